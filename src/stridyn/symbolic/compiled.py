"""The generated equations as a callable: ``f(q, qd, base=None)`` -> H, coriolis, gravity, A, d, B, G.

A derivation's module (:func:`stridyn.symbolic.emit.module_source`) is written once to the user
cache folder under a name made of a hash of what it was generated from (the chain's names and numbers,
parameter mode, generator version), and imported from there; numba caches its machine code next to
it (``__pycache__``), so a later process neither re-derives nor re-compiles. The folder is
``$STRIDYN_CACHE_DIR/symbolic``, else ``$XDG_CACHE_HOME/stridyn/symbolic``, else
``~/.cache/stridyn/symbolic``.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import os
import sys
import tempfile
from pathlib import Path
from typing import NamedTuple

import numpy as np

from stridyn._validation import check_option
from stridyn.errors import InputError
from stridyn.symbolic.base import BaseState
from stridyn.symbolic.emit import module_source

BACKENDS = ("numba", "numpy")


class Dynamics(NamedTuple):
    """One evaluation of ``H q̈ + B·products + gravity = A F + d + τ`` (batched like ``q``).

    Attributes:
        H: mass matrix (..., n, n).
        coriolis: ``B @ products`` (..., n) [N m].
        gravity: gravity torque, left-hand side (..., n) [N m].
        A: tip-force transmission (..., n, 3) [m], force in tip-frame components.
        d: body-motion torque, right-hand side (..., n) [N m].
        B: velocity-product matrix (..., n, n(n+1)/2).
        G: gravity torque per unit gravity component (root-frame components) (..., n, 3) [kg m].
    """

    H: np.ndarray
    coriolis: np.ndarray
    gravity: np.ndarray
    A: np.ndarray
    d: np.ndarray
    B: np.ndarray
    G: np.ndarray


def cache_dir() -> Path:
    """Folder of generated modules (and numba's cache of them); see the module docstring."""
    if os.environ.get("STRIDYN_CACHE_DIR"):
        root = Path(os.environ["STRIDYN_CACHE_DIR"])
    elif os.environ.get("XDG_CACHE_HOME"):
        root = Path(os.environ["XDG_CACHE_HOME"]) / "stridyn"
    else:
        root = Path.home() / ".cache" / "stridyn"
    return root / "symbolic"


@functools.lru_cache(maxsize=1)
def _generator_version() -> str:
    here = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for name in ("chain.py", "derive.py", "emit.py"):
        h.update((here / name).read_bytes())
    return h.hexdigest()[:12]


def module_key(chain, mode: str) -> str:
    """Cache name of the module generated from a chain (:class:`~stridyn.symbolic.chain.Chain`): a hash
    of the generator's source, the parameter mode and every number and name of the chain (joints, axes,
    placements, bodies, tip, gravity), so two descriptions that differ only outside the chain share it."""
    parts = [_generator_version(), mode, chain.description.name, chain.root, chain.tip,
             np.asarray(chain.tip_rotation).tobytes().hex(), np.asarray(chain.tip_translation).tobytes().hex(),
             np.asarray(chain.gravity).tobytes().hex()]
    for j in chain.joints:
        parts += [j.name, j.kind, str(j.nq)] + [np.asarray(a, dtype=float).tobytes().hex() for a in (
            j.axis, j.rotation, j.translation, [j.mass], j.com, j.inertia)]
    return "eom_" + hashlib.sha256("\n".join(parts).encode()).hexdigest()[:24]


def _import(path: Path):
    name = f"stridyn_generated_{path.stem}"
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


def _write(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
    with os.fdopen(fd, "w") as fh:
        fh.write(text)
    os.replace(tmp, path)  # atomic: parallel processes never import a half-written file


class _Scratch(Dynamics):
    """Outputs of one state that are views of one flat buffer (``_buf``), from :meth:`CompiledEOM.allocate`."""


class CompiledEOM:
    """Callable generated equations of one leg.

    Attributes:
        module: the generated module (``evaluate``, ``evaluate_one``, ``*_into``, ``PARAMETERS``).
        path: its file.
        joints, products: joint names root to tip; velocity-product pairs (1-based, j <= k).
        n: number of joints.
        parameters: default parameter vector (the description's values; empty when numeric).
        parameter_names: names of its entries.
        gravity: default gravity vector, world components [m/s^2] (the description's).
        backend: ``"numba"`` or ``"numpy"``.
    """

    def __init__(self, path: Path, backend: str = "numba"):
        self.backend = check_option(backend, "backend", BACKENDS)
        self.path = Path(path)
        self.module = _import(self.path)
        m = self.module
        self.joints, self.products, self.n = tuple(m.JOINTS), tuple(m.PRODUCTS), int(m.N_JOINTS)
        self.parameter_names = tuple(p[0] for p in m.PARAMETERS)
        self.parameters = np.array([p[1] for p in m.PARAMETERS], dtype=float)
        self.gravity = np.array(m.GRAVITY, dtype=float)
        self._gp = np.concatenate([self.gravity, self.parameters])
        self._one_flat = m.evaluate_one_flat if self.backend == "numba" else None
        if self.backend == "numpy":
            self._into = m.evaluate_numpy_into
            self._one_into = lambda q, qd, base, gp, *o: m.evaluate_numpy_into(q[None], qd[None], base, gp,
                                                                              *(x[None] for x in o))
        else:
            self._into, self._one_into = m.evaluate_into, m.evaluate_one_into
        self._rest = BaseState()
        self._shapes = ((self.n, self.n), (self.n,), (self.n,), (self.n, 3), (self.n,), (self.n, len(self.products)),
                        (self.n, 3))

    def allocate(self, N: int | None = None) -> Dynamics:
        """Zeroed outputs for ``out=``: one state (``N=None``) or a batch of N (scratch space reused
        across calls, as Pinocchio's ``data``)."""
        if N is None:
            buf, views = self.module.allocate_flat()
            out = _Scratch(*views)
            out._buf = buf
            return out
        return Dynamics(*self.module.allocate(int(N)))

    def parameter_vector(self, values) -> np.ndarray:
        """A parameter vector from a mapping name -> value (missing names keep their default) or an
        array of :attr:`parameter_names`' length.

        Raises:
            InputError: unknown names, wrong length or non-finite values.
        """
        if isinstance(values, dict):
            unknown = set(values) - set(self.parameter_names)
            if unknown:
                raise InputError(f"unknown parameters {sorted(unknown)}; known: {', '.join(self.parameter_names)}",
                                 sorted(unknown))
            p = self.parameters.copy()
            for k, v in values.items():
                p[self.parameter_names.index(k)] = float(v)
            values = p
        p = np.require(values, dtype=float, requirements=("C", "W"))
        if p.shape != self.parameters.shape or not np.isfinite(p).all():
            raise InputError(f"parameters must be {len(self.parameters)} finite numbers "
                             f"({', '.join(self.parameter_names)}), got {p.tolist()}", values)
        return p

    def __call__(self, q, qd, base: BaseState | None = None, *, parameters=None, gravity=None,
                 out: Dynamics | None = None) -> Dynamics:
        """Evaluate at one state (``q`` of shape (n,)) or a batch (``q`` of shape (N, n)).

        Args:
            q: joint positions (n,) or (N, n) [rad or m], root to tip.
            qd: joint rates, same shape [rad/s or m/s].
            base: motion of the root (:class:`~stridyn.symbolic.base.BaseState`, one state or N);
                ``None`` = at rest, identity attitude.
            parameters: parameter values (symbolic derivations), mapping or vector; default: the
                description's.
            gravity: gravity vector, world components [m/s^2]; default: the description's.
            out: outputs from :meth:`allocate` to write into (no allocation); default: fresh arrays.

        Returns:
            :class:`Dynamics` (``out`` itself when given), without a leading axis for a single state.

        Raises:
            InputError: wrong shapes, non-finite values (the message names the input), a ``base`` that
                is not a :class:`BaseState` or has a batch size other than 1 or N, an ``out`` of the
                wrong shapes.
        """
        if parameters is None and gravity is None:  # fast path: the compiled code checks shapes and values
            try:
                if type(out) is _Scratch and self._one_flat is not None:  # one state into reused scratch
                    self._one_flat(q, qd, self._rest.packed if base is None else base.packed, self._gp, out._buf)
                    return out
                if q.ndim == 1:
                    if out is None:
                        out = Dynamics(*[np.zeros(s) for s in self._shapes])
                    self._one_into(q, qd, (base or self._rest).packed, self._gp, *out)
                    return out
                if out is None:
                    out = self.allocate(q.shape[0])
                self._into(q, qd, (base or self._rest).packed, self._gp, *out)
                return out
            except Exception:  # noqa: BLE001 - anything unusual is re-done below with the checks that name it
                pass
        return self._checked(q, qd, base, parameters, gravity, out)

    def _checked(self, q, qd, base, parameters, gravity, out) -> Dynamics:
        q, qd = _array(q, "q"), _array(qd, "qd")
        if q.shape[-1:] != (self.n,) or q.ndim > 2 or qd.shape != q.shape:
            raise InputError(f"q and qd must both have shape ({self.n},) or (N, {self.n}) for joints "
                             f"{', '.join(self.joints)}; got {q.shape} and {qd.shape}", (q.shape, qd.shape))
        if base is None:
            base = self._rest
        elif not isinstance(base, BaseState):
            raise InputError(f"base must be a BaseState or None, got {base!r}", base)
        g = self.gravity if gravity is None else _array(gravity, "gravity")
        if g.shape != (3,):
            raise InputError(f"gravity must have shape (3,), got {g.shape}", gravity)
        p = self.parameters if parameters is None else self.parameter_vector(parameters)
        gp = np.concatenate([g, p])
        scalar = q.ndim == 1
        N = 1 if scalar else q.shape[0]
        if base.size not in (1, N):
            raise InputError(f"base has {base.size} states for {N} configuration(s)", base.size)
        for name, a in (("q", q), ("qd", qd), ("gravity", g)):
            if not np.isfinite(a).all():
                raise InputError(f"{name} must be finite, got {a.tolist()}", a)
        if out is None:
            out = self.allocate(None if scalar else N)
        else:
            want = self.allocate(None if scalar else N)
            if not isinstance(out, Dynamics) or any(
                    type(o) is not np.ndarray or o.shape != w.shape or o.dtype != np.float64 or not o.flags.c_contiguous
                    for o, w in zip(out, want)):
                raise InputError(f"out must come from allocate({None if scalar else N})", out)
        (self._one_into if scalar else self._into)(q, qd, base.packed, gp, *out)
        return out

    def __repr__(self) -> str:
        return f"CompiledEOM({self.module.ROBOT!r}: {' -> '.join(self.joints)}, backend={self.backend!r})"


def _array(x, name: str) -> np.ndarray:
    if isinstance(x, (str, bytes)) or x is None:
        raise InputError(f"{name} must be a numeric array, got {x!r}", x)
    try:
        # writable too: the kernels' explicit numba signatures take no read-only (e.g. broadcast) arrays
        a = np.require(x, dtype=float, requirements=("C", "W"))
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a numeric array, got {x!r}", x) from None
    return a


def compile_derivation(der, backend: str = "numba") -> CompiledEOM:
    """Write ``der``'s module (a :class:`~stridyn.symbolic.derive.Derivation`) to the cache folder (if not
    there) and load it."""
    backend = check_option(backend, "backend", BACKENDS)
    ch = der.chain
    path = cache_dir() / f"{module_key(ch, der.mode)}.py"
    if not path.exists():
        _write(path, module_source(der))
    return CompiledEOM(path, backend)
