"""Inverse displacement (eqs 1-8): Table 5, Pinocchio foot placement, branches, published form."""

import numpy as np
import pytest

from stridyn.errors import UnknownOptionError, UnreachableError
from stridyn.strider import PAPER_FEET, PAPER_POSE, BodyPose, Strider, inverse_displacement
from stridyn.strider.paper import TABLE5, TABLE5_DECIMALS
from stridyn.strider.tripod import Tripod
from strider_poses import random_stance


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
