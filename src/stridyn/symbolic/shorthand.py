"""Entries printed the way a paper prints them: trigonometric shorthand, factored, common parts named once.

Wright writes h22 with S2 = sin q2, C34 = cos(q3 + q4) and a few named products instead of the
expanded sines of :mod:`stridyn.symbolic.readable`. This stage computes such a form from the readable
one, and keeps it provably equal (:meth:`Printed.expand` substitutes everything back):

- **trigonometric shorthand**: within a run of parallel joints (:func:`readable.angle_groups`) every
  sum of consecutive angles gets a symbol, ``s234 = sin(q2 + q3 + q4)``, ``c4 = cos(q4)`` (joint
  numbers separated by ``_`` once a chain has 10 joints or more). A Fourier term whose angle is not such
  a sum is rewritten by the addition theorems, and the two terms cos(u + v), cos(u - v) (u, v sums,
  u - v a sum too) are rewritten together in whichever of their four product forms is shortest
  (``X cos(q3 + q4) - X cos(2 q2 + q3 + q4) = 2 X s2 s234``); cos 2u takes the constant it can absorb
  (``(X + X cos 2 q2)/2 = X c2^2``).
- **factoring**: each entry, a sum of products, is factored greedily (a multivariate Horner scheme:
  the factor shared by the most terms first, ties tried both ways, the shortest kept).
- **common parts** (``common="matrix"``, the default): sympy's common-subexpression elimination over
  the printed entries of each matrix (``"all"``: of all together); each part is named ``u1, u2, ...``
  and defined once, like Wright's K1 or alpha11, and kept only where it pays for its definition.

Operation counts are sympy's ``count_ops`` of the printed entries, the definitions counted apart.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
import math

import sympy as sp
from sympy.core.parameters import distribute

from stridyn.errors import InputError
from stridyn.symbolic import readable, trigpoly

Term = tuple  # (coefficient, monomial): monomial = ((atom index, exponent), ...) sorted


@dataclass(frozen=True)
class Printed:
    """Entries in the printed form, with what they are written in.

    Attributes:
        entries: entry name -> expression in the shorthand (same names as the input).
        trig: shorthand symbol -> its sine or cosine of a sum of joint angles [rad], in the order the
            joints come.
        common: ``(u_k, expression)`` in definition order; a later one may use an earlier one.
        constants: the grouped constants the entries use (symbolic derivations), else ``None``.
    """

    entries: dict[str, sp.Expr]
    trig: dict[sp.Symbol, sp.Expr]
    common: tuple[tuple[sp.Symbol, sp.Expr], ...] = ()
    constants: object = field(default=None, repr=False)

    def expand(self, expr: sp.Expr) -> sp.Expr:
        """``expr`` (an entry, or anything in the printed symbols) with the common parts and the
        trigonometric shorthand substituted back: in the derivation's symbols (grouped constants kept)."""
        with distribute(False):
            for sym, value in reversed(self.common):
                expr = expr.xreplace({sym: value})
            return expr.xreplace(self.trig)

    def operation_counts(self) -> dict[str, int]:
        """entry -> sympy ``count_ops`` of its printed expression."""
        return {n: int(sp.count_ops(e)) for n, e in self.entries.items()}

    def definition_counts(self) -> dict[str, int]:
        """``count_ops`` summed over the definitions: ``"trig"`` (each shorthand's sin/cos of its sum) and
        ``"common"`` (the common parts)."""
        return {"trig": sum(int(sp.count_ops(v)) for v in self.trig.values()),
                "common": sum(int(sp.count_ops(v)) for _, v in self.common)}

    def to_text(self) -> str:
        """Definitions first (grouped constants with their values, shorthand, common parts), then one
        ``NAME = EXPRESSION`` line per non-zero entry."""
        lines = self.constants.to_text().splitlines() if self.constants is not None else []
        lines += [f"{s} = {sp.sstr(v)}" for s, v in self.trig.items()]
        lines += [f"{s} = {sp.sstr(v, full_prec=False)}" for s, v in self.common]
        lines += [f"{n} = {sp.sstr(e, full_prec=False)}" for n, e in self.entries.items() if e != 0]
        return "\n".join(lines) + "\n"

    def to_latex(self) -> str:
        """:meth:`to_text` as LaTeX lines (``s_{234} = \\sin{\\left(q_{2} + q_{3} + q_{4} \\right)}``,
        ``H_{1,1} = ...``)."""
        lines = readable.constants_latex(self.constants) if self.constants is not None else []
        lines += [f"{sp.latex(s)} = {sp.latex(v)}" for s, v in self.trig.items()]
        lines += [f"{sp.latex(s)} = {sp.latex(v, full_prec=False)}" for s, v in self.common]
        lines += [readable.entry_latex(n, e) for n, e in self.entries.items() if e != 0]
        return "\n".join(lines) + "\n"


#: where common parts are looked for: within each matrix (H, B, G, A, d apart), across all entries, nowhere
COMMON = ("matrix", "all", None)


def printed(der, names=None, *, exprs=None, common: str | None = "matrix", rederive=None) -> Printed:
    """The printed form of the derivation's entries.

    Args:
        der: the derivation.
        names: entry names (:meth:`Derivation.entries`), default every entry.
        exprs: instead of entries, ``{name: expression}`` in the derivation's symbols (readable or raw;
            combinations of entries such as G against another frame's gravity axes).
        common: where to name common parts (:data:`COMMON`): ``"matrix"`` within each of H, B, G, A,
            d (an entry's parts are those of its own matrix, as the paper's K belong to B), ``"all"``
            across every entry, ``None`` nowhere.
        rederive: as :func:`stridyn.symbolic.readable.entry` (the grouped form of a symbolic derivation).

    Raises:
        InputError: an unknown entry name, or ``common`` not one of :data:`COMMON`.
    """
    if common not in COMMON:
        raise InputError(f"common must be one of {COMMON}, got {common!r}", common)
    if exprs is None:
        names = list(readable._entries(der)) if names is None else list(names)
        exprs = {n: readable.entry(der, n, True, rederive=rederive) for n in names}
    with distribute(False):  # 2*(a + b) stays so: sympy would distribute a number over a sum
        return _printed(der, exprs, common, rederive)


def _printed(der, exprs, common, rederive) -> Printed:
    ring = trigpoly.Ring(readable.revolute_angles(der))
    groups = readable.angle_groups(der)
    numbers = [der.q.index(q) + 1 for q in ring.angles]
    table = _Shorthand(ring, groups, numbers)
    out = {}
    for name, e in exprs.items():
        out[name] = _factor(table.terms(ring.poly(sp.sympify(e))), table.atoms)
    trig = table.definitions()
    constants = None
    if der.mode == "symbolic":
        base = readable.grouped_constants(der)
        if any(e.has(c.symbol) for e in out.values() for c in base.constants):
            constants = base
    if common is None:
        return Printed(out, trig, (), constants)
    heads = {n: (n.split("[")[0] if common == "matrix" else "") for n in out}
    parts: tuple = ()
    for head in dict.fromkeys(heads.values()):
        found, named = _common({n: e for n, e in out.items() if heads[n] == head}, len(parts))
        parts += found
        out.update(named)
    return Printed(out, trig, parts, constants)


# --- trigonometric shorthand ---------------------------------------------------------------------------

class _Shorthand:
    """Fourier series of one ring -> sums of products of shorthand symbols (the atoms of :attr:`atoms`)."""

    def __init__(self, ring: trigpoly.Ring, groups: list[list[int]], numbers: list[int]):
        self.ring, self.groups, self.numbers = ring, groups, numbers
        self.trig_gens = {i for pair in ring.trig.values() for i in pair}
        # the printed atoms (the ring's plain atoms and the shorthand symbols), multiplied without reductions
        self.plain = trigpoly.Ring()
        self.atoms, self.atom = self.plain.atoms, self.plain.gen
        self.used: dict[tuple, sp.Symbol] = {}  # (group, lo, hi, kind) -> symbol

    def sym(self, g: int, lo: int, hi: int, kind: str) -> int:
        """Atom of s/c of the sum of the group's angles lo..hi (positions in the group)."""
        key = (g, lo, hi, kind)
        if key not in self.used:
            nums = [self.numbers[k] for k in self.groups[g][lo:hi + 1]]
            sep = "_" if max(self.numbers, default=0) >= 10 else ""
            self.used[key] = sp.Symbol(("s" if kind == "sin" else "c") + sep.join(map(str, nums)), real=True)
        return self.atom(self.used[key])

    def definitions(self) -> dict[sp.Symbol, sp.Expr]:
        out = {}
        for (g, lo, hi, kind) in sorted(self.used, key=lambda k: (k[0], k[1], k[2], k[3] != "sin")):
            angle = sp.Add(*[self.ring.angles[k] for k in self.groups[g][lo:hi + 1]])
            out[self.used[(g, lo, hi, kind)]] = sp.sin(angle) if kind == "sin" else sp.cos(angle)
        return out

    # a "shorthand polynomial" is {monomial over shorthand atoms: integer}
    def _run(self, g, lo, hi):
        return {((self.sym(g, lo, hi, "cos"), 1),): 1}, {((self.sym(g, lo, hi, "sin"), 1),): 1}

    def expand(self, g: int, f: tuple, kind: str) -> dict:
        """cos or sin of f.q over group g as a shorthand polynomial (addition theorems over runs)."""
        mul, add, scale = self.plain.mul, trigpoly.add, trigpoly.scale
        re, im = {(): 1}, {}
        for lo, hi, sign in _runs(f):
            c, s = self._run(g, lo, hi)
            s = scale(s, sign)
            re, im = add(mul(re, c), scale(mul(im, s), -1)), add(mul(re, s), mul(im, c))
        return re if kind == "cos" else im

    def terms(self, poly: trigpoly.Poly) -> list[Term]:
        """The polynomial (normal form) as a list of (coefficient, monomial over :attr:`atoms`)."""
        series = self.ring.fourier(poly, self.groups)
        # key per group: ("F", f, kind) still Fourier, ("S", mono) done; value: coefficient poly (ring)
        cur: dict[tuple, trigpoly.Poly] = {tuple(("F", f, k) for f, k in key): c for key, c in series.items()}
        for gi in range(len(self.groups)):
            buckets: dict[tuple, dict] = {}
            for key, c in cur.items():
                buckets.setdefault(key[:gi] + key[gi + 1:], {})[key[gi][1:]] = c
            nxt: dict[tuple, trigpoly.Poly] = {}
            for rest, comps in buckets.items():
                for mono, c in self._group(gi, comps):
                    key = rest[:gi] + (("S", mono),) + rest[gi:]
                    nxt[key] = trigpoly.add(nxt.get(key, {}), c)
            cur = {k: v for k, v in nxt.items() if v}
        out: dict = {}
        for key, c in cur.items():
            trig = [x for comp in key for x in comp[1]]
            for m, v in c.items():
                mono = {}
                for i, e in m:
                    a = self.atom(self.ring.atoms[i])
                    mono[a] = mono.get(a, 0) + e
                for a, e in trig:
                    mono[a] = mono.get(a, 0) + e
                mk = tuple(sorted(mono.items()))
                out[mk] = out.get(mk, 0) + v
        return [(v, m) for m, v in out.items() if v != 0]

    def _group(self, gi: int, comps: dict) -> list[tuple]:
        """One group's Fourier components {(f, kind): coefficient} -> [(shorthand monomial, coefficient)]."""
        mul, add, sub, scale = self.plain.mul, trigpoly.add, trigpoly.sub, trigpoly.scale
        comps = dict(comps)
        n = len(self.groups[gi])
        zero = tuple([0] * n)
        out: list[tuple] = []

        def emit(sh: dict, coef: trigpoly.Poly):
            for m, k in sh.items():
                out.append((m, scale(coef, k)))

        # cos 2u: absorb into the constant when it holds +-the coefficient (cos 2u + 1 = 2 c^2, 1 - cos 2u = 2 s^2)
        for (f, kind) in sorted(comps):
            run = _double(f)
            if run is None or (f, kind) not in comps:
                continue
            P = comps.pop((f, kind))
            lo, hi = run
            c, s = self._run(gi, lo, hi)
            if kind == "sin":  # sin 2u = 2 s c
                emit(scale(mul(s, c), 2), P)
                continue
            K = comps.get((zero, "cos"), {})
            options = [(sub(K, P), scale(mul(c, c), 2)), (add(K, P), scale(mul(s, s), -2)),
                       (K, add(mul(c, c), scale(mul(s, s), -1)))]
            K2, sh = min(options, key=lambda o: (_poly_cost(o[0]), len(o[1])))
            comps[(zero, "cos")] = K2
            emit(sh, P)
        # cos(u + v) with its partner cos(u - v), u and v sums, u - v a sum: the shortest of four forms
        for (f, kind) in sorted(comps):
            pair = _pair(f)
            if pair is None or (f, kind) not in comps:
                continue
            (ulo, uhi), (vlo, vhi), r = pair
            P = comps.pop((f, kind))
            Q = comps.pop((_indicator(n, r), kind), {})
            cu, su = self._run(gi, ulo, uhi)
            cv, sv = self._run(gi, vlo, vhi)
            cr, sr = self._run(gi, *r)
            if kind == "cos":
                options = [((cr, Q), (mul(cu, cv), P), (mul(su, sv), scale(P, -1))),
                           ((mul(cu, cv), add(P, Q)), (mul(su, sv), sub(Q, P))),
                           ((cr, add(P, Q)), (mul(su, sv), scale(P, -2))),
                           ((cr, sub(Q, P)), (mul(cu, cv), scale(P, 2)))]
            else:
                options = [((sr, Q), (mul(su, cv), P), (mul(cu, sv), P)),
                           ((mul(su, cv), add(P, Q)), (mul(cu, sv), sub(P, Q))),
                           ((sr, add(P, Q)), (mul(cu, sv), scale(P, 2))),
                           ((sr, sub(Q, P)), (mul(su, cv), scale(P, 2)))]
            best = min(options, key=lambda o: sum(_poly_cost(c) + (1 if c else 0) for _, c in o))
            for sh, coef in best:
                if sh is cr or sh is sr:  # the partner's coefficient, still open for another pair
                    if coef:
                        comps[(_indicator(n, r), kind)] = coef
                else:
                    emit(sh, coef)
        for (f, kind), coef in comps.items():
            if coef:
                emit(self.expand(gi, f, kind) if any(f) else {(): 1}, coef)
        return out


def _runs(f: tuple) -> list[tuple[int, int, int]]:
    """f (integer frequencies over a group) as a sum of +-indicators of consecutive blocks: [(lo, hi, sign)]."""
    f = list(f)
    out = []
    while any(f):
        a = next(i for i, x in enumerate(f) if x)
        sign = 1 if f[a] > 0 else -1
        b = a
        while b + 1 < len(f) and f[b + 1] * sign > 0:
            b += 1
        for i in range(a, b + 1):
            f[i] -= sign
        out.append((a, b, sign))
    return out


def _block(f) -> tuple[int, int] | None:
    nz = [i for i, x in enumerate(f) if x]
    if not nz or nz != list(range(nz[0], nz[-1] + 1)):
        return None
    return nz[0], nz[-1]


def _double(f) -> tuple[int, int] | None:
    """The run u when f = 2 u."""
    b = _block(f)
    return b if b is not None and all(f[i] == 2 for i in range(b[0], b[1] + 1)) else None


def _pair(f):
    """f = u + v with u a run containing the run v, u - v a (non-empty) run: (u, v, u - v), else None."""
    S = _block(f)
    if S is None or any(x not in (0, 1, 2) for x in f):
        return None
    T = _block([1 if x == 2 else 0 for x in f])
    if T is None or T == S:
        return None
    if T[0] == S[0]:
        r = (T[1] + 1, S[1])
    elif T[1] == S[1]:
        r = (S[0], T[0] - 1)
    else:
        return None
    return S, T, r


def _indicator(n: int, run: tuple[int, int]) -> tuple:
    return tuple(1 if run[0] <= i <= run[1] else 0 for i in range(n))


def _poly_cost(p: trigpoly.Poly) -> int:
    """About sympy's count_ops of the polynomial written out."""
    if not p:
        return 0
    return len(p) - 1 + sum(max(0, sum(e for _, e in m) - 1) + (0 if abs(c) == 1 else 1) for m, c in p.items())


# --- factoring ------------------------------------------------------------------------------------------

def _factor(terms: list[Term], atoms: list[sp.Expr]) -> sp.Expr:
    """A greedy multivariate Horner form of sum(c * monomial): the factor (an atom, or a number) shared by
    the most terms is pulled out first; ties are tried and the form with the fewest operations kept."""
    memo: dict = {}

    def build(c, m) -> sp.Expr:
        return trigpoly._sym(c, readable.DIGITS) * sp.Mul(*[atoms[i] ** e for i, e in m])

    def rec(ts: tuple) -> sp.Expr:
        if ts in memo:
            return memo[ts]
        if len(ts) == 1:
            res = build(*ts[0])
        else:
            res = _best(ts)
        memo[ts] = res
        return res

    def _best(ts):
        # common content and monomial
        common = dict(ts[0][1])
        for _, m in ts[1:]:
            d = dict(m)
            common = {i: min(e, d[i]) for i, e in common.items() if i in d}
        content = _content([c for c, _ in ts])
        if min(ts, key=lambda t: t[1])[0] < 0:  # one sign per sum (its first monomial's +): -(a - b), not b - a,
            content = -content                  # so that a sum and its negative are the same common part
        if common or content != 1:
            inner = tuple(sorted(((c / content if content != 1 else c), _div(m, common)) for c, m in ts))
            return build(content, tuple(sorted(common.items()))) * rec(inner)
        counts: dict = {}
        for _, m in ts:
            for i, _e in m:
                counts[("a", i)] = counts.get(("a", i), 0) + 1
        if all(isinstance(c, (int, Fraction)) for c, _ in ts):
            for d in {abs(Fraction(c)) for c, _ in ts} - {1}:
                counts[("n", d)] = sum(1 for c, _ in ts if (Fraction(c) / d).denominator == 1)
        best = max(counts.values(), default=0)
        if best < 2:
            return sp.Add(*[build(c, m) for c, m in ts])
        tried = [k for k, v in sorted(counts.items(), key=lambda kv: (kv[1], str(kv[0][1])), reverse=True)
                 if v == best][:2]
        forms = []
        for kind, x in tried:
            if kind == "a":
                inside = [(c, _div(m, {x: 1})) for c, m in ts if any(i == x for i, _ in m)]
                outside = [(c, m) for c, m in ts if all(i != x for i, _ in m)]
                head = atoms[x]
            else:
                inside = [(Fraction(c) / x, m) for c, m in ts if (Fraction(c) / x).denominator == 1]
                outside = [(c, m) for c, m in ts if (Fraction(c) / x).denominator != 1]
                inside = [(_int(c), m) for c, m in inside]
                head = trigpoly._sym(x, None)
            e = head * rec(tuple(sorted(inside, key=str)))
            if outside:
                e = e + rec(tuple(sorted(outside, key=str)))
            forms.append(e)
        return min(forms, key=lambda e: (sp.count_ops(e), sp.default_sort_key(e)))

    if not terms:
        return sp.S.Zero
    return rec(tuple(sorted(terms, key=str)))


def _int(c):
    return int(c) if isinstance(c, Fraction) and c.denominator == 1 else c


def _div(m: tuple, common: dict) -> tuple:
    d = dict(m)
    for i, e in common.items():
        d[i] -= e
    return tuple(sorted((i, e) for i, e in d.items() if e))


def _content(coefs) -> object:
    """The positive rational content of exact coefficients, 1 for floats."""
    if not all(isinstance(c, (int, Fraction)) for c in coefs):
        return 1
    num = math.gcd(*[Fraction(c).numerator for c in coefs])
    den = math.lcm(*[Fraction(c).denominator for c in coefs])
    content = Fraction(num, den)
    return _int(content) if content != 1 else 1


# --- common parts -----------------------------------------------------------------------------------------

def _common(entries: dict[str, sp.Expr], start: int = 0) -> tuple[tuple, dict[str, sp.Expr]]:
    """sympy's cse over the entries; parts named u<start + 1>, u<start + 2>, ...; a part is kept only if it
    saves operations (used more than once, by entries or by other kept parts) and is more than one
    operation on other parts and symbols (not -2*x, not m*x)."""
    names = list(entries)
    exprs = [entries[n] for n in names]
    parts, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("_w"), order="none")
    value = dict(parts)
    owners: dict = {sym: set() for sym in value}  # part -> the entries and parts that use it directly
    for k, e in enumerate(reduced):
        for t in e.free_symbols & value.keys():
            owners[t].add(k)
    for sym, v in parts:
        for t in v.free_symbols & value.keys():
            owners[t].add(sym)
    full: dict = {}  # part -> its value in the entries' own symbols (what it costs where it is written out)
    for sym, val in parts:
        full[sym] = val.xreplace({t: full[t] for t in val.free_symbols & full.keys()})
    inline: dict = {}
    for sym, val in reversed(parts):  # the largest parts first: inlining one hands its parts its uses
        uses = len(owners[sym])
        # -2*x or m*x: one operation is no definition (the number or the factor belongs in the entry)
        small = val.is_Mul and (val.args[0].is_Number or (len(val.args) == 2 and bool(set(val.args) & value.keys())))
        if not (small or uses <= 1 or int(sp.count_ops(full[sym])) * (uses - 1) <= uses):
            continue
        inline[sym] = val
        for t in val.free_symbols & value.keys():
            owners[t].discard(sym)
            owners[t] |= owners[sym]
    resolved: dict = {}
    kept = []
    for sym, val in parts:  # a value uses earlier parts only
        val = val.xreplace({t: resolved[t] for t in val.free_symbols & resolved.keys()})
        if sym in inline:
            resolved[sym] = val
        else:
            kept.append((sym, val))
    reduced = [e.xreplace({t: resolved[t] for t in e.free_symbols & resolved.keys()}) for e in reduced]
    before = sum(sp.count_ops(e) for e in exprs)
    after = sum(sp.count_ops(e) for e in reduced) + sum(sp.count_ops(v) for _, v in kept)
    if not kept or after >= before:
        return (), entries
    rename = {s: sp.Symbol(f"u{start + k + 1}", real=True) for k, (s, _) in enumerate(kept)}
    kept = tuple((rename[s], v.xreplace(rename)) for s, v in kept)
    return kept, {n: e.xreplace(rename) for n, e in zip(names, reduced)}


__all__ = ["COMMON", "Printed", "printed"]
