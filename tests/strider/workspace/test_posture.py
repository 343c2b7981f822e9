"""Posture changes along the SE(3) geodesic: first unreachable step (and leg), stability boundary."""

import numpy as np
import pinocchio as pin
import pytest

from stridyn.errors import InputError, UnreachableError
from stridyn.strider import PAPER_FEET, PAPER_POSE, BodyPose, Strider, inverse_displacement, posture_path
from stridyn.strider.workspace.posture import geodesic
from stridyn.strider.model.stability import evaluate


@pytest.fixture(scope="module")
def robot():
    return Strider()


def test_geodesic_is_pinocchio_interpolation():
    goal = BodyPose.from_rotations(-0.1, 0.2, 0.4, [0.2, -0.1, 1.3])
    t = np.linspace(0, 1, 7)
    poses = geodesic(PAPER_POSE, goal, t)
    a, b = pin.SE3(PAPER_POSE.rotation, PAPER_POSE.translation), pin.SE3(goal.rotation, goal.translation)
    for s, pose in zip(t, poses):
        M = pin.SE3.Interpolate(a, b, float(s))
        np.testing.assert_allclose(pose.rotation, M.rotation, atol=1e-12)
        np.testing.assert_allclose(pose.translation, M.translation, atol=1e-12)


def test_goal_outside_workspace_reports_first_unreachable_step_and_leg(robot):
    goal = BodyPose(PAPER_POSE.rotation, [0.3, 0.1, 2.3])
    path = posture_path(robot, PAPER_FEET, PAPER_POSE, goal, steps=60)
    f = path.unreachable
    assert f is not None and path.first_failure is f and not path.feasible
    # every earlier step is reachable, this one is not, and exactly the reported legs fail
    for k, pose in enumerate(path.poses[:f.index + 1]):
        try:
            inverse_displacement(robot, pose, PAPER_FEET)
            assert k < f.index
        except UnreachableError as exc:
            assert k == f.index and int(str(exc).split()[1].rstrip(":")) == f.legs[0]
    assert np.all(np.isnan(path.angles[f.index, [leg - 1 for leg in f.legs]]))
    assert np.isfinite(path.angles[:f.index]).all()


def test_path_across_stability_boundary_reports_it(robot):
    # push the body centre forward past the support triangle's edge P2-P3 (x = -0.358 m), low enough to reach
    goal = BodyPose(PAPER_POSE.rotation, [-0.6, 0.0, 1.3])
    path = posture_path(robot, PAPER_FEET, PAPER_POSE, goal, steps=40, sigma_threshold=1e-9)
    f = path.unstable
    assert f is not None and path.unreachable is None and f.check == "stability"
    for k, pose in enumerate(path.poses[:f.index + 1]):
        q = robot.q_from(pose, inverse_displacement(robot, pose, PAPER_FEET))
        assert evaluate(robot, q, PAPER_FEET).stable == (k < f.index), k
    assert "outside the support triangle" in f.detail


def test_conditioning_threshold_reports_first_ill_conditioned_step(robot):
    goal = BodyPose(PAPER_POSE.rotation, [0.9, 0.0, 1.2])
    path = posture_path(robot, PAPER_FEET, PAPER_POSE, goal, steps=40, sigma_threshold=2e-3)
    f = path.ill_conditioned
    sig = path.map.min_singular_value
    assert f is not None and sig[f.index] < 2e-3 and np.all(sig[:f.index] >= 2e-3)


def test_feasible_path(robot):
    goal = BodyPose.from_rotations(0.15, 0.05, 0.05, [0.02, 0.0, 1.55])
    path = posture_path(robot, PAPER_FEET, PAPER_POSE, goal, steps=10, sigma_threshold=1e-4)
    assert path.feasible and path.angles.shape == (11, 3, 3)


def test_bad_steps(robot):
    with pytest.raises(InputError, match="steps"):
        posture_path(robot, PAPER_FEET, PAPER_POSE, PAPER_POSE, steps=0)
