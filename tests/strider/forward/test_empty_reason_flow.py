"""An empty result's reason is built from what the stages kept when they ran (issue 24: ``explain``
re-ran the candidate stage with a loose tolerance). The candidate stage runs once per pose, and the
nearest miss it reports is the one of its real roots (independently: the foot-distance errors of the
loosely accepted roots, evaluated from the forward kinematics)."""

from __future__ import annotations

import numpy as np
import pytest

from stridyn.strider import Strider, forward_displacement, sensed_from_angles
from stridyn.strider.forward.analytic import batch, cases
from stridyn.strider.forward.sensing import classify
from stridyn.strider.model import kinematics as kin
from stridyn.strider.workspace.sampling import random_stance

ROBOT = Strider()


def _stretched(seed: int, moved: int = 3):
    """A stance whose foothold ``moved`` is moved 0.6 m away from foothold 1: within reach, but not for
    its readings."""
    _, feet, th = random_stance(ROBOT, np.random.default_rng(seed))
    near = feet.copy()
    k = moved - 1
    near[k] = feet[k] + 0.6 * (feet[k] - feet[0]) / np.linalg.norm(feet[k] - feet[0])
    return near, th


def _side_errors(angles, feet) -> float:
    """Largest | |P_i - P_j| - |G_i - G_j| | [m] of one angle set (3, 3) from the DH chain."""
    P = np.array([kin.foot_in_body(ROBOT.geometry, leg, angles[leg - 1]) for leg in (1, 2, 3)])
    return max(abs(np.linalg.norm(P[i] - P[j]) - np.linalg.norm(feet[i] - feet[j]))
               for i, j in ((0, 1), (1, 2), (2, 0)))


@pytest.mark.parametrize("unsensed, moved", [(((3, 4),), 3), (((2, 2), (3, 3)), 3), (((3, 2), (3, 3)), 2),
                                             (((3, 3), (3, 4)), 2), (((3, 2), (3, 4)), 2)])
def test_empty_reason_solves_once_and_reports_the_nearest_real_root(monkeypatch, unsensed, moved):
    """Redundant readings no pose fits (a foothold moved 0.6 m): "inconsistent by X m", with X the
    foot-distance miss of the nearest real root after the polish, as the loose solve finds it."""
    feet, th = _stretched(1204, moved)
    sensed = sensed_from_angles(th, unsensed)
    calls = []
    real = batch.solve
    monkeypatch.setattr(batch, "solve", lambda *a, **k: calls.append(1) or real(*a, **k))
    res = forward_displacement(ROBOT, sensed, feet, least_squares=False)
    assert len(calls) == 1 and res.solutions == []
    loose = cases.solve(ROBOT.geometry, classify(sensed), feet, tol=1e3)       # every real root, polished
    if not loose.angles:                                                       # (the annulus here)
        assert res.reason.startswith("no real solution")
        return
    assert res.reason.startswith("the sensed angles are inconsistent by")
    reported = float(res.reason.split("inconsistent by ")[1].split(" m")[0])
    best = min(_side_errors(a, feet) for a in loose.angles)
    assert reported == pytest.approx(best, rel=0.01)                   # (3 digits printed)
