"""BodyPose validation, Table 3 rotation order and the eqs 9-10 pose-from-feet construction."""

import math
import re

import numpy as np
import pinocchio as pin
import pytest

from stridyn.errors import DegenerateGeometryError, InputError
from stridyn.strider.model import kinematics as kin
from stridyn.strider.model.paper_data import PAPER_FEET, TABLE5
from scipy.spatial.transform import Rotation

from stridyn.strider.model.pose import BodyPose, as_pose, least_squares_fit, pose_from_feet, rotation_angle


def _random_rotation(rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def test_table3_order_is_fixed_axes_x_then_y():
    """Rz Ry Rx reproduces Table 4 from Table 5's angles to the printed digits; Rx Ry does not."""
    g = kin.StriderGeometry()
    fb = kin.feet_in_body(g, np.radians(TABLE5))
    p = np.array([0, 0, 1.6])
    Rx, Ry = (Rotation.from_euler(ax, math.radians(a)).as_matrix() for ax, a in (("x", 10), ("y", 5)))
    good = fb @ (Ry @ Rx).T + p
    bad = fb @ (Rx @ Ry).T + p
    assert np.abs(good - PAPER_FEET).max() < 5e-5          # Table 5 is rounded to 1e-3 deg
    assert np.abs(bad - PAPER_FEET).max() > 5e-3
    pose = BodyPose.from_rotations(math.radians(10), math.radians(5), 0.0, p)
    np.testing.assert_allclose(pose.rotation, Ry @ Rx, atol=1e-15)


def test_pose_from_feet_recovers_random_poses():
    rng = np.random.default_rng(3)
    for _ in range(20):
        R, p = _random_rotation(rng), rng.normal(size=3)
        body = rng.normal(size=(3, 3))
        pose = pose_from_feet(body, body @ R.T + p)
        np.testing.assert_allclose(pose.rotation, R, atol=1e-12)
        np.testing.assert_allclose(pose.translation, p, atol=1e-12)


def test_pose_from_feet_non_congruent_is_least_squares():
    rng = np.random.default_rng(4)
    R, p = _random_rotation(rng), rng.normal(size=3)
    body = rng.normal(size=(3, 3))
    ground = body @ R.T + p + 1e-4 * rng.normal(size=(3, 3))
    pose = pose_from_feet(body, ground)
    cost = np.sum((pose.to_ground(body) - ground) ** 2)
    for _ in range(20):  # any perturbed pose fits worse
        dR = _random_rotation(np.random.default_rng(rng.integers(1 << 30)))
        w = 1e-3
        Rp = pose.rotation @ (np.eye(3) * (1 - w) + w * dR)
        U, _, Vt = np.linalg.svd(Rp)
        assert np.sum(((body @ (U @ Vt).T) + pose.translation - ground) ** 2) >= cost - 1e-15


@pytest.mark.parametrize("feet", [np.zeros((3, 3)), [[0, 0, 0], [1, 0, 0], [2, 0, 0]],
                                  [[1, 1, 0], [1, 1, 0], [0, 2, 0]]])
def test_degenerate_feet(feet):
    with pytest.raises(DegenerateGeometryError):
        pose_from_feet(feet, PAPER_FEET)
    with pytest.raises(DegenerateGeometryError):
        pose_from_feet(PAPER_FEET, feet)


def test_bodypose_rejects_non_rotations():
    with pytest.raises(InputError, match="reflection"):
        BodyPose(np.diag([1.0, 1.0, -1.0]), np.zeros(3))
    with pytest.raises(InputError, match="orthonormal"):
        BodyPose(np.diag([1.0, 2.0, 1.0]), np.zeros(3))
    with pytest.raises(InputError, match="shape"):
        BodyPose(np.eye(3), np.zeros(2))


def test_se3_and_homogeneous_in_and_out_round_trip():
    rng = np.random.default_rng(8)
    M = pin.SE3.Random()
    pose = BodyPose(M)
    np.testing.assert_array_equal(pose.rotation, M.rotation)
    np.testing.assert_array_equal(pose.translation, M.translation)
    assert pose.to_se3().isApprox(M, 1e-15)
    np.testing.assert_array_equal(pose.homogeneous, M.homogeneous)
    assert BodyPose(M.homogeneous) == pose
    # the pose acts like the SE3 on points (Pinocchio's act is the reference)
    x = rng.normal(size=3)
    np.testing.assert_allclose(pose.to_ground(x), M.act(x), atol=1e-15)
    assert as_pose(M) == pose and as_pose(M.homogeneous) == pose and as_pose(pose) is pose


def test_strider_configuration_takes_se3_and_gives_pinocchio_layout():
    from stridyn.strider import Strider

    robot = Strider()
    M = pin.SE3(pin.rpy.rpyToMatrix(0.1, -0.2, 0.3), np.array([0.1, 0.2, 1.5]))
    angles = np.radians(TABLE5)
    q = robot.q_from(M, angles)
    np.testing.assert_allclose(q[:7], pin.SE3ToXYZQUAT(M), atol=1e-15)
    assert robot.pose_from(q).to_se3().isApprox(M, 1e-12)
    np.testing.assert_array_equal(robot.q_from(M.homogeneous, angles), q)


@pytest.mark.parametrize("bad, fragment", [
    (np.eye(4) + np.diag([0, 0, 0, 1.0]), "(0, 0, 0, 1)"),
    (np.eye(5), "(5, 5)"),
    ("pose", "str"),
])
def test_bad_poses_are_input_errors(bad, fragment):
    with pytest.raises(InputError, match=re.escape(fragment)):
        as_pose(bad)


def test_rotation_angle_is_the_norm_of_log3():
    rng = np.random.default_rng(9)
    Ra = np.array([_random_rotation(rng) for _ in range(30)])
    Rb = np.array([_random_rotation(rng) for _ in range(30)])
    expected = [np.linalg.norm(pin.log3(a.T @ b)) for a, b in zip(Ra, Rb)]
    np.testing.assert_allclose(rotation_angle(Ra, Rb), expected, atol=1e-12)
    tiny = Ra[0] @ pin.exp3(np.array([1e-9, 0.0, 0.0]))  # accurate near 0, where acos(trace) is not
    assert rotation_angle(Ra[0], tiny) == pytest.approx(1e-9, rel=1e-6)


def test_least_squares_fit_minimises_the_squared_distances():
    """Against the closed-form Kabsch solution via SVD (an independent computation)."""
    rng = np.random.default_rng(10)
    body = rng.normal(size=(5, 4, 3))
    ground = body @ _random_rotation(rng).T + rng.normal(size=3) + 1e-2 * rng.normal(size=(5, 4, 3))
    R, p = least_squares_fit(body, ground)
    for k in range(5):
        cb, cg = body[k].mean(0), ground[k].mean(0)
        U, _, Vt = np.linalg.svd((body[k] - cb).T @ (ground[k] - cg))
        D = np.diag([1, 1, np.sign(np.linalg.det(Vt.T @ U.T))])
        Rk = Vt.T @ D @ U.T
        np.testing.assert_allclose(R[k], Rk, atol=1e-10)
        np.testing.assert_allclose(p[k], cg - Rk @ cb, atol=1e-10)
