"""An empty forward displacement says why (``ForwardResult.reason``): inconsistent sensed angles are told
apart from footholds out of reach, each checked independently (a known configuration reaching the
footholds; scipy's least squares on the Pinocchio contacts failing to), and the reported distances
match the least-squares pose the solver returns when asked for it."""

import re

import numpy as np
import pinocchio as pin
import pytest
from scipy.optimize import least_squares

import stridyn
from stridyn.stance.sampling import random_stance
from stance_robots import FEET, TELE_FEET, description, joint_values, tele_reference, tele_urdf

BROKEN = ("FL_KFE", "HR_HAA")


def _readings(stance, q):
    model = stance.model
    return {n: float(q[model.joints[model.getJointId(n)].idx_q]) for n in stance.joints if n not in BROKEN}


@pytest.fixture(scope="module")
def solo():
    q, feet = random_stance(description("solo12"), FEET["solo12"], np.random.default_rng(0))
    return q, feet, stridyn.Stance(description("solo12"), feet)


def test_solutions_have_no_reason(solo):
    q, _, stance = solo
    res = stance.forward_displacement(_readings(stance, q))
    assert len(res.solutions) == 1 and res.reason is None


def test_inconsistent_readings_say_by_how_much(solo):
    q, _, stance = solo
    sensed = _readings(stance, q)
    sensed["FR_KFE"] += 0.3                                  # one wrong encoder, the sensing redundant
    res = stance.forward_displacement(sensed)
    assert res.solutions == []
    m = re.match(r"the sensed angles are inconsistent by ([0-9.e+-]+) m: the footholds are reachable", res.reason)
    assert m, res.reason
    assert stance.residual(q) < 1e-12                        # the true configuration does reach them
    tol = float(re.search(r"residual_tol=([0-9.e+-]+)", res.reason).group(1))
    ls = stance.forward_displacement(sensed, residual_tol=tol)   # the hint gives the least-squares pose
    assert len(ls.solutions) >= 1 and ls.reason is None
    assert float(m.group(1)) == pytest.approx(min(s.residual for s in ls.solutions), rel=1e-3)


def test_footholds_out_of_reach_name_the_foot(solo):
    q, feet, _ = solo
    centre = np.mean(list(feet.values()), axis=0)
    wide = {k: centre + (v - centre) * [2.0, 2.0, 1.0] for k, v in feet.items()}   # within pairwise reach
    stance = stridyn.Stance(description("solo12"), wide)
    res = stance.forward_displacement(_readings(stance, q))
    m = re.match(r"footholds out of reach: .* foot '(\w+)' stays ([0-9.e+-]+) m from its foothold", res.reason)
    assert res.solutions == [] and m, res.reason
    # independent: scipy's least squares over every joint on the Pinocchio contacts, from several starts
    model, rng = stance.model, np.random.default_rng(1)
    best = None
    for _ in range(6):
        q0 = pin.integrate(model, q, rng.normal(scale=0.5, size=model.nv))
        fit = least_squares(lambda dv: stance.contacts.errors(pin.integrate(model, q0, dv)).ravel(),
                            np.zeros(model.nv), method="trf")
        if best is None or fit.cost < best.cost:
            best = fit
    miss = np.linalg.norm(best.fun.reshape(-1, 3), axis=1)
    assert miss.max() > 1e-3                                  # scipy cannot reach them either
    assert m.group(1) == stance.legs[int(np.argmax(miss))].foot
    assert float(m.group(2)) == pytest.approx(miss.max(), rel=1e-3)


def test_rejected_candidate_gives_its_residual(solo):
    q, _, stance = solo
    res = stance.forward_displacement(_readings(stance, q), residual_tol=1e-18)
    m = re.search(r"best rejected candidate misses the footholds by ([0-9.e+-]+) m", res.reason)
    assert res.solutions == [] and m, res.reason
    assert 1e-18 < float(m.group(1)) < 1e-12


def test_joints_outside_their_limits_are_named(tmp_path):
    path = tmp_path / "tele.urdf"
    path.write_text(tele_urdf())
    model = stridyn.load(str(path)).model
    ref = tele_reference(model)
    long = ref.copy()
    for i in (1, 2, 3):        # telescopic shanks beyond their 1.0 m upper limit
        long[model.joints[model.getJointId(f"slide{i}")].idx_q] = 1.3
    q, feet = random_stance(str(path), TELE_FEET, np.random.default_rng(1), reference=long, joint_spread=0.1)
    stance = stridyn.Stance(str(path), feet, reference=ref)
    truth = joint_values(model, q, stance.joints)
    res = stance.forward_displacement({n: v for n, v in truth.items() if not n.startswith("slide")})
    m = re.search(r"outside its limits: the nearest has (slide\d) \(solved for\) = ([0-9.]+) outside \[0.2, 1\]",
                  res.reason)
    assert res.solutions == [] and m, res.reason
    # the candidate is the configuration the footholds came from: its longest shank is named
    assert m.group(1) == max(("slide1", "slide2", "slide3"), key=truth.get)
    assert float(m.group(2)) == pytest.approx(truth[m.group(1)], abs=1e-3)


def test_a_multistart_stopped_short_is_not_blamed_on_the_readings(solo, monkeypatch):
    """Exact readings whose starts all stop early (the solver cut to one iteration): the refinement of the
    best ends closes the contacts, so the reason asks for more starts instead of calling the readings
    inconsistent."""
    from stridyn.stance import newton

    q, _, stance = solo
    solve = newton.solve
    monkeypatch.setattr(newton, "solve", lambda *a, stall=True, max_iter=60, **kw:
                        solve(*a, stall=stall, max_iter=1 if stall else max_iter, **kw))
    res = stance.forward_displacement(_readings(stance, q))
    assert res.solutions == [] and res.reason.startswith("no solution from the 97 starts"), res.reason
    assert float(re.search(r"closes the contacts to ([0-9.e+-]+) m", res.reason).group(1)) <= 1e-9


def test_the_default_verdict_is_the_full_one_and_an_upside_down_body_is_not_stable():
    """issue 22: a body turned over (roll π) with its centre of mass above the feet passes the CoM-only
    test but not the default (full) verdict; the tilt is the angle between the body's z axis (from
    Pinocchio's quaternion) and the ground normal."""
    import stridyn
    from stridyn.stance.sampling import random_stance
    from stridyn.stance.support import FULL

    robot = stridyn.load("solo12")
    feet_names = ("FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT")
    q, feet = random_stance(robot, feet_names, np.random.default_rng(0))
    full, com_only = stridyn.Stance(robot, feet), stridyn.Stance(robot, feet, stability="com")
    assert full.stability == FULL and "upright" in FULL and com_only.stability == ("com",)
    flipped = q.copy()
    R = pin.Quaternion(q[3:7] / np.linalg.norm(q[3:7])).toRotationMatrix() @ pin.rpy.rpyToMatrix(np.pi, 0.0, 0.0)
    flipped[3:7] = pin.Quaternion(R).coeffs()
    up, down = full.support(q), full.support(flipped)
    tilt = np.arccos(np.clip(R[:, 2] @ full.ground[1], -1.0, 1.0))
    assert down.body_tilt == pytest.approx(tilt, abs=1e-12) and tilt > np.pi / 2
    assert not down.stable and "not upright" in down.reason
    assert "not upright" not in com_only.support(flipped).reason            # the CoM test alone does not look
    assert up.body_tilt < np.pi / 2 and ("not upright" not in up.reason)
