"""Design: required torques against Pinocchio's RNEA with the body moving; envelopes; the optimiser."""

from __future__ import annotations

import numpy as np
import pytest

from stridyn.errors import InputError, UnknownOptionError
from stridyn.wright import BaseMotion, LegParameters
from stridyn.wright.design import (envelope_of, optimise, pinocchio_torques, reach_margin, required_torques,
                                   torque_envelope, with_design)
from stridyn.wright.trajectory import BodyTrajectory, Stride, joint_motion

PARAMS = LegParameters.example()


def _rel(a, b):
    return np.abs(a - b).max() / np.abs(b).max()


def test_required_torques_equal_rnea_with_a_different_body_motion_per_row():
    rng = np.random.default_rng(7)
    n = 12
    q, qd, qdd = rng.uniform(-2, 2, (n, 4)), rng.normal(0, 2, (n, 4)), rng.normal(0, 5, (n, 4))
    bases = [BaseMotion.random(rng) for _ in range(n)]
    F = rng.normal(0, 30, (n, 3))
    assert _rel(required_torques(PARAMS, q, qd, qdd, base=bases, ground_force=F),
                pinocchio_torques(PARAMS, q, qd, qdd, base=bases, ground_force=F)) <= 1e-9


def test_required_torques_equal_rnea_along_a_stride_on_a_walking_body():
    s = Stride.nominal(PARAMS)
    t = np.linspace(0, 1, 24, endpoint=False)
    q, qd, qdd = joint_motion(PARAMS, s).sample(t)
    body = BodyTrajectory.gait(2.0, 1.0).sample(t)
    tau = required_torques(PARAMS, q, qd, qdd, base=body)
    ref = pinocchio_torques(PARAMS, q, qd, qdd, base=body)
    assert _rel(tau, ref) <= 1e-9
    # one shared BaseMotion (a single eom call) and a batch shape (2, 12, 4) agree too
    b = BaseMotion.random(np.random.default_rng(1))
    assert _rel(required_torques(PARAMS, q, qd, qdd, base=b), pinocchio_torques(PARAMS, q, qd, qdd, base=b)) <= 1e-9
    shaped = required_torques(PARAMS, q.reshape(2, 12, 4), qd.reshape(2, 12, 4), qdd.reshape(2, 12, 4),
                              base=body.__class__(*(np.reshape(getattr(body, f), (2, 12, -1)) if f != "t" else body.t
                                                    for f in ("t", "position", "euler", "omega", "alpha", "accel"))))
    assert np.allclose(shaped.reshape(-1, 4), tau, rtol=0, atol=1e-12 * np.abs(tau).max())


def test_body_motion_changes_the_torques():
    s = Stride.nominal(PARAMS)
    still = torque_envelope(PARAMS, s, None)
    moving = torque_envelope(PARAMS, s, BodyTrajectory.gait(1.0, 1.0))
    assert np.abs(moving.peak[:3] - still.peak[:3]).max() > 1e-3 * still.peak[:3].max()


def test_envelope_is_peak_rms_and_positive_work_of_the_pinocchio_torques():
    s, body = Stride.nominal(PARAMS), BodyTrajectory.gait(1.0, 1.0)
    env = torque_envelope(PARAMS, s, body, samples=32)
    q, qd, qdd = joint_motion(PARAMS, s).sample(env.t)
    ref = pinocchio_torques(PARAMS, q, qd, qdd, base=body.sample(env.t))
    assert np.allclose(env.peak, np.abs(ref).max(0), rtol=1e-9)
    assert np.allclose(env.rms, np.sqrt((ref**2).mean(0)), rtol=1e-9)
    work = sum(max(ref[k, j] * qd[k, j], 0.0) for k in range(32) for j in range(3)) * (1.0 / 32)
    assert np.isclose(env.energy, work, rtol=1e-9)
    assert envelope_of(env.t, env.tau, qd).objective("peak") == env.peak[:3].max()


def test_with_design_keeps_a_physical_box_and_changes_only_what_is_asked():
    p = with_design(PARAMS, L2=0.5, m3=2.0)
    assert p.L[1] == 0.5 and p.m[2] == 2.0 and np.array_equal(p.L[[0, 2, 3]], PARAMS.L[[0, 2, 3]])
    assert np.allclose(p.inertia[[0, 3]], PARAMS.inertia[[0, 3]])
    assert np.isclose(p.inertia[1, 0], PARAMS.inertia[1, 0])  # axial moment: same cross-section and mass
    assert p.inertia[1, 1] > PARAMS.inertia[1, 1]  # longer link: larger transverse moment
    assert np.allclose(p.inertia[2], PARAMS.inertia[2] * 2.0 / PARAMS.m[2])
    assert np.allclose(with_design(PARAMS).inertia, PARAMS.inertia, rtol=1e-12)  # the box reproduces the inertia


def test_optimum_is_feasible_and_lowers_the_peak_checked_on_pinocchio():
    s, body = Stride.nominal(PARAMS), BodyTrajectory.gait(1.0, 1.0)
    res = optimise(PARAMS, s, body, variables=("L2", "L3", "xc2", "xc3"), samples=32, maxiter=80)
    # feasible: a valid leg, the stride reachable on the kept branch with the margin, within the bounds
    m = joint_motion(res.params, s)
    t = np.arange(32) / 32
    assert reach_margin(res.params, s, m.branch, t).min() >= 0.02 - 1e-9
    assert np.all(res.x >= 0.6 * res.x0 - 1e-12) and np.all(res.x <= 1.4 * res.x0 + 1e-12)
    # lower objective, recomputed here from Pinocchio's RNEA for both legs
    def pin_peak(p):
        mm = joint_motion(p, s)
        q, qd, qdd = mm.sample(t)
        return np.abs(pinocchio_torques(p, q, qd, qdd, base=body.sample(t))[:, :3]).max()
    before, after = pin_peak(PARAMS), pin_peak(res.params)
    assert after < before
    assert np.isclose(before, res.f0_pinocchio, rtol=1e-9) and np.isclose(after, res.f_pinocchio, rtol=1e-9)


def test_energy_objective_is_lowered_too():
    s = Stride.nominal(PARAMS)
    res = optimise(PARAMS, s, None, variables=("m2", "m3"), objective="energy", samples=24, maxiter=40)
    assert res.f_pinocchio < res.f0_pinocchio and np.all(res.x <= res.x0 + 1e-12)  # lighter links, less work


@pytest.mark.parametrize("kwargs, error, fragment", [
    (dict(objective="speed"), UnknownOptionError, "'speed'"),
    (dict(variables=("L9",)), UnknownOptionError, "'L9'"),
    (dict(variables=("L2",), bounds={"L2": (0.5, 0.3)}), InputError, "(0.5, 0.3)"),
])
def test_optimise_bad_input(kwargs, error, fragment):
    with pytest.raises(error) as info:
        optimise(PARAMS, Stride.nominal(PARAMS), **kwargs)
    assert fragment in str(info.value)


def test_required_torques_bad_input():
    with pytest.raises(InputError, match=r"\(3,\)"):
        required_torques(PARAMS, np.zeros(4), np.zeros(4), np.zeros(3))
    with pytest.raises(InputError, match="base"):
        required_torques(PARAMS, np.zeros(4), np.zeros(4), np.zeros(4), base="moving")
