"""Readable entries: written with the grouped constants they are the derivation's entries exactly; Wright's
corrected eqs 21-24 are the generated entries so written (and the published wrong ones are not); the
printed forms are short (a joint's own inertia is one number, hyq's leg fits in 100 kB of LaTeX, Wright's
generated H, B, G are as long as the paper's) and still the same functions (Pinocchio, the raw entries)."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from stridyn.errors import InputError
from stridyn.symbolic import derive, load_chain
from stridyn.symbolic import readable
from stridyn.symbolic.reference import reference
from stridyn.symbolic.xacro_args import xacro_parameters

from .conftest import derivation, states
from .urdfs import GENERIC, PRISMATIC, write_chain


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    d = tmp_path_factory.mktemp("readable")
    return {"solo12-FL": ("solo12", "FL_FOOT"),
            "prismatic-2": (write_chain(d / "prismatic2.urdf", "prismatic2", PRISMATIC), "tip"),
            "generic-3": (write_chain(d / "generic3.urdf", "generic3", GENERIC), "tip")}


def _sympy_zero(expr, q) -> bool:
    """expr == 0 as an identity, by sympy alone (independent of stridyn.symbolic.trigpoly): expand the
    trigonometric sums, then reduce modulo s_i^2 + c_i^2 - 1 with sympy's Groebner division (the check of
    tests/wright/test_generated.py, for any number of angles)."""
    n = len(q)
    cs, ss = sp.symbols(f"c1:{n + 1}", real=True), sp.symbols(f"s1:{n + 1}", real=True)
    poly = sp.expand(sp.expand_trig(expr)).xreplace({**dict(zip(map(sp.cos, q), cs)), **dict(zip(map(sp.sin, q), ss))})
    return poly == 0 or sp.expand(sp.reduced(poly, [s**2 + c**2 - 1 for s, c in zip(ss, cs)], *ss, *cs)[1]) == 0


@pytest.mark.parametrize("name", ["solo12-FL", "prismatic-2", "generic-3"])
def test_the_grouped_constants_reproduce_every_entry(small, name):
    """Every entry of H, B, G, A, d printed with the grouped constants, the constants replaced by their
    expressions, is the derivation's entry: exactly for exact geometry, to float rounding for skew frames
    (there H, G, A only: its B and d entries take minutes each in sympy)."""
    source, tip = small[name]
    der = derive(source, tip, parameters="symbolic")
    exact = name != "generic-3"
    for entry in der.entries():
        if not exact and entry[0] in "Bd":
            continue
        err = readable.verify(der, entry, True, rederive=derive)
        assert (err == 0.0) if exact else (err <= 1e-12), (entry, err)
    assert readable.grouped_constants(der).minimal


def test_the_grouped_mass_matrix_equals_the_entries_by_sympy_alone(small):
    """The same claim for H of the prismatic chain, checked by sympy's expand and Groebner reduction."""
    source, tip = small["prismatic-2"]
    der = derive(source, tip, parameters="symbolic")
    sub = readable.grouped_constants(der).substitution()
    q = [s for s, jt in zip(der.q, der.chain.joints) if jt.kind == "revolute"]
    for i in range(der.n):
        for j in range(i, der.n):
            shown = der.entry(f"H[{i + 1},{j + 1}]", simplify=True)
            assert shown.free_symbols & set(sub), "written with the grouped constants"
            assert _sympy_zero(shown.xreplace(sub) - der.H[i, j], q), (i, j)


# --- Wright's leg: the corrected eqs 21-24 are the generated entries written with grouped constants -------

@pytest.fixture(scope="module")
def wright():
    return wright_entries()


def wright_entries():
    """(derivation, printed H/B/G/A in the paper's layout, the same in the paper's symbols, namespace, eqs)."""
    from stridyn.wright import equations as eqs
    from stridyn.wright.generated import ROOT, TIP

    der = derive("wright", TIP, root=ROOT, parameters="symbolic")
    ns = eqs.sympy_symbols()
    paper = {"xc1": "xC1", "xc2": "xC2", "xc3": "xC3", "xc4": "xC4"}
    to_paper = {sp.Symbol(n, real=True): s * ns.get(paper.get(a, a), sp.Symbol(a, real=True))
                for n, (a, s) in xacro_parameters("wright", TIP, root=ROOT).items()}
    q = der.q
    c1, s1 = sp.cos(q[0]), sp.sin(q[0])
    M = sp.Matrix([[-c1, 0, -s1], [-s1, 0, c1], [0, 1, 0]])  # e13, e11, e12 in e0 components (eq 13)
    perm = [der.products.index(p) for p in eqs.PRODUCTS_CORRECTED]
    shown = {}
    for i in range(4):
        for j in range(i, 4):
            shown[f"H[{i + 1},{j + 1}]"] = der.entry(f"H[{i + 1},{j + 1}]", simplify=True)
        for c in range(10):
            shown[f"B[{i + 1},{c + 1}]"] = der.entry(f"B[{i + 1},{perm[c] + 1}]", simplify=True)
        G = [der.entry(f"G[{i + 1},{a + 1}]", simplify=True) for a in range(3)]
        for a in range(3):
            shown[f"G[{i + 1},{a + 1}]"] = readable.readable_expr(sum(G[b] * M[b, a] for b in range(3)), der)
            shown[f"A[{i + 1},{a + 1}]"] = der.entry(f"A[{i + 1},{a + 1}]", simplify=True)
    sub = readable.grouped_constants(der).substitution()
    return der, shown, {k: v.xreplace(sub).xreplace(to_paper) for k, v in shown.items()}, ns, eqs


def test_wright_corrected_entries_equal_the_grouped_generated_ones(wright):
    der, shown, in_paper, ns, eqs = wright
    for name, expr in in_paper.items():
        corrected = sp.sympify(eqs.ENTRY[name].correct, locals=ns)
        assert _sympy_zero(expr - corrected, der.q), f"{name}: {shown[name]}"
    assert len(in_paper) == 4 * 4 - 6 + 40 + 12 + 12


def test_wright_published_wrong_entries_stay_wrong(wright):
    der, shown, in_paper, ns, eqs = wright
    wrong = [e.name for e in eqs.ENTRIES if e.name in in_paper and e.published is not None and e.corrected]
    assert len(wrong) == 11
    for name in wrong:
        assert not _sympy_zero(in_paper[name] - sp.sympify(eqs.ENTRY[name].published, locals=ns), der.q), name


def _paper_ops(eqs, ns, name: str) -> tuple[int, int]:
    """Operations of the corrected entry as the paper prints it (the shorthand alpha, beta, gamma, J, K of
    eqs 19-20 and S*, C* as symbols), and with the shorthand written out (sin, cos of the sums of angles)."""
    names = {n: sp.Symbol(n) for n in ("I1_11", "I2_11", "I2_22", "I3_11", "I3_22", "I4_11", "I4_22", "I4_33",
                                       "L2", "L3", "L4", "m2", "m3", "m4", "xC2", "xC3", "xC4", "C2", "S2", "C23",
                                       "S23", "C234", "S234", *eqs.SHORTHAND)}
    text = eqs.ENTRY[name].correct
    return int(sp.count_ops(sp.sympify(text, locals=names))), int(sp.count_ops(sp.sympify(text, locals=ns)))


def test_wright_grouped_entries_are_as_short_as_the_papers(wright):
    """H, B and G printed with the grouped constants, matrix by matrix: no longer than the corrected eqs 21,
    22, 24 with the shorthand written out, within 3x of them as printed (the shorthand hides a product and
    a sine per symbol), and a small fraction of the raw entries."""
    der, shown, _, ns, eqs = wright
    for head in ("H", "B", "G"):
        names = [n for n in shown if n.startswith(head)]
        ours = sum(int(sp.count_ops(shown[n])) for n in names)
        printed, written = (sum(x) for x in zip(*(_paper_ops(eqs, ns, n) for n in names)))
        raw = sum(int(sp.count_ops(e)) for n, e in der.entries().items() if n.startswith(head))
        assert ours <= written and ours <= 3 * printed and 10 * ours < raw, (head, ours, printed, written, raw)


# --- numbers ----------------------------------------------------------------------------------------------

@pytest.mark.parametrize("source,tip", [("wright", "foot"), ("anymal", "LF_FOOT"), ("solo12", "FL_FOOT"),
                                        ("generic-3", "tip")])
def test_a_joints_own_inertia_prints_as_one_number_pinocchio_agrees(small, source, tip):
    if source in small:
        source, tip = small[source]
    der = derivation(source, tip)
    n = der.n
    last = der.entry(f"H[{n},{n}]", simplify=True)
    assert last.is_Number
    q, qd, base = states(der, 5, seed=4)
    H = reference(der.chain, q, qd, base).H[:, n - 1, n - 1]
    assert np.allclose(H, float(last), rtol=1e-12, atol=0)


def test_hyq_leg_latex_is_short_and_still_the_same_functions():
    der = derive("hyq", "lf_foot")
    tex = der.to_latex()
    raw = sum(len(sp.latex(e)) for e in der.entries().values())
    assert len(tex.encode()) <= 100_000 < raw
    # dropped terms were rounding only: the printed entries are the raw ones at random states, and a
    # structurally zero entry computed with floats prints as 0
    q, qd, base = states(der, 4, seed=5)
    args = (*der.q, *der.qd, *der.omega, *der.alpha, *der.accel)
    entries = der.entries()
    ref = reference(der.chain, q, qd, base, with_B=True)
    for name, e in entries.items():
        shown = der.entry(name, simplify=True)
        f, g = sp.lambdify(args, e, "numpy"), sp.lambdify(args, shown, "numpy")
        head = name.split("[")[0]
        scale = np.abs(getattr(ref, head)).max()
        for k in range(len(q)):
            x = (*q[k], *qd[k], *base.omega[k], *base.alpha[k], *base.accel[k])
            assert abs(float(f(*x)) - float(g(*x))) <= 1e-11 * scale, name
    zeros = [n for n, e in entries.items() if e != 0 and der.entry(n, simplify=True) == 0]
    assert zeros, "some structural zeros of hyq's leg carry float noise in the raw entries"
    for name in zeros:
        head, idx = name.split("[")
        i, *j = (int(x) - 1 for x in idx.rstrip("]").split(","))
        vals = getattr(ref, head)[(slice(None), i, *j)]
        assert np.abs(vals).max() <= 1e-11 * np.abs(getattr(ref, head)).max(), name


def test_bad_requests_name_the_value():
    der = derivation("solo12", "FL_FOOT")
    with pytest.raises(InputError, match=r"H\[9,9\]"):
        der.entry("H[9,9]", simplify=True)
    with pytest.raises(InputError, match="sideways"):
        der.entry("H[1,1]", simplify="sideways")
    with pytest.raises(InputError, match="numeric"):
        der.entry("H[1,1]", simplify="grouped")
    chain = load_chain("solo12", "FL_FOOT")
    assert chain.names == der.joints
