"""Equations of motion of one leg on a moving body, generated from the recursive algorithms with sympy.

For the chain of :mod:`stridyn.symbolic.chain`, :func:`derive` runs the composite-rigid-body and
Newton–Euler recursions once on symbols (:mod:`stridyn.symbolic.recursion`): every intermediate
element that is neither zero nor a number becomes a temporary, shared wherever it recurs, so the cost
grows with the operation count of the algorithms (SYMORO, RobCoGen) instead of the size of the expanded
entries. The code is written from those temporaries (:mod:`stridyn.symbolic.emit`); the closed-form
entries of ``H q̈ + B·products + gravity = A F + d + τ`` (:attr:`Derivation.H` ...) are the temporaries
substituted back, built only when asked. The body motion enters only through d, gravity through G.
See ``docs/symbolic.md`` for the convention.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import sympy as sp

from stridyn import descriptions
from stridyn._validation import check_option
from stridyn.symbolic import compiled, emit, recursion
from stridyn.symbolic.chain import Chain, exact as _exact, load_chain

PARAMETER_MODES = ("numeric", "symbolic")
def _number(x: float) -> sp.Expr:
    return sp.S.Zero if x == 0.0 else (sp.Integer(int(x)) if float(x).is_integer() else sp.Float(float(x)))


@dataclass
class Derivation:
    """A leg's equations of motion in closed form (sympy), with the chain they came from.

    ``H q̈ + B·products + gravity = A F + d + τ`` with, for n joints (root to tip) — H, B, G, A, d,
    gravity and coriolis are sympy matrices in closed form, built from :attr:`tape` on first access
    (seconds for a 7-joint chain with generic frames; the generated code never needs them):

    Attributes:
        chain: the :class:`~stridyn.symbolic.chain.Chain`.
        joints: joint names, root to tip.
        q, qd: joint positions [rad or m] and rates, symbols ``q1..qn``, ``qd1..qdn``.
        H: (n, n) mass matrix [kg m^2 for revolute rows/columns].
        products: the velocity products, pairs (j, k) of 1-based joint indices, j ≤ k, in the order
            (1,1), (1,2), ..., (1,n), (2,2), ..., (n,n); ``product_terms`` are the sympy products qd_j qd_k.
        B: (n, n(n+1)/2) velocity-product matrix; column c multiplies ``product_terms[c]``.
        G: (n, 3) gravity torque per unit gravity component, gravity in root-frame components [kg m]:
            ``gravity = G @ (R^T g_world)``.
        A: (n, 3) tip-force transmission, ``A = J_tip,linear^T`` with the tip-frame Jacobian [m]: A @ F
            is the joint torque of a force F at the tip frame origin given in tip-frame components.
        d: (n,) body-motion torque (right-hand side) from the root's angular velocity ``omega``,
            angular acceleration ``alpha`` and the classical linear acceleration ``accel`` of its origin,
            all root-frame components [N m].
        gravity: (n,) ``G @ (R^T g)`` with ``R`` (symbols R11..R33, root to world) and ``g`` (symbols
            gx, gy, gz, world components [m/s^2]).
        coriolis: (n,) ``B @ product_terms`` [N m].
        omega, alpha, accel, rotation, gravity_world: the input symbols (3,), (3,), (3,), (3, 3), (3,).
        parameters: symbol -> description value, for ``parameters="symbolic"`` (empty when numeric).
        parameter_names: the symbols' meaning, symbol name -> text.
        mode: ``"numeric"`` or ``"symbolic"``.
        seconds: wall time of the derivation [s].
    """

    chain: Chain
    joints: tuple[str, ...]
    q: tuple[sp.Symbol, ...]
    qd: tuple[sp.Symbol, ...]
    products: tuple[tuple[int, int], ...]
    product_terms: tuple[sp.Expr, ...]
    omega: tuple[sp.Symbol, ...]
    alpha: tuple[sp.Symbol, ...]
    accel: tuple[sp.Symbol, ...]
    rotation: sp.Matrix
    gravity_world: tuple[sp.Symbol, ...]
    parameters: dict[sp.Symbol, float] = field(default_factory=dict)
    parameter_names: dict[str, str] = field(default_factory=dict)
    mode: str = "numeric"
    seconds: float = 0.0
    #: the recursion's straight-line program and its outputs (nested lists of tape values), see
    #: :mod:`stridyn.symbolic.recursion`; the matrices below are these expanded
    tape: recursion.Tape = field(default=None, repr=False)
    outputs: dict = field(default_factory=dict, repr=False)
    _closed: dict = field(default_factory=dict, repr=False)

    def _matrix(self, name: str) -> sp.Matrix:
        """The closed form of output ``name``: its temporaries substituted back (built once, on first use)."""
        if name not in self._closed:
            rows = self.outputs[name]
            if rows and isinstance(rows[0], list):
                flat = self.tape.expand([x for r in rows for x in r])
                self._closed[name] = sp.Matrix(len(rows), len(rows[0]), flat)
            else:
                self._closed[name] = sp.Matrix(self.tape.expand(rows))
        return self._closed[name]

    H = property(lambda self: self._matrix("H"), doc="(n, n) mass matrix, closed form.")
    B = property(lambda self: self._matrix("B"), doc="(n, n(n+1)/2) velocity-product matrix, closed form.")
    G = property(lambda self: self._matrix("G"), doc="(n, 3) gravity torque per unit gravity, closed form.")
    A = property(lambda self: self._matrix("A"), doc="(n, 3) tip-force transmission, closed form.")
    d = property(lambda self: self._matrix("d"), doc="(n,) body-motion torque, closed form.")
    gravity = property(lambda self: self._matrix("gravity"), doc="(n,) gravity torque, closed form.")
    coriolis = property(lambda self: self._matrix("coriolis"), doc="(n,) velocity-product torque, closed form.")

    def structure(self) -> dict[str, sp.Expr]:
        """Every entry as :meth:`entries` names them, but as the recursion's value (a number, a symbol or a
        temporary of :attr:`tape`) instead of the closed form: cheap at any size; zero where the entry is
        structurally zero."""
        out = self.outputs
        n = self.n
        res = {f"H[{i + 1},{j + 1}]": out["H"][i][j] for i in range(n) for j in range(i, n)}
        for name in ("B", "G", "A"):
            res.update({f"{name}[{i + 1},{j + 1}]": v for i, row in enumerate(out[name]) for j, v in enumerate(row)})
        res.update({f"d[{i + 1}]": v for i, v in enumerate(out["d"])})
        return res

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.joints)

    def matrices(self) -> dict[str, sp.Matrix]:
        """The entry-bearing matrices by name: H, B, G, A, d."""
        return {"H": self.H, "B": self.B, "G": self.G, "A": self.A, "d": self.d}

    def entries(self) -> dict[str, sp.Expr]:
        """Every entry, named ``"H[1,1]"`` (1-based; H upper triangle only, it is symmetric), ``"B[i,c]"``
        (c = column of :attr:`products`), ``"G[i,a]"``, ``"A[i,a]"``, ``"d[i]"``."""
        out: dict[str, sp.Expr] = {}
        n = self.n
        for i in range(n):
            for j in range(i, n):
                out[f"H[{i + 1},{j + 1}]"] = self.H[i, j]
        for name in ("B", "G", "A"):
            M = getattr(self, name)
            for i in range(M.rows):
                for j in range(M.cols):
                    out[f"{name}[{i + 1},{j + 1}]"] = M[i, j]
        for i in range(n):
            out[f"d[{i + 1}]"] = self.d[i]
        return out

    def entry(self, name: str, *, simplify: bool | str = False) -> sp.Expr:
        """One entry by name (as :meth:`entries` names them). ``simplify``: ``False`` the expression as
        derived; ``"trig"`` the readable form in the same symbols (sums of angles, numbers below 1e-12 of
        the matrix dropped, floats to 15 digits); ``"grouped"`` (symbolic parameters) written in the base
        parameters (``stridyn.symbolic.readable.grouped_constants(der)``); ``True`` what :meth:`to_latex` prints: grouped when
        symbolic, trig when numeric. See :mod:`stridyn.symbolic.readable`.

        Raises:
            InputError: not an entry name of this leg, or a ``simplify`` it does not know.
        """
        from stridyn.symbolic import readable

        return readable.entry(self, name, simplify, rederive=derive)

    def symbols(self) -> dict[str, sp.Symbol]:
        """Every symbol an entry may contain, by name (joint variables, body motion, parameters)."""
        syms = [*self.q, *self.qd, *self.omega, *self.alpha, *self.accel, *self.rotation, *self.gravity_world,
                *self.parameters]
        return {s.name: s for s in syms}

    def to_latex(self, *, shorthand: bool = False) -> str:
        """Every entry as a LaTeX equation line (``H_{1,1} = ...``) in its readable form, the grouped
        constants first for symbolic parameters; see :func:`stridyn.symbolic.emit.latex`.
        ``shorthand=True``: the printed form of :meth:`printed` instead, its definitions first."""
        if shorthand:
            return self.printed().to_latex()
        return emit.latex(self, derive)

    def printed(self, names=None, *, common: str | None = "matrix"):
        """The entries as a paper prints them (:func:`stridyn.symbolic.shorthand.printed`): trigonometric
        shorthand ``s234 = sin(q2 + q3 + q4)`` [angles in rad], factored, the grouped constants (symbolic
        parameters) and common parts named once (``u1, u2, ...``; ``common``: within each matrix,
        ``"all"`` across them, ``None`` none); a
        :class:`~stridyn.symbolic.shorthand.Printed` whose ``expand`` gives each entry back."""
        from stridyn.symbolic import shorthand

        return shorthand.printed(self, names, common=common, rederive=derive)

    def compile(self, backend: str = "c"):
        """The callable ``f(q, qd, base=None, *, parameters=None)`` (see
        :class:`stridyn.symbolic.compiled.CompiledEOM`); ``backend="c"`` (default) is the C extension
        built with the machine's compiler, ``"numba"`` the Python module compiled by numba,
        ``"numpy"`` the readable vectorised path (all cached on disk, verified by digest)."""
        return compiled.compile_derivation(self, backend=backend)

    def to_python(self, path: str | Path) -> Path:
        """Write a standalone module (numpy; numba if installed; no stridyn import) to ``path``."""
        path = Path(path)
        path.write_text(emit.module_source(self))
        return path

    def __repr__(self) -> str:
        return (f"Derivation({self.chain.description.name!r}, {self.chain.root} -> {self.chain.tip}, joints="
                f"{list(self.joints)}, parameters={self.mode!r}, {self.seconds:.2f} s)")


def parameter_table(chain: Chain) -> dict[str, tuple[float, str]]:
    """Every number of the chain the derivation uses, by the symbol name ``parameters="symbolic"`` gives
    it: name -> (value in the description, meaning). Joint k = 1..n root to tip: ``px<k>, py<k>, pz<k>``
    origin of joint k in the previous frame [m]; ``m<k>`` mass [kg], ``cx<k>..`` centre of mass [m] and
    ``Ixx<k>, Iyy<k>, Izz<k>, Ixy<k>, Ixz<k>, Iyz<k>`` inertia about it [kg m^2] of joint k's body, in
    joint-k frame; ``px_tip..`` the tip frame origin in the last joint frame [m]."""
    out: dict[str, tuple[float, str]] = {}
    for k, jt in enumerate(chain.joints, start=1):
        for i, a in enumerate("xyz"):
            out[f"p{a}{k}"] = (float(jt.translation[i]), f"origin of joint {jt.name} in the previous frame, {a} [m]")
        out[f"m{k}"] = (jt.mass, f"mass of {jt.name}'s body [kg]")
        for i, a in enumerate("xyz"):
            out[f"c{a}{k}"] = (float(jt.com[i]), f"centre of mass of {jt.name}'s body, joint frame, {a} [m]")
        for nm, (i, j) in zip(_INERTIA, ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))):
            out[f"I{nm}{k}"] = (float(jt.inertia[i, j]), f"inertia of {jt.name}'s body about its CM, joint frame, "
                                                         f"{nm} [kg m^2]")
    for i, a in enumerate("xyz"):
        out[f"p{a}_tip"] = (float(chain.tip_translation[i]), f"tip frame origin in the last joint frame, {a} [m]")
    return out


_INERTIA = ("xx", "yy", "zz", "xy", "xz", "yz")


class _Params:
    """Numbers of the chain as sympy values: floats, or named symbols (``parameters="symbolic"``)."""

    def __init__(self, chain: Chain, symbolic: bool):
        self.table = parameter_table(chain)
        self.symbolic = symbolic
        self.values: dict[sp.Symbol, float] = {}
        self.names: dict[str, str] = {}

    def __call__(self, name: str) -> sp.Expr:
        value, meaning = self.table[name]
        if not self.symbolic or value == 0.0:  # a zero of the description is structure: it stays 0
            return _number(value)
        s = sp.Symbol(name, real=True)
        self.values[s] = value
        self.names[name] = meaning
        return s


def derive(source: str | Path | descriptions.RobotDescription, tip: str, *, root: str | None = None,
           parameters: str = "numeric", hold: dict[str, float] | None = None) -> Derivation:
    """Derive H, B, G, A and d of the leg from ``root`` to ``tip`` in closed form.

    Args:
        source: bundled name, example-robot-data name, URDF/Xacro path or ``RobotDescription``.
        tip: frame at the end of the leg (force point of A).
        root: frame whose motion is prescribed (body, or any frame above ``tip``); default: the
            free-flyer body.
        hold: values of the joints on branches off the chain, name -> [rad or m] (default: neutral);
            see :func:`~stridyn.symbolic.chain.load_chain`.
        parameters: ``"numeric"`` (the description's numbers substituted) or ``"symbolic"`` (every
            non-zero number of :func:`parameter_table` kept as a symbol of that name; zeros of the
            description are structure and stay 0).

    Returns:
        The :class:`Derivation`.

    Raises:
        UnknownOptionError: ``parameters`` is not ``"numeric"`` or ``"symbolic"``.
        InputError: as :func:`stridyn.symbolic.chain.load_chain` (unknown frame, unsupported joint, bad hold).
    """
    mode = check_option(parameters, "parameters", PARAMETER_MODES)
    t0 = time.perf_counter()
    chain = load_chain(source, tip, root=root, hold=hold)
    P = _Params(chain, mode == "symbolic")
    n = len(chain.joints)
    q = tuple(sp.Symbol(f"q{k + 1}", real=True) for k in range(n))
    qd = tuple(sp.Symbol(f"qd{k + 1}", real=True) for k in range(n))
    omega = tuple(sp.symbols("omega_x omega_y omega_z", real=True))
    alpha = tuple(sp.symbols("alpha_x alpha_y alpha_z", real=True))
    accel = tuple(sp.symbols("accel_x accel_y accel_z", real=True))
    rotation = sp.Matrix(3, 3, sp.symbols("R11 R12 R13 R21 R22 R23 R31 R32 R33", real=True))
    g_world = tuple(sp.symbols("gx gy gz", real=True))
    tape, outputs = recursion.unroll(chain, P, q, qd, omega, alpha, accel, rotation, g_world, _exact)
    pairs = tuple((j, k) for j in range(n) for k in range(j, n))
    terms = tuple(qd[j] * qd[k] for j, k in pairs)
    return Derivation(chain, chain.names, q, qd, tuple((j + 1, k + 1) for j, k in pairs), terms, omega, alpha,
                      accel, rotation, g_world, P.values, P.names, mode, time.perf_counter() - t0, tape, outputs)


def generated(source, tip: str, *, root: str | None = None, parameters: str = "numeric",
              backend: str = "c", hold: dict[str, float] | None = None) -> compiled.CompiledEOM:
    """The compiled equations of a leg, derived only if no cached module exists for these inputs.

    Args:
        source, tip, root, parameters, hold: as :func:`stridyn.symbolic.derive`.
        backend: ``"c"``, ``"numba"`` or ``"numpy"``.

    Returns:
        :class:`CompiledEOM`.

    Raises:
        InputError, UnknownOptionError, DescriptionError: as :func:`stridyn.symbolic.derive`.
    """
    backend = check_option(backend, "backend", compiled.BACKENDS)
    mode = check_option(parameters, "parameters", PARAMETER_MODES)
    chain = load_chain(source, tip, root=root, hold=hold)
    cached = compiled.load(chain, mode, backend)
    if cached is not None:
        return cached
    return compiled.compile_derivation(derive(chain.description, tip, root=chain.root, parameters=mode,
                                              hold=chain.hold), backend)
