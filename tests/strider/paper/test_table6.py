"""Table 6 reproduced at test time: 16 roots, 6 real, each printed value to its 3 decimals unless the
errata (computed separately) say the paper is wrong there, and the paper's stability verdicts."""

import numpy as np
import pytest

from stridyn.strider import Strider
from stridyn.strider.model.paper_data import TABLE6_PRINTED, TABLE6_STABLE
from stridyn.strider.paper.table6 import format_table6, reproduce_table6


@pytest.fixture(scope="module")
def table6():
    return reproduce_table6(Strider())


def test_sixteen_roots_six_real(table6):
    assert table6.n_total == 16 and table6.n_real == 6
    assert len(table6.roots_deg) == 16 and not table6.unmatched
    assert table6.loop_residuals.max() < 1e-12           # every root closes the three loops
    assert np.sum(np.abs(table6.roots_deg.imag).max(axis=1) < 1e-9) == 6


def test_printed_values_to_the_printed_decimals_except_the_errata(table6):
    """Every printed value is the computed one rounded to 3 decimals, except Θ32 of rows 1 (sign) and
    4 (last digit); row 2 prints Θ32 outside (-180, 180] (190.845 = -169.155 mod 360)."""
    mismatches = {(r.number, k) for r in table6.rows for k in range(3) if not r.match[k]}
    assert mismatches == {(1, 1), (4, 1)}
    assert {(r.number, k) for r in table6.rows for k in range(3) if not r.in_range[k]} == {(2, 1)}
    row1, row4 = table6.rows[0], table6.rows[3]
    assert row1.computed[1] == pytest.approx(-TABLE6_PRINTED[0, 1], abs=5e-4)       # sign flipped in print
    assert row1.printed_residual > 1.0 > 1e-3 > row1.rounded_residual                 # printed row: no solution
    assert abs(row4.computed[1] - TABLE6_PRINTED[3, 1]) < 1e-3                        # one unit in the last digit
    assert row4.printed_residual < 3 * row4.rounded_residual


def test_errata_records_flag_exactly_the_mismatching_rows(table6):
    from stridyn.strider.paper.errata import _table6_records

    recs = {r.entry: r for r in _table6_records()}
    wrong = {e for e, r in recs.items() if e.startswith("Table 6 row") and r.status == "wrong"}
    assert wrong == {f"Table 6 row {r.number}" for r in table6.rows if not r.ok} == {"Table 6 row 1", "Table 6 row 4"}
    assert recs["Table 6 header"].status == "wrong"


def test_stability_as_the_paper_says(table6):
    assert [r.number for r in table6.rows if r.stable] == list(TABLE6_STABLE)
    assert all(r.paper_stable == r.stable for r in table6.rows)
    assert all(r.reasons for r in table6.rows if not r.stable)
    assert all(r.computed_residual < 1e-10 for r in table6.rows)


def test_solution_5_is_the_true_pose_and_the_text_table_shows_it(table6):
    five = table6.rows[4]
    assert five.ok and np.allclose(five.computed, table6.sensed_deg[[0, 1, 2], [0, 1, 2]], atol=1e-9)
    text = format_table6(table6)
    assert "16 roots" in text and "6 real" in text and "174.937  -100.922" in text.replace("   ", "  ")


def test_printed_table5_inputs_shift_the_last_digits():
    """With the rounded Table 5 as input the solutions move by up to ~0.005 deg (why the exact inverse
    displacement is the default input)."""
    t5 = reproduce_table6(Strider(), sensed_from="table5")
    assert t5.n_total == 16 and t5.n_real == 6
    shift = max(float(np.abs((r.computed - r.printed + 180) % 360 - 180).max()) for r in t5.rows if r.number != 1)
    assert 5e-4 < shift < 1e-2
