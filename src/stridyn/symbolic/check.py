"""Check a hand-derived entry table against Pinocchio, entry by entry, and report errata records.

A table maps entry names (``"H[1,1]"``, ``"B[2,3]"``, ``"G[1,2]"``, ``"A[3,1]"``, ``"d[2]"``, 1-based,
B's columns in the order of :attr:`~stridyn.symbolic.derive.Derivation.products`) to expressions in
the leg's symbols: ``q1..qn``, ``qd1..qdn``, the body motion ``omega_x..``, ``alpha_x..``, ``accel_x..``
(root-frame components) and any name given in ``definitions`` (shorthand such as ``S2 = sin(q2)`` or a
parameter's value, applied in order). Every entry is evaluated at random states and compared with
Pinocchio (:mod:`stridyn.symbolic.reference`); the generated expression is the correction offered for
a wrong entry, and entries the table leaves out of a matrix it mentions are reported missing where
the reference is not zero. Records are :class:`stridyn.errata.ErrataRecord`, as ``stridyn errata``
writes them.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import sympy as sp
from sympy.parsing.sympy_parser import parse_expr

from stridyn import descriptions
from stridyn.errata import ErrataRecord
from stridyn.errors import InputError
from stridyn.symbolic.base import BaseState
from stridyn.symbolic.derive import Derivation, derive
from stridyn.symbolic.reference import reference

#: relative agreement (to the largest entry of the matrix at the same state) that counts as "ok"
TOL = 1e-9
_NAME = re.compile(r"^(H|B|G|A)\[(\d+),(\d+)\]$|^d\[(\d+)\]$")
_FUNCTIONS = {"sin": sp.sin, "cos": sp.cos, "tan": sp.tan, "sqrt": sp.sqrt, "pi": sp.pi, "atan2": sp.atan2,
              "exp": sp.exp, "Abs": sp.Abs}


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


def _parse(text: str, what: str, local: dict) -> sp.Expr:
    if not isinstance(text, str) or not text.strip():
        raise InputError(f"{what}: expected an expression string, got {text!r}", text)
    try:
        return sp.sympify(parse_expr(text, local_dict=dict(local), evaluate=True))
    except (SyntaxError, TypeError, ValueError, sp.SympifyError) as exc:
        raise InputError(f"{what}: cannot parse {text!r} ({type(exc).__name__}: {exc})", text) from None
    except Exception as exc:  # noqa: BLE001 - tokenizer errors and the like: still the entry's fault
        raise InputError(f"{what}: cannot parse {text!r} ({type(exc).__name__}: {exc})", text) from None


def parse_expression(text: str, what: str, symbols: Mapping[str, sp.Expr]) -> sp.Expr:
    """One expression string as sympy, in the given symbols (and sin, cos, sqrt, pi, ...).

    Args:
        text: the expression.
        what: how to name it in an error (``"entry H[1,1]"``).
        symbols: name -> sympy symbol or expression the text may use.

    Raises:
        InputError: a syntax error or a name that is not in ``symbols`` (the message names ``what``).
    """
    expr = _parse(text, what, {**symbols, **_FUNCTIONS})
    allowed = set().union(*(sp.sympify(v).free_symbols for v in symbols.values())) | {
        sp.Symbol(k, real=True) for k in symbols} | {sp.Symbol(k) for k in symbols}
    bad = {str(s) for s in expr.free_symbols} - {str(s) for s in allowed}
    if bad:
        raise InputError(f"{what} = {text!r} uses unknown symbols {sorted(bad)}", what)
    return expr


def parse_table(entries: Mapping[str, str], der: Derivation, definitions: Mapping[str, str] | None = None
                ) -> dict[str, sp.Expr]:
    """Entries as sympy expressions in the leg's symbols (definitions substituted).

    Raises:
        InputError: a bad entry name, a syntax error, or a symbol that is neither the leg's nor
            defined (the message names the entry and the symbols).
    """
    known = {**der.symbols(), **_FUNCTIONS}
    allowed = set(der.symbols().values())
    defs: dict[sp.Symbol, sp.Expr] = {}
    for name, text in (definitions or {}).items():
        if not re.match(r"^[A-Za-z_]\w*$", str(name)):
            raise InputError(f"definition name {name!r} is not an identifier", name)
        expr = _parse(str(text) if isinstance(text, (int, float)) else text, f"definition {name}", known)
        bad = expr.free_symbols - allowed
        if bad:
            raise InputError(f"definition {name} = {text!r} uses unknown symbols {sorted(map(str, bad))}", name)
        s = sp.Symbol(name, real=True)
        known[name] = s
        allowed.add(s)
        defs[s] = expr.xreplace(defs)
    out = {}
    for name, text in entries.items():
        parse_entry_name(name, der)
        expr = _parse(text, f"entry {name}", known)
        bad = expr.free_symbols - allowed
        if bad:
            raise InputError(f"entry {name} = {text!r} uses unknown symbols {sorted(map(str, bad))}; known: "
                             f"{', '.join(sorted(map(str, allowed)))}", name)
        out[name] = expr.xreplace(defs)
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


def check(entries: Mapping[str, str], source: str | Path | descriptions.RobotDescription, tip: str, *,
          root: str | None = None, definitions: Mapping[str, str] | None = None, samples: int = 20,
          seed: int = 0, tol: float = TOL, derivation: Derivation | None = None) -> list[ErrataRecord]:
    """Compare a hand-derived entry table with Pinocchio; one errata record per entry.

    Args:
        entries: entry name -> expression (see the module docstring).
        source, tip, root: the leg, as :func:`stridyn.symbolic.derive`.
        definitions: name -> expression or number, applied in order (shorthand, parameter values).
        samples: random states (joint positions and rates, attitude and body motion).
        seed: random seed.
        tol: relative agreement (to the matrix's largest entry at the same state) that counts as ok.
        derivation: a numeric derivation of the same leg, to skip deriving again.

    Returns:
        Records in table order, then ``missing`` records for left-out entries of the mentioned matrices
        whose reference is not zero. ``corrected`` is the generated expression where an entry is wrong.

    Raises:
        InputError: bad entry names, syntax errors, unknown symbols (naming the entry), ``samples`` < 1.
        DescriptionError, UnknownOptionError: as :func:`stridyn.symbolic.derive`.
    """
    if not isinstance(samples, int) or samples < 1:
        raise InputError(f"samples must be a positive integer, got {samples!r}", samples)
    der = derivation if derivation is not None else derive(source, tip, root=root)
    table = parse_table(entries, der, definitions)
    q, qd, base = random_states(der, samples, seed)
    ref = reference(der.chain, q, qd, base, with_B=True)
    mats = {"H": ref.H, "B": ref.B, "G": ref.G, "A": ref.A, "d": ref.d[:, :, None]}
    scale = {k: np.maximum(np.abs(v).reshape(samples, -1).max(axis=1), np.finfo(float).tiny) for k, v in mats.items()}
    args = [*der.q, *der.qd, *der.omega, *der.alpha, *der.accel]
    cols = [*q.T, *qd.T, *base.omega.T, *base.alpha.T, *base.accel.T]
    generated = der.entries()

    def values(expr: sp.Expr) -> np.ndarray:
        f = sp.lambdify(args, expr, "numpy")
        return np.broadcast_to(np.asarray(f(*cols), dtype=float), (samples,))

    def record(name: str, text: str | None) -> ErrataRecord | None:
        head, idx = parse_entry_name(name, der)
        r = mats[head][(slice(None), *idx)] if head != "d" else mats["d"][:, idx[0], 0]
        gen = values(generated[name if head != "H" or idx[0] <= idx[1] else f"H[{idx[1] + 1},{idx[0] + 1}]"])
        gen_rel = float((np.abs(gen - r) / scale[head]).max())
        ev = {"samples": samples, "reference": "Pinocchio", "reference_max_abs": float(np.abs(r).max()),
              "generated_max_rel_error": gen_rel}
        shown_gen = sp.sstr(generated.get(name, sp.S.Zero)) if head != "H" or idx[0] <= idx[1] else \
            sp.sstr(generated[f"H[{idx[1] + 1},{idx[0] + 1}]"])
        if text is None:
            if float((np.abs(r) / scale[head]).max()) <= tol:
                return None
            return ErrataRecord(name, "(not given)", "missing", shown_gen, float(np.abs(r).max()), ev)
        e = np.abs(values(table[name]) - r)
        rel = float((e / scale[head]).max())
        ev["max_rel_error"] = rel
        ok = rel <= tol
        return ErrataRecord(name, text, "ok" if ok else "wrong", text if ok else shown_gen, float(e.max()), ev)

    records = [record(name, text) for name, text in entries.items()]
    heads = {parse_entry_name(n, der)[0] for n in entries}
    given = {parse_entry_name(n, der) for n in entries}
    for name in generated:
        head, idx = parse_entry_name(name, der)
        if head in heads and (head, idx) not in given and not (head == "H" and (head, idx[::-1]) in given):
            rec = record(name, None)
            if rec is not None:
                records.append(rec)
    return [r for r in records if r is not None]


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
        except json.JSONDecodeError as exc:
            raise InputError(f"{path}: not valid JSON ({exc})", str(path)) from None
        if not isinstance(data, dict):
            raise InputError(f"{path}: expected a JSON object, got {type(data).__name__}", str(path))
        if "entries" in data:
            return dict(data["entries"]), dict(data.get("definitions", {}))
        return dict(data), {}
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
