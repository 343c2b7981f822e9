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


def test_foot_jacobian_is_pinocchios_tripod_jacobian_in_the_body_frame():
    """The one tripod Jacobian (LegChains.foot_jacobian) is Pinocchio's constraint Jacobian of the
    tripod with its rows rotated into the body frame (R^T per foot) and its joint columns in (leg, joint)
    order; workspace.singularity.tripod_jacobian is its column subset."""
    from stridyn.strider.model.tripod import Tripod
    from stridyn.strider.workspace.singularity import tripod_jacobian
    robot = Strider()
    rng = np.random.default_rng(2404)
    angles = rng.uniform(-0.6, 0.6, (4, 3, 3)) + np.array([0.0, 0.9, -1.2])
    J = leg_chains(robot).foot_jacobian(angles)
    for k in range(len(angles)):
        pose = BodyPose(pin.rpy.rpyToMatrix(*rng.uniform(-0.2, 0.2, 3)), rng.normal(size=3))
        q = robot.q_from(pose, angles[k])
        feet = robot.feet_world(q)
        ref = Tripod(robot, feet).jacobian(q)
        cols = list(range(6)) + [int(robot.idx_v[leg, j]) for leg in range(3) for j in range(3)]
        R = pose.rotation
        body = np.kron(np.eye(3), R.T) @ ref[:, cols]
        np.testing.assert_allclose(J[k], body, atol=1e-12)
    uns = [(1, 2), (2, 3), (3, 4)]
    np.testing.assert_array_equal(tripod_jacobian(robot, angles, uns), J[:, :, [0, 1, 2, 3, 4, 5, 6, 10, 14]])
