"""The STriDER Xacro model: URDF validity, Pinocchio vs yourdfpy, DH chain vs URDF, overrides."""

import math

import numpy as np
import pinocchio as pin
import pytest

from stridyn.strider import Strider, StriderGeometry


@pytest.fixture(scope="module")
def robot():
    return Strider()


def _dh(a, alpha, d, theta):
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1]])


def _table2_foot(g, leg, th):
    """Plain matrix product of the corrected Table 2 (alpha_2 = 90 deg) after Rz(phi) Tx(L0)."""
    phi = (0.0, 2 * math.pi / 3, 4 * math.pi / 3)[leg - 1]
    H = _dh(g.L0, 0.0, 0.0, phi)  # Rz(phi) Tx(L0) is a DH row with a = L0
    H = H @ _dh(g.L1, math.pi / 2, 0.0, g.theta1 + math.pi / 2)
    H = H @ _dh(0.0, math.pi / 2, g.L2, th[0] - math.pi / 2)
    H = H @ _dh(g.L3, 0.0, 0.0, th[1]) @ _dh(g.L4, 0.0, 0.0, th[2])
    return H[:3, 3]


def _random_q(model, rng):
    q = pin.neutral(model)
    q[:3] = rng.normal(size=3)
    quat = rng.normal(size=4)
    q[3:7] = quat / np.linalg.norm(quat)
    q[7:] = rng.uniform(-np.pi, np.pi, model.nq - 7)
    return q


def test_dimensions_and_joint_names(robot):
    m = robot.model
    assert (m.nq, m.nv) == (16, 15)
    assert list(m.names) == ["universe", "root_joint"] + [f"leg{i}_J{j}" for i in (1, 2, 3) for j in (2, 3, 4)]
    for leg in (1, 2, 3):
        assert m.existFrame(f"leg{leg}_foot") and m.existFrame(f"leg{leg}_J1")
    assert abs(sum(i.mass for i in m.inertias) - 6.7) < 1e-12


def test_urdf_validates_and_yourdfpy_agrees_on_every_link(robot):
    y = robot.description.yourdfpy()
    assert y.validate()
    m, data = robot.model, robot.model.createData()
    names = [j for j in y.actuated_joint_names]
    rng = np.random.default_rng(0)
    links = [f.name for f in m.frames if f.type == pin.FrameType.BODY]
    assert len(links) == len(y.link_map) == 1 + 3 * 6
    for _ in range(100):
        q = _random_q(m, rng)
        pin.framesForwardKinematics(m, data, q)
        base = data.oMf[robot.body_frame_id].homogeneous
        cfg = [q[m.joints[m.getJointId(n)].idx_q] for n in names]
        y.update_cfg(cfg)
        for link in links:
            want = base @ y.get_transform(link, "body")
            got = data.oMf[m.getFrameId(link)].homogeneous
            assert np.abs(got - want).max() <= 1e-12, link


def test_table2_chain_matches_urdf_feet(robot):
    rng = np.random.default_rng(1)
    m, data = robot.model, robot.model.createData()
    for _ in range(50):
        th = rng.uniform(-np.pi, np.pi, (3, 3))
        q = robot.q_from(robot.pose_from(pin.neutral(m)), th)
        pin.framesForwardKinematics(m, data, q)
        for leg in (1, 2, 3):
            got = data.oMf[robot.foot_frame_ids[leg - 1]].translation
            assert np.abs(got - _table2_foot(robot.geometry, leg, th[leg - 1])).max() <= 1e-12


def test_override_changes_model():
    long = Strider(L1=0.02, L2=0.12, L3=0.6, theta1=0.3, m_shank=1.0)
    assert long.geometry == StriderGeometry(L1=0.02, L2=0.12, L3=0.6, theta1=0.3)
    m = long.model
    joint = m.joints[m.getJointId("leg2_J4")]
    assert abs(m.jointPlacements[joint.id].translation[0] - 0.6) < 1e-15
    assert abs(sum(i.mass for i in m.inertias) - (2.5 + 3 * (0.2 + 0.5 + 1.0))) < 1e-12
    data = m.createData()
    th = np.random.default_rng(2).uniform(-np.pi, np.pi, (3, 3))
    q = long.q_from(long.pose_from(pin.neutral(m)), th)
    pin.framesForwardKinematics(m, data, q)
    for leg in (1, 2, 3):
        np.testing.assert_allclose(data.oMf[long.foot_frame_ids[leg - 1]].translation,
                                   _table2_foot(long.geometry, leg, th[leg - 1]), atol=1e-12)


def test_q_roundtrip(robot):
    rng = np.random.default_rng(3)
    q = _random_q(robot.model, rng)
    q2 = robot.q_from(robot.pose_from(q), robot.angles_from(q))
    assert np.abs(robot.feet_world(q) - robot.feet_world(q2)).max() < 1e-14
