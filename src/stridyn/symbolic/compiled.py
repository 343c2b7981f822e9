"""The generated equations as a callable: ``f(q, qd, base=None)`` -> H, coriolis, gravity, A, d, B, G.

A derivation's code is written once to the user cache folder under a name made of a hash of what it
was generated from (the chain's names and numbers, parameter mode, generator version): the Python
module (:func:`stridyn.symbolic.emit.module_source`; numba caches its machine code next to it) and,
for the default ``backend="c"``, the C extension built from the same program
(:mod:`stridyn.symbolic.ckernel`). A later process neither re-derives nor re-compiles.

The cache is content-addressed and verified: a stamp file ``<name>.json`` beside the code holds the
sha256 of each file; code whose digest does not match its stamp (planted, truncated, edited) is never
run: :func:`generated` and :meth:`~stridyn.symbolic.derivation.Derivation.compile` build it again,
:class:`CompiledEOM` refuses it. Folders are created 0700, and a cache folder (or the
``STRIDYN_CACHE_DIR`` above it) writable by group or others is refused (:class:`~stridyn.errors.CacheError`).
A build that fails (non-finite numbers, a compiler error) leaves no file in the cache and no module
in ``sys.modules``. The folder is ``$STRIDYN_CACHE_DIR/symbolic``, else
``$XDG_CACHE_HOME/stridyn/symbolic``, else ``~/.cache/stridyn/symbolic``.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.machinery
import importlib.util
import json
import os
import shutil
import stat
import sys
import tempfile
from pathlib import Path
from typing import NamedTuple

import numpy as np

from stridyn._validation import as_float_array, check_option
from stridyn.errors import CacheError, GenerationError, InputError
from stridyn.symbolic.base import BaseState
from stridyn.symbolic.emit import module_source

#: native float64 (a singleton: ``dtype is _F64`` is the fast path's check, half the cost of ``==``)
_F64 = np.dtype(np.float64)

#: "c": the C extension (default); "numba": the Python module compiled by numba; "numpy": vectorised numpy
BACKENDS = ("c", "numba", "numpy")


class Dynamics(NamedTuple):
    """One evaluation of ``H q̈ + B·products + gravity = A F + d + τ`` (batched like ``q``).

    Attributes:
        H: mass matrix (..., n, n).
        coriolis: ``B @ products`` (..., n) [N m].
        gravity: gravity torque, left-hand side (..., n) [N m].
        A: tip-force transmission (..., n, 3) [m], force in tip-frame components.
        d: body-motion torque, right-hand side (..., n) [N m].
        B: velocity-product matrix (..., n, n(n+1)/2) [kg m^2]; None unless asked for (``with_B=True``):
            it is most of the arithmetic (at 10 joints 14 380 of 20 148 operations) and ``coriolis`` does
            not need it.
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
    for name in ("chain.py", "derivation.py", "emit.py", "recursion.py", "ckernel.py"):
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


def _unsafe(path: Path) -> bool:
    return bool(path.stat().st_mode & (stat.S_IWGRP | stat.S_IWOTH))


def secure_cache_dir() -> Path:
    """:func:`cache_dir`, created 0700 where missing, after checking that neither it nor the
    ``STRIDYN_CACHE_DIR`` above it is writable by group or others (where anyone could plant code).

    Raises:
        CacheError: such a folder, named with the fix; or a folder that cannot be created.
    """
    folder = cache_dir()
    for p in (folder.parent, folder):
        if p.exists() and p.is_dir() and _unsafe(p):
            raise CacheError(f"the equation cache folder {str(p)!r} is writable by group or others, so anyone could "
                             f"plant code in it: run `chmod go-w {p}` or set STRIDYN_CACHE_DIR to a private folder", str(p))
    try:
        folder.parent.mkdir(mode=0o700, parents=True, exist_ok=True)
        folder.mkdir(mode=0o700, exist_ok=True)
    except OSError as exc:
        raise CacheError(f"cannot create the equation cache folder {str(folder)!r}: {exc}", str(folder)) from None
    return folder


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _stamp(py_path: Path) -> dict:
    """The stamp beside a module: {file suffix: sha256}; empty when missing or unreadable."""
    try:
        data = json.loads(py_path.with_suffix(".json").read_text())
    except (OSError, ValueError):
        return {}
    return data.get("sha256", {}) if isinstance(data, dict) and isinstance(data.get("sha256"), dict) else {}


def verified(py_path: Path, backend: str) -> bool:
    """True when the module (and, for ``backend="c"``, its extension) exist and match their stamp."""
    stamp = _stamp(py_path)
    suffixes = (".py", ".so") if backend == "c" else (".py",)
    for suffix in suffixes:
        f = py_path.with_suffix(suffix)
        if suffix not in stamp or not f.is_file() or _digest(f) != stamp[suffix]:
            return False
    return True


def _module_name(py_path: Path, use_numba: bool) -> str:
    return f"stridyn_generated_{py_path.stem}" + ("" if use_numba else "_numpy")


def _import_python(py_path: Path, use_numba: bool):
    """Run the module from the bytes whose digest was checked (not a second read of the file)."""
    name = _module_name(py_path, use_numba)
    if name in sys.modules:
        return sys.modules[name]
    source = py_path.read_bytes()
    if hashlib.sha256(source).hexdigest() != _stamp(py_path).get(".py"):
        raise CacheError(f"generated module {str(py_path)!r} does not match its stamp: not run", str(py_path))
    spec = importlib.util.spec_from_file_location(name, py_path)
    mod = importlib.util.module_from_spec(spec)
    mod._USE_NUMBA = use_numba
    sys.modules[name] = mod
    try:
        # the source the stridyn generator wrote, verified above against the digest stored apart
        exec(compile(source, str(py_path), "exec"), mod.__dict__)  # noqa: S102
    except Exception as exc:
        sys.modules.pop(name, None)
        raise GenerationError(f"generated module {py_path.name} failed to build: {type(exc).__name__}: "
                              f"{str(exc)[:2000]}", py_path.name) from None
    return mod


def _import_extension(py_path: Path):
    so = py_path.with_suffix(".so")
    name = py_path.stem
    if name in sys.modules:
        return sys.modules[name]
    if _digest(so) != _stamp(py_path).get(".so"):
        raise CacheError(f"generated extension {str(so)!r} does not match its stamp: not loaded", str(so))
    loader = importlib.machinery.ExtensionFileLoader(name, str(so))
    spec = importlib.util.spec_from_file_location(name, so, loader=loader)
    mod = importlib.util.module_from_spec(spec)
    loader.exec_module(mod)
    sys.modules[name] = mod
    return mod


def _publish(folder: Path, key: str, der, backend: str) -> Path:
    """Write (and for "c" compile) ``der``'s code in a private scratch folder, then move it in place,
    stamp last; nothing is left behind when any step fails."""
    from stridyn.symbolic import ckernel

    py_path = folder / f"{key}.py"
    tmp = Path(tempfile.mkdtemp(dir=folder, prefix=".build-"))
    moved: list[Path] = []
    try:
        files = {".py": tmp / f"{key}.py"}
        files[".py"].write_text(module_source(der))
        if backend == "c":
            files[".so"] = tmp / f"{key}.so"
            ckernel.build(ckernel.c_source(der, key), tmp / f"{key}.c", files[".so"])
        stamp = _stamp(py_path) if verified(py_path, "numba") else {}
        stamp.update({suffix: _digest(f) for suffix, f in files.items()})
        (tmp / f"{key}.json").write_text(json.dumps({"key": key, "sha256": stamp}, indent=1))
        for suffix in (*files, ".json"):  # atomic renames: a parallel process never reads a half-written file
            target = py_path.with_suffix(suffix)
            os.replace(tmp / f"{key}{suffix}", target)
            moved.append(target)
    except BaseException:
        for f in moved:
            f.unlink(missing_ok=True)
        raise
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return py_path


def _discard(py_path: Path) -> None:
    """Remove a module's files, stamp and loaded modules (after a failed build or load)."""
    for suffix in (".py", ".so", ".json", ".c"):
        py_path.with_suffix(suffix).unlink(missing_ok=True)
    for name in (_module_name(py_path, True), _module_name(py_path, False), py_path.stem):
        sys.modules.pop(name, None)
    shutil.rmtree(py_path.parent / "__pycache__" / py_path.stem, ignore_errors=True)
    for f in (py_path.parent / "__pycache__").glob(f"{py_path.stem}*"):
        f.unlink(missing_ok=True)


class _Scratch(Dynamics):
    """Outputs of one state that are views of one flat buffer (``_buf``), from :meth:`CompiledEOM.allocate`."""


def _b_scratch(fn, n: int, npairs: int):
    """``fn`` (a numba or numpy entry point that always writes B) taking ``B=None``: B then goes to scratch."""
    def call(q, qd, base, gp, H, coriolis, gravity, A, d, B, G):
        if B is None:
            B = np.zeros(H.shape[:-2] + (n, npairs))
        fn(q, qd, base, gp, H, coriolis, gravity, A, d, B, G)
    return call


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
        backend: ``"c"``, ``"numba"`` or ``"numpy"``.

    Raises:
        CacheError: the code at ``path`` does not match its stamp (it is not run).
        GenerationError: the module failed to build (e.g. a numba error; nothing stays in ``sys.modules``).
    """

    def __init__(self, path: Path, backend: str = "c"):
        self.backend = check_option(backend, "backend", BACKENDS)
        self.path = Path(path)
        if not verified(self.path, self.backend):
            raise CacheError(f"generated code {str(self.path)!r} is missing or does not match its stamp "
                             f"{str(self.path.with_suffix('.json'))!r}: not run (derive and compile again)",
                             str(self.path))
        self.module = _import_python(self.path, self.backend == "numba")
        m = self.module
        self.joints, self.products, self.n = tuple(m.JOINTS), tuple(m.PRODUCTS), int(m.N_JOINTS)
        self.parameter_names = tuple(p[0] for p in m.PARAMETERS)
        self.parameters = np.array([p[1] for p in m.PARAMETERS], dtype=float)
        self.gravity = np.array(m.GRAVITY, dtype=float)
        self._gp = np.concatenate([self.gravity, self.parameters])
        self._one_flat = self._one_new = None
        npairs = len(self.products)
        if self.backend == "numpy":
            self._into = _b_scratch(m.evaluate_numpy_into, self.n, npairs)
            self._one_into = _b_scratch(lambda q, qd, base, gp, *o: m.evaluate_numpy_into(
                q[None], qd[None], base, gp, *(x[None] for x in o)), self.n, npairs)
        elif self.backend == "numba":
            self._into, self._one_into = _b_scratch(m.evaluate_into, self.n, npairs), \
                _b_scratch(m.evaluate_one_into, self.n, npairs)
            self._one_flat = m.evaluate_one_flat
        else:  # the extension takes B=None (then skips what only B needs) and writes every entry
            ext = _import_extension(self.path)
            self._into, self._one_into, self._one_flat, self._one_new = ext.rows, ext.one_into, ext.one_flat, ext.one_new
        self._rest = BaseState()
        self._shapes = ((self.n, self.n), (self.n,), (self.n,), (self.n, 3), (self.n,), (self.n, npairs), (self.n, 3))

    def allocate(self, N: int | None = None, *, with_B: bool = False) -> Dynamics:
        """Zeroed outputs for ``out=``: one state (``N=None``) or a batch of N (scratch space reused
        across calls, as Pinocchio's ``data``); B is None unless ``with_B`` (then calls into these
        outputs compute B)."""
        if N is None:
            if self.backend == "c":  # the extension's flat layout: H, coriolis, gravity, A, d, G, then B
                sizes = [int(np.prod(s)) for s in self._shapes]
                order = (0, 1, 2, 3, 4, 6, 5) if with_B else (0, 1, 2, 3, 4, 6)
                buf = np.zeros(sum(sizes[k] for k in order))
                views, at = [None] * 7, 0
                for k in order:
                    views[k] = buf[at:at + sizes[k]].reshape(self._shapes[k])
                    at += sizes[k]
            else:
                buf, views = self.module.allocate_flat()
                views = list(views)
                if not with_B:
                    views[5] = None
            out = _Scratch(*views)
            out._buf = buf
            return out
        out = [np.zeros((int(N),) + s) for s in self._shapes]
        if not with_B:
            out[5] = None
        return Dynamics(*out)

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
                 out: Dynamics | None = None, with_B: bool = False) -> Dynamics:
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
                B is computed into them when ``out.B`` is an array (``allocate(..., with_B=True)``).
            with_B: also compute the velocity-product matrix B (default: ``B`` is None; ``coriolis``
                is there either way). With ``out``, ``out.B`` decides.

        Returns:
            :class:`Dynamics` (``out`` itself when given), without a leading axis for a single state.

        Raises:
            InputError: wrong shapes, non-finite values (the message names the input), a ``base`` that
                is not a :class:`BaseState` or has a batch size other than 1 or N, an ``out`` of the
                wrong shapes, ``with_B=True`` with an ``out`` that has no B.
        """
        if parameters is None and gravity is None and self._one_new is not None:
            # the C extension's one-state entry points check the arrays themselves (exact float64 ndarrays,
            # shapes, finiteness) and raise on anything else, which the paths below then take
            try:
                if out is None:  # the default call: fresh arrays filled by the extension
                    return self._one_new(q, qd, (base or self._rest).packed, self._gp, Dynamics, with_B)
                if type(out) is _Scratch and not (with_B and out.B is None):  # into reused scratch
                    self._one_flat(q, qd, self._rest.packed if base is None else base.packed, self._gp, out._buf)
                    return out
            except Exception:  # noqa: BLE001 - a batch, or anything unusual: below
                pass
        # fast path for float64 arrays (anything else, a list or strings or bools, takes the checks that
        # name it: numba would cast them); the compiled code checks shapes and values
        if (parameters is None and gravity is None and type(q) is np.ndarray and q.dtype is _F64
                and type(qd) is np.ndarray and qd.dtype is _F64 and not (with_B and out is not None and out.B is None)):
            try:
                if type(out) is _Scratch and self._one_flat is not None:  # one state into reused scratch
                    self._one_flat(q, qd, self._rest.packed if base is None else base.packed, self._gp, out._buf)
                    return out
                if q.ndim == 1:
                    if out is None:
                        out = Dynamics(*[np.zeros(s) if k != 5 or with_B else None for k, s in enumerate(self._shapes)])
                    self._one_into(q, qd, (base or self._rest).packed, self._gp, *out)
                    return out
                if out is None:
                    out = self.allocate(q.shape[0], with_B=with_B)
                self._into(q, qd, (base or self._rest).packed, self._gp, *out)
                return out
            except Exception:  # noqa: BLE001 - anything unusual is re-done below with the checks that name it
                pass
        return self._checked(q, qd, base, parameters, gravity, out, with_B)

    def _checked(self, q, qd, base, parameters, gravity, out, with_B=False) -> Dynamics:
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
            out = self.allocate(None if scalar else N, with_B=with_B)
        else:
            lead = () if scalar else (N,)
            if not isinstance(out, Dynamics) or any(
                    not (k == 5 and o is None) and (type(o) is not np.ndarray or o.shape != lead + s
                                                    or o.dtype != np.float64 or not o.flags.c_contiguous)
                    for k, (o, s) in enumerate(zip(out, self._shapes))):
                raise InputError(f"out must come from allocate({None if scalar else N})", out)
            if with_B and out.B is None:
                raise InputError(f"with_B=True needs an out with B: allocate({None if scalar else N}, with_B=True)",
                                 with_B)
        (self._one_into if scalar else self._into)(q, qd, base.packed, gp, *out)
        return out

    def __repr__(self) -> str:
        return f"CompiledEOM({self.module.ROBOT!r}: {' -> '.join(self.joints)}, backend={self.backend!r})"


def _array(x, name: str) -> np.ndarray:
    """``x`` as a C-contiguous, writable float64 array after the project's one check of real numbers
    (:func:`stridyn._validation.as_float_array`: no str, bool, complex or object values)."""
    a = as_float_array(x, name)
    # writable too: the kernels' explicit numba signatures take no read-only (e.g. broadcast) arrays
    return np.require(a, dtype=float, requirements=("C", "W"))


def load(chain, mode: str, backend: str = "c") -> CompiledEOM | None:
    """The cached code of a chain (:class:`~stridyn.symbolic.chain.Chain`) and parameter mode, or None
    when there is none that matches its stamp (then derive and :func:`compile_derivation`).

    Raises:
        CacheError: an unsafe cache folder (see :func:`secure_cache_dir`).
    """
    backend = check_option(backend, "backend", BACKENDS)
    path = secure_cache_dir() / f"{module_key(chain, mode)}.py"
    return CompiledEOM(path, backend) if verified(path, backend) else None


def compile_derivation(der, backend: str = "c") -> CompiledEOM:
    """Write ``der``'s code (a :class:`~stridyn.symbolic.derivation.Derivation`) to the cache folder unless a
    copy matching its stamp is there, and load it.

    Raises:
        CacheError: an unsafe cache folder.
        GenerationError: non-finite numbers, a compiler or numba failure (nothing is left in the cache).
    """
    backend = check_option(backend, "backend", BACKENDS)
    folder = secure_cache_dir()
    key = module_key(der.chain, der.mode)
    path = folder / f"{key}.py"
    if not verified(path, backend):
        for name in (_module_name(path, True), _module_name(path, False), key):
            sys.modules.pop(name, None)  # a stale module of the same name must not be reused
        _publish(folder, key, der, backend)
    try:
        return CompiledEOM(path, backend)
    except GenerationError:
        _discard(path)
        raise
