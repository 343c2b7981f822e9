"""Noisy encoders: the least-squares pose of redundant sensing, its first-order covariance, and the
reason every empty result carries (references: the true pose of a random stance, finite differences
of the solver, the Pinocchio tripod residual)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pinocchio as pin
import pytest

from stridyn.errors import InputError
from stridyn.strider import Strider, forward_displacement
from stridyn.strider.forward.sensing import sensed_from_angles
from stridyn.strider.model.tripod import Tripod
from strider.strider_poses import random_stance

JOINTS = [(leg, j) for leg in (1, 2, 3) for j in (2, 3, 4)]
#: Every redundant pattern (more than six sensed joints): 3-3-3, 3-3-2 (9), 3-3-1 (9), 3-2-2 (27).
REDUNDANT = [()] + [(u,) for u in JOINTS] + list(itertools.combinations(JOINTS, 2))


@pytest.fixture(scope="module")
def robot():
    return Strider()


def _nearest(res, pose):
    return min(res.solutions, key=lambda s: s.pose.distance(pose))


def test_every_redundant_pattern_is_listed():
    assert len(REDUNDANT) == 46


def test_least_squares_pose_within_five_sigma_covariance_bounds(robot):
    """Acceptance test: sigma = 0.001, 0.01, 0.1 deg on random stances and every redundant pattern:
    the returned (default: least-squares) pose nearest the truth lies within 5 sqrt(C_kk) of the true
    pose in every body-twist component, in >= 99 % of the trials."""
    rng = np.random.default_rng(1200)
    stances = [random_stance(robot, rng) for _ in range(4)]
    trials = inside = 0
    for k, uns in enumerate(REDUNDANT):
        for sigma_deg in (0.001, 0.01, 0.1):
            pose, feet, th = stances[(k + int(sigma_deg * 1000)) % len(stances)]
            sigma = math.radians(sigma_deg)
            res = forward_displacement(robot, sensed_from_angles(th + rng.normal(0, sigma, (3, 3)), uns), feet)
            trials += 1
            if not res.solutions:
                continue
            s = _nearest(res, pose)
            err = pin.difference(robot.model, robot.q_from(pose, th), s.q)[:6]
            inside += bool(np.all(np.abs(err) <= 5 * np.sqrt(np.diag(s.covariance(sigma)))))
    assert trials == 138
    assert inside >= 0.99 * trials


@pytest.mark.parametrize("uns", [(), ((3, 4),), ((3, 2), (3, 4)), ((2, 2), (3, 3))], ids=str)
def test_least_squares_pose_is_on_the_tripod_and_reports_its_residual(robot, uns):
    """The least-squares pose closes the Pinocchio tripod (independent re-check) with corrected sensed
    angles; ``correction`` is angles - readings, ``misfit`` the feet's miss with the readings locked."""
    rng = np.random.default_rng(1201)
    pose, feet, th = random_stance(robot, rng)
    noisy = th + rng.normal(0, math.radians(0.05), (3, 3))
    sensed = sensed_from_angles(noisy, uns)
    res = forward_displacement(robot, sensed, feet)
    assert res.reason is None and res.solutions
    tri = Tripod(robot, feet)
    for s in res.solutions:
        assert tri.residual(s.q) <= 1e-10 and s.residual <= 1e-10
        for (leg, j), val in sensed.items():
            assert abs(s.angles[leg - 1, j - 2] - val - s.correction[leg - 1, j - 2]) < 1e-12
        assert 0 < np.abs(s.correction).max() < math.radians(1.0)
        q_read = s.q.copy()
        for (leg, j), val in sensed.items():
            q_read[robot.idx_q[leg - 1, j - 2]] = val
        # the best fit with the readings locked misses by misfit, this pose with the readings by more
        assert 1e-7 < s.misfit <= tri.residual(q_read) + 1e-12


@pytest.mark.parametrize("uns", [(), ((3, 4),), ((3, 2), (3, 3)), ((2, 2), (3, 3))], ids=str)
def test_exact_data_results_unchanged_by_the_least_squares_default(robot, uns):
    """Exact readings: the default (least squares) gives the same solutions, same order, as without it."""
    rng = np.random.default_rng(1202)
    for _ in range(3):
        pose, feet, th = random_stance(robot, rng)
        sensed = sensed_from_angles(th, uns)
        a = forward_displacement(robot, sensed, feet).solutions
        b = forward_displacement(robot, sensed, feet, least_squares=False).solutions
        assert len(a) == len(b) >= 1
        for x, y in zip(a, b):
            assert x.pose.distance(y.pose) < 1e-12
            np.testing.assert_allclose(x.angles, y.angles, atol=1e-12)
            assert np.abs(x.correction).max() < 1e-12 and x.misfit < 1e-10


@pytest.mark.parametrize("uns", [((1, 2), (2, 3), (3, 4)), ((3, 4),)], ids=["2-2-2", "3-3-2"])
def test_covariance_equals_finite_differences_of_the_solver(robot, uns):
    """sigma^2 B B^T with B = d(pose)/d(readings) by central differences of forward_displacement (the
    solution continued from the true one) equals Solution.covariance(sigma)."""
    rng = np.random.default_rng(1203)
    pose, feet, th = random_stance(robot, rng)
    sensed = sensed_from_angles(th, uns)
    s0 = _nearest(forward_displacement(robot, sensed, feet), pose)
    h = 1e-6
    cols = []
    for key in sensed:
        twist = []
        for sign in (1, -1):
            moved = dict(sensed)
            moved[key] += sign * h
            s = min(forward_displacement(robot, moved, feet).solutions, key=lambda x: x.pose.distance(s0.pose))
            twist.append(pin.difference(robot.model, s0.q, s.q)[:6])
        cols.append((twist[0] - twist[1]) / (2 * h))
    B = np.array(cols).T
    sigma = 1e-3
    C = s0.covariance(sigma)
    np.testing.assert_allclose(C, sigma ** 2 * B @ B.T, atol=1e-6 * np.abs(C).max())


def test_empty_results_say_why_and_distinguish_reach_from_inconsistency(robot):
    """Footholds no leg can span -> "footholds out of reach"; redundant readings off by 0.2 rad ->
    "the sensed angles are inconsistent by X m"; non-redundant readings with no real pose -> the best
    rejected candidate or "no real solution"; a result with solutions has reason None."""
    rng = np.random.default_rng(1204)
    pose, feet, th = random_stance(robot, rng)
    far = feet.copy()
    far[2] += np.array([10.0, 0.0, 0.0])
    for uns in ((), ((3, 4),), ((1, 2), (2, 3), (3, 4)), ((2, 3), (3, 2), (3, 4))):
        for method in ("analytic", "numeric"):
            res = forward_displacement(robot, sensed_from_angles(th, uns), far, method=method)
            assert res.solutions == [] and res.reason.startswith("footholds out of reach")
    bad = th.copy()
    bad[0, 0] += 0.2
    for uns in ((), ((3, 4),), ((3, 2), (3, 4))):
        res = forward_displacement(robot, sensed_from_angles(bad, uns), feet)
        assert res.solutions == [] and res.reason.startswith("the sensed angles are inconsistent by")
        metres = float(res.reason.split("inconsistent by ")[1].split(" m")[0])
        assert 1e-3 < metres < 1.0
        assert forward_displacement(robot, sensed_from_angles(th, uns), feet).reason is None
    # 2-2-2 (never inconsistent): footholds within reach but not for these readings
    near = feet.copy()
    near[2] = feet[2] + 0.6 * (feet[2] - feet[0]) / np.linalg.norm(feet[2] - feet[0])
    res = forward_displacement(robot, sensed_from_angles(th, ((1, 2), (2, 3), (3, 4))), near)
    if not res.solutions:
        assert res.reason.startswith(("no real solution", "no solution within"))
    else:
        assert res.reason is None


def test_kinematic_batch_covariance_equals_the_pinocchio_one(robot):
    """The batch's kinematic verification (``jacobians=True``) carries the foot Jacobian in body-frame
    rows: the same null space, hence the same covariance as the Pinocchio tripod Jacobian of the
    per-pose path; without it the covariance says it has no Jacobian."""
    from stridyn.strider import forward_displacement_batch

    rng = np.random.default_rng(1205)
    uns = ((1, 2), (2, 3), (3, 4))
    stances = [random_stance(robot, rng) for _ in range(3)]
    keep = [k for k in JOINTS if k not in uns]
    sensed = {k: np.array([th[k[0] - 1, k[1] - 2] for _, _, th in stances]) for k in keep}
    feet = np.array([f for _, f, _ in stances])
    for res, (_, f, th) in zip(forward_displacement_batch(robot, sensed, feet, jacobians=True), stances):
        ref = forward_displacement(robot, sensed_from_angles(th, uns), f).solutions
        assert len(ref) == len(res.solutions)
        for a, b in zip(res.solutions, ref):
            C, D = a.covariance(1e-3), b.covariance(1e-3)
            np.testing.assert_allclose(C, D, atol=1e-9 * np.abs(D).max())
    plain = forward_displacement_batch(robot, sensed, feet)[0].solutions[0]
    with pytest.raises(InputError, match="no constraint Jacobian"):
        plain.covariance(1e-3)
