"""``LegParameters.example()``: the leg every demo, figure and README line uses shows every erratum.

The wrong entries come from the errata records themselves (random legs), never from a list typed
here: an entry that is wrong in general but agrees with Pinocchio on the example leg would be a
coincidence of the example's numbers that hides the erratum from everyone who only runs the demos.
"""

import numpy as np
import pytest

from stridyn.errors import ParameterError
from stridyn.wright import LegParameters, eom
from stridyn.wright.errata import errata
from stridyn.wright.ik_errata import ik_errata_records


@pytest.fixture(scope="module")
def general():
    return {r.entry: r for r in errata(n_samples=20)}


@pytest.fixture(scope="module")
def at_example():
    return {r.entry: r for r in errata(n_samples=20, params=LegParameters.example())}


def test_every_entry_wrong_in_general_is_wrong_on_the_example_leg(general, at_example):
    wrong = [e for e, r in general.items() if r.status != "ok"]
    assert len(wrong) >= 10  # the errata find the paper's misprints at all
    hidden = [e for e in wrong if at_example[e].status == "ok"]
    assert not hidden, f"the example leg hides the errata of {hidden}"


def test_the_example_leg_adds_no_erratum_of_its_own(general, at_example):
    assert {e for e, r in at_example.items() if r.status != "ok"} == {e for e, r in general.items()
                                                                       if r.status != "ok"}


def test_published_eom_differs_from_corrected_in_the_wrong_matrix_entries(general):
    """The public ``eom`` (what the README tour calls) shows the same entries differ at the example."""
    p = LegParameters.example()
    rng = np.random.default_rng(3)
    q, qd = rng.uniform(-np.pi, np.pi, (16, 4)), rng.uniform(-3, 3, (16, 4))
    pub, cor = eom(p, q, qd, form="published"), eom(p, q, qd)
    for entry, rec in general.items():
        head, _, idx = entry.partition("[")
        if head not in ("H", "G", "A") or rec.status == "ok":
            continue
        i, j = (int(k) - 1 for k in idx.rstrip("]").split(","))
        diff = np.abs(getattr(pub, head)[:, i, j] - getattr(cor, head)[:, i, j]).max()
        scale = np.abs(getattr(cor, head)).max()
        assert diff > 1e-6 * scale, f"{entry}: published and corrected agree at the example ({diff:.3g})"


def test_example_lengths_are_distinct_and_cms_off_mid_link():
    p = LegParameters.example()
    assert len(set(p.L.tolist())) == 4
    assert np.all(np.abs(p.xc - p.L / 2) > 1e-3)
    assert all(len(set(row.tolist())) == 3 for row in p.inertia)


def test_errata_on_a_fixed_leg_reject_a_non_leg():
    with pytest.raises(ParameterError, match="dict"):
        errata(n_samples=2, params={"L": 1})
    with pytest.raises(ParameterError, match="dict"):
        ik_errata_records(2, params={"L": 1})
