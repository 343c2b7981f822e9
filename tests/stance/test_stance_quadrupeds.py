"""solo12 and anymal (example-robot-data) with 1-4 broken encoders on random stances: the true pose is
always among the solutions and every solution closes every contact (re-checked with Pinocchio's frame
forward kinematics, independent of the constraint models the solver used)."""

import numpy as np
import pinocchio as pin
import pytest

import stridyn
from stridyn.stance.sampling import random_stance
from stance_robots import FEET, description

STANCES = 2   # per robot and broken count in CI; the bench runs hundreds


def _check(stance, q_true, broken):
    model = stance.model
    data = model.createData()
    sensed = {n: float(q_true[model.joints[model.getJointId(n)].idx_q]) for n in stance.joints if n not in broken}
    res = stance.forward_displacement(sensed)
    assert set(res.unsensed) == set(broken)
    R_true = pin.Quaternion(q_true[3:7]).toRotationMatrix()
    hits = [s for s in res.solutions if np.linalg.norm(s.pose.translation - q_true[:3]) < 1e-8
            and np.abs(s.pose.rotation - R_true).max() < 1e-8]
    assert len(hits) == 1, f"true pose missing with {broken} broken"
    sets = [hits[0].angles] + [{**hits[0].angles, **tw} for tw in hits[0].twins]
    truth = {n: float(q_true[model.joints[model.getJointId(n)].idx_q]) for n in broken}
    assert any(max(abs(np.angle(np.exp(1j * (a[n] - v)))) for n, v in truth.items()) < 1e-7 for a in sets)
    for s in res.solutions:
        pin.framesForwardKinematics(model, data, s.q)
        for leg, foothold in zip(stance.legs, stance.footholds):
            assert np.linalg.norm(data.oMf[leg.frame_id].translation - foothold) <= 1e-10
        for n, v in sensed.items():
            assert s.angles[n] == v                      # sensed joints untouched
    return res


@pytest.mark.parametrize("robot", ["solo12", "anymal"])
@pytest.mark.parametrize("n_broken", [1, 2, 3, 4])
def test_true_pose_among_solutions(robot, n_broken):
    rng = np.random.default_rng(100 * n_broken + len(robot))
    for _ in range(STANCES):
        q, feet = random_stance(description(robot), FEET[robot], rng)
        stance = stridyn.Stance(description(robot), feet)
        while True:   # random broken joints, redrawn while they leave the pose under-determined
            broken = tuple(rng.choice(stance.joints, n_broken, replace=False))
            if stance.mobility({n: 0.0 for n in stance.joints if n not in broken}).determined:
                break
        _check(stance, q, broken)


def test_three_feet_down_swing_leg_joints_only_move_the_com():
    """solo12 on three feet: the swing leg's joints are not unknowns; sensed, they set the centre of mass."""
    rng = np.random.default_rng(7)
    q, feet = random_stance(description("solo12"), FEET["solo12"][:3], rng)
    stance = stridyn.Stance(description("solo12"), feet)
    assert "HR_KFE" not in stance.joints
    model = stance.model
    sensed = {n: float(q[model.joints[model.getJointId(n)].idx_q]) for n in stance.joints if n != "FL_KFE"}
    swing = {n: float(q[model.joints[model.getJointId(n)].idx_q]) for n in ("HR_HAA", "HR_HFE", "HR_KFE")}
    res = stance.forward_displacement({**sensed, **swing})
    hit = min(res.solutions, key=lambda s: np.linalg.norm(s.pose.translation - q[:3]))
    assert np.abs(hit.q - q).max() < 1e-8                      # swing leg too: the whole configuration
    com = pin.centerOfMass(model, model.createData(), q)
    assert np.linalg.norm(hit.support.com - com) < 1e-9


def test_noisy_redundant_readings_give_the_least_squares_pose():
    """Every joint sensed with noise: no pose closes the contacts; the solution is the least-squares
    one, a stationary point of the sum of squared foot errors (J^T e = 0 over the pose) that scipy's
    least_squares, started at the true pose, also reaches."""
    from scipy.optimize import least_squares

    rng = np.random.default_rng(3)
    q, feet = random_stance(description("solo12"), FEET["solo12"], rng)
    stance = stridyn.Stance(description("solo12"), feet)
    model = stance.model
    noisy = {n: float(q[model.joints[model.getJointId(n)].idx_q]) + rng.normal(0, 2e-3) for n in stance.joints}
    assert stance.forward_displacement(noisy).solutions == []        # exact: nothing closes
    res = stance.forward_displacement(noisy, residual_tol=1e-2)
    assert len(res.solutions) == 1
    s = res.solutions[0]
    e, J = stance.contacts.errors_and_jacobian(s.q)
    assert np.abs(J[:, :6].T @ e).max() < 1e-12
    q0 = stance.configuration((pin.Quaternion(q[3:7]).toRotationMatrix(), q[:3]), noisy)

    def residual(x):
        return stance.contacts.errors(pin.integrate(model, q0, np.r_[x, np.zeros(model.nv - 6)])).ravel()

    x = least_squares(residual, np.zeros(6), xtol=1e-15, ftol=1e-15, gtol=1e-15).x
    q_ls = pin.integrate(model, q0, np.r_[x, np.zeros(model.nv - 6)])
    assert np.linalg.norm(q_ls[:3] - s.q[:3]) < 1e-9
    assert 1e-5 < np.linalg.norm(s.q[:3] - q[:3]) < 1e-2       # the noise moved it, but not far
