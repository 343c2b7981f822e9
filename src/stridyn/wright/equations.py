"""Wright's equations of motion (eq 18) in closed form: every published entry next to its correction.

Each entry of H, B, G, A (eqs 21-24) and of the gravity-direction vector of eq 18 is one
:class:`Entry` holding the expression exactly as printed (ASCII transcription in the paper's own
symbols of eqs 19-20) and, where it disagrees with Pinocchio, the corrected expression in the same
symbols; the strings are what gets evaluated (vectorised over a batch of configurations), so the
errata table shows the code. The base-motion disturbance d (eqs 25-39) is vector algebra and is
written out twice below, literally and corrected.

Conventions (the paper's, kept by the corrected form; see ``docs/wright.md``): joint angles q [rad]
as in eqs 13 and 15; e03 (E3) is the vertical along gravity (the equations' convention; the text says
E2); F_G has components (e41, e42, e43) in the foot frame; d sits on the right-hand side of eq 18.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from stridyn._validation import as_angles, as_float_array, check_angles, check_option
from stridyn.errors import InputError, ParameterError
from stridyn.wright.params import BaseMotion, LegParameters

FORMS = ("corrected", "published")

#: Velocity products of eq 18, as (j, k) pairs for qd_j qd_k (1-based): the paper's 7 ...
PRODUCTS_PUBLISHED = ((1, 1), (1, 2), (1, 3), (1, 4), (2, 2), (2, 3), (3, 3))
#: ... and the complete basis: the quadratic form also needs qd2 qd4, qd3 qd4 and qd4^2 (columns 8-10).
PRODUCTS_CORRECTED = PRODUCTS_PUBLISHED + ((2, 4), (3, 4), (4, 4))


@dataclass(frozen=True)
class Entry:
    """One matrix entry of eq 18.

    Attributes:
        name: ``"H[2,2]"`` style, 1-based, B in the column layout of :data:`PRODUCTS_CORRECTED`
            (columns 1-7 are the paper's).
        eq: equation number where the entry is printed.
        symbol: the paper's name for it (``"h22"``, ``"b45"``, ``"g1"``, ``"a3"``) or ``"0"``.
        published: expression as printed, ``None`` when the paper prints nothing (missing column).
        corrected: expression that agrees with Pinocchio; ``None`` when the published one does.
        note: why the published expression is wrong (one line), empty when it is right.
    """

    name: str
    eq: str
    symbol: str
    published: str | None
    corrected: str | None = None
    note: str = ""

    @property
    def correct(self) -> str:
        """The expression the corrected form evaluates."""
        return self.published if self.corrected is None else self.corrected


def _E(name, eq, symbol, published, corrected=None, note=""):
    return Entry(name, eq, symbol, published, corrected, note)


_BK = "2*m4*(beta11 + beta12 + alpha13)"
# fmt: off
#: Every entry of eqs 21-24 and the gravity-direction vector of eq 18. H is symmetric (upper triangle
#: listed; the paper prints h23 = h32 etc.). Zeros are entries too: a printed 0 is a claim to check.
ENTRIES: tuple[Entry, ...] = (
    # --- eq 21, mass matrix [H] [kg m^2] --------------------------------------------------------
    _E("H[1,1]", "21", "h11",
       "I1_11 + I2_11*C2**2 + I2_22*S2**2 + m2*alpha11**2 + I3_11*C23**2 + I3_22*S23**2"
       " + m3*(beta11 + alpha12)**2 + I4_11*C234**2 + I4_22*S234**2 + m4*(beta11 + beta12 + alpha13)**2"),
    _E("H[1,2]", "21", "0", "0"),
    _E("H[1,3]", "21", "0", "0"),
    _E("H[1,4]", "21", "0", "0"),
    _E("H[2,2]", "21", "h22",
       "J3 + m3*(L2**2 + 2*xC3*gamma23) + m4*(L2**2 + L3**2 + 2*(L3*gamma23 + xC4*(gamma24 + gamma21)))",
       "J3 + m3*(L2**2 + 2*xC3*gamma23) + m4*(L2**2 + L3**2 + 2*(L3*gamma23 + xC4*(gamma22 + gamma21)))",
       "gamma24 = L3*C34 where gamma22 = L2*C34 belongs: link 4's CM is reached from joint 2 through L2"),
    _E("H[2,3]", "21", "h23",
       "J2 + m4*L3**2 + (m3*xC3 + m4*L3)*gamma23 + m4*xC4*(2*gamma21 + gamma22)"),
    _E("H[2,4]", "21", "h24", "J1 + m4*xC4*(gamma22 + gamma21)"),
    _E("H[3,3]", "21", "h33", "J2 + m4*(L3**2 + 2*xC4*gamma21)"),
    _E("H[3,4]", "21", "h34", "J1 + m4*xC4*gamma21"),
    _E("H[4,4]", "21", "h44", "I4_33 + m4*xC4**2"),
    # --- eq 22, velocity-product matrix [B] [kg m^2]; columns = PRODUCTS_CORRECTED -----------------
    _E("B[1,1]", "22", "0", "0"),
    _E("B[1,2]", "22", "b12",
       "K1 + K2 + K3 + 2*m2*alpha11*alpha21 + 2*m3*(beta11 + alpha12)*(beta21 + alpha22)"
       f" + {_BK}*(beta21 + beta22 + alpha23)",
       "-(K1 + K2 + K3) + 2*m2*alpha11*alpha21 + 2*m3*(beta11 + alpha12)*(beta21 + alpha22)"
       f" + {_BK}*(beta21 + beta22 + alpha23)",
       "b12 = dh11/dq2: the K terms change sign (d(I11 C^2 + I22 S^2)/dq = -K); b21 = -b12/2 is printed right"),
    _E("B[1,3]", "22", "b13",
       f"K2 + K3 + 2*m3*(beta11 + alpha12)*alpha22 + {_BK}*(beta22 + alpha23)",
       f"-(K2 + K3) + 2*m3*(beta11 + alpha12)*alpha22 + {_BK}*(beta22 + alpha23)",
       "b13 = dh11/dq3: K terms have the wrong sign (cf. b31 = -b13/2, printed right)"),
    _E("B[1,4]", "22", "b14", f"K3 + {_BK}*alpha23", f"-K3 + {_BK}*alpha23",
       "b14 = dh11/dq4: K3 has the wrong sign (cf. b41 = -b14/2, printed right)"),
    _E("B[1,5]", "22", "0", "0"),
    _E("B[1,6]", "22", "0", "0"),
    _E("B[1,7]", "22", "0", "0"),
    _E("B[2,1]", "22", "b21",
       "(K1 + K2 + K3)/2 - m2*alpha11*alpha21 - m3*(beta11 + alpha12)*(beta21 + alpha22)"
       " - m4*(beta11 + beta12 + alpha13)*(beta21 + beta22 + alpha23)"),
    _E("B[2,2]", "22", "0", "0"),
    _E("B[2,3]", "22", "0", "0"),
    _E("B[2,4]", "22", "0", "0"),
    _E("B[2,5]", "22", "0", "0"),
    _E("B[2,6]", "22", "b26", "-2*(m3*xC3*gamma13 + m4*xC4*gamma12)",
       "-2*((m3*xC3 + m4*L3)*gamma13 + m4*xC4*gamma12)",
       "b26 = dh22/dq3 misses link 4's m4*L3*gamma13 (link 4 hangs on L3 too; cf. b35, printed right)"),
    _E("B[2,7]", "22", "b27", "-(m3*xC3*gamma13 + m4*xC4*gamma12)",
       "-((m3*xC3 + m4*L3)*gamma13 + m4*xC4*gamma12)",
       "b27 = dh23/dq3 misses m4*L3*gamma13, as b26"),
    _E("B[3,1]", "22", "b31",
       "(K2 + K3)/2 - m3*(beta11 + alpha12)*alpha22 - m4*(beta11 + beta12 + alpha13)*(beta22 + alpha23)"),
    _E("B[3,2]", "22", "0", "0"),
    _E("B[3,3]", "22", "0", "0"),
    _E("B[3,4]", "22", "0", "0"),
    _E("B[3,5]", "22", "b35", "(m3*xC3 + m4*L3)*gamma13 + m4*xC4*gamma12"),
    _E("B[3,6]", "22", "0", "0"),
    _E("B[3,7]", "22", "0", "0"),
    _E("B[4,1]", "22", "b41", "K3/2 - m4*(beta11 + beta12 + alpha13)*alpha23"),
    _E("B[4,2]", "22", "0", "0"),
    _E("B[4,3]", "22", "0", "0"),
    _E("B[4,4]", "22", "0", "0"),
    _E("B[4,5]", "22", "b45", "m4*xC4*(gamma11 + gamma12 + xC4)", "m4*xC4*(gamma11 + gamma12)",
       "the '+ xC4' inside a sum of lengths x angles is dimensionally a length, not a moment arm: drop it"),
    _E("B[4,6]", "22", "b46", "2*m4*xC4*(gamma11 + gamma12 + xC4)", "2*m4*xC4*gamma11",
       "b46 = dh42/dq3 + dh43/dq2 - dh23/dq4 = 2*m4*xC4*gamma11: no gamma12, no xC4"),
    _E("B[4,7]", "22", "b47", "m4*xC4*(gamma11 + gamma12 + xC4)", "m4*xC4*gamma11",
       "b47 = dh43/dq3 - dh33/dq4/2 = m4*xC4*gamma11: no gamma12, no xC4"),
    # columns 8-10 (qd2 qd4, qd3 qd4, qd4^2) are not printed: the 7-product basis misses them
    _E("B[1,8]", "22", "-", None, "0"), _E("B[1,9]", "22", "-", None, "0"), _E("B[1,10]", "22", "-", None, "0"),
    _E("B[2,8]", "22", "-", None, "-2*m4*xC4*(gamma11 + gamma12)", "qd2 qd4 term of row 2 (dh22/dq4) not printed"),
    _E("B[2,9]", "22", "-", None, "-2*m4*xC4*(gamma11 + gamma12)",
       "qd3 qd4 term of row 2 (dh23/dq4 + dh24/dq3) not printed"),
    _E("B[2,10]", "22", "-", None, "-m4*xC4*(gamma11 + gamma12)", "qd4^2 term of row 2 (dh24/dq4) not printed"),
    _E("B[3,8]", "22", "-", None, "-2*m4*xC4*gamma11", "qd2 qd4 term of row 3 not printed"),
    _E("B[3,9]", "22", "-", None, "-2*m4*xC4*gamma11", "qd3 qd4 term of row 3 (dh33/dq4) not printed"),
    _E("B[3,10]", "22", "-", None, "-m4*xC4*gamma11", "qd4^2 term of row 3 (dh34/dq4) not printed"),
    _E("B[4,8]", "22", "-", None, "0"), _E("B[4,9]", "22", "-", None, "0"), _E("B[4,10]", "22", "-", None, "0"),
    # --- eq 24, gravity matrix [G] [kg m]; multiplies g * gravity_direction --------------------------
    _E("G[1,1]", "24", "g1", "m2*alpha11 + m3*(beta11 + alpha12) + m4*(beta11 + beta12 + alpha13)",
       "-(m2*alpha11 + m3*(beta11 + alpha12) + m4*(beta11 + beta12 + alpha13))",
       "sign: the CMs move along +e13 when q1 grows (eq 13), so dV/dq1 = -g*g1*(gravity . e13); "
       "consistent with a derivation that measured q1 the other way"),
    _E("G[1,2]", "24", "0", "0"),
    _E("G[1,3]", "24", "0", "0"),
    _E("G[2,1]", "24", "0", "0"),
    _E("G[2,2]", "24", "g1", "m2*alpha11 + m3*(beta11 + alpha12) + m4*(beta11 + beta12 + alpha13)"),
    _E("G[2,3]", "24", "g2", "-m2*alpha21 - m3*(beta21 + alpha22) - m4*(beta21 + beta22 + alpha23)"),
    _E("G[3,1]", "24", "0", "0"),
    _E("G[3,2]", "24", "g3", "m3*alpha12 + m4*(beta12 + alpha13)"),
    _E("G[3,3]", "24", "g4", "-m3*alpha22 - m4*(beta22 + alpha23)"),
    _E("G[4,1]", "24", "0", "0"),
    _E("G[4,2]", "24", "g5", "m4*alpha13"),
    _E("G[4,3]", "24", "g6", "-m4*alpha23"),
    # --- eq 23, force-transmission matrix [A] [m]; multiplies F_G in foot-frame components ----------
    _E("A[1,1]", "23", "0", "0"),
    _E("A[1,2]", "23", "0", "0"),
    _E("A[1,3]", "23", "a1", "-beta11 - beta12 - beta13", "beta11 + beta12 + beta13",
       "sign: the foot moves along +e13 = +e43 when q1 grows (eq 13); same flip as G[1,1]"),
    _E("A[2,1]", "23", "a2", "gamma11 + gamma12"),
    _E("A[2,2]", "23", "a3", "gamma21 + gamma22 + gamma14"),
    _E("A[2,3]", "23", "0", "0"),
    _E("A[3,1]", "23", "a4", "gamma11"),
    _E("A[3,2]", "23", "a5", "gamma21 + gamma14"),
    _E("A[3,3]", "23", "0", "0"),
    _E("A[4,1]", "23", "0", "0"),
    _E("A[4,2]", "23", "a6", "gamma14"),
    _E("A[4,3]", "23", "0", "0"),
    # --- eq 18, gravity-direction vector (unit vector along gravity, ordered e13, e11, e12) -----------
    _E("gravity_direction[1]", "18", "-", "C1*sin_theta - S1*sin_phi*cos_theta"),
    _E("gravity_direction[2]", "18", "-", "cos_phi*cos_theta"),
    _E("gravity_direction[3]", "18", "-", "S1*sin_theta + C1*sin_phi*cos_theta"),
)
# fmt: on

ENTRY = {e.name: e for e in ENTRIES}


#: The paper's shorthand, eq 19 (alpha, beta, gamma) and eq 20 (J, K), in its own symbols; evaluated in
#: order over the trigonometric terms S*/C* (numbers in :func:`symbols`, sympy in :func:`sympy_symbols`).
SHORTHAND = {
    # eq 19
    "alpha11": "xC2*S2", "alpha21": "xC2*C2", "alpha12": "xC3*S23", "alpha22": "xC3*C23",
    "alpha13": "xC4*S234", "alpha23": "xC4*C234",
    "beta11": "L2*S2", "beta21": "L2*C2", "beta12": "L3*S23", "beta22": "L3*C23", "beta13": "L4*S234",
    "beta23": "L4*C234",
    "gamma11": "L3*S4", "gamma21": "L3*C4", "gamma12": "L2*S34", "gamma22": "L2*C34", "gamma13": "L2*S3",
    "gamma23": "L2*C3", "gamma14": "L4", "gamma24": "L3*C34",
    # eq 20
    "J1": "I4_33 + m4*xC4**2", "J2": "J1 + I3_33 + m3*xC3**2", "J3": "J2 + I2_33 + m2*xC2**2",
    "K1": "2*(I2_11 - I2_22)*S2*C2", "K2": "2*(I3_11 - I3_22)*S23*C23", "K3": "2*(I4_11 - I4_22)*S234*C234",
}
#: The angle of each trigonometric term S*/C* of eq 19 (sums of joint angles q1..q4).
ANGLES = {"1": (1,), "2": (2,), "23": (2, 3), "234": (2, 3, 4), "3": (3,), "4": (4,), "34": (3, 4)}


def _shorthand(ns: dict) -> dict:
    for name, expr in SHORTHAND.items():
        ns[name] = eval(_compiled(expr), {"__builtins__": {}}, ns)  # noqa: S307 - our own expressions
    return ns


def symbols(params: LegParameters, q: np.ndarray, euler: np.ndarray | None = None) -> dict[str, np.ndarray | float]:
    """The paper's shorthand (eqs 19-20) and parameters, as a namespace for the entry expressions.

    Args:
        params: leg parameters.
        q: joint angles, shape (N, 4) [rad].
        euler: Euler angles (psi, theta, phi) of eq 11 [rad], for the gravity direction.

    Returns:
        Mapping symbol -> value (arrays of shape (N,) or floats).
    """
    ns: dict[str, np.ndarray | float] = {}
    for i in range(4):
        ns[f"L{i + 1}"], ns[f"xC{i + 1}"], ns[f"m{i + 1}"] = float(params.L[i]), float(params.xc[i]), float(params.m[i])
        for j, ax in enumerate(("11", "22", "33")):
            ns[f"I{i + 1}_{ax}"] = float(params.inertia[i, j])
    for name, idx in ANGLES.items():
        angle = q[:, idx[0] - 1] if len(idx) == 1 else sum(q[:, i - 1] for i in idx)
        ns[f"S{name}"], ns[f"C{name}"] = np.sin(angle), np.cos(angle)
    _shorthand(ns)
    if euler is not None:
        _, theta, phi = (float(x) for x in euler)
        ns.update(sin_theta=np.sin(theta), cos_theta=np.cos(theta), sin_phi=np.sin(phi), cos_phi=np.cos(phi))
    return ns


def sympy_symbols() -> dict:
    """The same namespace in sympy: parameters and q1..q4 as real symbols, S*/C* as sin/cos of the joint
    angles, the eq 19-20 shorthand as expressions of them (for symbolic checks of the entries)."""
    import sympy as sp

    q = sp.symbols("q1:5", real=True)
    ns: dict = {}
    for i in range(1, 5):
        for name in (f"L{i}", f"xC{i}", f"m{i}", *(f"I{i}_{ax}" for ax in ("11", "22", "33"))):
            ns[name] = sp.Symbol(name, real=True)
    for name, idx in ANGLES.items():
        angle = sum(q[i - 1] for i in idx)
        ns[f"S{name}"], ns[f"C{name}"] = sp.sin(angle), sp.cos(angle)
    for name, expr in SHORTHAND.items():
        ns[name] = sp.sympify(expr, locals=ns)
    ns.update({f"q{i}": q[i - 1] for i in range(1, 5)})
    return ns


@lru_cache(maxsize=512)
def _compiled(expr: str):
    return compile(expr, f"<wright entry {expr[:40]}>", "eval")


def evaluate(expr: str | ParsedEntry, ns: Mapping[str, np.ndarray | float], n: int) -> np.ndarray:
    """Evaluate one entry over a batch of ``n`` configurations -> shape (n,): one of this module's texts,
    or a caller's entry read by :func:`parsed_entries` (never evaluated as text)."""
    if isinstance(expr, ParsedEntry):
        return expr(ns, n)
    value = eval(_compiled(expr), {"__builtins__": {}}, ns)  # noqa: S307 - our own expressions
    return np.broadcast_to(np.asarray(value, dtype=float), (n,))


class ParsedEntry:
    """A caller's entry expression read by the whitelist parser (:mod:`stridyn.symbolic.safe_parse`: numbers,
    the names of :func:`symbols`, arithmetic, sin/cos/sqrt/...) and evaluated from the parsed tree through
    ``sympy.lambdify``, as the generic checker evaluates tables: the text itself is never executed.

    Raises:
        InputError: a syntax error, a construct that is not arithmetic or an unknown name (the message
            names the entry and quotes the text).
    """

    def __init__(self, name: str, text: str):
        import sympy as sp

        from stridyn.symbolic.table_check import parse_expression

        known = {k: sp.Symbol(k, real=True) for k in _numeric_names()}
        self.name, self.text = name, text
        expr = parse_expression(text, f"entry {name}", known)
        self.names = sorted(str(x) for x in expr.free_symbols)
        self.fn = sp.lambdify([known[k] for k in self.names], expr, "numpy")

    def __call__(self, ns: Mapping[str, np.ndarray | float], n: int) -> np.ndarray:
        return np.broadcast_to(np.asarray(self.fn(*(ns[k] for k in self.names)), dtype=float), (n,))


@lru_cache(maxsize=1)
def _numeric_names() -> tuple[str, ...]:
    """The names an entry may use: those of :func:`symbols` (parameters, S*/C*, eqs 19-20, gravity angles)."""
    return tuple(symbols(LegParameters.example(), np.zeros((1, 4)), np.zeros(3)))


def parsed_entries(entries: Mapping[str, str | None]) -> dict[str, ParsedEntry | None]:
    """A caller's entry replacements (name -> expression text, or None for 0), each read as a
    :class:`ParsedEntry`.

    Raises:
        InputError: an entry name not in :data:`ENTRY`, or a text :class:`ParsedEntry` refuses.
    """
    unknown = set(entries) - set(ENTRY)
    if unknown:
        raise InputError(f"unknown entries {sorted(unknown)}; known: {', '.join(ENTRY)}", sorted(unknown))
    return {name: None if text is None else ParsedEntry(name, text) for name, text in entries.items()}


@lru_cache(maxsize=64)
def _plan(items: tuple[tuple[str, str | None], ...], n_products: int):
    """Targets (matrix, index) and one compiled tuple expression for all non-zero entries."""
    targets, exprs = [], []
    for name, expr in items:
        if expr is None or expr == "0":
            continue
        head, idx = _parse(name)
        if head == "B" and idx[1] >= n_products:
            continue
        targets.append((head, idx))
        exprs.append(f"({expr})")
    return tuple(targets), compile("(" + ", ".join(exprs) + ",)", "<wright entries>", "eval")


def _parse(name: str) -> tuple[str, tuple[int, ...]]:
    head, idx = name.split("[")
    return head, tuple(int(i) - 1 for i in idx.rstrip("]").split(","))


def assemble(entries: Mapping[str, str | ParsedEntry | None], ns: Mapping, n: int, n_products: int
             ) -> dict[str, np.ndarray]:
    """Build H (n,4,4), B (n,4,n_products), G (n,4,3), A (n,4,3), gravity_direction (n,3) from entry
    expressions: this module's texts or a caller's :class:`ParsedEntry` (entries missing from the
    mapping, or ``None``, count as 0)."""
    out = {"H": np.zeros((n, 4, 4)), "B": np.zeros((n, 4, n_products)), "G": np.zeros((n, 4, 3)),
           "A": np.zeros((n, 4, 3)), "gravity_direction": np.zeros((n, 3))}
    parsed = {k: v for k, v in entries.items() if isinstance(v, ParsedEntry)}  # a caller's (parsed_entries)
    targets, code = _plan(tuple((k, None if k in parsed else v) for k, v in entries.items()), n_products)
    values = eval(code, {"__builtins__": {}}, ns)  # noqa: S307 - our own expressions
    for name, entry in parsed.items():
        head, idx = _parse(name)
        if not (head == "B" and idx[1] >= n_products):
            targets, values = (*targets, (head, idx)), (*values, entry(ns, n))
    for (head, idx), val in zip(targets, values):
        out[head][(slice(None), *idx)] = val
        if head == "H":
            out[head][:, idx[1], idx[0]] = val
    return out


def published_entries() -> dict[str, str | None]:
    """Entry name -> expression as printed (a fresh dict: copy, edit and pass it to plant a typo)."""
    return {e.name: e.published for e in ENTRIES}


def corrected_entries() -> dict[str, str]:
    """Entry name -> expression that agrees with Pinocchio."""
    return {e.name: e.correct for e in ENTRIES}


# ---------------------------------------------------------------------------------------------
# Frames of eqs 13 and 15 and the disturbance d (eqs 25-39), all vectors in body components e0.

def link_rotations(q: np.ndarray) -> np.ndarray:
    """R_0i, shape (N, 4, 3, 3): columns are the axes e_i1, e_i2, e_i3 of link i in e0 components."""
    n = q.shape[0]
    c1, s1 = np.cos(q[:, 0]), np.sin(q[:, 0])
    A10 = np.zeros((n, 3, 3))  # eq 13: rows are e1i in e0 components
    A10[:, 0, 2] = 1.0
    A10[:, 1, 0], A10[:, 1, 1] = -s1, c1
    A10[:, 2, 0], A10[:, 2, 1] = -c1, -s1
    R = np.empty((n, 4, 3, 3))
    R[:, 0] = np.swapaxes(A10, 1, 2)
    for i in (1, 2, 3):
        c, s = np.cos(q[:, i]), np.sin(q[:, i])
        Ai = np.zeros((n, 3, 3))  # eq 15: [A]_{i,i-1}
        Ai[:, 0, 0], Ai[:, 0, 1], Ai[:, 1, 0], Ai[:, 1, 1], Ai[:, 2, 2] = c, s, -s, c, 1.0
        R[:, i] = R[:, i - 1] @ np.swapaxes(Ai, 1, 2)
    return R


def _cross(a, b):
    """a x b over the last axis (broadcasting; np.cross is several times slower on small trailing axes)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def _dot_inertia(R: np.ndarray, moments: np.ndarray, v: np.ndarray) -> np.ndarray:
    """I . v for the dyadic I = sum_k I_kk e_k e_k (principal axes = columns of R), batched."""
    local = np.einsum("nji,nj->ni", R, v)
    return np.einsum("nij,nj->ni", R, local * moments)


def _dyadic_rate(R, moments, w, v):
    """[(w x I) - (I x w)] . v = w x (I v) - I (w x v), the bracket of eqs 31-34."""
    return _cross(w, _dot_inertia(R, moments, v)) - _dot_inertia(R, moments, _cross(w, v))


def _leg_vectors(params: LegParameters, q: np.ndarray, qd: np.ndarray):
    R = link_rotations(q)
    e1 = R[:, :, :, 0]  # (N, 4, 3): e_i1
    e3 = R[:, :, :, 2]
    Lv = e1 * params.L[None, :, None]  # L_i = L_i e_i1
    xCv = e1 * params.xc[None, :, None]  # x_Ci = x_Ci e_i1
    Om = np.empty_like(e1)  # eqs 14, 16
    Om[:, 0] = qd[:, :1] * e1[:, 0]
    Om[:, 1:] = qd[:, 1:, None] * e3[:, 1:]
    axes = np.concatenate([e1[:, :1], e3[:, 1:]], axis=1)  # eq 39: e11, e23, e33, e43
    return R, Lv, xCv, Om, axes


def disturbance_published(params: LegParameters, q: np.ndarray, qd: np.ndarray, base: BaseMotion) -> np.ndarray:
    """d of eqs 25-39 exactly as printed, shape (N, 4) [N m]."""
    n = q.shape[0]
    R, Lv, xCv, Om, axes = _leg_vectors(params, q, qd)
    w0 = np.broadcast_to(base.omega, (n, 3))
    al0 = np.broadcast_to(base.alpha, (n, 3))  # eq 25
    X0 = np.broadcast_to(params.X0, (n, 3))
    L1, L2, L3 = Lv[:, 0], Lv[:, 1], Lv[:, 2]
    xC1, xC2, xC3, xC4 = xCv[:, 0], xCv[:, 1], xCv[:, 2], xCv[:, 3]
    O1, O2, O3, O4 = Om[:, 0], Om[:, 1], Om[:, 2], Om[:, 3]
    X = _cross
    a1 = base.accel + X(al0, X0) + X(w0, X(w0, X0))  # eq 26
    r1, r2, r3, r4 = xC1, L1 + xC2, L1 + L2 + xC3, L1 + L2 + L3 + xC4
    p1 = a1 + X(al0, r1) + X(w0, X(w0, r1)) + 2 * X(w0, X(O1, r1))  # eq 27
    p2 = a1 + X(al0, r2) + X(w0, X(w0, r2)) + 2 * X(w0, X(O1, r2)) + X(O2, xC2)  # eq 28
    p3 = (a1 + X(al0, r3) + X(w0, X(w0, r3)) + 2 * X(w0, X(O1, r3))
          + X(O2, L2 + xC3) + X(O3, xC3))  # eq 29
    p4 = (a1 + X(al0, r4) + X(w0, X(w0, r4))
          + 2 * X(w0, X(O1, r4) + X(O2, L2 + L3 + xC4) + X(O3, L3 + xC4) + X(O4, xC4)))  # eq 30
    Q = []
    for i in range(4):  # eqs 31-34
        Rs, Ii = R[:, i], params.inertia[i]
        Osum = Om[:, : i + 1].sum(axis=1)
        Q.append(_dot_inertia(Rs, Ii, al0 + X(w0, Osum)) + _dyadic_rate(Rs, Ii, w0, w0 + Osum)
                 + _dyadic_rate(Rs, Ii, Osum, w0))
    m1, m2, m3, m4 = params.m
    d1 = (-Q[0] - Q[1] - Q[2] - Q[3] - m1 * X(xC1, p1) - m2 * X(L1 + xC2, p2)
          - m3 * X(L1 + L2 + xC3, p3) - m4 * X(L1 + L2 + L3 + xC4, p4))  # eq 35
    d2 = -Q[1] - Q[2] - Q[3] - m2 * X(xC2, p2) - m3 * X(L2 + xC3, p3) - m4 * X(L2 + L3 + xC4, p4)  # eq 36
    d3 = -Q[2] - Q[3] - m3 * X(xC3, p3) - m4 * X(L3 + xC4, p4)  # eq 37
    d4 = -Q[3] - m4 * X(xC4, p4)  # eq 38
    return np.einsum("nij,nij->ni", np.stack([d1, d2, d3, d4], axis=1), axes)  # eq 39


def disturbance_corrected(params: LegParameters, q: np.ndarray, qd: np.ndarray, base: BaseMotion) -> np.ndarray:
    """d of eqs 25-39 with eqs 28 and 29 corrected, shape (N, 4) [N m].

    The Coriolis acceleration of a CM is 2 omega_0 x (its velocity relative to the body): in eqs 28
    and 29 the bracket closes too early, leaving ``Omega_2 x x_C2`` (a velocity) added to an
    acceleration; eq 30 has the bracket where it belongs. Vectorised over links: every link's
    inertial torque and force is formed once and summed from the foot up (suffix sums).
    """
    n = q.shape[0]
    if base.at_rest:
        return np.zeros((n, 4))
    R, Lv, xCv, Om, axes = _leg_vectors(params, q, qd)
    X = _cross
    w0, al0 = base.omega, base.alpha
    a1 = base.accel + X(al0, params.X0) + X(w0, X(w0, params.X0))  # eq 26
    joint = np.concatenate([np.zeros((n, 1, 3)), np.cumsum(Lv[:, :3], axis=1)], axis=1)  # joint i-1 of link i
    r = joint + xCv  # CM of link i from the shoulder
    W = np.cumsum(Om, axis=1)  # angular velocity of link i relative to the body
    u = X(W, r) - np.cumsum(X(Om, joint), axis=1)  # CM velocity relative to the body
    p = a1 + X(al0, r) + X(w0, X(w0, r)) + 2 * X(w0, u)  # eqs 27-30, bracket as in eq 30

    def inertia_dot(v):  # I_i . v for each link, principal moments in its frame
        return np.einsum("nlij,nlj->nli", R, np.einsum("nlji,nlj->nli", R, v) * params.inertia[None])

    # eqs 31-34 (printed right), in the equivalent form I.(alpha0 + w0 x W) + w0 x I.(w0 + W) + W x I.w0
    Q = inertia_dot(al0 + X(w0, W)) + X(w0, inertia_dot(w0 + W)) + X(W, inertia_dot(np.broadcast_to(w0, W.shape)))
    F = params.m[None, :, None] * p
    T = Q + X(r, F)
    Tsum = np.cumsum(T[:, ::-1], axis=1)[:, ::-1]  # links i..4
    Fsum = np.cumsum(F[:, ::-1], axis=1)[:, ::-1]
    moment = Tsum - X(joint, Fsum)  # eqs 35-38: about joint i-1
    return -np.einsum("nik,nik->ni", moment, axes)  # eq 39


#: Printed text of d (eqs 35-39 with 25-34), for the errata.
D_PUBLISHED = {
    "d[1]": "d1 = (-Q1 - Q2 - Q3 - Q4 - m1 xC1 x p1 - m2 (L1 + xC2) x p2 - m3 (L1 + L2 + xC3) x p3"
            " - m4 (L1 + L2 + L3 + xC4) x p4) . e11  (eqs 35, 39; p2, p3 of eqs 28, 29)",
    "d[2]": "d2 = (-Q2 - Q3 - Q4 - m2 xC2 x p2 - m3 (L2 + xC3) x p3 - m4 (L2 + L3 + xC4) x p4) . e23  (eqs 36, 39)",
    "d[3]": "d3 = (-Q3 - Q4 - m3 xC3 x p3 - m4 (L3 + xC4) x p4) . e33  (eqs 37, 39)",
    "d[4]": "d4 = (-Q4 - m4 xC4 x p4) . e43  (eqs 38, 39)",
}
#: The correction common to every d_i: eqs 28 and 29 with the Coriolis bracket closed as in eq 30.
D_CORRECTION = ("same, with eq 28: p2 = a1 + alpha0 x r2 + w0 x (w0 x r2) + 2 w0 x (Omega1 x (L1 + xC2) + Omega2 x xC2) "
                "and eq 29: p3 = ... + 2 w0 x (Omega1 x (L1 + L2 + xC3) + Omega2 x (L2 + xC3) + Omega3 x xC3)")


# ---------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class LegEquations:
    """The quantities of eq 18 at one configuration, or a batch of them (leading axes).

    ``H qdd + B @ products + g G @ gravity_direction = A @ F_G + d + [tau1, tau2, tau3, 0] + spring``.

    Attributes:
        H: mass matrix, (..., 4, 4) [kg m^2].
        B: velocity-product matrix, (..., 4, n) [kg m^2]; columns follow :attr:`product_pairs`.
        products: velocity products qd_j qd_k, (..., n) [rad^2/s^2].
        coriolis: ``B @ products``, (..., 4) [N m].
        G: gravity matrix, (..., 4, 3) [kg m].
        gravity_direction: unit vector along gravity with components (e13, e11, e12) (eq 18), (..., 3).
        gravity: ``g G @ gravity_direction``, (..., 4) [N m] (left-hand side).
        A: force-transmission matrix, (..., 4, 3) [m]; multiplies F_G in foot-frame components
            (e41, e42, e43) [N].
        d: base-motion disturbance, (..., 4) [N m] (right-hand side).
        spring: foot-spring torque ``[0, 0, 0, -k q4]``, (..., 4) [N m] (right-hand side).
        form: ``"published"``, ``"corrected"`` or ``"pinocchio"``.
        product_pairs: 1-based (j, k) of each product column.
    """

    H: np.ndarray
    B: np.ndarray
    products: np.ndarray
    coriolis: np.ndarray
    G: np.ndarray
    gravity_direction: np.ndarray
    gravity: np.ndarray
    A: np.ndarray
    d: np.ndarray
    spring: np.ndarray
    form: str = "corrected"
    product_pairs: tuple[tuple[int, int], ...] = field(default=PRODUCTS_CORRECTED)

    def residual(self, qdd, tau, F_G) -> np.ndarray:
        """Left minus right-hand side of eq 18 [N m]; zero on a trajectory of the leg.

        Args:
            qdd: joint accelerations, (..., 4) [rad/s^2].
            tau: motor torques (tau1, tau2, tau3), (..., 3) [N m]; a 4th column, if given, is an extra
                torque on joint 4 added to the spring's.
            F_G: ground force on the foot, foot-frame components (e41, e42, e43), (..., 3) [N].

        Returns:
            (..., 4) [N m].

        Raises:
            InputError: shapes that do not match the configuration batch, or non-finite values.
        """
        batch = self.H.shape[:-2]
        qdd = _batched(qdd, "qdd", 4, batch)
        F_G = _batched(F_G, "F_G", 3, batch)
        tau = as_float_array(tau, "tau", (None,), batch=True)
        if tau.shape[-1] not in (3, 4):
            raise InputError(f"tau must have 3 (or 4) components, got shape {tau.shape}", tau)
        tau4 = np.zeros(np.broadcast_shapes(tau.shape[:-1], batch) + (4,))
        tau4[..., : tau.shape[-1]] = tau
        lhs = np.einsum("...ij,...j->...i", self.H, qdd) + self.coriolis + self.gravity
        rhs = np.einsum("...ij,...j->...i", self.A, F_G) + self.d + tau4 + self.spring
        return lhs - rhs


def _batched(value, name: str, size: int, batch: tuple[int, ...]) -> np.ndarray:
    arr = as_float_array(value, name, (size,), batch=True)
    try:
        np.broadcast_shapes(arr.shape[:-1], batch)
    except ValueError:
        raise InputError(f"{name} has batch shape {arr.shape[:-1]}, the equations have {batch}", value) from None
    return arr


def check_state(params, q, qd) -> tuple[LegParameters, np.ndarray, np.ndarray, tuple[int, ...]]:
    """Validate ``params``, ``q`` (..., 4) [rad] and ``qd`` (same shape) [rad/s]; flatten the batch."""
    if not isinstance(params, LegParameters):
        raise ParameterError(f"params must be a LegParameters, got {type(params).__name__}: {params!r}", params)
    q = as_angles(q, "q", (4,), batch=True)
    qd = as_float_array(qd, "qd", (4,), batch=True)
    if qd.shape != q.shape:
        raise InputError(f"qd must have the shape of q {q.shape}, got {qd.shape}", qd)
    batch = q.shape[:-1]
    return params, q.reshape(-1, 4), qd.reshape(-1, 4), batch


def products_of(qd: np.ndarray, pairs) -> np.ndarray:
    """Velocity products qd_j qd_k for each 1-based pair, shape (N, len(pairs)) [rad^2/s^2]."""
    j = np.array([p[0] - 1 for p in pairs])
    k = np.array([p[1] - 1 for p in pairs])
    return qd[:, j] * qd[:, k]


def eom(params: LegParameters, q, qd, base: BaseMotion | None = None, *, form: str = "corrected",
        entries: Mapping[str, str | None] | None = None) -> LegEquations:
    """Eq 18 in closed form: H, B, G, A (eqs 19-24), the gravity direction and d (eqs 25-39).

    Args:
        params: leg parameters.
        q: joint angles (..., 4) [rad] (eqs 13, 15).
        qd: joint rates, same shape [rad/s].
        base: vehicle-body motion (Euler angles, omega_0, alpha_0 and d^2R0/dt^2 in body components
            e0); ``None`` = body at rest and level.
        form: ``"corrected"`` (agrees with Pinocchio; B has the 10 products of
            :data:`PRODUCTS_CORRECTED`) or ``"published"`` (the paper literally, B with its 7 products).
        entries: override entry expressions (name -> expression, see :func:`published_entries`); for
            checking a hand-written variant. Entries not given keep the chosen form's expression.

    Returns:
        :class:`LegEquations`, batched like ``q``.

    Raises:
        ParameterError: ``params`` is not a :class:`LegParameters`.
        InputError: ``q``/``qd`` of wrong shape or non-finite.
        UnknownOptionError: ``form`` is not ``"corrected"`` or ``"published"``.
    """
    if (form == "corrected" and not entries and type(params) is LegParameters and type(q) is np.ndarray
            and type(qd) is np.ndarray and q.dtype == np.float64 and qd.dtype == np.float64 and q.shape == qd.shape
            and q.shape[-1:] == (4,) and (base is None or type(base) is BaseMotion)):
        # fast path for float arrays: the compiled code checks finiteness; anything it refuses is
        # re-done below by the checks that name the bad value
        check_angles(q, "q")                                # degrees passed as radians: refused here too
        try:
            return _generated_eom(params, q.reshape(-1, 4), qd.reshape(-1, 4), base or _AT_REST, q.shape[:-1])
        except (ValueError, TypeError):
            pass
    form = check_option(form, "form", FORMS)
    entries = parsed_entries(entries) if entries else None  # a caller's texts: parsed, never run
    params, q2, qd2, batch = check_state(params, q, qd)
    base = BaseMotion.resolve(base)
    n = q2.shape[0]
    if form == "corrected":
        return _generated_eom(params, q2, qd2, base, batch, entries)
    pairs = PRODUCTS_CORRECTED if form == "corrected" else PRODUCTS_PUBLISHED
    exprs = corrected_entries() if form == "corrected" else published_entries()
    if entries:
        exprs.update(entries)
    mats = assemble(exprs, symbols(params, q2, base.euler), n, len(pairs))
    products = products_of(qd2, pairs)
    coriolis = np.einsum("nij,nj->ni", mats["B"], products)
    gravity = params.g * np.einsum("nij,nj->ni", mats["G"], mats["gravity_direction"])
    d = (disturbance_corrected if form == "corrected" else disturbance_published)(params, q2, qd2, base)
    spring = np.zeros((n, 4))
    spring[:, 3] = -params.k * q2[:, 3]
    return _shaped(batch, form, pairs, H=mats["H"], B=mats["B"], products=products, coriolis=coriolis,
                   G=mats["G"], gravity_direction=mats["gravity_direction"], gravity=gravity, A=mats["A"], d=d,
                   spring=spring)


_AT_REST = BaseMotion()


def _generated_eom(params: LegParameters, q: np.ndarray, qd: np.ndarray, base: BaseMotion,
                   batch: tuple[int, ...], entries: Mapping[str, str | None] | None = None) -> LegEquations:
    """The corrected form from the equation generator's compiled code for the Xacro leg
    (:mod:`stridyn.wright.generated`), symbolically equal to the corrected entries above
    (tests/wright/test_generated.py); ``entries`` (from :func:`parsed_entries`) replace single entries."""
    from stridyn.wright import generated

    lg = generated.leg(PRODUCTS_CORRECTED)
    mats = generated.corrected(params, q, qd, base, PRODUCTS_CORRECTED, _world_e0)
    if entries:  # parsed by eom (parsed_entries)
        n = q.shape[0]
        ns = symbols(params, q, base.euler)
        for name, expr in entries.items():
            head, idx = _parse(name)
            value = np.zeros(n) if expr is None else evaluate(expr, ns, n)
            mats[head][(slice(None), *idx)] = value
            if head == "H":
                mats[head][:, idx[1], idx[0]] = value
        mats["coriolis"] = np.einsum("nij,nj->ni", mats["B"], mats["products"])
        mats["gravity"] = params.g * np.einsum("nij,nj->ni", mats["G"], mats["gravity_direction"])
    return _shaped(batch, "corrected", PRODUCTS_CORRECTED, **mats)


def _world_e0(base: BaseMotion, R_body_e0: np.ndarray) -> np.ndarray:
    """e0 to URDF-world components: R_wE = R_body,e0 (docs/wright.md), R_E,e0 = [A]_0I^T (eq 11)."""
    return R_body_e0 @ body_orientation(base.euler).T if base.euler.any() else R_body_e0


def _shaped(batch, form, pairs, **fields) -> LegEquations:
    if len(batch) == 1:  # already (N, ...)
        return LegEquations(**fields, form=form, product_pairs=tuple(pairs))
    if not batch:  # one configuration: drop the batch axis of one
        return LegEquations(**{k: v[0] for k, v in fields.items()}, form=form, product_pairs=tuple(pairs))
    out = {k: v.reshape(batch + v.shape[1:]) for k, v in fields.items()}
    return LegEquations(**out, form=form, product_pairs=tuple(pairs))


def body_orientation(euler) -> np.ndarray:
    """[A]_0I of eq 11: maps inertial (E) components to body (e0) components.

    Args:
        euler: (psi, theta, phi) [rad].

    Returns:
        (3, 3) rotation; its rows are e01, e02, e03 in E components.
    """
    psi, theta, phi = (float(x) for x in as_float_array(euler, "euler", (3,)))
    cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
    R_phi = np.array([[1, 0, 0], [0, cf, sf], [0, -sf, cf]])
    R_theta = np.array([[ct, 0, -st], [0, 1, 0], [st, 0, ct]])
    R_psi = np.array([[cp, sp, 0], [-sp, cp, 0], [0, 0, 1]])
    return R_phi @ R_theta @ R_psi  # eq 11
