"""Base inertial parameters of a chain: the few combinations of masses, first moments and inertias
that its equations of motion depend on (Khalil & Kleinfinger's grouping, as SYMORO prints them).

Each body has ten standard parameters about its joint origin, in joint-frame axes (Pinocchio's order:
``M, MX, MY, MZ, XX, XY, YY, XZ, YZ, ZZ``; ``MS = m c``, ``J = I_c + m (|c|^2 1 - c c^T)``). Walking from
the tip to the root, the part of body k that a joint's motion cannot reveal is moved, as a rigid body,
onto the body before it: for a revolute joint about axis a, its mass M, its first moment along a and the
inertia ``YY (1 - a a^T)`` (YY: the component on the second axis of a frame whose third axis is a) —
a body symmetric about the axis, whose motion is the previous body's; for a prismatic joint the whole
inertia tensor J (its rotation is the previous body's). What reaches the root (the body whose motion
is prescribed) acts on no joint and is dropped. What stays are the base parameters: 7 per revolute
joint (``XXR = XX - YY``, ``XY, XZ, YZ, ZZ, MX, MY`` in that frame), 4 per prismatic joint (``M, MX,
MY, MZ``), each a linear combination of standard parameters with coefficients from the geometry.

:func:`base_parameters` returns them as a table (name -> expression in the derivation's parameter
symbols ``m<k>, cx<k>, Ixx<k>, px<k>`` ... -> value for the description) and as the projection
``pi_base = P pi`` on the standard parameters, checked against Pinocchio's joint-torque regressor on a
model holding only the chain (random states, root moving): the regressor must depend on pi only through
P (``Y (1 - P^+ P) = 0``) and have rank len(pi_base) (no further combination is hidden).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
import sympy as sp

from stridyn.errors import InputError
from stridyn.symbolic.chain import Chain, exact

#: the standard parameters of one body, Pinocchio's ``Inertia.toDynamicParameters`` order
STANDARD = ("M", "MX", "MY", "MZ", "XX", "XY", "YY", "XZ", "YZ", "ZZ")
#: A joint axis this close to a coordinate axis is that axis (the rule :func:`~stridyn.symbolic.chain.exact` snaps by).
_AXIS_TOL = 1e-9
_PAIRS = {"XX": (0, 0), "XY": (0, 1), "YY": (1, 1), "XZ": (0, 2), "YZ": (1, 2), "ZZ": (2, 2)}

@dataclass(frozen=True)
class GroupedConstant:
    """One base parameter.

    Attributes:
        name: symbol name, e.g. ``"ZZR3"`` (R: it collects parameters of the bodies beyond joint 3) or
            ``"MX4"`` (a standard parameter left alone).
        symbol: the sympy symbol (real).
        joint: 1-based joint index whose body carries it.
        lead: the standard parameter it starts from, in the joint's basis (``"XX"`` ... for a coordinate
            axis; ``"J_uu"`` ... for a skew axis, see :attr:`BaseParameters.bases`).
        component: the same as ``("J", c, d)`` (inertia on basis directions c <= d), ``("MS", c)`` or
            ``("M",)``, directions 0, 1, 2 = the columns of the joint's basis.
        linear: standard-parameter symbol (``M4``, ``XX3``, ...) -> coefficient (geometry).
        expression: the same in the derivation's symbols (``m<k>``, ``cx<k>``, ``Ixx<k>``, ``px<k>``...),
            zeros of the description substituted.
        value: its value for the description [kg, kg m or kg m^2].
        unit: ``"kg"``, ``"kg m"`` or ``"kg m^2"``.
    """

    name: str
    symbol: sp.Symbol
    joint: int
    lead: str
    component: tuple
    linear: dict
    expression: sp.Expr
    value: float
    unit: str

    def __repr__(self) -> str:
        return f"{self.name} = {self.expression} = {self.value:.6g} [{self.unit}]"


@dataclass(frozen=True)
class BaseParameters:
    """The base parameters of a chain (see the module docstring).

    Attributes:
        chain: the chain.
        constants: the :class:`GroupedConstant` s, root to tip, structurally zero ones left out.
        standard: (10 n,) standard-parameter symbols, joint by joint in :data:`STANDARD` order.
        standard_values: (10 n,) their values for the description (Pinocchio's dynamic parameters).
        P: (m, 10 n) projection on every base parameter of the chain's structure (also those zero for
            this description, which :attr:`constants` leaves out), description geometry.
        names: (m,) the base parameters P's rows give, root to tip.
        bases: per joint the (3, 3) basis [u v a] (columns, joint-frame components) the constants of a
            revolute joint are written in; the identity axes reordered when a is a coordinate axis.
        rank: numerical rank of Pinocchio's joint-torque regressor of the chain (root moving).
        residual: max |Y (1 - P^+ P)| / max |Y| over the sampled states (0 up to rounding: the
            dynamics depend on the standard parameters only through the constants).
        symbolic: whether the geometry entered as symbols (``px<k>`` ...), as for ``parameters="symbolic"``.
    """

    chain: Chain
    constants: tuple[GroupedConstant, ...]
    standard: tuple[sp.Symbol, ...]
    standard_values: np.ndarray
    P: np.ndarray
    names: tuple[str, ...]
    bases: tuple[np.ndarray, ...]
    rank: int
    residual: float
    symbolic: bool

    @property
    def minimal(self) -> bool:
        """No combination of the constants is itself invisible (rank = number of rows of P, the constants
        including those zero for this description)."""
        return self.rank == self.P.shape[0]

    def table(self) -> dict[str, tuple[sp.Expr, float, str]]:
        """name -> (expression in the derivation's symbols, value, unit)."""
        return {c.name: (c.expression, c.value, c.unit) for c in self.constants}

    def substitution(self) -> dict[sp.Symbol, sp.Expr]:
        """constant symbol -> its expression (to write an entry back in the derivation's symbols)."""
        return {c.symbol: c.expression for c in self.constants}

    def values(self) -> dict[sp.Symbol, float]:
        """constant symbol -> value for the description."""
        return {c.symbol: c.value for c in self.constants}

    def to_text(self) -> str:
        """The table, one ``name = expression = value [unit]`` line per constant."""
        return "\n".join(repr(c) for c in self.constants) + "\n"

    def __repr__(self) -> str:
        return (f"BaseParameters({self.chain!r}: {len(self.constants)} constants, rank {self.rank}, "
                f"{'minimal' if self.minimal else 'NOT minimal'})")


def chain_numbers(chain: Chain) -> dict[str, float]:
    """The chain's numbers by the names a ``parameters="symbolic"`` derivation gives them
    (``stridyn.symbolic.derivation.parameter_table``, which this layer below the derivation does not import):
    ``px<k>, py<k>, pz<k>`` joint origin [m], ``m<k>`` [kg], ``cx<k>..`` centre of mass [m],
    ``Ixx<k>, Iyy<k>, Izz<k>, Ixy<k>, Ixz<k>, Iyz<k>`` about it [kg m^2], joint-k frame."""
    out = {}
    for k, jt in enumerate(chain.joints, start=1):
        out.update({f"p{a}{k}": float(jt.translation[i]) for i, a in enumerate("xyz")})
        out[f"m{k}"] = float(jt.mass)
        out.update({f"c{a}{k}": float(jt.com[i]) for i, a in enumerate("xyz")})
        out.update({f"I{_name(i, j)}{k}": float(jt.inertia[i, j]) for i in range(3) for j in range(i, 3)})
    return out


def standard_expressions(chain: Chain, k: int, values: dict[str, sp.Expr]) -> dict[str, sp.Expr]:
    """The ten standard parameters of joint k's body (1-based) in the derivation's symbols ``m<k>,
    c<a><k>, I<ab><k>`` (``values`` maps a name to its symbol or number)."""
    m = values[f"m{k}"]
    c = [values[f"c{a}{k}"] for a in "xyz"]
    Ic = sp.Matrix(3, 3, lambda i, j: values[f"I{_name(i, j)}{k}"])
    J = Ic + m * ((c[0] ** 2 + c[1] ** 2 + c[2] ** 2) * sp.eye(3) - sp.Matrix(c) * sp.Matrix(c).T)
    out = {"M": m, "MX": m * c[0], "MY": m * c[1], "MZ": m * c[2]}
    out.update({nm: sp.expand(J[i, j]) for nm, (i, j) in _PAIRS.items()})
    return out


def _name(i: int, j: int) -> str:
    i, j = min(i, j), max(i, j)
    return "xyz"[i] + "xyz"[j]


def joint_basis(axis: np.ndarray) -> tuple[sp.Matrix, tuple[str, str, str]]:
    """[u v a] for a joint axis a (joint-frame components) and the names of its three directions: a
    coordinate axis keeps the frame's axes in cyclic order (a = ±z: x, y, z; ±x: y, z, x; ±y: z, x, y),
    so the constants are the frame's own components; a skew axis gets u ⟂ a, v = a × u."""
    a = np.asarray(axis, dtype=float)
    k = int(np.argmax(np.abs(a)))
    if abs(abs(a[k]) - 1.0) < _AXIS_TOL:
        order = [(k + 1) % 3, (k + 2) % 3, k]
        Q = sp.zeros(3, 3)
        for col, row in enumerate(order):
            Q[row, col] = 1
        return Q, tuple("xyz"[i] for i in order)
    u = np.cross(a, np.eye(3)[int(np.argmin(np.abs(a)))])
    u /= np.linalg.norm(u)
    v = np.cross(a, u)
    return sp.Matrix(np.column_stack([u, v, a]).tolist()).applyfunc(exact), ("u", "v", "a")


def _mm(A: sp.Matrix, B: sp.Matrix) -> sp.Matrix:
    """A B entry by entry, expanded (sympy's matrix product goes through a slow generic domain when
    floats and symbols mix)."""
    return sp.Matrix(A.rows, B.cols, lambda i, j: sp.expand(sp.Add(*[A[i, k] * B[k, j] for k in range(A.cols)])))


def _transport(M, MS: sp.Matrix, J: sp.Matrix, R: sp.Matrix, p: sp.Matrix):
    """A rigid body's (M, MS, J about its origin, its frame's axes) in a frame where that origin is at p
    and its axes are R: J' = R J R^T + M (|p|^2 1 - p p^T) + 2 (p.s) 1 - p s^T - s p^T, s = R MS."""
    s = _mm(R, MS)
    ps = sp.expand(_mm(p.T, s)[0])
    Jn = _mm(_mm(R, J), R.T) + M * ((p.T * p)[0] * sp.eye(3) - p * p.T) + 2 * ps * sp.eye(3) - p * s.T - s * p.T
    return M, M * p + s, Jn


def _chain_model(chain: Chain) -> pin.Model:
    """A Pinocchio model of only the chain, on a free flyer (the root, moving freely)."""
    model = pin.Model()
    parent = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root")
    for jt in chain.joints:
        jm = (pin.JointModelRevoluteUnaligned(*jt.axis) if jt.kind == "revolute"
              else pin.JointModelPrismaticUnaligned(*jt.axis))
        parent = model.addJoint(parent, jm, pin.SE3(jt.rotation, jt.translation), jt.name)
        model.appendBodyToJoint(parent, pin.Inertia(jt.mass, jt.com, jt.inertia), pin.SE3.Identity())
    return model


def chain_regressor(chain: Chain, samples: int, seed: int = 0) -> np.ndarray:
    """Pinocchio's joint-torque regressor of the chain's joints on its bodies' standard parameters,
    (samples * n, 10 n), at random joint states and root motions (free-flyer velocity and acceleration
    random: the root moving as the derivation's d allows)."""
    model = _chain_model(chain)
    data = model.createData()
    rng = np.random.default_rng(seed)
    n = len(chain.joints)
    rows = []
    for _ in range(samples):
        q = pin.integrate(model, pin.neutral(model), rng.normal(0, 1.5, model.nv))
        v, a = rng.normal(0, 1.5, model.nv), rng.normal(0, 1.5, model.nv)
        Y = pin.computeJointTorqueRegressor(model, data, q, v, a)
        rows.append(np.asarray(Y)[6:, 10:].reshape(n, 10 * n))
    return np.vstack(rows)


def base_parameters(chain: Chain, *, symbolic: bool = True, samples: int | None = None,
                    seed: int = 0) -> BaseParameters:
    """The chain's base parameters by the grouping rules, checked against Pinocchio's regressor.

    Args:
        chain: the chain (:func:`stridyn.symbolic.load_chain`).
        symbolic: geometry (joint origins ``px<k>`` ...) and inertial parameters as the derivation's
            symbols (``parameters="symbolic"``; zeros of the description stay 0), else numbers.
        samples: random states for the regressor check (default 4 n + 4).
        seed: their random seed.

    Returns:
        :class:`BaseParameters`.

    Raises:
        InputError: a joint that is neither revolute nor prismatic, or ``samples`` < 1.
    """
    n = len(chain.joints)
    samples = 4 * n + 4 if samples is None else samples
    if not isinstance(samples, int) or samples < 1:
        raise InputError(f"samples must be a positive integer, got {samples!r}", samples)
    table = chain_numbers(chain)
    values = {k: (sp.S.Zero if v == 0.0 else (sp.Symbol(k, real=True) if symbolic else sp.Float(v)))
              for k, v in table.items()}
    std = [sp.Symbol(f"{nm}{k}", real=True) for k in range(1, n + 1) for nm in STANDARD]
    acc = []
    for k in range(n):
        s = dict(zip(STANDARD, std[10 * k:10 * k + 10]))
        J = sp.Matrix(3, 3, lambda i, j: s[_upper(i, j)])
        acc.append([s["M"], sp.Matrix([s["MX"], s["MY"], s["MZ"]]), J])
    found: list[tuple[int, str, str, sp.Expr]] = []
    bases = []
    for k in range(n - 1, -1, -1):
        jt = chain.joints[k]
        M, MS, J = acc[k]
        if jt.kind == "revolute":
            Q, names = joint_basis(jt.axis)
            a = Q[:, 2]
            Jp, MSp = _mm(_mm(Q.T, J), Q), _mm(Q.T, MS)
            Y = Jp[1, 1]
            u, v, w = names
            kept = [(_pair(u, u), ("J", 0, 0), Jp[0, 0] - Y), (_pair(u, v), ("J", 0, 1), Jp[0, 1]),
                    (_pair(u, w), ("J", 0, 2), Jp[0, 2]), (_pair(v, w), ("J", 1, 2), Jp[1, 2]),
                    (_pair(w, w), ("J", 2, 2), Jp[2, 2]), (_first(u), ("MS", 0), MSp[0]),
                    (_first(v), ("MS", 1), MSp[1])]
            moved = (M, MSp[2] * a, Y * (sp.eye(3) - a * a.T))
        else:
            Q = sp.eye(3)
            kept = [("M", ("M",), M), ("MX", ("MS", 0), MS[0]), ("MY", ("MS", 1), MS[1]), ("MZ", ("MS", 2), MS[2])]
            moved = (sp.S.Zero, sp.zeros(3, 1), J)
        bases.append(np.array(Q.tolist(), dtype=float))
        found += [(k, lead, comp, sp.expand(e)) for lead, comp, e in kept]
        if k > 0:  # onto the previous body, rigidly, at joint k's placement (q_k = 0)
            R = sp.Matrix(3, 3, [exact(x) for x in jt.rotation.ravel()])
            p = sp.Matrix([values[f"p{c}{k + 1}"] for c in "xyz"])
            Mt, St, Jt = _transport(*moved, R, p)
            # expanded at every step: linear in the standard parameters, they stay short
            acc[k - 1] = [sp.expand(acc[k - 1][0] + Mt), (acc[k - 1][1] + St).applyfunc(sp.expand),
                          (acc[k - 1][2] + Jt).applyfunc(sp.expand)]
    bases.reverse()
    found.reverse()
    found.sort(key=lambda f: f[0])

    # the standard parameters in the derivation's symbols, and the description's numbers
    to_params, std_values = {}, []
    for k in range(n):
        ex = standard_expressions(chain, k + 1, values)
        to_params.update({std[10 * k + i]: ex[nm] for i, nm in enumerate(STANDARD)})
        jt = chain.joints[k]
        std_values += list(pin.Inertia(jt.mass, jt.com, jt.inertia).toDynamicParameters())
    std_values = np.array(std_values)
    numbers = {sp.Symbol(k, real=True): v for k, v in table.items()}
    constants, rows, names = [], [], []
    for k, lead, comp, lin in found:
        expression = sp.expand(lin.xreplace(to_params))
        coeffs = sp.Poly(lin, *std).as_dict() if lin != 0 else {}
        linear = {}
        for mono, cf in coeffs.items():
            linear[std[mono.index(1)]] = cf
        plain = len(linear) == 1 and next(iter(linear.values())) == 1
        name = f"{lead}{'' if plain else 'R'}{k + 1}"
        row = np.zeros(10 * n)
        for sym, cf in linear.items():
            row[std.index(sym)] = float(cf.xreplace(numbers))
        rows.append(row)
        names.append(name)
        if expression == 0:  # zero for this description; kept in P, which must span the regressor
            continue
        unit = {"M": "kg"}.get(lead, "kg m" if lead.startswith("M") else "kg m^2")
        constants.append(GroupedConstant(name, sp.Symbol(name, real=True), k + 1, lead, comp, linear,
                                         expression, float(row @ std_values), unit))
    P = np.array(rows).reshape(len(rows), 10 * n)
    Y = chain_regressor(chain, samples, seed)
    scale = max(float(np.abs(Y).max()), 1e-300)
    residual = float(np.abs(Y - Y @ np.linalg.pinv(P) @ P).max()) / scale if P.size else float(np.abs(Y).max())
    sv = np.linalg.svd(Y, compute_uv=False)
    rank = int((sv > 1e-9 * sv[0]).sum()) if sv.size and sv[0] > 0 else 0
    return BaseParameters(chain, tuple(constants), tuple(std), std_values, P, tuple(names), tuple(bases), rank,
                          residual, symbolic)


def _upper(i: int, j: int) -> str:
    i, j = min(i, j), max(i, j)
    return "XYZ"[i] + "XYZ"[j]


def _pair(a: str, b: str) -> str:
    """Name of the inertia component on directions a, b (frame letters sorted as XY, XZ, YZ; skew: J_ab)."""
    if a in "xyz" and b in "xyz":
        return "".join(sorted((a + b).upper()))
    if a == b:
        return f"J_{a}{a}"
    return f"J_{a}{b}"


def _first(a: str) -> str:
    return f"M{a.upper()}" if a in "xyz" else f"MS_{a}"
