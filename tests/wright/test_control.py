"""Computed-torque control on the ABA plant with the body moving: the three models, measured.

Every claim is read off the closed-loop simulation (Pinocchio's ABA on the Xacro model is the plant):
the corrected model tracks the motor joints to integration accuracy, dropping d (the controller the
paper criticises) loses orders of magnitude, and the published equations do worse than the corrected.
"""

from __future__ import annotations

import numpy as np
import pytest

from stridyn.errors import InputError, UnknownOptionError
from stridyn.wright import BaseMotion, LegParameters
from stridyn.wright.control import KD_DEFAULT, KP_DEFAULT, MODELS, control_law, track
from stridyn.wright.simulation import _Aba
from stridyn.wright.trajectory import BodyTrajectory, Stride, joint_motion

PARAMS = LegParameters.example()
T_FINAL = 0.4  # long enough for a full swing phase to start and the body to pitch, roll and bob


@pytest.fixture(scope="module")
def setup():
    stride = Stride.nominal(PARAMS, period=0.8, duty=0.6)
    return joint_motion(PARAMS, stride), BodyTrajectory.gait(1.0, 1.25)  # realistic: 20 mm heave, 0.05 rad pitch


@pytest.fixture(scope="module")
def runs(setup):
    motion, body = setup
    return {m: track(PARAMS, motion, body, model=m, t_final=T_FINAL, samples=81) for m in MODELS}


def test_the_partial_linearisation_gives_the_commanded_motor_accelerations_on_the_plant(setup):
    motion, body = setup
    plant = _Aba(PARAMS)
    kp, kd = np.full(3, KP_DEFAULT), np.full(3, KD_DEFAULT)
    rng = np.random.default_rng(2)
    for t in (0.1, 0.55):
        q_r, qd_r, qdd_r = motion(t)
        q, qd = q_r + rng.normal(0, 0.02, 4), qd_r + rng.normal(0, 0.1, 4)
        b = body(t)
        tau = control_law(PARAMS, "corrected", q, qd, q_r, qd_r, qdd_r, b, np.zeros(3), kp, kd)
        v = qdd_r[:3] + kd * (qd_r[:3] - qd[:3]) + kp * (q_r[:3] - q[:3])
        assert np.allclose(plant.qdd(q, qd, b, tau, np.zeros(3))[:3], v, rtol=0, atol=1e-9 * np.abs(v).max())


def test_corrected_model_tracks_the_motor_joints_with_the_body_moving(runs, setup):
    r = runs["corrected"]
    assert r.max_error <= 1e-6
    assert np.ptp(r.q_ref[:, :3], axis=0).max() > 0.1  # the leg really moves ...
    motion, body = setup
    assert np.abs(body(0.2).omega).max() > 0.05 and np.abs(body(0.2).accel).max() > 0.2  # ... and so does the body
    assert r.error.shape == (81, 4) and r.tau.shape == (81, 3) and r.t[-1] == T_FINAL


def test_without_d_the_error_is_over_100_times_larger(runs):
    assert runs["no-disturbance"].max_error >= 100 * max(runs["corrected"].max_error, 1e-12)


def test_the_published_model_tracks_worse_than_the_corrected_one(runs):
    assert runs["published"].max_error > runs["corrected"].max_error
    assert runs["published"].max_error >= 10 * max(runs["corrected"].max_error, 1e-12)


def test_on_a_body_at_rest_the_no_disturbance_controller_is_exact(setup):
    motion, _ = setup
    a = track(PARAMS, motion, None, model="no-disturbance", t_final=0.1, samples=11)
    b = track(PARAMS, motion, None, model="corrected", t_final=0.1, samples=11)
    assert a.max_error <= 1e-6 and np.allclose(a.q, b.q, atol=1e-9)  # d = 0 at rest: the same controller


def test_track_bad_input(setup):
    motion, body = setup
    with pytest.raises(UnknownOptionError, match="'textbook'"):
        track(PARAMS, motion, body, model="textbook")
    with pytest.raises(InputError, match="inconsistent"):
        track(PARAMS, motion, BaseMotion(omega=(0.0, 0.3, 0.0)), t_final=0.01)
    with pytest.raises(InputError, match=r"inconsistent body motion at t=0 s"):
        track(PARAMS, motion, lambda t: BaseMotion(euler=(0.0, 0.1 * t, 0.0)), t_final=0.01)
    with pytest.raises(InputError, match="kp"):
        track(PARAMS, motion, body, kp=-1.0, t_final=0.01)
