"""Batched leg chains read from the Pinocchio model, against Pinocchio's own forward kinematics."""

from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest

from stridyn import descriptions
from stridyn.errors import DescriptionError
from stridyn.strider import BodyPose, Strider
from stridyn.strider.model.chains import LegChains, leg_chains


@pytest.mark.parametrize("overrides", [{}, {"L1": 0.03, "L2": 0.12, "L3": 0.45, "theta1": 0.4}])
@pytest.mark.parametrize("rodrigues", [False, True])
def test_feet_and_axes_match_pinocchio(overrides, rodrigues):
    robot = Strider(**overrides)
    chains = LegChains(robot)
    if rodrigues:               # the general-axis path, on the same model
        chains._all_z = False
    th = np.random.default_rng(0).uniform(-np.pi, np.pi, (30, 3, 3))
    feet, points, dirs = chains.kinematics(th)
    data = robot.model.createData()
    for s in range(len(th)):
        pin.framesForwardKinematics(robot.model, data, robot.q_from(BodyPose.identity(), th[s]))
        for leg in range(3):
            assert np.abs(data.oMf[robot.foot_frame_ids[leg]].translation - feet[s, leg]).max() < 1e-12
            for k, j in enumerate((2, 3, 4)):
                oMi = data.oMi[robot.model.getJointId(f"leg{leg + 1}_J{j}")]
                assert np.abs(oMi.rotation[:, 2] - dirs[s, leg, k]).max() < 1e-12   # URDF axis z
                assert np.abs(oMi.translation - points[s, leg, k]).max() < 1e-12


def test_cached_per_robot():
    robot = Strider()
    assert leg_chains(robot) is leg_chains(robot)


def test_rejects_a_model_without_strider_legs():
    wright = descriptions.load("wright")
    fake = SimpleNamespace(model=wright.model, body_frame_id=wright.model.getFrameId("body"),
                           foot_frame_ids=(0, 0, 0))
    with pytest.raises(DescriptionError, match="leg1_J2"):
        LegChains(fake)
