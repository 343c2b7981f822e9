"""Body trajectories and strides: every derivative checked against finite differences and the FK.

The body's omega/alpha/acceleration are compared with finite differences of the Euler-angle matrix of
eq 11 (``equations.body_orientation``) and of the position; the stride's q̇, q̈ with finite differences
of q and with the foot Jacobian; its q with the forward kinematics (eq 42).
"""

from __future__ import annotations

import numpy as np
import pytest

from stridyn.errors import InputError, UnreachableError
from stridyn.wright import LegParameters, foot_jacobian, foot_position, inverse_kinematics_all
from stridyn.wright.equations import body_orientation
from stridyn.wright.params import BaseMotion
from stridyn.wright.trajectory import (BodyTrajectory, Channel, Harmonic, Sampled, Stride, check_base_motion,
                                       foot_bias_acceleration, joint_motion)

PARAMS = LegParameters.example()


def _skew_inv(W):
    return np.array([W[2, 1], W[0, 2], W[1, 0]])


@pytest.mark.parametrize("body", [
    BodyTrajectory.gait(1.5, 1.3),
    BodyTrajectory(heave=Harmonic(0.03, 2.0), pitch=[Harmonic(0.2, 1.0), Harmonic(0.05, 3.0, 1.0)],
                   roll=Harmonic(0.3, 0.7, 0.2, 0.1), yaw=Harmonic(0.8, 0.5), surge=Harmonic(0.05, 1.1),
                   sway=Harmonic(0.02, 0.9, 0.4)),
])
def test_body_motion_fields_are_each_others_derivatives(body):
    h = 1e-5
    for t in np.linspace(0.0, 2.0, 7):
        m = body(t)
        A, Ap, Am = (body_orientation(body(x).euler) for x in (t, t + h, t - h))
        omega_fd = _skew_inv(-((Ap - Am) / (2 * h)) @ A.T)  # dA/dt = -[omega] A (A maps E to e0)
        assert np.allclose(m.omega, omega_fd, rtol=0, atol=1e-8 * (1 + np.abs(m.omega).max()))
        alpha_fd = (body(t + h).omega - body(t - h).omega) / (2 * h)
        assert np.allclose(m.alpha, alpha_fd, rtol=0, atol=1e-7 * (1 + np.abs(m.alpha).max()))
        pos = [body.sample(x).position[0] for x in (t - h, t, t + h)]
        accel_fd = A @ ((pos[2] - 2 * pos[1] + pos[0]) / h**2)
        assert np.allclose(m.accel, accel_fd, rtol=0, atol=1e-4 * (1 + np.abs(m.accel).max()))
    check_base_motion(body, np.linspace(0, 2, 5))  # and the public check agrees


def test_sampled_channel_interpolates_and_is_consistent():
    t = np.linspace(0.0, 1.0, 41)
    values = 0.1 * np.sin(2 * np.pi * t)
    ch = Sampled(t, values, periodic=True)
    v, r, a = ch(t)
    assert np.allclose(v, values, atol=1e-15)
    assert np.allclose(r, 0.2 * np.pi * np.cos(2 * np.pi * t), atol=2e-4)  # a spline of the sine
    assert np.allclose(ch(t + 1.0)[0], v, atol=1e-15)  # periodic
    body = BodyTrajectory(pitch=ch)
    check_base_motion(body, np.linspace(0.05, 0.95, 9))
    with pytest.raises(InputError, match="outside"):
        Sampled(t, values)(1.5)


def test_inconsistent_channel_and_body_motion_are_refused():
    with pytest.raises(InputError, match=r"inconsistent body trajectory: heave rate .* at t="):
        Channel(np.sin, lambda t: 2 * np.cos(t), lambda t: -np.sin(t), name="heave")
    Channel(np.sin, np.cos, lambda t: -np.sin(t), name="heave")  # the consistent one passes
    spinning = lambda t: BaseMotion(euler=(0.0, 0.0, 0.0), omega=(0.0, 0.0, 1.0))  # noqa: E731 - yaws, angles fixed
    with pytest.raises(InputError, match=r"inconsistent body motion at t=0 s: omega"):
        check_base_motion(spinning, [0.0, 0.5])
    jerky = lambda t: BaseMotion(euler=(0.0, 0.0, t), omega=(1.0, 0.0, 0.0), alpha=(1.0, 0.0, 0.0))  # noqa: E731
    with pytest.raises(InputError, match="alpha"):
        check_base_motion(jerky, [0.3])


def test_stride_foot_path_is_c2_and_stance_is_at_constant_speed():
    s = Stride.nominal(PARAMS, period=0.8, duty=0.65, length=0.2, lift=0.05, foot_swing=0.1)
    eps = 1e-9
    for tb in (0.0, 0.65 * 0.8, 0.8):  # stance -> swing -> stance
        before, after = s.foot(tb - eps), s.foot(tb + eps)
        for b, a in zip(before, after):
            assert np.allclose(b, a, atol=1e-5)
    t = np.linspace(0.01, 0.5, 20)
    X, Xd, Xdd, phi, _, _ = s.foot(t)
    assert np.allclose(Xd, Xd[0]) and np.allclose(Xdd, 0) and np.allclose(phi, s.foot_angle)
    assert np.isclose(Xd[0, 0], -0.2 / (0.65 * 0.8))
    X, Xd, Xdd, phi, phid, phidd = s.foot(np.linspace(0, 0.8, 4001))
    h = 0.8 / 4000
    assert np.abs(np.gradient(X, h, axis=0) - Xd)[1:-1].max() < 1e-4
    assert np.abs(np.gradient(Xd, h, axis=0) - Xdd)[1:-1].max() < 1e-2 * np.abs(Xdd).max()
    assert np.isclose(-X[:, 2].min() + s.center[2], 0.05)  # lifted by `lift`, upwards (-e03)


def test_foot_bias_acceleration_equals_the_jacobian_rate_times_qd():
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, qd = rng.uniform(-2, 2, 4), rng.normal(0, 2, 4)
        h = 1e-6
        Jdot = (foot_jacobian(PARAMS, q + h * qd) - foot_jacobian(PARAMS, q - h * qd)) / (2 * h)
        assert np.allclose(foot_bias_acceleration(PARAMS, q, qd), Jdot @ qd, atol=1e-6)


def test_joint_motion_follows_the_stride_with_consistent_rates():
    s = Stride.nominal(PARAMS, foot_swing=0.15)
    m = joint_motion(PARAMS, s)
    t = np.linspace(0.0, s.period, 2001)
    q, qd, qdd = m.sample(t)
    X, Xd, Xdd, phi, phid, _ = s.foot(t)
    assert np.abs(foot_position(PARAMS, q) - X).max() < 1e-12
    assert np.allclose(q[:, 1:].sum(1), phi, atol=1e-12)
    assert np.allclose(np.einsum("tij,tj->ti", foot_jacobian(PARAMS, q), qd), np.c_[Xd, phid], atol=1e-12)
    h = t[1] - t[0]
    assert np.abs(np.gradient(q, h, axis=0) - qd)[1:-1].max() < 1e-3 * np.abs(qd).max()
    assert np.abs(np.gradient(qd, h, axis=0) - qdd)[1:-1].max() < 2e-2 * np.abs(qdd).max()
    assert np.abs(np.diff(q, axis=0)).max() < 0.05  # continuous (no branch switch, no 2 pi jumps)
    for ti in (0.13, 0.61, 0.97):  # the per-step path equals the batched one
        for a, b in zip(m(ti), m.sample(ti)):
            assert np.allclose(a, b[0], atol=1e-12)


class _Outward:
    """A foot path (duck-typed like Stride) moving from the nominal stance point straight away from the
    shoulder: reachable at t = 0, out of reach later."""

    period = 1.0

    def __init__(self, start):
        self.start = start

    def foot(self, t):
        t = np.atleast_1d(t).astype(float)
        X = self.start * (1 + t)[:, None]
        return (X, np.broadcast_to(self.start, X.shape), np.zeros_like(X), np.full(t.shape, -0.3), np.zeros_like(t),
                np.zeros_like(t))


def test_unreachable_stride_names_the_time_and_the_gap():
    path = _Outward(Stride.nominal(PARAMS).center)
    with pytest.raises(UnreachableError) as info:
        joint_motion(PARAMS, path, check_samples=100)
    msg, t, gap = str(info.value), info.value.value["t"], info.value.value["gap"]
    assert f"t={t:.6g} s" in msg and f"{gap:.6g} m" in msg and gap > 0 and 0 < t < 1
    # it is the first check time at which the stride's IK branch misses, and the time before is reachable
    k = info.value.value["branch"]
    reach = [inverse_kinematics_all(PARAMS, path.foot(x)[0][0], -0.3).reached[k] for x in (t - 0.01, t)]
    assert reach == [True, False]
    far = Stride(center=np.array([0.0, 2.0, 2.0]) * PARAMS.L.sum())
    with pytest.raises(UnreachableError, match="t=0 s") as info:
        joint_motion(PARAMS, far)
    # the foot is farther from the shoulder than the whole leg: the gap is at least the excess
    assert info.value.value["gap"] >= np.linalg.norm(far.center) - PARAMS.L.sum() - 0.1 * PARAMS.L.sum()
