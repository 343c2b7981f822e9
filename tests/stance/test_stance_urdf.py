"""A user's own URDF, loaded from its path: a three-legged robot whose legs are a continuous hip yaw, a
limited hip pitch and a prismatic (telescopic) shank. Inverse and forward displacement recover the
posture that produced the footholds, with the broken encoders on the continuous and prismatic joints."""

import numpy as np
import pinocchio as pin
import pytest

import stridyn
from stridyn.stance.sampling import random_stance
from stance_robots import TELE_FEET, joint_values, tele_reference, tele_urdf


@pytest.fixture(scope="module")
def robot(tmp_path_factory):
    path = tmp_path_factory.mktemp("urdf") / "tele.urdf"
    path.write_text(tele_urdf())
    return str(path)


@pytest.mark.parametrize("broken", [("yaw1", "slide2"), ("slide1", "slide2", "pitch3"), ("yaw1", "yaw2", "yaw3")])
def test_continuous_and_prismatic_legs(robot, broken):
    model = stridyn.load(robot).model
    rng = np.random.default_rng(len(broken))
    q, feet = random_stance(robot, TELE_FEET, rng, reference=tele_reference(model))
    stance = stridyn.Stance(robot, feet, reference=tele_reference(model))
    assert [leg.revolute.tolist() for leg in stance.legs] == [[True, True, False]] * 3
    truth = joint_values(model, q, stance.joints)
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
