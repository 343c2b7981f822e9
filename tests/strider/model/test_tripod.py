"""Pinocchio tripod constraints: residual, Jacobian against finite differences, singularity detection."""

import numpy as np
import pinocchio as pin
import pytest
from scipy.optimize import fsolve

from stridyn.errors import DegenerateGeometryError
from stridyn.strider import PAPER_FEET, PAPER_POSE, Strider, inverse_displacement, pose_from_feet
from stridyn.strider.model.kinematics import feet_in_body, leg_frames
from stridyn.strider.model.tripod import Tripod
from strider.strider_poses import random_stance


@pytest.fixture(scope="module")
def robot():
    return Strider()


def test_errors_are_foot_minus_foothold(robot):
    rng = np.random.default_rng(20)
    pose, feet, angles = random_stance(robot, rng)
    q = robot.q_from(pose, angles + 0.05)
    tri = Tripod(robot, feet)
    np.testing.assert_allclose(tri.errors(q), robot.feet_world(q) - feet, atol=1e-14)


def test_jacobian_matches_finite_differences(robot):
    rng = np.random.default_rng(21)
    pose, feet, angles = random_stance(robot, rng)
    q = robot.q_from(pose, angles + rng.normal(0, 0.1, (3, 3)))
    tri = Tripod(robot, feet)
    e0, J = tri.errors_and_jacobian(q)
    eps = 1e-7
    for k in range(robot.model.nv):
        dv = np.zeros(robot.model.nv)
        dv[k] = eps
        fd = (tri.errors(pin.integrate(robot.model, q, dv)).ravel() - e0) / eps
        assert np.abs(fd - J[:, k]).max() < 1e-5


def test_solve_closes_the_loop_with_sensed_joints_locked(robot):
    rng = np.random.default_rng(22)
    pose, feet, angles = random_stance(robot, rng)
    tri = Tripod(robot, feet)
    unknown = list(range(6)) + [int(robot.idx_v[2, 2])]          # 3-3-2: leg 3's knee unsensed
    dv = np.zeros(robot.model.nv)
    dv[unknown] = 0.01
    q0 = pin.integrate(robot.model, robot.q_from(pose, angles), dv)
    q, res, _ = tri.solve(q0, unknown)
    assert res < 1e-13
    locked = [i for i in range(robot.model.nv) if i not in unknown]
    np.testing.assert_array_equal(q[np.asarray(locked) + 1], q0[np.asarray(locked) + 1])


def _singular_332(robot):
    """A stance where 3-3-2 sensing (leg 3's knee unsensed) is singular: leg 3's knee axis and shank
    both lie in the plane of the feet, so turning the knee moves P3 normal to the foot triangle, the
    same direction as rotating the body about P1P2. Leg 3's rotator and knee are tuned to get there."""
    base = inverse_displacement(robot, PAPER_POSE, PAPER_FEET)
    g = robot.geometry

    def conditions(x):
        th = base.copy()
        th[2, [0, 2]] = x
        P = feet_in_body(g, th)
        n = np.cross(P[1] - P[0], P[2] - P[0])
        F = leg_frames(g, 3, th[2])
        shank = P[2] - F[2, :3, 3]
        return [F[2, :3, 2] @ n / np.linalg.norm(n), shank @ n / np.linalg.norm(n) / g.L4]

    th = base.copy()
    th[2, [0, 2]] = fsolve(conditions, [0.5, 0.5], xtol=1e-13)
    assert np.abs(conditions(th[2, [0, 2]])).max() < 1e-12
    return th


def _min_sv(robot, th, unknown):
    body = feet_in_body(robot.geometry, th)        # footholds = the feet, body frame = ground frame
    tri = Tripod(robot, body)
    q = robot.q_from(pose_from_feet(body, body), th)
    assert tri.residual(q) < 1e-12
    return tri.min_singular_value(q, unknown)


def test_singular_configuration_has_small_min_singular_value(robot):
    th = _singular_332(robot)
    unknown = list(range(6)) + [int(robot.idx_v[2, 2])]
    s_sing = _min_sv(robot, th, unknown)
    th_gen = th.copy()
    th_gen[2, 2] += 0.5
    s_gen = _min_sv(robot, th_gen, unknown)
    near = []
    for delta in (1e-3, 1e-4):
        th_near = th.copy()
        th_near[2, 2] += delta
        near.append(_min_sv(robot, th_near, unknown))
    assert s_sing < 1e-12 and s_gen > 0.05
    # near the singularity the value is small and shrinks in proportion to the distance from it
    assert near[0] < 1e-2 and 5 < near[0] / near[1] < 20


@pytest.mark.parametrize("feet", [np.zeros((3, 3)), [[0, 0, 0], [0.5, 0, 0], [1.0, 0, 0]]])
def test_degenerate_footholds(robot, feet):
    with pytest.raises(DegenerateGeometryError):
        Tripod(robot, feet)
