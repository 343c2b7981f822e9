"""The Wright Xacro model: frames as eqs 11, 13, 15 define them, parameters from LegParameters,
Pinocchio and yourdfpy agreeing on it."""

import numpy as np
import pinocchio as pin
import pytest

from stridyn import descriptions
from stridyn.wright import LegParameters
from stridyn.wright.equations import link_rotations
from stridyn.wright.model import base_state, foot_spring_stiffness, wright_model
from stridyn.wright.params import BaseMotion

LINKS = ("body", "e0", "link1", "link2", "link3", "link4", "foot")


def test_xacro_defaults_are_the_example_parameters():
    declared = descriptions.xacro_arguments("wright")
    example = LegParameters.example().xacro_overrides()
    for name, value in example.items():
        assert float(declared[name]) == value, name
    extra = set(declared) - set(example)
    assert extra == {"body_mass", "body_length", "body_width", "body_height"}


def test_free_flyer_layout():
    model = wright_model(LegParameters.example()).model
    assert (model.nq, model.nv) == (11, 10)
    assert list(model.names) == ["universe", "root_joint", "q1", "q2", "q3", "q4"]
    assert model.joints[1].shortname() == "JointModelFreeFlyer"
    assert [model.joints[j].shortname() for j in range(2, 6)] == ["JointModelRX", "JointModelRZ", "JointModelRZ",
                                                                 "JointModelRZ"]


def test_yourdfpy_and_pinocchio_agree_on_every_link_frame():
    rng = np.random.default_rng(0)
    params = LegParameters.random(rng)
    wm = wright_model(params)
    model, data = wm.model, wm.model.createData()
    robot = wm.description.yourdfpy()
    assert robot.validate()
    assert robot.actuated_joint_names == ["q1", "q2", "q3", "q4"]
    for _ in range(100):
        q = rng.uniform(-np.pi, np.pi, 4)
        robot.update_cfg(q)
        pin.framesForwardKinematics(model, data, np.r_[np.zeros(6), 1.0, q])
        for link in LINKS:
            T_pin = data.oMf[model.getFrameId(link)].homogeneous
            assert np.abs(robot.get_transform(link, "body") - T_pin).max() <= 1e-12, link


def test_link_frames_are_eqs_13_and_15():
    """R_0i from the printed [A]_10 and [A]_{i,i-1}; joint i at L_{i-1} along e_{i-1,1}; the shoulder at X0
    (e0 components); the foot L4 along e41."""
    rng = np.random.default_rng(1)
    params = LegParameters.random(rng)
    wm = wright_model(params)
    model, data = wm.model, wm.model.createData()
    q = rng.uniform(-np.pi, np.pi, (20, 4))
    R0 = link_rotations(q)
    for qi, R in zip(q, R0):
        pin.framesForwardKinematics(model, data, np.r_[np.zeros(6), 1.0, qi])
        e0 = data.oMf[model.getFrameId("e0")]
        joint = params.X0.copy()
        for i in range(4):
            Mi = e0.actInv(data.oMf[model.getFrameId(f"link{i + 1}")])
            assert np.allclose(Mi.rotation, R[i], atol=1e-14)
            assert np.allclose(Mi.translation, joint, atol=1e-14)
            joint = joint + params.L[i] * R[i][:, 0]
        assert np.allclose(e0.actInv(data.oMf[wm.foot]).translation, joint, atol=1e-14)


def test_e0_and_vertical_convention():
    """e0 = body rotated by pi about x (e01 forward, e03 down); at zero Euler angles E = e0, and
    Pinocchio's gravity is +g along E3."""
    params = LegParameters.example()
    wm = wright_model(params)
    assert np.allclose(wm.R_body_e0, np.diag([1.0, -1.0, -1.0]), atol=1e-15)
    assert np.allclose(wm.model.gravity.linear, wm.R_body_e0 @ [0, 0, params.g])
    q_base, _, _ = base_state(wm, BaseMotion(euler=(0.4, 0.0, 0.0)))  # psi: yaw about E3 (vertical)
    R = pin.Quaternion(q_base[3:]).matrix()
    assert np.allclose(R[:, 2], [0, 0, 1])  # yaw keeps the body's z axis vertical


def test_inertial_parameters_come_from_the_arguments():
    params = LegParameters.random(np.random.default_rng(2))
    model = wright_model(params).model
    for i in range(4):
        Y = model.inertias[i + 2]
        assert Y.mass == pytest.approx(params.m[i], rel=1e-15)
        assert np.allclose(Y.lever, [params.xc[i], 0, 0], atol=1e-15)
        assert np.allclose(Y.inertia, np.diag(params.inertia[i]), atol=1e-15)
    assert wright_model(params).k == pytest.approx(params.k, rel=1e-15)


def test_override_changes_the_pinocchio_model():
    base = descriptions.load("wright")
    longer = descriptions.load("wright", {"L2": 0.55})
    j3 = base.model.getJointId("q3")
    assert base.model.jointPlacements[j3].translation[0] == pytest.approx(LegParameters.example().L[1])
    assert longer.model.jointPlacements[j3].translation[0] == pytest.approx(0.55)
    assert foot_spring_stiffness(descriptions.load("wright", {"k": 12.5}).urdf) == 12.5
    heavier = descriptions.load("wright", {"m3": 2.5})
    assert heavier.model.inertias[j3].mass == 2.5 and base.model.inertias[j3].mass == 1.2


def test_model_cache_returns_the_same_object_for_equal_parameters():
    a = wright_model(LegParameters.example())
    assert wright_model(LegParameters.example()) is a
    assert len(a.description.visual_model.geometryObjects) >= 6
