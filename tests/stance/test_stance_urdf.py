"""A user's own URDF, loaded from its path: a three-legged robot whose legs are a continuous hip yaw, a
limited hip pitch and a prismatic (telescopic) shank. Inverse and forward displacement recover the
posture that produced the footholds, with the broken encoders on the continuous and prismatic joints."""

import numpy as np
import pinocchio as pin
import pytest

import stridyn
from stridyn.stance.sampling import random_stance

INERTIAL = '<inertial><mass value="{m}"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>'


def _urdf() -> str:
    legs = []
    for i, a in enumerate((0.0, 2 * np.pi / 3, 4 * np.pi / 3), start=1):
        legs.append(f"""
  <joint name="yaw{i}" type="continuous"><parent link="body"/><child link="hip{i}"/>
    <origin xyz="{0.3 * np.cos(a):.6f} {0.3 * np.sin(a):.6f} 0" rpy="0 0 {a:.6f}"/><axis xyz="0 0 1"/></joint>
  <link name="hip{i}">{INERTIAL.format(m=0.2)}</link>
  <joint name="pitch{i}" type="revolute"><parent link="hip{i}"/><child link="thigh{i}"/>
    <origin xyz="0.05 0 0"/><axis xyz="0 1 0"/><limit lower="-1.4" upper="1.4" effort="1" velocity="1"/></joint>
  <link name="thigh{i}">{INERTIAL.format(m=0.3)}</link>
  <joint name="slide{i}" type="prismatic"><parent link="thigh{i}"/><child link="shank{i}"/>
    <origin xyz="0.1 0 0"/><axis xyz="1 0 0"/><limit lower="0.2" upper="1.0" effort="1" velocity="1"/></joint>
  <link name="shank{i}">{INERTIAL.format(m=0.1)}</link>
  <joint name="foot{i}_fixed" type="fixed"><parent link="shank{i}"/><child link="foot{i}"/>
    <origin xyz="0.05 0 0"/></joint>
  <link name="foot{i}"/>""")
    return f'<robot name="tele">\n  <link name="body">{INERTIAL.format(m=2.0)}</link>{"".join(legs)}\n</robot>\n'


FEET = ("foot1", "foot2", "foot3")


@pytest.fixture(scope="module")
def robot(tmp_path_factory):
    path = tmp_path_factory.mktemp("urdf") / "tele.urdf"
    path.write_text(_urdf())
    return str(path)


def _reference(model):
    q = pin.neutral(model)
    for i in (1, 2, 3):
        q[model.joints[model.getJointId(f"pitch{i}")].idx_q] = 0.9
        q[model.joints[model.getJointId(f"slide{i}")].idx_q] = 0.6
    return q


def _joint_values(model, q, names):
    out = {}
    for n in names:
        j = model.joints[model.getJointId(n)]
        out[n] = float(np.arctan2(q[j.idx_q + 1], q[j.idx_q]) if j.nq == 2 else q[j.idx_q])
    return out


@pytest.mark.parametrize("broken", [("yaw1", "slide2"), ("slide1", "slide2", "pitch3"), ("yaw1", "yaw2", "yaw3")])
def test_continuous_and_prismatic_legs(robot, broken):
    model = stridyn.load(robot).model
    rng = np.random.default_rng(len(broken))
    q, feet = random_stance(robot, FEET, rng, reference=_reference(model))
    stance = stridyn.Stance(robot, feet, reference=_reference(model))
    assert [leg.revolute.tolist() for leg in stance.legs] == [[True, True, False]] * 3
    truth = _joint_values(model, q, stance.joints)
    R = pin.Quaternion(q[3:7]).toRotationMatrix()
    inv = stance.inverse_displacement((R, q[:3]))
    assert max(abs(np.angle(np.exp(1j * (inv.angles[n] - v)))) for n, v in truth.items()) < 1e-9
    res = stance.forward_displacement({n: v for n, v in truth.items() if n not in broken})
    hits = [s for s in res.solutions if np.linalg.norm(s.pose.translation - q[:3]) < 1e-8
            and np.abs(s.pose.rotation - R).max() < 1e-8]
    assert len(hits) == 1
    data = model.createData()
    for s in res.solutions:
        assert np.linalg.norm(s.q[3:7]) == pytest.approx(1.0, abs=1e-12)
        pin.framesForwardKinematics(model, data, s.q)
        for leg, foothold in zip(stance.legs, stance.footholds):
            assert np.linalg.norm(data.oMf[leg.frame_id].translation - foothold) <= 1e-10
        for n in broken:
            if n.startswith("slide"):
                assert 0.2 - 1e-9 <= s.angles[n] <= 1.0 + 1e-9        # prismatic within its limits
            if n.startswith("yaw"):
                j = model.joints[model.getJointId(n)]
                assert np.hypot(*s.q[j.idx_q: j.idx_q + 2]) == pytest.approx(1.0, abs=1e-12)
