"""``stridyn warmup`` runs one public call per kernel path, and covers every STriDER sensing case.

The compilation itself is what ``make test`` / CI run before the suite (and ``stridyn bench --only cold``
times); here the steps are replaced by recorders, so the test checks what is run, not how long it takes.
"""

from __future__ import annotations

import numpy as np
import pytest

from stridyn import warmup
from stridyn.cli import main


def test_every_sensing_case_and_subcase_of_the_analytic_solver_is_warmed():
    from stridyn.bench.suites.strider import PATTERNS  # the benchmark's own list of solver paths
    from stridyn.strider import classify, sensed_from_angles

    assert set(warmup.STRIDER_CASES) == set(PATTERNS)
    for name, unsensed in warmup.STRIDER_CASES.items():
        pattern = classify(sensed_from_angles(np.zeros((3, 3)), unsensed))
        assert name == pattern.case + (f".{pattern.subcase}" if pattern.subcase else ""), name


@pytest.mark.parametrize("only, parts", [([], ["wright", "strider"]), (["--only", "strider"], ["strider"])])
def test_the_command_runs_each_step_of_the_chosen_parts_once(only, parts, monkeypatch, capsys):
    ran = []
    fake = {part: (lambda part=part: [(f"{part} {k}", lambda label=f"{part} {k}": ran.append(label)) for k in "ab"])
            for part in warmup.PARTS}
    monkeypatch.setattr(warmup, "PARTS", fake)
    assert main(["warmup", "--no-progress", *only]) == 0
    expected = [f"{p} {k}" for p in parts for k in "ab"]
    assert ran == expected
    out = capsys.readouterr().out
    assert f"warmup: {len(expected)} steps" in out and all(label in out for label in expected)


def test_run_step_runs_the_named_step_and_rejects_others(monkeypatch):
    ran = []
    monkeypatch.setattr(warmup, "PARTS", {"x": lambda: [("x one", lambda: ran.append(1))]})
    warmup.run_step("x one")
    assert ran == [1]
    with pytest.raises(KeyError):
        warmup.run_step("x two")
