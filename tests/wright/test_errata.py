"""The errata come from the comparison with Pinocchio: planted typos are flagged, corrections fixed,
and the committed docs/errata/wright.{md,json} are what the code generates."""

import json
from pathlib import Path

import pytest

from stridyn.errata import summary
from stridyn.errors import InputError
from stridyn.wright import equations as eqs
from stridyn.wright.errata import errata

DOCS = Path(__file__).resolve().parents[2] / "docs" / "errata"


@pytest.fixture(scope="module")
def records():
    return errata(n_samples=30, seed=2, include_ik=False)


def test_one_record_per_printed_entry(records):
    names = [r.entry for r in records]
    assert len(names) == len(set(names))
    printed = [e.name for e in eqs.ENTRIES if e.published is not None]
    assert set(printed) <= set(names)
    assert {"products", "d[1]", "d[2]", "d[3]", "d[4]", "vertical axis"} <= set(names)
    assert all(r.status in ("ok", "wrong", "missing") for r in records)


def test_every_correction_agrees_with_pinocchio(records):
    for r in records:
        if "corrected_max_abs_error" in r.evidence:
            assert r.evidence["corrected_max_abs_error"] <= 1e-9 * max(1.0, r.evidence.get("reference_max_abs", 1.0)), r.entry
        if r.status == "ok":
            assert r.corrected == r.published and r.max_abs_error <= 1e-8


def test_a_planted_typo_is_flagged():
    entry = eqs.ENTRY["H[2,3]"]
    typo = entry.published.replace("2*gamma21", "2*gamma22")
    assert typo != entry.published
    clean = {r.entry: r for r in errata(n_samples=8, seed=3, include_ik=False)}
    planted = {r.entry: r for r in errata(n_samples=8, seed=3, include_ik=False, published={"H[2,3]": typo})}
    assert clean["H[2,3]"].status == "ok"
    assert planted["H[2,3]"].status == "wrong" and planted["H[2,3]"].max_abs_error > 1e-3
    assert typo in planted["H[2,3]"].published
    # a sign slip in a printed zero's neighbour and a vector component too
    flipped = errata(n_samples=4, seed=3, include_ik=False,
                     published={"A[2,1]": "-(gamma11 + gamma12)",
                                "gravity_direction[2]": "cos_phi*sin_theta"})
    status = {r.entry: r.status for r in flipped}
    assert status["A[2,1]"] == "wrong" and status["gravity_direction[2]"] == "wrong"
    assert status["vertical axis"] == "wrong"


def test_replacing_a_wrong_entry_by_its_correction_makes_it_ok():
    fixed = {r.entry: r.status for r in errata(n_samples=6, seed=4, include_ik=False,
                                              published={"H[2,2]": eqs.ENTRY["H[2,2]"].corrected,
                                                         "B[4,5]": eqs.ENTRY["B[4,5]"].corrected})}
    assert fixed["H[2,2]"] == "ok" and fixed["B[4,5]"] == "ok"


def test_unknown_planted_entry_is_rejected():
    with pytest.raises(InputError, match="H\\[9,9\\]"):
        errata(n_samples=1, published={"H[9,9]": "0"})


def test_committed_report_counts_its_own_records():
    """docs/errata/wright.json's summary and wright.md's count line agree with its records (that the
    records are what `stridyn errata wright` generates, byte for byte, is tests/test_reproduce.py's)."""
    doc = json.loads((DOCS / "wright.json").read_text())
    s = doc["summary"]
    assert s["entries"] == len(doc["records"])
    for status in ("ok", "wrong", "missing"):
        assert s[status] == sum(r["status"] == status for r in doc["records"]), status
    md = (DOCS / "wright.md").read_text()
    assert f"{s['entries']} entries: {s['ok']} ok, {s['wrong']} wrong, {s['missing']} missing" in md


def test_a_replaced_entry_is_judged_without_its_text_being_executed(monkeypatch):
    """A caller's replacement of an eq 18 entry is read by the whitelist parser and evaluated from the
    parsed tree: the text never reaches Python's evaluator, and the error is what the change implies."""
    name = "gravity_direction[2]"
    planted = f"({eqs.ENTRY[name].published}) + 0.5"
    seen = []
    real = eqs.evaluate
    monkeypatch.setattr(eqs, "evaluate", lambda expr, ns, n: (seen.append(expr), real(expr, ns, n))[1])
    recs = {r.entry: r for r in errata(n_samples=4, seed=1, include_ik=False, published={name: planted})}
    assert seen and planted not in seen  # the paper's own texts still go through evaluate; the caller's does not
    assert recs[name].status == "wrong" and recs[name].max_abs_error == pytest.approx(0.5, abs=1e-12)
    assert recs[name].published == planted
