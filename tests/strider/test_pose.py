"""BodyPose validation, Table 3 rotation order and the eqs 9-10 pose-from-feet construction."""

import math

import numpy as np
import pytest

from stridyn.errors import DegenerateGeometryError, InputError
from stridyn.strider import kinematics as kin
from stridyn.strider.paper import PAPER_FEET, TABLE5
from stridyn.strider.pose import BodyPose, pose_from_feet, rot_x, rot_y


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
    good = fb @ (rot_y(math.radians(5)) @ rot_x(math.radians(10))).T + p
    bad = fb @ (rot_x(math.radians(10)) @ rot_y(math.radians(5))).T + p
    assert np.abs(good - PAPER_FEET).max() < 5e-5          # Table 5 is rounded to 1e-3 deg
    assert np.abs(bad - PAPER_FEET).max() > 5e-3
    pose = BodyPose.from_rotations(math.radians(10), math.radians(5), 0.0, p)
    np.testing.assert_allclose(pose.rotation, rot_y(math.radians(5)) @ rot_x(math.radians(10)), atol=1e-16)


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
