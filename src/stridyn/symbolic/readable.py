"""Entries of the equations of motion as a person reads them: grouped constants, sums of angles, numbers.

A derivation's entry is a correct but sprawling sympy tree. Its readable form is computed, not
guessed: the entry is brought to the normal form of :mod:`stridyn.symbolic.trigpoly` (a polynomial in
sin q_k, cos q_k reduced modulo sin^2 + cos^2 = 1: exact, unique) and written over sines and cosines of
sums of angles, the angles of consecutive parallel joints added (q2 + q3 + q4, as Wright writes S234)
and products kept across the others. Numbers: a structurally constant entry prints as one number,
coefficients below 1e-12 of the largest in the entry's matrix are rounding and dropped, floats keep 15
digits (printed without trailing zeros).
With ``parameters="symbolic"`` the entry is written in the chain's base parameters
(:mod:`stridyn.symbolic.grouping`: ``ZZR2``, ``MXR3``, ... like Wright's J1..J3): every entry is linear
in the standard inertial parameters, E = sum_i e_i(q) pi_i, and the grouped constants gamma_b =
pi_lead(b) + sum K pi_dependent satisfy E = sum_b e_lead(b)(q) gamma_b exactly, so the coefficients
e_lead are read off a derivation of the same chain with every inertial number symbolic.
"""

from __future__ import annotations

import weakref

import numpy as np
import pinocchio as pin
import sympy as sp

from stridyn.descriptions import RobotDescription
from stridyn.errors import InputError
from stridyn.symbolic import trigpoly
from stridyn.symbolic.grouping import BaseParameters, base_parameters

SIMPLIFY = (False, True, "trig", "grouped")
#: relative size below which a float coefficient is rounding, and the digits floats print with
DROP, DIGITS = 1e-12, 15
_INERTIA = ("xx", "yy", "zz", "xy", "xz", "yz")
_cache: dict[int, dict] = {}


def _state(der) -> dict:
    """Per-derivation memory (normal forms, grouped forms), released with the derivation."""
    key = id(der)
    st = _cache.get(key)
    if st is None:
        st = _cache[key] = {"ring": trigpoly.Ring(revolute_angles(der)), "poly": {}, "readable": {}}
        weakref.finalize(der, _cache.pop, key, None)
    return st


def revolute_angles(der) -> list[sp.Symbol]:
    """The joint variables that enter through sines and cosines (revolute and continuous joints)."""
    return [q for q, jt in zip(der.q, der.chain.joints) if jt.kind == "revolute"]


def angle_groups(der) -> list[list[int]]:
    """Runs of consecutive revolute joints with parallel axes, as indices into :func:`revolute_angles`:
    their angles add up in the readable form (the axis of joint k+1, seen from joint k, is fixed, so
    parallel stays parallel at every q)."""
    groups: list[list[int]] = []
    prev = None
    i = -1
    for jt in der.chain.joints:
        if jt.kind != "revolute":
            prev = None
            continue
        i += 1
        axis_in_prev = jt.rotation @ jt.axis
        if prev is not None and abs(abs(float(axis_in_prev @ prev)) - 1.0) < 1e-9:
            groups[-1].append(i)
        else:
            groups.append([i])
        prev = jt.axis
    return groups


def normal_form(der, name: str) -> trigpoly.Poly:
    """The normal form (:mod:`~stridyn.symbolic.trigpoly`) of entry ``name`` of ``der``."""
    st = _state(der)
    if name not in st["poly"]:
        st["poly"][name] = st["ring"].poly(_entries(der)[name])
    return st["poly"][name]


def _entries(der) -> dict:
    st = _state(der)
    if "entries" not in st:
        st["entries"] = der.entries()
    return st["entries"]


def readable_expr(expr: sp.Expr, der) -> sp.Expr:
    """Any expression in the derivation's symbols (an entry, a combination of entries) in the readable
    trigonometric form, in the same symbols (floats below 1e-12 of its largest dropped)."""
    st = _state(der)
    ring = st["ring"]
    return ring.fourier_expr(ring.poly(expr), angle_groups(der), drop=DROP, digits=DIGITS)


def text(expr: sp.Expr, der) -> str:
    """:func:`readable_expr` as plain text (``check-eom``'s corrected column): floats without trailing zeros."""
    return sp.sstr(readable_expr(expr, der), full_prec=False)


def entry(der, name: str, simplify=True, *, rederive=None) -> sp.Expr:
    """One entry, readable.

    Args:
        der: the derivation.
        name: an entry name of :meth:`Derivation.entries` (``"H[1,1]"``, ``"B[2,3]"``, ``"d[1]"`` ...).
        simplify: ``False`` the derivation's own expression; ``"trig"`` the readable trigonometric form
            in the derivation's symbols (equal to it); ``"grouped"`` written in the base parameters
            (:func:`grouped_constants`; symbolic derivations); ``True`` what the printed forms use:
            ``"grouped"`` for a symbolic derivation, ``"trig"`` for a numeric one.
        rederive: the derivation function (``stridyn.symbolic.derive``), for the grouped form: it derives
            the chain once more with every inertial number a symbol (this printing layer does not import
            the derivation; :meth:`Derivation.entry` passes it).

    Raises:
        InputError: not an entry of this leg, or ``simplify`` not one of :data:`SIMPLIFY`.
            ``"grouped"`` asked of a numeric derivation.
    """
    entries = _entries(der)
    if rederive is not None:
        _state(der)["rederive"] = rederive
    if name not in entries:
        raise InputError(f"no entry {name!r}; entries: {', '.join(entries)}", name)
    if not (simplify is True or simplify is False or simplify in ("trig", "grouped")):
        raise InputError(f"simplify must be one of {SIMPLIFY}, got {simplify!r}", simplify)
    if simplify is False:
        return entries[name]
    mode = ("grouped" if der.mode == "symbolic" else "trig") if simplify is True else simplify
    st = _state(der)
    key = (name, mode)
    if key not in st["readable"]:
        if mode == "grouped":
            st["readable"][key] = grouped_entry(der, name)
        else:
            ring = st["ring"]
            st["readable"][key] = ring.fourier_expr(normal_form(der, name), angle_groups(der), drop=DROP,
                                                    scale=matrix_scale(der, name), digits=DIGITS)
    return st["readable"][key]


def matrix_scale(der, name: str) -> float:
    """The largest coefficient magnitude over the normal forms of every entry of the matrix ``name``
    belongs to (H, B, G, A or d): what "relative 1e-12" is relative to, so that an entry which is only
    rounding noise (a structural zero computed with floats) vanishes too."""
    head = name.split("[")[0]
    st = _state(der)
    scales = st.setdefault("scale", {})
    if head not in scales:
        scales[head] = max((trigpoly.max_abs(normal_form(der, n)) for n in _entries(der) if n.split("[")[0] == head),
                           default=0.0)
    return scales[head]


def readable_entries(der, simplify=True, *, rederive=None) -> dict[str, sp.Expr]:
    """Every entry (as :meth:`Derivation.entries` names them) readable, see :func:`entry`."""
    return {name: entry(der, name, simplify, rederive=rederive) for name in _entries(der)}


# --- grouped constants -------------------------------------------------------------------------------

def grouped_constants(der) -> BaseParameters:
    """The base parameters of the derivation's chain (symbolic geometry for a symbolic derivation)."""
    st = _state(der)
    if "base" not in st:
        st["base"] = base_parameters(der.chain, symbolic=der.mode == "symbolic")
    return st["base"]


def generic_derivation(der):
    """A derivation of the same chain with every inertial number a symbol (generic non-zero values in
    a copy of the model), in its own ring: its entries show each standard parameter's coefficient."""
    st = _state(der)
    if der.mode != "symbolic":
        raise InputError("grouped constants are written for parameters='symbolic' derivations; this one is "
                         f"{der.mode!r}", der.mode)
    if "generic" not in st:
        derive = st.get("rederive")
        if derive is None:
            raise InputError("the grouped form derives the chain again: pass rederive=stridyn.symbolic.derive "
                             "(Derivation.entry and to_latex do)", "rederive")
        ch = der.chain
        model = ch.description.model.copy()
        rng = np.random.default_rng(0)
        for jt in ch.joints:
            A = rng.uniform(0.5, 1.0, (3, 3))
            model.inertias[jt.pin_id] = pin.Inertia(1.0 + rng.random(), rng.uniform(0.1, 0.2, 3),
                                                    A @ A.T + np.eye(3))
        src = ch.description
        desc = RobotDescription(src.name, src.urdf, model, package_dirs=src.package_dirs, overrides=src.overrides,
                                meshes=False)
        gen = derive(desc, ch.tip, root=ch.root, parameters="symbolic", hold=ch.hold)
        st["generic"] = (gen, trigpoly.Ring(revolute_angles(gen)), gen.entries())
    return st["generic"]


def coefficients(der, name: str) -> dict[sp.Symbol, trigpoly.Poly]:
    """Entry ``name`` as sum over base parameters gamma_b of (coefficient_b) gamma_b: constant symbol
    -> coefficient (a normal-form polynomial in the generic derivation's ring, see :func:`generic_derivation`)."""
    gen, ring, entries = generic_derivation(der)
    base = grouped_constants(der)
    n = der.n
    poly = ring.poly(entries[name])
    # the derivation's inertial symbols -> (joint, role)
    role = {}
    for k in range(1, n + 1):
        role[sp.Symbol(f"m{k}", real=True)] = (k, "m", None)
        for i, a in enumerate("xyz"):
            role[sp.Symbol(f"c{a}{k}", real=True)] = (k, "c", i)
        for nm in _INERTIA:
            role[sp.Symbol(f"I{nm}{k}", real=True)] = (k, "I", ("xyz".index(nm[0]), "xyz".index(nm[1])))
    gens = {ring.index[s]: r for s, r in role.items() if s in ring.index}
    # coefficient of each standard parameter (frame components): M <- m, MS_a <- m c_a, J_ab <- I_ab
    std: dict[tuple, trigpoly.Poly] = {}
    for mono, c in poly.items():
        inert = [(i, e) for i, e in mono if i in gens]
        if not inert:
            continue
        rest = tuple((i, e) for i, e in mono if i not in gens)
        roles = [(gens[i], e) for i, e in inert]
        if len({r[0] for r, _ in roles}) != 1:  # pragma: no cover - the energy is a sum over bodies
            raise AssertionError(f"entry {name}: a term mixes bodies {roles}")
        k = roles[0][0][0]
        kinds = sorted((r[1], r[2], e) for r, e in roles)
        if kinds == [("m", None, 1)]:
            key = (k, "M")
        elif len(kinds) == 2 and kinds[0][0] == "c" and kinds[0][2] == 1 and kinds[1] == ("m", None, 1):
            key = (k, "MS", kinds[0][1])
        elif len(kinds) == 1 and kinds[0][0] == "I" and kinds[0][2] == 1:
            key = (k, "J") + tuple(sorted(kinds[0][1]))
        else:  # m c c terms: implied by the J coefficients (checked by verify)
            continue
        d = std.setdefault(key, {})
        d[rest] = d.get(rest, 0) + c
    out = {}
    for const in base.constants:  # the others are zero for this description: their terms vanish
        k = const.joint
        Q = np.asarray(base.bases[k - 1])
        comp = const.component
        acc: trigpoly.Poly = {}
        if comp[0] == "M":
            terms = [((k, "M"), 1.0)]
        elif comp[0] == "MS":
            terms = [((k, "MS", a), Q[a, comp[1]]) for a in range(3)]
        else:
            c_, d_ = comp[1], comp[2]
            terms = []
            for a in range(3):
                for b in range(a, 3):
                    w = Q[a, c_] * Q[b, d_] + (Q[a, d_] * Q[b, c_] if c_ != d_ else 0.0)  # dJ_ab/dJ'_cd
                    terms.append(((k, "J", a, b), w))
        for key, w in terms:
            if abs(w) < 1e-15 or key not in std:
                continue
            w = int(round(w)) if abs(w - round(w)) < 1e-12 else float(w)
            acc = trigpoly.add(acc, trigpoly.scale(std[key], w))
        if acc:
            out[const.symbol] = acc
    return out


def grouped_entry(der, name: str) -> sp.Expr:
    """Entry ``name`` written in the base parameters (their symbols; values in
    :func:`grouped_constants`), readable trigonometric form."""
    gen, ring, entries = generic_derivation(der)
    coefs = coefficients(der, name)
    if not coefs:  # A, or an entry the inertia does not enter: the trigonometric form of the entry itself
        return entry(der, name, "trig")
    total: trigpoly.Poly = {}
    for sym, poly in coefs.items():
        total = trigpoly.add(total, ring.mul(poly, {((ring.gen(sym), 1),): 1}))
    return ring.fourier_expr(total, angle_groups(der), drop=DROP, digits=DIGITS)


def verify(der, name: str, simplify=True, *, rederive=None) -> float:
    """How far the printed form (:func:`entry`) is from the entry: both in normal form, the grouped
    constants replaced by their expressions; max |difference| over the coefficients relative to the
    entry's matrix scale. 0 exactly for exact numbers (a symbolic derivation of an axis-aligned chain);
    ~1e-15 where floats are rounded to 15 digits, up to 1e-12 where rounding noise was dropped."""
    shown = entry(der, name, simplify, rederive=rederive)
    if simplify == "grouped" or (simplify is True and der.mode == "symbolic"):
        shown = shown.xreplace(grouped_constants(der).substitution())
    ring = trigpoly.Ring(revolute_angles(der))
    diff = trigpoly.sub(ring.poly(shown), ring.poly(_entries(der)[name]))
    if not diff:
        return 0.0
    return trigpoly.max_abs(diff) / max(matrix_scale(der, name), 1e-300)


# --- printing -----------------------------------------------------------------------------------------

def latex(der, *, rederive=None) -> str:
    """Every entry as a LaTeX line ``H_{1,1} = ...`` in the readable form (:func:`entry` with
    ``simplify=True``); for a symbolic derivation the grouped constants first, one line each with its
    expression and value (``rederive``: as :func:`entry`)."""
    if rederive is not None:
        _state(der)["rederive"] = rederive
    lines = constants_latex(grouped_constants(der)) if der.mode == "symbolic" else []
    lines += [entry_latex(name, entry(der, name, True)) for name in _entries(der)]
    return "\n".join(lines) + "\n"


def constants_latex(base: BaseParameters) -> list[str]:
    """One LaTeX line per grouped constant: ``symbol = expression % = value unit``."""
    return [f"{sp.latex(c.symbol)} = {sp.latex(c.expression)} % = {c.value:.12g} {c.unit}" for c in base.constants]


def entry_latex(name: str, expr: sp.Expr) -> str:
    """``H[1,2]`` = expr as the LaTeX line ``H_{1,2} = ...`` (floats without trailing zeros)."""
    head, idx = name.split("[")
    return f"{head}_{{{idx.rstrip(']')}}} = {sp.latex(expr, full_prec=False)}"


def operation_counts(der, names=None, simplify=True, *, rederive=None) -> dict[str, tuple[int, int]]:
    """entry -> (sympy ``count_ops`` of the derivation's expression, of the readable one)."""
    names = list(_entries(der)) if names is None else names
    return {n: (int(sp.count_ops(_entries(der)[n])), int(sp.count_ops(entry(der, n, simplify, rederive=rederive))))
            for n in names}


__all__ = ["SIMPLIFY", "angle_groups", "coefficients", "constants_latex", "entry", "entry_latex", "generic_derivation", "grouped_constants",
           "grouped_entry", "latex", "matrix_scale", "normal_form", "operation_counts", "readable_entries",
           "readable_expr", "revolute_angles", "text", "verify"]
