"""Inverse displacement (eqs 1-8): Table 5, Pinocchio foot placement, branches, published form."""

import numpy as np
import pytest

from stridyn.errors import UnknownOptionError, UnreachableError
from stridyn.strider import PAPER_FEET, PAPER_POSE, BodyPose, Strider, inverse_displacement
from stridyn.strider.model.paper_data import TABLE5, TABLE5_DECIMALS
from stridyn.strider.model.tripod import Tripod
from strider.strider_poses import random_stance


@pytest.fixture(scope="module")
def robot():
    return Strider()


def test_table5_reproduced_to_printed_decimals(robot):
    angles = np.degrees(inverse_displacement(robot, PAPER_POSE, PAPER_FEET, elbow="down"))
    for i in range(3):
        for j in range(3):
            dec = TABLE5_DECIMALS[i, j]
            assert round(angles[i, j], dec) == pytest.approx(TABLE5[i, j], abs=1e-9), (i + 1, j + 2, angles[i, j])


@pytest.mark.parametrize("elbow", ["down", "up"])
def test_each_solution_puts_feet_on_footholds_in_pinocchio(robot, elbow):
    rng = np.random.default_rng(10)
    stances = [(PAPER_POSE, PAPER_FEET)] + [random_stance(robot, rng)[:2] for _ in range(20)]
    for pose, feet in stances:
        angles = inverse_displacement(robot, pose, feet, elbow=elbow)
        assert np.all(angles <= np.pi) and np.all(angles > -np.pi)
        assert np.all(angles[:, 2] <= 0) if elbow == "down" else np.all(angles[:, 2] >= 0)
        q = robot.q_from(pose, angles)
        assert np.abs(robot.feet_world(q) - feet).max() <= 1e-12
        assert Tripod(robot, feet).residual(q) <= 1e-12


def test_batch_equals_scalar(robot):
    rng = np.random.default_rng(11)
    stances = [random_stance(robot, rng) for _ in range(6)]
    R = np.stack([s[0].rotation for s in stances])
    p = np.stack([s[0].translation for s in stances])
    feet = np.stack([s[1] for s in stances])
    batch = inverse_displacement(robot, (R, p), feet)
    for k, (pose, f, a) in enumerate(stances):
        np.testing.assert_allclose(batch[k], inverse_displacement(robot, pose, f), atol=1e-15)
    np.testing.assert_allclose(inverse_displacement(robot, [s[0] for s in stances], feet), batch, atol=0)


def test_published_form_disagrees_with_pinocchio(robot):
    """Eqs 5, 6, 8 read with atan2(y, x) argument order give the wrong angles (Θ21 = -80 deg, not -10)."""
    pub = inverse_displacement(robot, PAPER_POSE, PAPER_FEET, form="published")
    assert abs(np.degrees(pub[0, 0]) - (-80.0)) < 1e-9
    q = robot.q_from(PAPER_POSE, pub)
    assert np.abs(robot.feet_world(q) - PAPER_FEET).max() > 0.1


def test_unreachable_names_leg_and_distance(robot):
    feet = PAPER_FEET.copy()
    feet[1] *= 3.0
    with pytest.raises(UnreachableError) as info:
        inverse_displacement(robot, PAPER_POSE, feet)
    msg = str(info.value)
    assert "leg 2" in msg and f"{info.value.value:.6g}" in msg and info.value.value > 1.8
    too_close = BodyPose(np.eye(3), [0.0, 0.0, 0.1])
    with pytest.raises(UnreachableError, match="leg 1"):
        inverse_displacement(robot, too_close, PAPER_FEET * 0.3)


def test_bad_options(robot):
    with pytest.raises(UnknownOptionError, match="sideways"):
        inverse_displacement(robot, PAPER_POSE, PAPER_FEET, elbow="sideways")


# --- per-item inverse displacement (issue 14) --------------------------------------------------------

def _random_poses(rng, n):
    import pinocchio as pin

    R = np.array([pin.rpy.rpyToMatrix(*a) for a in rng.uniform(-0.3, 0.3, (n, 3))])  # Rz Ry Rx
    p = rng.uniform([-0.5, -0.5, 0.9], [0.5, 0.5, 2.0], (n, 3))
    return R, p


def test_all_agrees_with_strict_verdict_pose_by_pose(robot):
    """inverse_displacement_all's reached mask is the strict call's own verdict, pose by pose."""
    from stridyn.strider import inverse_displacement_all

    R, p = _random_poses(np.random.default_rng(3), 200)
    res = inverse_displacement_all(robot, (R, p), PAPER_FEET)
    assert 0 < res.reachable.sum() < len(R)                    # both kinds are exercised
    for i in range(len(R)):
        try:
            th = inverse_displacement(robot, BodyPose(R[i], p[i]), PAPER_FEET)
        except UnreachableError as exc:
            assert not res.reachable[i]
            leg = int(str(exc).split()[1].rstrip(":"))
            assert not res.reached[i, leg - 1]
            assert np.all(np.isnan(res.angles[i, leg - 1]))
            continue
        assert res.reachable[i]
        np.testing.assert_array_equal(res.angles[i], th)


def test_gap_is_pinocchio_distance_outside_reach(robot):
    """The gap of an unreachable leg is |foothold - J3| outside [|L3 - L4|, L3 + L4], with J3 placed by
    Pinocchio's forward kinematics (J3 lies on the rotator axis, so any Θ2 gives it)."""
    import pinocchio as pin

    from stridyn.strider import inverse_displacement_all

    R, p = _random_poses(np.random.default_rng(4), 60)
    res = inverse_displacement_all(robot, (R, p), PAPER_FEET)
    g = robot.geometry
    data = robot.model.createData()
    for i in range(len(R)):
        q = robot.q_from(BodyPose(R[i], p[i]), np.zeros((3, 3)))
        pin.forwardKinematics(robot.model, data, q)
        for leg in (1, 2, 3):
            j3 = data.oMi[robot.model.getJointId(f"leg{leg}_J3")].translation
            d = np.linalg.norm(PAPER_FEET[leg - 1] - j3)
            want = max(d - (g.L3 + g.L4), abs(g.L3 - g.L4) - d, 0.0)
            assert res.distance[i, leg - 1] == pytest.approx(d, abs=1e-12)
            assert res.gap[i, leg - 1] == pytest.approx(want, abs=1e-12)
            assert res.reached[i, leg - 1] == (want == 0.0)


def test_mismatched_batches_name_both_shapes(robot):
    from stridyn.errors import InputError

    with pytest.raises(InputError) as info:
        inverse_displacement(robot, [PAPER_POSE] * 3, np.stack([PAPER_FEET] * 2))
    assert "(3,)" in str(info.value) and "(2, 3, 3)" in str(info.value)


def test_pinocchio_and_homogeneous_poses_give_the_same_angles(robot):
    """inverse_displacement takes a pin.SE3, a 4x4 matrix, a list of them or an (N, 4, 4) array, as it
    takes BodyPoses (Table 5's pose; a second pose from pin.rpy)."""
    import pinocchio as pin

    other = pin.SE3(pin.rpy.rpyToMatrix(0.05, -0.1, 0.2), PAPER_POSE.translation + [0.03, -0.02, 0.01])
    want = inverse_displacement(robot, [PAPER_POSE, BodyPose(other)], PAPER_FEET)
    oMb = PAPER_POSE.to_se3()
    assert np.allclose(inverse_displacement(robot, oMb, PAPER_FEET), want[0], atol=1e-12)
    assert np.allclose(inverse_displacement(robot, oMb.homogeneous, PAPER_FEET), want[0], atol=1e-12)
    for batch in ([oMb, other], [oMb.homogeneous, other.homogeneous], np.stack([oMb.homogeneous, other.homogeneous])):
        assert np.allclose(inverse_displacement(robot, batch, PAPER_FEET), want, atol=1e-12)
