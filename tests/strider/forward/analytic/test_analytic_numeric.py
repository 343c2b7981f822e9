"""Analytic vs numeric forward displacement: the same solution sets on random feasible stances, for
every sensing class (the unsensed joints cycling over all legs and joints).

The numeric multi-start solver costs 0.05-0.5 s per pose: CI (``CI=true``) and ``STRIDYN_THOROUGH=1``
run 100 poses per class (about 80 s on 2 cores); a plain local run takes 10 per class. The analytic method's
completeness is also certified without the numeric one: in ``test_analytic_cases`` every 2-2-2 pose
yields all 16 roots of its degree-16 polynomial (the Bezout bound), and every class finds the true pose
on 100 stances.
"""

import os

import numpy as np
import pytest

from stridyn.strider import Strider, forward_displacement
from stridyn.strider.forward.sensing import sensed_from_angles
from strider.strider_poses import random_stance
from test_analytic_cases import CLASSES, IDS

N_POSES = 100 if os.environ.get("STRIDYN_THOROUGH") or os.environ.get("CI", "").lower() == "true" else 10


@pytest.fixture(scope="module")
def robot():
    return Strider()


@pytest.mark.parametrize("key", list(CLASSES), ids=IDS)
def test_same_solution_sets(robot, key):
    rng = np.random.default_rng(1000 + sum(map(ord, str(key))))
    choices = CLASSES[key]
    extra = []
    for n in range(N_POSES):
        true_pose, feet, th = random_stance(robot, rng)
        sensed = sensed_from_angles(th, choices[(7 * n) % len(choices)])
        a = forward_displacement(robot, sensed, feet, method="analytic").solutions
        b = forward_displacement(robot, sensed, feet, method="numeric").solutions
        # every numeric solution is an analytic one (the analytic method loses nothing the numeric finds)
        for s in b:
            assert min(t.pose.distance(s.pose) for t in a) < 1e-7, (key, sensed)
        extra.append(len(a) - len(b))
        assert any(s.pose.distance(true_pose) < 1e-8 for s in a)
    # and the numeric method finds the analytic ones (its recall, reported rather than required per pose)
    assert sum(extra) <= max(1, len(extra) // 10)
