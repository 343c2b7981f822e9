"""STriDER errata: computed records with the expected verdicts, planted errors caught, and the
committed docs/errata/strider.* generated from them."""

import json
from pathlib import Path

import numpy as np
import pytest

from stridyn.errata import write_report
from stridyn.strider.paper import errata as se
from stridyn.strider.forward.analytic import loops

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="module")
def records():
    return se.errata(n_samples=20, seed=1)


def test_one_record_per_entry_and_valid_status(records):
    entries = [r.entry for r in records]
    assert len(entries) == len(set(entries))
    assert all(r.status in ("ok", "wrong", "missing") for r in records)
    assert all(r.corrected for r in records)


def test_expected_verdicts(records):
    by = {r.entry: r for r in records}
    wrong = {"eq 15.4", "eq 15", "eq 16 substitution", "Table 6 row 1", "Table 6 row 4", "Table 6 header",
             "§3.2.1 pose from H_0^B", "§3.2.3 circular plane", "§3.2.4 figure reference"}
    ok = {"eq 15.1", "eq 15.2", "eq 15.3", "eq 15.5", "eq 15.6", "eq 15.7", "eq 15.8", "eq 15.9",
          *(f"eq 16.{k}" for k in range(1, 10)), "eqs 13-14 (circle C_i)", "eq 10 line 3",
          "Table 6 row 2", "Table 6 row 3", "Table 6 row 5", "Table 6 row 6", "§4.2 solution count",
          "§4.2 stability", "§3.2.3 3-3-1 torus", "§3.2.4 3-2-1 skew", "§3.2.4 Bezout numbers"}
    for e in wrong:
        assert by[e].status == "wrong", e
    for e in ok:
        assert by[e].status == "ok", e
    assert by["eq 15.4"].max_abs_error > 0.1 and by["eq 15.3"].max_abs_error < 1e-12
    assert by["eq 15.4"].evidence["corrected_max_rel_error"] < 1e-12
    assert by["eq 15"].evidence["corrected_max_rel_error"] < 1e-12
    assert by["Table 6 row 1"].evidence["residual_m"] > 1.0
    # S1's checks come first and are kept
    assert "Table 2 link 2 α" in by and "Table 5 leg 3 Θ4" in by


def test_a_planted_typo_in_eq15_is_caught(monkeypatch):
    """Swap 15.1 for the printed-looking typo u_i v_(i+1): the record turns wrong (the check is real)."""
    original = loops.q_coefficients

    def planted(*args, **kw):
        q = original(*args, **kw)
        if kw.get("published"):
            Ui, Vj = args[1], args[5]
            q[..., 0] = 2 * np.sum(Ui * Vj, axis=-1)
        return q

    monkeypatch.setattr(loops, "q_coefficients", planted)
    recs = {r.entry: r for r in se._eq15_records(10, np.random.default_rng(0))}
    assert recs["eq 15.1"].status == "wrong"


def test_report_files_written_and_committed_docs_match(records, tmp_path):
    md, js = write_report(records, "strider", tmp_path, title=se.TITLE, preamble=se.PREAMBLE)
    data = json.loads(js.read_text())
    assert data["summary"]["entries"] == len(records)
    committed = ROOT / "docs" / "errata" / "strider.json"
    assert committed.exists(), "run `stridyn errata strider`"
    cdata = {r["entry"]: r["status"] for r in json.loads(committed.read_text())["records"]}
    # every record is in the committed report with the same verdict (regenerate with `stridyn errata strider`)
    assert {r.entry: r.status for r in records}.items() <= cdata.items()
    assert "eq 15.4" in md.read_text()
