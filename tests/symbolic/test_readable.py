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
from stridyn.wright.printed import paper_operations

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
    from stridyn.wright import printed

    shown = printed.generated_entries()
    return printed.derivation(), shown, {k: printed.to_paper(v) for k, v in shown.items()}, eqs.sympy_symbols(), eqs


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


def test_wright_grouped_entries_are_as_short_as_the_papers(wright):
    """H, B and G printed with the grouped constants, matrix by matrix: no longer than the corrected eqs 21,
    22, 24 with the shorthand written out, within 3x of them as printed (the shorthand hides a product and
    a sine per symbol), and a small fraction of the raw entries."""
    der, shown, _, ns, eqs = wright
    for head in ("H", "B", "G"):
        names = [n for n in shown if n.startswith(head)]
        ours = sum(int(sp.count_ops(shown[n])) for n in names)
        printed, written = (sum(x) for x in zip(*(paper_operations(n) for n in names)))
        raw = sum(int(sp.count_ops(e)) for n, e in der.entries().items() if n.startswith(head))
        assert ours <= written and ours <= 3 * printed and 10 * ours < raw, (head, ours, printed, written, raw)


def test_wright_printed_entries_are_the_corrected_ones(wright):
    """The printed form (shorthand s234, c4, ..., common parts u1.., grouped constants) substituted back is
    the corrected eqs 21-24, entry by entry, by sympy alone."""
    from stridyn.wright import printed

    der, shown, _, ns, eqs = wright
    p = printed.printed_entries()
    assert set(p.entries) == set(shown) and p.common and p.trig
    assert not {s.name for e in p.entries.values() for s in e.free_symbols} & {"q2", "q3", "q4"}, "all in shorthand"
    for name, e in p.entries.items():
        assert _sympy_zero(printed.to_paper(p.expand(e)) - sp.sympify(eqs.ENTRY[name].correct, locals=ns), der.q), name


def test_wright_printed_entries_are_shorter_than_the_papers_and_the_docs_say_so(wright):
    """Printed H, B, G (and A) have no more operations than the paper's as printed, matrix by matrix, and
    entries plus definitions no more than the paper's entries plus its eq 19-20 shorthand; docs/symbolic.md
    shows exactly these counts (printed.count_table)."""
    from pathlib import Path

    from stridyn.wright import printed

    counts = printed.operation_counts()
    for head in "HBGA":
        assert counts[head]["printed"] <= counts[head]["paper"], (head, counts[head])
    ours, theirs = printed.printed_entries().definition_counts(), printed.paper_definition_operations()
    assert (sum(c["printed"] for c in counts.values()) + ours["trig"] + ours["common"]
            <= sum(c["paper"] for c in counts.values()) + theirs["trig"] + theirs["shorthand"])
    assert set(printed.longer_than_the_paper()) <= {"A[3,1]", "A[3,2]"}  # L3*S4 is the paper's gamma11
    doc = (Path(__file__).parents[2] / "docs" / "symbolic.md").read_text()
    assert printed.count_table() in doc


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
