"""The Wright errata through the generic checker: the paper's H, B and A entries, as a table in the
generator's layout, checked by stridyn.symbolic.check on a random leg of the Xacro, are wrong or
missing exactly where wright/equations.py records a correction; the corrected table passes."""

import numpy as np

from stridyn import descriptions
from stridyn.symbolic import check
from stridyn.wright import LegParameters
from stridyn.wright import equations as eqs
from stridyn.wright.errata import generator_table

PAIRS = [(j, k) for j in range(1, 5) for k in range(j, 5)]


def _generator_name(name: str) -> str:
    head, idx = eqs._parse(name)
    return f"B[{idx[0] + 1},{PAIRS.index(eqs.PRODUCTS_CORRECTED[idx[1]]) + 1}]" if head == "B" else name


def test_published_entries_fail_exactly_where_the_table_records_a_correction():
    params = LegParameters.random(np.random.default_rng(5))
    leg = descriptions.load("wright", params.xacro_overrides())
    for form in ("published", "corrected"):
        table, definitions = generator_table(form, params)
        records = check(table, leg, "foot", root="e0", definitions=definitions, samples=6, seed=1)
        status = {r.entry: r.status for r in records}
        expected = {}
        for e in eqs.ENTRIES:
            if e.name[0] not in "HBA" or form == "corrected":
                continue
            if e.published is None and e.correct != "0":
                expected[_generator_name(e.name)] = "missing"
            elif e.published is not None and e.corrected is not None:
                expected[_generator_name(e.name)] = "wrong"
        assert {k: v for k, v in status.items() if v != "ok"} == expected, form
        assert all(r.evidence["generated_max_rel_error"] <= 1e-9 for r in records)


def test_g_entries_through_the_checker_fail_exactly_where_the_table_records_a_correction():
    """Eq 24's G against eq 18's gravity components (along e13, e11, e12 of link 1): with the checker's
    gravity_axes, each printed entry keeps its own verdict, as in the errata."""
    from stridyn.wright.errata import GRAVITY_AXES

    params = LegParameters.random(np.random.default_rng(6))
    leg = descriptions.load("wright", params.xacro_overrides())
    for form in ("published", "corrected"):
        table, definitions = generator_table(form, params, with_G=True)
        G = {k: v for k, v in table.items() if k.startswith("G[")}
        assert len(G) == 12
        records = check(G, leg, "foot", root="e0", definitions=definitions, samples=6, seed=2,
                        gravity_axes=GRAVITY_AXES)
        wrong = {r.entry for r in records if r.status != "ok"}
        expected = {e.name for e in eqs.ENTRIES if e.name.startswith("G[") and e.corrected is not None}
        assert wrong == (expected if form == "published" else set()), form
        assert expected and all(r.evidence["generated_max_rel_error"] <= 1e-9 for r in records)
    # without the axes the same entries are compared in e0 components: the verdicts are not the paper's
    table, definitions = generator_table("corrected", params, with_G=True)
    plain = check({k: v for k, v in table.items() if k.startswith("G[")}, leg, "foot", root="e0",
                  definitions=definitions, samples=6, seed=2)
    assert any(r.status == "wrong" for r in plain)
