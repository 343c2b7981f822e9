"""``stridyn stance``: from a pose with broken encoders, the printed solutions are the API's and one of
them is the given pose; from readings, the same solutions as ``Stance.forward_displacement``, and
without solutions the API's reason."""

import re

import numpy as np
import pinocchio as pin

import stridyn
from stridyn.cli import main
from stridyn.stance.sampling import random_stance
from stance_robots import FEET, description


def test_pose_with_broken_encoders_finds_the_pose(capsys, tmp_path):
    html = tmp_path / "s.html"
    argv = ["stance", "solo12", "--pose", "0.05,0,0.25,0.05,-0.1,0.3", "--foot", "FL_FOOT", "--foot", "FR_FOOT",
            "--foot", "HL_FOOT", "--foot", "HR_FOOT", "--broken", "FL_KFE", "--broken", "HR_HAA", "--html", str(html)]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert out.count("<- the given pose") == 1 and "unsensed: FL_KFE, HR_HAA" in out
    assert html.is_file() and "<html" in html.read_text()[:2000].lower()
    # the same readings through the API
    pose = pin.SE3(pin.rpy.rpyToMatrix(0.05, -0.1, 0.3), np.array([0.05, 0.0, 0.25]))
    probe = stridyn.Stance("solo12", {f: np.zeros(3) for f in ("FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT")})
    model, data = probe.model, probe.model.createData()
    pin.framesForwardKinematics(model, data, probe.configuration(pose, {}))
    stance = stridyn.Stance("solo12", {leg.foot: data.oMf[leg.frame_id].translation.copy() for leg in probe.legs})
    readings = {n: v for n, v in stance.inverse_displacement(pose).angles.items() if n not in ("FL_KFE", "HR_HAA")}
    res = stance.forward_displacement(readings)
    assert f"{len(res.solutions)} solution" in out
    printed = [float(x) for x in re.findall(r"FL_KFE=([+-]\d+\.\d+)", out)]
    assert any(abs(v - s.angles["FL_KFE"]) < 1e-6 for s in res.solutions for v in printed)


def test_sensed_readings_on_strider(capsys):
    feet = {"leg1_foot": [1.0, 0.0, 0.0], "leg2_foot": [-0.5, 0.85, 0.0], "leg3_foot": [-0.5, -0.85, 0.0]}
    stance = stridyn.Stance("strider", feet)
    pose = pin.SE3(np.eye(3), np.array([0.0, 0.0, 1.4]))
    angles = stance.inverse_displacement(pose).angles
    sensed = {n: v for n, v in angles.items() if n not in ("leg1_J2", "leg2_J3", "leg3_J4")}
    argv = ["stance", "strider", *[f"--foot={k}={','.join(map(str, v))}" for k, v in feet.items()],
            *[f"--sensed={k}={v!r}" for k, v in sensed.items()]]
    assert main(argv) == 0
    out = capsys.readouterr().out
    n = len(stance.forward_displacement(sensed).solutions)
    assert f"{n} solution" in out and len(re.findall(r"^  \d+\. position", out, re.M)) == n


def test_empty_result_prints_the_reason(capsys):
    q, feet = random_stance(description("solo12"), FEET["solo12"], np.random.default_rng(0))
    stance = stridyn.Stance(description("solo12"), feet)
    model = stance.model
    sensed = {n: float(q[model.joints[model.getJointId(n)].idx_q]) for n in stance.joints
              if n not in ("FL_KFE", "HR_HAA")}
    sensed["FR_KFE"] += 0.3
    argv = ["stance", "solo12", *[f"--foot={k}={','.join(map(repr, v.tolist()))}" for k, v in feet.items()],
            *[f"--sensed={k}={v!r}" for k, v in sensed.items()]]
    assert main(argv) == 0
    out = capsys.readouterr().out
    reason = stance.forward_displacement(sensed).reason
    assert reason.startswith("the sensed angles are inconsistent by") and "0 solutions (" in out and reason in out


def test_stability_criteria_option(capsys):
    feet = {"leg1_foot": [1.0, 0.0, 0.0], "leg2_foot": [-0.5, 0.85, 0.0], "leg3_foot": [-0.5, -0.85, 0.0]}
    paper = ("height", "body", "com")
    stance = stridyn.Stance("strider", feet, stability=paper)
    angles = stance.inverse_displacement(pin.SE3(np.eye(3), np.array([0.0, 0.0, 1.4]))).angles
    sensed = {n: v for n, v in angles.items() if n not in ("leg1_J2", "leg2_J3", "leg3_J4")}
    argv = ["stance", "strider", *[f"--foot={k}={','.join(map(str, v))}" for k, v in feet.items()],
            *[f"--sensed={k}={v!r}" for k, v in sensed.items()], "--stability", ",".join(paper)]
    assert main(argv) == 0
    out = capsys.readouterr().out
    sols = stance.forward_displacement(sensed).solutions
    below = [s for s in sols if s.support.body_height <= 0]
    assert below and all(not s.stable for s in below)     # these poses have the body under the ground
    assert out.count(" unstable (") == sum(not s.stable for s in sols)
    assert all(s.support.reason in out for s in sols if not s.stable)


def test_a_nearly_upside_down_body_is_unstable_by_default(capsys):
    """The full verdict is the default: solo12 rolled by 3 rad is not "stable" because its CoM happens to
    project inside the feet; ``--stability com`` is the CoM-only test, and it agrees with the API's."""
    feet = ["--foot", "FL_FOOT", "--foot", "FR_FOOT", "--foot", "HL_FOOT", "--foot", "HR_FOOT"]
    argv = ["stance", "solo12", "--pose", "0.05,0,0.25,3,-0.1,0.3", *feet, "--broken", "FL_KFE"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "<- the given pose" in out
    assert " unstable (" in out and "upright" in out, out
    assert main([*argv, "--stability", "com"]) == 0
    com_only = capsys.readouterr().out
    pose = pin.SE3(pin.rpy.rpyToMatrix(3.0, -0.1, 0.3), np.array([0.05, 0.0, 0.25]))
    probe = stridyn.Stance("solo12", {f: np.zeros(3) for f in ("FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT")})
    model, data = probe.model, probe.model.createData()
    q = probe.configuration(pose, {})
    pin.framesForwardKinematics(model, data, q)
    footholds = {leg.foot: data.oMf[leg.frame_id].translation.copy() for leg in probe.legs}
    full, com = (stridyn.Stance("solo12", footholds, stability=s).support(q) for s in ("full", "com"))
    assert not full.stable and "upright" in full.reason
    assert (" stable (" in com_only) == com.stable
