"""Check a hand-derived entry table against Pinocchio, entry by entry, and report errata records.

A table maps entry names (``"H[1,1]"``, ``"B[2,3]"``, ``"G[1,2]"``, ``"A[3,1]"``, ``"d[2]"``, 1-based,
B's columns in the order of :attr:`~stridyn.symbolic.derivation.Derivation.products`) to expressions in
the leg's symbols: ``q1..qn``, ``qd1..qdn``, the body motion ``omega_x..``, ``alpha_x..``, ``accel_x..``
(root-frame components) and any name given in ``definitions`` (shorthand such as ``S2 = sin(q2)`` or a
parameter's value, applied in order). Every entry is evaluated at random states and compared with
Pinocchio (:mod:`stridyn.symbolic.reference`); the generated expression is the correction offered for
a wrong entry, and entries the table leaves out of a matrix it mentions are reported missing where
the reference is not zero. Records are :class:`stridyn.errata.ErrataRecord`, as ``stridyn errata``
writes them.

Two conventions can be the table's own: ``gravity_axes`` says along which directions (root-frame
components, expressions in the leg's symbols) the table's G columns take gravity, and ``states``
replaces the random states by given :class:`Samples` (each on its own parameter set of a
``parameters="symbolic"`` derivation, with Pinocchio's reference on that leg) — how Wright's errata,
200 random legs with G in link-1 components, are this checker's use.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import sympy as sp

from stridyn import descriptions
from stridyn.errata import ErrataRecord
from stridyn.errors import InputError
from stridyn.symbolic import safe_parse
from stridyn.symbolic.base import BaseState
from stridyn.symbolic.derivation import Derivation, derive
from stridyn.symbolic.compiled import Dynamics
from stridyn.symbolic.reference import reference

#: relative agreement (to the largest entry of the matrix at the same state) that counts as "ok"
TOL = 1e-9
_NAME = re.compile(r"^(H|B|G|A)\[(\d+),(\d+)\]$|^d\[(\d+)\]$")


def parse_entry_name(name: str, der: Derivation) -> tuple[str, tuple[int, ...]]:
    """``"B[2,3]"`` -> ("B", (1, 2)) (0-based), checked against the leg's sizes.

    Raises:
        InputError: not an entry name, or an index out of range (the message names it).
    """
    m = _NAME.match(str(name).replace(" ", ""))
    sizes = {"H": der.H.shape, "B": der.B.shape, "G": der.G.shape, "A": der.A.shape, "d": (der.n,)}
    if not m:
        raise InputError(f"entry {name!r} is not an entry name (H[i,j], B[i,c], G[i,a], A[i,a] or d[i], "
                         "1-based)", name)
    head = m.group(1) or "d"
    idx = tuple(int(x) - 1 for x in (m.group(2, 3) if m.group(1) else (m.group(4),)))
    if any(i < 0 or i >= s for i, s in zip(idx, sizes[head])):
        raise InputError(f"entry {name!r} is out of range: {head} is {'x'.join(map(str, sizes[head]))} for "
                         f"joints {', '.join(der.joints)}", name)
    return head, idx


def parse_expression(text: str, what: str, symbols: Mapping[str, sp.Expr]) -> sp.Expr:
    """One expression string as sympy, in the given symbols (and sin, cos, sqrt, pi, ...), read by the
    whitelist parser :func:`stridyn.symbolic.safe_parse.parse` (nothing in the text is executed).

    Args:
        text: the expression.
        what: how to name it in an error (``"entry H[1,1]"``).
        symbols: name -> sympy symbol or expression the text may use.

    Raises:
        InputError: a syntax error, a construct that is not arithmetic (attribute, subscript, lambda,
            call of an unlisted function, ...), a name that is not in ``symbols`` or an exponent or
            exact number too large (the message names ``what`` and quotes the text).
    """
    return safe_parse.parse(text, what, symbols)


def parse_table(entries: Mapping[str, str], der: Derivation, definitions: Mapping[str, str] | None = None
                ) -> dict[str, sp.Expr]:
    """Entries as sympy expressions in the leg's symbols, definitions substituted (each definition is
    parsed in the leg's symbols and the definitions before it, and substituted once parsed, as
    ``xreplace`` does, with the parser's size bounds).

    Raises:
        InputError: a bad entry name or definition name, a syntax error, a construct that is not
            arithmetic, or a symbol that is neither the leg's nor defined (the message names the
            entry and the offending text).
    """
    known: dict[str, sp.Expr] = dict(der.symbols())
    defs: dict[sp.Symbol, sp.Expr] = {}
    for name, text in (definitions or {}).items():
        if not re.match(r"^[A-Za-z_]\w*$", str(name)):
            raise InputError(f"definition name {name!r} is not an identifier", name)
        what = f"definition {name}"
        expr = safe_parse.parse(text, what, known)
        s = sp.Symbol(name, real=True)
        known[name] = s
        defs[s] = safe_parse.substitute(expr, defs, what)
    out = {}
    for name, text in entries.items():
        parse_entry_name(name, der)
        what = f"entry {name}"
        expr = safe_parse.parse(text, what, known)
        out[name] = safe_parse.substitute(expr, defs, what) if defs else expr
    return out


def random_states(der: Derivation, samples: int, seed: int):
    """``samples`` random states of the leg: joint positions (uniform in ±π [rad], ±0.2 m for prismatic
    joints) and rates (normal, σ = 2), uniformly random attitudes, body ω ~ N(0, 1) [rad/s], α ~ N(0, 2)
    [rad/s^2], a ~ N(0, 3) [m/s^2] (root-frame components). Returns (q, qd, BaseState)."""
    rng = np.random.default_rng(seed)
    lim = np.array([np.pi if j.kind == "revolute" else 0.2 for j in der.chain.joints])
    q = rng.uniform(-1, 1, (samples, der.n)) * lim
    qd = rng.normal(0.0, 2.0, (samples, der.n))
    quat = rng.normal(size=(samples, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    w, x, y, z = quat.T
    R = np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                  2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                  2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=1).reshape(-1, 3, 3)
    base = BaseState(R, rng.normal(0, 1.0, (samples, 3)), rng.normal(0, 2.0, (samples, 3)),
                     rng.normal(0, 3.0, (samples, 3)))
    return q, qd, base


@dataclass(frozen=True)
class Samples:
    """States at which :func:`check` compares, all on one parameter set of the leg.

    Attributes:
        q, qd: (N, n) joint positions [rad or m] and rates [rad/s or m/s], root to tip.
        base: the root's motion (:class:`BaseState`, 1 or N states).
        reference: Pinocchio's values at these states on the leg with these parameters
            (:func:`stridyn.symbolic.reference.reference` with ``with_B=True``).
        parameters: values of the derivation's parameter symbols (name -> value) for a
            ``parameters="symbolic"`` derivation; empty for a numeric one.
        context: whatever the table's code entries need of these states (Wright's errata: the leg's
            ``LegParameters`` and ``BaseMotion``).
    """

    q: np.ndarray
    qd: np.ndarray
    base: BaseState
    reference: Dynamics
    parameters: Mapping[str, float] = field(default_factory=dict)
    context: object = None


def check(entries: Mapping[str, str | Callable], source: str | Path | descriptions.RobotDescription, tip: str, *,
          root: str | None = None, hold: Mapping[str, float] | None = None,
          definitions: Mapping[str, str] | None = None, samples: int = 20,
          seed: int = 0, tol: float = TOL, derivation: Derivation | None = None,
          gravity_axes=None, states: Iterable[Samples] | None = None) -> list[ErrataRecord]:
    """Compare a hand-derived entry table with Pinocchio; one errata record per entry.

    Args:
        entries: entry name -> expression (see the module docstring), or code: a callable of a
            :class:`Samples` returning the entry's (N,) values there (a derivation written as vector
            algebra, such as Wright's d; its record shows the callable's docstring).
        source, tip, root, hold: the leg, as :func:`stridyn.symbolic.derive` (``hold``: joints off the
            chain held at {joint: value [rad or m]}).
        definitions: name -> expression or number, applied in order (shorthand, parameter values).
        samples: random states (joint positions and rates, attitude and body motion).
        seed: random seed.
        tol: relative agreement (to the matrix's largest entry at the same state) that counts as ok.
        derivation: a derivation of the same leg, to skip deriving again (numeric, or symbolic with
            ``states`` giving the parameter values).
        gravity_axes: the directions of the table's three gravity components as three vectors in
            root-frame components (expressions in the leg's symbols, e.g. ``("-cos(q1)", "-sin(q1)", "0")``);
            the table's G is then ``G @ [axes as columns]`` (gravity torque per unit component along
            them). Default: the root-frame axes.
        states: the states to compare at, instead of ``samples`` random ones (``samples`` and ``seed``
            are then not used); each :class:`Samples` carries its reference and parameter values.

    Returns:
        Records in table order, then ``missing`` records for left-out entries of the mentioned matrices
        whose reference is not zero. ``corrected`` is the generated expression where an entry is wrong.
        ``evidence``: ``samples`` (states compared), ``reference_max_abs``, ``max_rel_error`` (for a
        missing entry: of the reference itself), ``generated_max_rel_error``.

    Raises:
        InputError: bad entry names, syntax errors, unknown symbols (naming the entry), ``samples`` < 1,
            a ``gravity_axes`` that is not three vectors of three expressions.
        DescriptionError, UnknownOptionError: as :func:`stridyn.symbolic.derive`.
    """
    if states is None and (not isinstance(samples, int) or samples < 1):
        raise InputError(f"samples must be a positive integer, got {samples!r}", samples)
    der = derivation if derivation is not None else derive(source, tip, root=root, hold=hold)
    table = parse_table({k: v for k, v in entries.items() if not callable(v)}, der, definitions)
    table.update({k: v for k, v in entries.items() if callable(v)})
    if states is None:  # the description's leg, so a symbolic derivation takes its values
        q, qd, base = random_states(der, samples, seed)
        states = [Samples(q, qd, base, reference(der.chain, q, qd, base, with_B=True),
                          {s.name: v for s, v in der.parameters.items()})]
    axes = _axes(gravity_axes, der)
    generated = der.entries()
    if axes is not None:
        G = der.G * axes
        generated.update({f"G[{i + 1},{a + 1}]": G[i, a] for i in range(G.rows) for a in range(3)})
    args = [*der.q, *der.qd, *der.omega, *der.alpha, *der.accel, *der.parameters]

    def symmetric(name: str) -> str:  # H's lower triangle is generated as the upper one
        head, idx = parse_entry_name(name, der)
        return f"H[{idx[1] + 1},{idx[0] + 1}]" if head == "H" and idx[0] > idx[1] else name

    heads = {parse_entry_name(n, der)[0] for n in entries}
    given = {symmetric(n) for n in entries}
    left_out = [n for n in generated if parse_entry_name(n, der)[0] in heads and n not in given]
    compare = {name: _Errors(name, der, table[name], generated[symmetric(name)], args) for name in entries}
    compare.update({name: _Errors(name, der, None, generated[name], args) for name in left_out})
    axes_f = None if axes is None else [sp.lambdify(args, x, "numpy") for x in axes]  # row-major
    count = 0
    for st in states:
        n = st.q.shape[0]
        count += n
        cols = [*st.q.T, *st.qd.T] + [np.broadcast_to(c, (n,)) for c in (*st.base.omega.T, *st.base.alpha.T,
                                                                         *st.base.accel.T)]
        lacking = [s.name for s in der.parameters if s.name not in st.parameters]
        if lacking:
            raise InputError(f"Samples lack values of the derivation's parameters {lacking}", lacking)
        cols += [st.parameters[s.name] for s in der.parameters]
        ref = st.reference
        mats = {"H": ref.H, "B": ref.B, "G": ref.G, "A": ref.A, "d": ref.d[:, :, None]}
        if axes_f is not None:
            M = np.stack([np.broadcast_to(np.asarray(f(*cols), dtype=float), (n,)) for f in axes_f],
                         axis=1).reshape(n, 3, 3)
            mats["G"] = np.einsum("nib,nba->nia", ref.G, M)
        scale = {k: np.maximum(np.abs(v).reshape(n, -1).max(axis=1), np.finfo(float).tiny) for k, v in mats.items()}
        for c in compare.values():
            c.add(cols, mats, scale, st)

    records = [compare[name].record(text, count, tol) for name, text in entries.items()]
    records += [compare[name].record(None, count, tol) for name in left_out]
    return [r for r in records if r is not None]


class _Errors:
    """One entry's running maxima over the sampled states: |table - reference|, the same relative to the
    matrix's largest entry at each state, |reference| and the generated expression's relative error."""

    def __init__(self, name: str, der: Derivation, expr, gen: sp.Expr, args):
        self.name, self.head, self.idx = name, *parse_entry_name(name, der)
        self.gen, self.der = gen, der
        self.code = callable(expr) and not isinstance(expr, sp.Basic)  # an entry given as code: f(Samples)
        self.f = expr if self.code or expr is None else _lambdify(tuple(args), expr)
        self.g = _lambdify(tuple(args), gen)
        self.abs = self.rel = self.ref_abs = self.ref_rel = self.gen_rel = 0.0

    def add(self, cols, mats: dict, scale: dict, st: Samples) -> None:
        n = len(cols[0])
        r = mats[self.head][(slice(None), *self.idx)] if self.head != "d" else mats["d"][:, self.idx[0], 0]
        s = scale[self.head]
        gen = np.broadcast_to(np.asarray(self.g(*cols), dtype=float), (n,))
        self.gen_rel = max(self.gen_rel, float((np.abs(gen - r) / s).max()))
        self.ref_abs = max(self.ref_abs, float(np.abs(r).max()))
        self.ref_rel = max(self.ref_rel, float((np.abs(r) / s).max()))
        if self.f is not None:
            e = np.abs(np.broadcast_to(np.asarray(self.f(st) if self.code else self.f(*cols), dtype=float), (n,)) - r)
            self.abs, self.rel = max(self.abs, float(e.max())), max(self.rel, float((e / s).max()))

    def record(self, text: str | None, count: int, tol: float) -> ErrataRecord | None:
        ev = {"samples": count, "reference": "Pinocchio", "reference_max_abs": self.ref_abs,
              "generated_max_rel_error": self.gen_rel}
        if text is None:
            if self.ref_rel <= tol:
                return None
            ev["max_rel_error"] = self.ref_rel
            return ErrataRecord(self.name, "(not given)", "missing", self.corrected(), self.ref_abs, ev)
        ev["max_rel_error"] = self.rel
        ok = self.rel <= tol
        if self.code:
            text = (text.__doc__ or text.__name__).strip()
        return ErrataRecord(self.name, text, "ok" if ok else "wrong", text if ok else self.corrected(), self.abs, ev)

    def corrected(self) -> str:
        """The generated expression as a person reads it (sums of angles, rounding noise dropped)."""
        from stridyn.symbolic import readable

        return readable.text(self.gen, self.der)


@functools.lru_cache(maxsize=4096)
def _lambdify(args: tuple, expr: sp.Expr):
    """``expr`` as a numpy function of ``args``, remembered: the same entries are checked again and again
    (Wright's errata check two tables of ~75 entries per call, and the generated ones each time)."""
    return sp.lambdify(args, expr, "numpy")


def _axes(gravity_axes, der: Derivation) -> sp.Matrix | None:
    """The table's gravity directions (three vectors, root-frame components) as the columns of a 3x3 matrix."""
    if gravity_axes is None:
        return None
    rows = [list(v) for v in gravity_axes] if not isinstance(gravity_axes, str) else None
    if rows is None or len(rows) != 3 or any(len(v) != 3 for v in rows):
        raise InputError(f"gravity_axes must be three vectors of three expressions, got {gravity_axes!r}",
                         gravity_axes)
    cols = [[parse_expression(str(x), f"gravity_axes[{k}][{i}]", der.symbols()) for i, x in enumerate(v)]
            for k, v in enumerate(rows)]
    return sp.Matrix(cols).T


def read_table(path: str | Path) -> tuple[dict[str, str], dict[str, str]]:
    """Read an entry table file: JSON ``{"entries": {...}, "definitions": {...}}`` (or a flat JSON object
    of entries), or text with one ``NAME = EXPRESSION`` per line (``#`` starts a comment), where entry
    names (``H[1,1]``, ``d[2]``) are entries and plain identifiers are definitions, applied in order.

    Returns:
        (entries, definitions).

    Raises:
        InputError: a line that is not ``NAME = EXPRESSION``, or JSON of another shape.
        FileNotFoundError: no such file.
    """
    import json

    text = Path(path).read_text()
    if str(path).endswith(".json"):
        try:
            data = json.loads(text)
        except (json.JSONDecodeError, RecursionError) as exc:
            raise InputError(f"{path}: not valid JSON ({exc})", str(path)) from None
        if not isinstance(data, dict):
            raise InputError(f"{path}: expected a JSON object, got {type(data).__name__}", str(path))
        entries, definitions = (data["entries"], data.get("definitions", {})) if "entries" in data else (data, {})
        for part, value in (("entries", entries), ("definitions", definitions)):
            if not isinstance(value, dict):
                raise InputError(f"{path}: {part} must be a JSON object of NAME: EXPRESSION, got "
                                 f"{type(value).__name__}", value)
        return dict(entries), dict(definitions)
    entries: dict[str, str] = {}
    definitions: dict[str, str] = {}
    for k, line in enumerate(text.splitlines(), start=1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        name, sep, expr = line.partition("=")
        name = name.strip().replace(" ", "")
        if not sep or not name or not expr.strip():
            raise InputError(f"{path}:{k}: expected NAME = EXPRESSION, got {line!r}", line)
        (entries if "[" in name else definitions)[name] = expr.strip()
    return entries, definitions
