"""Polynomials in sines and cosines of joint angles, in a normal form, and their Fourier form.

An entry of the equations of motion is a polynomial in s_k = sin q_k, c_k = cos q_k and other symbols
(parameters, rates, body motion). Reducing every s_k^2 to 1 - c_k^2 (and sqrt(2)^2 to 2, sqrt(3)^2 to
3) gives a unique representative — the ideal's generators are a Gröbner basis — so two entries are
equal as functions exactly when their normal forms are equal, whatever order sympy wrote them in.
Writing the same polynomial over the Fourier basis cos(f.q), sin(f.q) (f integer frequency vectors:
``C2^2 = (1 + cos 2q2)/2``, ``C2 C3 - S2 S3 = cos(q2 + q3)``) is unique too, and it is how Wright's
paper writes them: sums of angles and a few constants. The arithmetic is on sparse dicts of exact
numbers (``Fraction``) or floats, much faster than ``sympy.expand`` on the derivation's trees.
"""

from __future__ import annotations

from fractions import Fraction
from functools import lru_cache
import math
from math import comb

import sympy as sp

Mono = tuple  # ((generator index, exponent), ...) sorted by index
Poly = dict  # Mono -> coefficient (int, Fraction or float)


class Ring:
    """The generators a set of polynomials is written in: plain atoms (symbols, opaque subexpressions),
    sine/cosine pairs of angle symbols, and the square roots of 2 and 3 (from exact rotations)."""

    def __init__(self, angles=()):
        self.atoms: list[sp.Expr] = []
        self.index: dict = {}
        self.sine: dict[int, int] = {}  # sine generator -> its cosine generator (s^2 = 1 - c^2)
        self.root: dict[int, int] = {}  # sqrt(n) generator -> n
        self.angles: list[sp.Symbol] = []
        self.trig: dict[sp.Symbol, tuple[int, int]] = {}
        self._mul: dict = {}
        self._memo: dict = {}
        for a in angles:
            self.angle(a)

    def gen(self, atom) -> int:
        """The index of a plain generator (created on first use)."""
        i = self.index.get(atom)
        if i is None:
            i = self.index[atom] = len(self.atoms)
            self.atoms.append(atom)
        return i

    def angle(self, q: sp.Symbol) -> tuple[int, int]:
        """(sine, cosine) generator indices of angle ``q``."""
        if q not in self.trig:
            s, c = self.gen(sp.sin(q)), self.gen(sp.cos(q))
            self.sine[s] = c
            self.trig[q] = (s, c)
            self.angles.append(q)
        return self.trig[q]

    def mono_mul(self, a: Mono, b: Mono) -> list[tuple[Mono, int]]:
        """a b in normal form: a list of (monomial, integer factor)."""
        key = (a, b)
        hit = self._mul.get(key)
        if hit is not None:
            return hit
        d = dict(a)
        for i, e in b:
            d[i] = d.get(i, 0) + e
        factor = 1
        for i, n in self.root.items():
            if d.get(i, 0) >= 2:
                factor *= n ** (d[i] // 2)
                d[i] %= 2
        out = [(d, factor)]
        for s, c in self.sine.items():
            e = d.get(s, 0)
            if e < 2:
                continue
            h = e // 2  # s^e = s^(e % 2) (1 - c^2)^h
            nxt = []
            for dd, f in out:
                for j in range(h + 1):
                    d2 = dict(dd)
                    d2[s] = e % 2
                    d2[c] = d2.get(c, 0) + 2 * j
                    nxt.append((d2, f * comb(h, j) * (-1) ** j))
            out = nxt
        res = [(tuple(sorted((i, e) for i, e in dd.items() if e != 0)), f) for dd, f in out]
        self._mul[key] = res
        return res

    # --- arithmetic -------------------------------------------------------------------------------
    def mul(self, p: Poly, q: Poly) -> Poly:
        out: Poly = {}
        for ma, ca in p.items():
            for mb, cb in q.items():
                for m, f in self.mono_mul(ma, mb):
                    out[m] = out.get(m, 0) + ca * cb * f
        return _clean(out)

    def power(self, p: Poly, e: int) -> Poly:
        out: Poly = {(): 1}
        base = p
        while e:
            if e & 1:
                out = self.mul(out, base)
            e >>= 1
            if e:
                base = self.mul(base, base)
        return out

    # --- from sympy ---------------------------------------------------------------------------------
    def poly(self, expr) -> Poly:
        """``expr`` (sympy) in normal form; subtrees are remembered (the derivation shares them)."""
        hit = self._memo.get(expr)
        if hit is not None:
            return hit
        out = _const(_number(sp.Integer(expr) if isinstance(expr, int) else sp.Float(expr))) \
            if isinstance(expr, (int, float)) else self._poly(expr)
        self._memo[expr] = out
        return out

    def _poly(self, e) -> Poly:
        if e.is_Number:
            return _const(_number(e))
        if e.is_Symbol:
            return {((self.gen(e), 1),): 1}
        if e.is_Add:
            out: Poly = {}
            for a in e.args:
                for m, c in self.poly(a).items():
                    out[m] = out.get(m, 0) + c
            return _clean(out)
        if e.is_Mul:
            out = {(): 1}
            for a in e.args:
                out = self.mul(out, self.poly(a))
            return out
        if e.is_Pow:
            b, x = e.args
            if x.is_Integer and x >= 0:
                return self.power(self.poly(b), int(x))
            if b.is_Integer and int(b) in (2, 3) and x == sp.S.Half:
                i = self.gen(sp.sqrt(b))
                self.root[i] = int(b)
                return {((i, 1),): 1}
            if b.is_Number and x.is_Number:
                return _const(float(e))
            if x.is_Integer and b.is_Symbol:  # a negative power of a plain symbol (1/m)
                return {((self.gen(b), int(x)),): 1}
            return {((self.gen(e), 1),): 1}
        if isinstance(e, (sp.sin, sp.cos)):
            z = self._exp_i(e.args[0])
            if z is not None:
                return z[1] if isinstance(e, sp.sin) else z[0]
        if e.is_number:
            return _const(float(e))
        return {((self.gen(e), 1),): 1}

    def _exp_i(self, arg):
        """(cos arg, sin arg) for arg = sum of integer multiples of angle symbols + a number, else None."""
        re, im = {(): 1}, {}
        for term, coef in arg.as_coefficients_dict().items():
            if term == 1:
                if not coef.is_number:
                    return None
                cr, ci = _const(float(sp.cos(coef))), _const(float(sp.sin(coef)))
            elif term in self.trig and coef.is_Integer:
                s, c = self.angle(term)
                n = int(coef)
                cr, ci = self.power_pair({((c, 1),): 1}, {((s, 1),): 1 if n > 0 else -1}, abs(n))
            else:
                return None
            re, im = (_sub(self.mul(re, cr), self.mul(im, ci)), _add(self.mul(re, ci), self.mul(im, cr)))
        return re, im

    def power_pair(self, cr: Poly, ci: Poly, n: int) -> tuple[Poly, Poly]:
        re, im = {(): 1}, {}
        for _ in range(n):
            re, im = _sub(self.mul(re, cr), self.mul(im, ci)), _add(self.mul(re, ci), self.mul(im, cr))
        return re, im

    # --- to sympy -------------------------------------------------------------------------------------
    def expr(self, p: Poly, digits: int | None = None) -> sp.Expr:
        """The polynomial as a sympy sum (floats with ``digits`` significant digits when given)."""
        return sp.Add(*[_sym(c, digits) * self._mono_expr(m) for m, c in p.items()])

    def _mono_expr(self, m: Mono) -> sp.Expr:
        return sp.Mul(*[self.atoms[i] ** e for i, e in m])

    def fourier(self, p: Poly, groups=None) -> dict[tuple, Poly]:
        """The polynomial over products, one factor per group of angles, of cos(f.q) or sin(f.q) (f an
        integer frequency vector over the group, first non-zero component positive): key = per group
        (f, "cos" or "sin"), value = coefficient, a polynomial in the other generators. ``groups``:
        lists of angle indices into :attr:`angles` (default: one group of all), e.g. consecutive
        parallel joints, whose angles add up (q2 + q3 + q4), while across groups products stay."""
        groups = [list(range(len(self.angles)))] if groups is None else [list(g) for g in groups]
        pos = {}
        for gi, g in enumerate(groups):
            for j, k in enumerate(g):
                s, c = self.trig[self.angles[k]]
                pos[s], pos[c] = (gi, j, 1), (gi, j, 0)
        out: dict = {}
        for m, coef in p.items():
            ab = [[[0, 0] for _ in g] for g in groups]
            rest = []
            for i, e in m:
                if i in pos:
                    gi, j, is_sin = pos[i]
                    ab[gi][j][is_sin] = e
                else:
                    rest.append((i, e))
            rest = tuple(rest)
            terms = [((), coef)]
            for gi in range(len(groups)):
                real, den = _real_series(tuple(tuple(x) for x in ab[gi]))
                terms = [(key + (fk,), _div(c * v, den)) for key, c in terms for fk, v in real]
            for key, c in terms:
                d = out.setdefault(key, {})
                d[rest] = d.get(rest, 0) + c
        return {k: v for k, v in ((k, _clean(d)) for k, d in out.items()) if v}

    def fourier_expr(self, p: Poly, groups=None, *, drop: float = 1e-12, scale: float | None = None,
                     digits: int | None = 12) -> sp.Expr:
        """:meth:`fourier` as a sympy sum; float coefficients below ``drop`` times ``scale`` (default: the
        largest coefficient of ``p``) are left out; each trigonometric term's coefficient has its common
        monomial and content pulled out."""
        series = self.fourier(p, groups)
        groups = [list(range(len(self.angles)))] if groups is None else [list(g) for g in groups]
        floats = [abs(c) for part in series.values() for c in part.values() if isinstance(c, float)]
        limit = drop * (scale if scale is not None else max(floats, default=0.0))
        terms = []
        for key in sorted(series, key=_order):
            part = {m: c for m, c in series[key].items() if not (isinstance(c, float) and abs(c) <= limit)}
            if not part:
                continue
            trig = []
            for g, (f, kind) in zip(groups, key):
                angle = sp.Add(*[k * self.angles[i] for k, i in zip(f, g)])
                if angle != 0:
                    trig.append(sp.cos(angle) if kind == "cos" else sp.sin(angle))
            terms.append(self._factored(part, digits) * sp.Mul(*trig))
        return sp.Add(*terms)

    def _factored(self, part: Poly, digits: int | None) -> sp.Expr:
        """content * common monomial * (the rest), cheaply (sympy's factor_terms sorts a lot)."""
        if len(part) == 1:
            return self.expr(part, digits)
        monos = list(part)
        common = dict(monos[0])
        for m in monos[1:]:
            d = dict(m)
            common = {i: min(e, d[i]) for i, e in common.items() if i in d and d[i] > 0 and e > 0}
        content = 1
        coefs = list(part.values())
        if all(isinstance(c, (int, Fraction)) for c in coefs):
            num = math.gcd(*[Fraction(c).numerator for c in coefs])
            den = math.lcm(*[Fraction(c).denominator for c in coefs])
            content = Fraction(num, den) * (-1 if coefs[0] < 0 else 1)
        inner = {}
        for m, c in part.items():
            d = dict(m)
            for i, e in common.items():
                d[i] -= e
            inner[tuple((i, e) for i, e in sorted(d.items()) if e != 0)] = c / content if content != 1 else c
        head = _sym(content, digits) * self._mono_expr(tuple(sorted(common.items())))
        return head * self.expr(inner, digits)


def _order(key) -> tuple:
    """Terms by total frequency, then frequencies, cosines first: the constant first, q2 before 2 q2."""
    return tuple((sum(abs(x) for x in f), f, kind) for f, kind in key)


@lru_cache(maxsize=None)
def _real_series(ab: tuple[tuple[int, int], ...]) -> tuple[tuple, int]:
    """prod_k cos^a_k sin^b_k q_k (one group) = 2^-den sum of v * cos(f.q) or v * sin(f.q), v integer:
    ((((f, kind), v), ...), den)."""
    series, den = _multi_series(ab)
    out = []
    for f, (zr, zi) in series.items():
        first = next((x for x in f if x != 0), 0)
        if first < 0:
            continue
        if first == 0:
            if zr:
                out.append(((f, "cos"), zr))
            continue
        if zr:
            out.append(((f, "cos"), 2 * zr))
        if zi:
            out.append(((f, "sin"), -2 * zi))
    return tuple(out), den


@lru_cache(maxsize=None)
def _series(a: int, b: int) -> dict[int, tuple[int, int]]:
    """cos^a sin^b q = 2^-(a+b) sum over g of z_g e^{i g q}, z_g a Gaussian integer (re, im)."""
    out = {0: (1, 0)}
    for factor, times in (({1: (1, 0), -1: (1, 0)}, a), ({1: (0, -1), -1: (0, 1)}, b)):
        for _ in range(times):
            nxt: dict = {}
            for g, z in out.items():
                for h, w in factor.items():
                    r = _cmul(z, w)
                    o = nxt.get(g + h, (0, 0))
                    nxt[g + h] = (o[0] + r[0], o[1] + r[1])
            out = {g: z for g, z in nxt.items() if z != (0, 0)}
    return out


@lru_cache(maxsize=None)
def _multi_series(ab: tuple[tuple[int, int], ...]) -> tuple[dict, int]:
    """prod_k cos^a_k sin^b_k q_k = 2^-den sum over f of z_f e^{i f.q} (Gaussian integers z_f)."""
    series = {(): (1, 0)}
    for a, b in ab:
        one = _series(a, b)
        series = {f + (g,): _cmul(z, w) for f, z in series.items() for g, w in one.items()}
    return {f: z for f, z in series.items() if z != (0, 0)}, sum(a + b for a, b in ab)


def _div(x, den: int):
    """x / 2^den, exact for integers and fractions."""
    if den == 0:
        return x
    if isinstance(x, float):
        return x / (1 << den)
    return Fraction(x, 1 << den)


def _cmul(z, w):
    return z[0] * w[0] - z[1] * w[1], z[0] * w[1] + z[1] * w[0]


def _number(e):
    if e.is_Integer:
        return int(e)
    if e.is_Rational:
        return Fraction(int(e.p), int(e.q))
    return float(e)


def _const(c) -> Poly:
    return {(): c} if c != 0 else {}


def _clean(p: Poly) -> Poly:
    return {m: c for m, c in p.items() if c != 0}


def _add(p: Poly, q: Poly) -> Poly:
    out = dict(p)
    for m, c in q.items():
        out[m] = out.get(m, 0) + c
    return _clean(out)


def _sub(p: Poly, q: Poly) -> Poly:
    return _add(p, {m: -c for m, c in q.items()})


def add(p: Poly, q: Poly) -> Poly:
    """p + q."""
    return _add(p, q)


def sub(p: Poly, q: Poly) -> Poly:
    """p - q."""
    return _sub(p, q)


def scale(p: Poly, c) -> Poly:
    """c p for a number c."""
    return _clean({m: c * v for m, v in p.items()})


def max_abs(p: Poly) -> float:
    """The largest coefficient magnitude (0 for the zero polynomial)."""
    return max((abs(float(c)) for c in p.values()), default=0.0)


def is_zero(p: Poly, *, scale_: float = 0.0, rtol: float = 1e-12) -> bool:
    """Whether p vanishes: exactly, or (float coefficients) every |coefficient| <= rtol * scale_."""
    return all(c == 0 or (isinstance(c, float) and abs(c) <= rtol * scale_) for c in p.values())


def _sym(c, digits: int | None) -> sp.Expr:
    if isinstance(c, float):
        if c.is_integer() and abs(c) < 1e15:
            return sp.Integer(int(c))
        return sp.Float(c, digits) if digits else sp.Float(c)
    if isinstance(c, Fraction):
        return sp.Rational(c.numerator, c.denominator)
    return sp.Integer(c)
