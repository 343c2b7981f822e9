"""Each forward displacement solution's sensitivity to its readings and its first-order pose covariance,
against the solver itself: central finite differences of ``forward_displacement`` (a redundant solo12
sensing, where the answer is the least-squares pose, and STriDER's square 2-2-2), and a Monte-Carlo
estimate over noisy readings solved by Gauss-Newton on the Pinocchio contacts."""

import numpy as np
import pinocchio as pin
import pytest

import stridyn
from stridyn.stance.sampling import random_stance
from stridyn.stance.sensitivity import pose_covariance, sensitivity
from stance_robots import FEET, description

H = 1e-5   # [rad] finite-difference step


def _readings(stance, q, broken):
    model = stance.model
    return {n: float(q[model.joints[model.getJointId(n)].idx_q]) for n in stance.joints if n not in broken}


def _finite_differences(stance, sensed, sol, **kw):
    """(6 + unsensed, sensed) central differences of the solution nearest ``sol`` [m/rad, rad/rad]."""
    model = stance.model
    unsensed = [n for n in stance.joints if n not in sensed]
    cols = []
    for name in sol.sensed_joints:
        ends = []
        for sign in (1.0, -1.0):
            res = stance.forward_displacement({**sensed, name: sensed[name] + sign * H}, **kw)
            s = min(res.solutions, key=lambda s: np.linalg.norm(pin.difference(model, sol.q, s.q)))
            ends.append(s)
        twist = pin.difference(model, ends[1].q, ends[0].q)[:6]
        joints = [np.angle(np.exp(1j * (ends[0].angles[n] - ends[1].angles[n]))) for n in unsensed]
        cols.append(np.concatenate([twist, joints]) / (2 * H))
    return np.array(cols).T


@pytest.fixture(scope="module")
def solo():
    q, feet = random_stance(description("solo12"), FEET["solo12"], np.random.default_rng(0))
    stance = stridyn.Stance(description("solo12"), feet)
    sensed = _readings(stance, q, ("FL_KFE", "HR_HAA"))
    return stance, sensed, stance.forward_displacement(sensed).solutions[0]


def test_redundant_sensitivity_matches_finite_differences_of_the_least_squares_pose(solo):
    stance, sensed, sol = solo
    assert sol.sensitivity.shape == (8, 10) and sol.sensed_joints == tuple(n for n in stance.joints if n in sensed)
    fd = _finite_differences(stance, sensed, sol, residual_tol=1e-3)   # perturbed readings: least squares
    assert np.abs(fd - sol.sensitivity).max() < 1e-7 * max(1.0, np.abs(fd).max())


def test_square_sensitivity_matches_finite_differences_on_strider():
    robot = description("strider")
    q, feet = random_stance(robot, FEET["strider"], np.random.default_rng(3))
    stance = stridyn.Stance(robot, feet)
    sensed = _readings(stance, q, ("leg1_J2", "leg2_J3", "leg3_J4"))            # 2-2-2: 9 unknowns, 9 constraints
    res = stance.forward_displacement(sensed)
    sol = min(res.solutions, key=lambda s: np.linalg.norm(pin.difference(stance.model, q, s.q)))
    assert np.linalg.norm(pin.difference(stance.model, q, sol.q)) < 1e-8
    fd = _finite_differences(stance, sensed, sol)
    assert np.abs(fd - sol.sensitivity).max() < 1e-6 * max(1.0, np.abs(fd).max())


def test_pose_covariance_matches_monte_carlo(solo):
    stance, sensed, sol = solo
    model = stance.model
    sigma, n = 1e-4, 400
    unknown_v = stance._unknown_v([stance.joints.index(j) for j in stance.joints if j not in sensed])
    rng = np.random.default_rng(11)
    errors = []
    for _ in range(n):
        q0 = sol.q.copy()
        for name in sol.sensed_joints:
            q0[model.joints[model.getJointId(name)].idx_q] += rng.normal(scale=sigma)
        q, _ = stance.contacts.solve(q0, unknown_v)      # the least-squares pose of the noisy readings
        errors.append(pin.difference(model, sol.q, q)[:6])
    E = np.array(errors)
    C_mc = E.T @ E / n
    C = sol.covariance(sigma)
    assert C.shape == (6, 6) and np.allclose(C, C.T) and np.linalg.eigvalsh(C).min() > 0
    # sampling error of a 400-sample covariance is ~sqrt(2/400) = 7 %; 20 % leaves a margin
    assert np.linalg.norm(C_mc - C) / np.linalg.norm(C) < 0.2
    assert np.allclose(sol.covariance(2 * sigma), 4 * C) and not sol.covariance(0.0).any()


def test_undetermined_directions_give_infinite_covariance():
    rng = np.random.default_rng(1)
    J = rng.normal(size=(9, 12))
    J[:, 7] = J[:, 6]                            # two unknowns with the same effect: not determined
    S = sensitivity(J, np.arange(8), np.arange(8, 12))
    assert np.isinf(S).all() and np.isinf(pose_covariance(S, 1e-3)).all()
    J[:, 7] = rng.normal(size=9)
    S = sensitivity(J, np.arange(8), np.arange(8, 12))
    dtheta = rng.normal(size=4)
    dx = S @ dtheta                              # 9 constraints, 8 unknowns: the least-squares step
    assert np.abs(J[:, :8].T @ (J[:, :8] @ dx + J[:, 8:] @ dtheta)).max() < 1e-12
