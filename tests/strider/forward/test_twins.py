"""Joint-space twins: the analytic solvers' candidates already contain every twin (so the analytic
paths skip the numerical search of twins.find_twins), checked against that search."""

from __future__ import annotations

import numpy as np
import pytest

from stridyn.strider import Strider
from stridyn.strider.forward.analytic import solve
from stridyn.strider.forward.sensing import classify, sensed_from_angles
from stridyn.strider.forward.twins import find_twins
from strider.strider_poses import PATTERNS, random_stance


@pytest.fixture(scope="module")
def robot():
    return Strider()


@pytest.mark.parametrize("name", ["3-3-1 sphere", "3-3-1 torus", "3-3-1 plane", "3-2-1 sphere", "3-2-1 torus",
                                  "3-2-1 plane"])
def test_analytic_candidates_contain_every_twin(robot, name):
    """For feasible and fully random angle sets: every twin the numerical search finds for an analytic
    candidate is itself an analytic candidate (to 1e-8 rad)."""
    rng = np.random.default_rng(1400)
    found = 0
    for k in range(8):
        _, feet, th = random_stance(robot, rng)
        if k % 2:
            th = rng.uniform(-np.pi, np.pi, (3, 3))
        pattern = classify(sensed_from_angles(th, PATTERNS[name]))
        cands = np.array(solve(robot.geometry, pattern, feet).angles).reshape(-1, 3, 3)
        if not len(cands):
            continue
        extra, _ = find_twins(robot, pattern, cands)
        found += len(extra)
        for t in extra:
            diff = np.abs(np.angle(np.exp(1j * (cands - t)))).reshape(len(cands), -1).max(axis=1)
            assert diff.min() < 1e-8
    assert found > 0 or name.endswith("torus")     # sphere and plane always have twins
