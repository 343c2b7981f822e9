"""Errata records of Table 2-5 and eqs 1-10: computed, and flagging exactly what the model shows."""

import pytest

from stridyn.strider.paper.checks import records


@pytest.fixture(scope="module")
def recs():
    return {r.entry: r for r in records(n_samples=40, seed=1)}


def test_table2_only_alpha2_is_wrong(recs):
    t2 = {k: r for k, r in recs.items() if k.startswith("Table 2")}
    assert len(t2) == 16
    assert [k for k, r in t2.items() if r.status != "ok"] == ["Table 2 link 2 α"]
    r = t2["Table 2 link 2 α"]
    assert r.published == "0" and r.corrected == "90°"
    assert r.evidence["table5_feet_error_published_m"] > 0.5 > 1e-4 > r.evidence["table5_feet_error_corrected_m"]


def test_eqs_5_6_8_wrong_as_read_1_4_7_ok(recs):
    assert recs["eqs 1-4 (foothold in the rotator frame 1i)"].max_abs_error < 1e-12
    assert recs["eq 7 (D)"].status == "ok" and recs["eq 7 (D)"].max_abs_error < 1e-12
    for e in ("eq 5 (Θ2i)", "eq 6 (Θ4i)", "eq 8 (Θ3i)"):
        assert recs[e].status == "wrong" and recs[e].max_abs_error > 0.1
    assert recs["eq 5 (Θ2i)"].evidence["feet_error_corrected_m"] < 1e-12
    assert recs["eq 5 (Θ2i)"].evidence["feet_error_published_m"] > 0.1


def test_table5_all_ok_and_table3_order(recs):
    t5 = [r for k, r in recs.items() if k.startswith("Table 5")]
    assert len(t5) == 9 and all(r.status == "ok" for r in t5)
    assert "Rz Ry Rx" in recs["Table 3 rotation order"].corrected


def test_table4_sides(recs):
    sides = [r for k, r in recs.items() if k.startswith("Table 4 |P")]
    assert len(sides) == 3 and all(r.status == "ok" for r in sides)
    assert all(abs(r.evidence["side_m"] - 1.24) < 5e-3 for r in sides)
