"""Closed-form equations of motion of one leg on a moving body, derived with sympy.

For the chain of :mod:`stridyn.symbolic.chain` the generator writes, in root-frame components, every
joint axis z_j, joint origin o_j, link centre of mass r_l and the tip, then the paper's quantities
of ``H q̈ + B·products + gravity = A F + d + τ`` from the link Jacobians (columns z_j × (x - o_j) or
z_j) and their closed-form derivatives (∂J_j/∂q_k = z_j × (z_k × (x - o_k)) for k ≥ j, etc.), so no
expression is differentiated symbolically and none needs simplifying. The body motion enters only
through d (Newton-Euler of each link in the moving root frame: transport, centripetal and Coriolis
accelerations of its centre of mass, Euler and gyroscopic torques); gravity through G. See
``docs/symbolic.md`` for the convention.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import sympy as sp

from stridyn import descriptions
from stridyn._validation import check_option
from stridyn.symbolic import compiled, emit
from stridyn.symbolic.chain import Chain, load_chain

PARAMETER_MODES = ("numeric", "symbolic")
_SNAP = 1e-12


def _exact(x: float) -> sp.Expr:
    """A rotation or axis entry as an exact number: within 1e-12 of 0, ±1/2, ±1 or ±√2/2, ±√3/2 it is
    snapped (URDF rpy of ±π/2 leave 6e-17 residues that would otherwise become terms)."""
    for v, e in ((0.0, sp.S.Zero), (1.0, sp.S.One), (0.5, sp.Rational(1, 2)), (np.sqrt(0.5), sp.sqrt(2) / 2),
                 (np.sqrt(0.75), sp.sqrt(3) / 2)):
        if abs(x - v) < _SNAP:
            return e
        if abs(x + v) < _SNAP:
            return -e
    return sp.Float(x)


def _number(x: float) -> sp.Expr:
    return sp.S.Zero if x == 0.0 else (sp.Integer(int(x)) if float(x).is_integer() else sp.Float(float(x)))


def _cross(a: sp.Matrix, b: sp.Matrix) -> sp.Matrix:
    return sp.Matrix([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _dot(a: sp.Matrix, b: sp.Matrix) -> sp.Expr:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _rotation(axis: sp.Matrix, c: sp.Expr, s: sp.Expr) -> sp.Matrix:
    """Rotation by the angle with cosine c and sine s about the unit ``axis`` (Rodrigues)."""
    x, y, z = axis
    K = sp.Matrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    return sp.eye(3) + s * K + (1 - c) * (K * K)


@dataclass
class Derivation:
    """A leg's equations of motion in closed form (sympy), with the chain they came from.

    ``H q̈ + B·products + gravity = A F + d + τ`` with, for n joints (root to tip):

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
    H: sp.Matrix
    products: tuple[tuple[int, int], ...]
    product_terms: tuple[sp.Expr, ...]
    B: sp.Matrix
    G: sp.Matrix
    A: sp.Matrix
    d: sp.Matrix
    gravity: sp.Matrix
    coriolis: sp.Matrix
    omega: tuple[sp.Symbol, ...]
    alpha: tuple[sp.Symbol, ...]
    accel: tuple[sp.Symbol, ...]
    rotation: sp.Matrix
    gravity_world: tuple[sp.Symbol, ...]
    parameters: dict[sp.Symbol, float] = field(default_factory=dict)
    parameter_names: dict[str, str] = field(default_factory=dict)
    mode: str = "numeric"
    seconds: float = 0.0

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

    def to_latex(self) -> str:
        """Every entry as a LaTeX equation line (``H_{1,1} = ...``) in its readable form, the grouped
        constants first for symbolic parameters; see :func:`stridyn.symbolic.emit.latex`."""
        return emit.latex(self, derive)

    def compile(self, backend: str = "numba"):
        """The callable ``f(q, qd, base=None, *, parameters=None)`` (see
        :class:`stridyn.symbolic.compiled.CompiledEOM`); ``backend="numpy"`` is the readable
        vectorised path, ``"numba"`` the compiled one (cached on disk)."""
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
           parameters: str = "numeric") -> Derivation:
    """Derive H, B, G, A and d of the leg from ``root`` to ``tip`` in closed form.

    Args:
        source: bundled name, example-robot-data name, URDF/Xacro path or ``RobotDescription``.
        tip: frame at the end of the leg (force point of A).
        root: frame whose motion is prescribed (body); default: the free-flyer body.
        parameters: ``"numeric"`` (the description's numbers substituted) or ``"symbolic"`` (every
            non-zero number of :func:`parameter_table` kept as a symbol of that name; zeros of the
            description are structure and stay 0).

    Returns:
        The :class:`Derivation`.

    Raises:
        UnknownOptionError: ``parameters`` is not ``"numeric"`` or ``"symbolic"``.
        InputError: as :func:`stridyn.symbolic.chain.load_chain` (unknown frame, unsupported joint).
    """
    mode = check_option(parameters, "parameters", PARAMETER_MODES)
    t0 = time.perf_counter()
    chain = load_chain(source, tip, root=root)
    P = _Params(chain, mode == "symbolic")
    n = len(chain.joints)
    q = tuple(sp.Symbol(f"q{k + 1}", real=True) for k in range(n))
    qd = tuple(sp.Symbol(f"qd{k + 1}", real=True) for k in range(n))

    # --- kinematics in root components: axes z, joint origins o, CoM r, body inertia I ----------------
    R, p = sp.eye(3), sp.zeros(3, 1)
    z, o, rc, Ib, revolute = [], [], [], [], []
    for k, jt in enumerate(chain.joints):
        kk = k + 1
        t = sp.Matrix([P(f"p{a}{kk}") for a in "xyz"])
        p = p + R * t
        R = R * sp.Matrix(3, 3, [_exact(x) for x in jt.rotation.ravel()])
        axis = sp.Matrix([_exact(x) for x in jt.axis])
        zk = R * axis
        z.append(zk)
        revolute.append(jt.kind == "revolute")
        if jt.kind == "revolute":
            R = R * _rotation(axis, sp.cos(q[k]), sp.sin(q[k]))
        else:
            p = p + zk * q[k]
        o.append(p)
        c = sp.Matrix([P(f"c{a}{kk}") for a in "xyz"])
        m = P(f"m{kk}")
        Iv = {nm: P(f"I{nm}{kk}") for nm in _INERTIA}
        Il = sp.Matrix([[Iv["xx"], Iv["xy"], Iv["xz"]], [Iv["xy"], Iv["yy"], Iv["yz"]],
                        [Iv["xz"], Iv["yz"], Iv["zz"]]])
        rc.append((m, p + R * c))
        Ib.append(R * Il * R.T)
    t_tip = sp.Matrix([P(f"p{a}_tip") for a in "xyz"])
    x_tip = p + R * t_tip
    R_tip = R * sp.Matrix(3, 3, [_exact(x) for x in chain.tip_rotation.ravel()])
    zero = sp.zeros(3, 1)

    def jv(j: int, x: sp.Matrix) -> sp.Matrix:  # column j of the Jacobian of point x
        return _cross(z[j], x - o[j]) if revolute[j] else z[j]

    def jw(j: int) -> sp.Matrix:
        return z[j] if revolute[j] else zero

    def djv(j: int, k: int, x: sp.Matrix) -> sp.Matrix:  # ∂(column j)/∂q_k for a point x distal of both
        if revolute[j] and revolute[k]:
            return _cross(z[j], _cross(z[k], x - o[k])) if k >= j else _cross(z[k], _cross(z[j], x - o[j]))
        if revolute[j]:  # k prismatic: x slides along z_k if k is distal
            return _cross(z[j], z[k]) if k > j else zero
        if revolute[k]:  # j prismatic: its axis turns with a proximal k
            return _cross(z[k], z[j]) if k < j else zero
        return zero

    pairs = tuple((j, k) for j in range(n) for k in range(j, n))
    Jv = [[jv(j, r) if j <= l else zero for j in range(n)] for l, (_, r) in enumerate(rc)]

    # --- H, B, G ----------------------------------------------------------------------------------------
    H = sp.zeros(n, n)
    for i in range(n):
        for j in range(i, n):
            s = sp.S.Zero
            for l in range(j, n):
                m = rc[l][0]
                s += m * _dot(Jv[l][i], Jv[l][j]) + _dot(jw(i), Ib[l] * jw(j))
            H[i, j] = H[j, i] = s
    B = sp.zeros(n, len(pairs))
    for c, (j, k) in enumerate(pairs):
        for l in range(k, n):
            m, r = rc[l]
            acc = djv(j, j, r) if j == k else djv(j, k, r) + djv(k, j, r)
            wdot = _cross(z[j], z[k]) if (j != k and revolute[j] and revolute[k]) else zero
            gyro = _cross(jw(j), Ib[l] * jw(j)) if j == k else (_cross(jw(j), Ib[l] * jw(k))
                                                                 + _cross(jw(k), Ib[l] * jw(j)))
            torque = Ib[l] * wdot + gyro
            for i in range(l + 1):
                B[i, c] += m * _dot(Jv[l][i], acc) + _dot(jw(i), torque)
    G = sp.zeros(n, 3)
    for i in range(n):
        for l in range(i, n):
            G[i, :] -= rc[l][0] * Jv[l][i].T

    # --- A: tip Jacobian (linear part) in tip-frame components, transposed -----------------------------
    A = sp.zeros(n, 3)
    for i in range(n):
        A[i, :] = (R_tip.T * jv(i, x_tip)).T

    # --- d: the body's motion in each link's Newton-Euler equation --------------------------------------
    omega = sp.Matrix(sp.symbols("omega_x omega_y omega_z", real=True))
    alpha = sp.Matrix(sp.symbols("alpha_x alpha_y alpha_z", real=True))
    accel = sp.Matrix(sp.symbols("accel_x accel_y accel_z", real=True))
    d = sp.zeros(n, 1)
    for l in range(n):
        m, r = rc[l]
        u = sum((Jv[l][j] * qd[j] for j in range(l + 1)), zero)  # CM velocity relative to the root
        W = sum((jw(j) * qd[j] for j in range(l + 1)), zero)  # link angular velocity relative to the root
        f = m * (accel + _cross(alpha, r) + _cross(omega, _cross(omega, r)) + 2 * _cross(omega, u))
        tau = (Ib[l] * (alpha + _cross(omega, W)) + _cross(omega, Ib[l] * (omega + W))
               + _cross(W, Ib[l] * omega))
        for i in range(l + 1):
            d[i] -= _dot(Jv[l][i], f) + _dot(jw(i), tau)

    rotation = sp.Matrix(3, 3, sp.symbols("R11 R12 R13 R21 R22 R23 R31 R32 R33", real=True))
    g_world = sp.Matrix(sp.symbols("gx gy gz", real=True))
    g_body = rotation.T * g_world
    gravity = G * g_body
    terms = tuple(qd[j] * qd[k] for j, k in pairs)
    coriolis = B * sp.Matrix(terms)
    return Derivation(chain, chain.names, q, qd, H, tuple((j + 1, k + 1) for j, k in pairs), terms, B, G, A, d,
                      gravity, coriolis, tuple(omega), tuple(alpha), tuple(accel), rotation, tuple(g_world),
                      P.values, P.names, mode, time.perf_counter() - t0)


def generated(source, tip: str, *, root: str | None = None, parameters: str = "numeric",
              backend: str = "numba") -> compiled.CompiledEOM:
    """The compiled equations of a leg, derived only if no cached module exists for these inputs.

    Args:
        source, tip, root, parameters: as :func:`stridyn.symbolic.derive`.
        backend: ``"numba"`` or ``"numpy"``.

    Returns:
        :class:`CompiledEOM`.

    Raises:
        InputError, UnknownOptionError, DescriptionError: as :func:`stridyn.symbolic.derive`.
    """
    backend = check_option(backend, "backend", compiled.BACKENDS)
    mode = check_option(parameters, "parameters", PARAMETER_MODES)
    chain = load_chain(source, tip, root=root)
    path = compiled.cache_dir() / f"{compiled.module_key(chain, mode)}.py"
    if path.exists():
        return compiled.CompiledEOM(path, backend)
    return compiled.compile_derivation(derive(chain.description, tip, root=chain.root, parameters=mode), backend)
