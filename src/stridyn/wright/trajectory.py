"""Body trajectories and strides: consistent inputs for simulating and controlling Wright's leg.

A :class:`BodyTrajectory` describes the vehicle body's motion over a gait by six channels — surge,
sway, heave (the body CM's position in the inertial frame E) and yaw, pitch, roll (the Euler angles
psi, theta, phi of eq 11) — each a smooth function of time with its exact first and second
derivatives (:class:`Harmonic`, :class:`Sampled` splines, or checked user callables). From them it
builds :class:`~stridyn.wright.BaseMotion` whose Euler angles, omega_0, alpha_0 and acceleration are
each other's derivatives. A :class:`Stride` is a foot path in body coordinates (stance at constant
speed, a C2 swing, a foot angle); :func:`joint_motion` turns it into q, q̇, q̈ through the corrected
inverse kinematics (eq 43) and the foot Jacobian, q̇ = J^-1 ẋ and q̈ = J^-1 (ẍ - J̇ q̇), with J̇ q̇ in
closed form (:func:`foot_bias_acceleration`), not by finite differences.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from stridyn._validation import as_count as _as_count
from stridyn._validation import as_float_array, as_positive, check_option
from stridyn.errors import InputError, ParameterError, SingularityError, UnreachableError
from stridyn.wright.equations import check_state
from stridyn.wright.kinematics import (BRANCHES, cos_q3_line, foot_angle, foot_jacobian, foot_position,
                                       inverse_kinematics_all, q1_corrected, rho1_line, rho2_corrected, tan_q2_terms)
from stridyn.wright.params import BaseMotion, LegParameters

#: Relative tolerance of the consistency checks (derivatives against central finite differences).
CONSISTENCY_RTOL = 1e-6
#: Most time samples one call takes (stride samples, check samples): bounds its memory and time.
MAX_SAMPLES = 1_000_000


# --------------------------------------------------------------------------------------------- channels
@dataclass(frozen=True)
class Harmonic:
    """``offset + amplitude sin(2 pi frequency t + phase)``, with its exact derivatives.

    Args:
        amplitude: in the channel's unit ([m] or [rad]).
        frequency: [Hz], >= 0.
        phase: [rad].
        offset: in the channel's unit.
    """

    amplitude: float
    frequency: float
    phase: float = 0.0
    offset: float = 0.0

    def __post_init__(self):
        for name in ("amplitude", "phase", "offset"):
            object.__setattr__(self, name, float(as_float_array(getattr(self, name), name, ())))
        object.__setattr__(self, "frequency", as_positive(self.frequency, "frequency", allow_zero=True))

    def __call__(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Value, rate and acceleration at the times t [s] (any shape).

        Raises:
            InputError: non-numeric or non-finite t.
        """
        t = as_float_array(t, "t")
        w = 2 * np.pi * self.frequency
        s, c = np.sin(w * t + self.phase), np.cos(w * t + self.phase)
        a = self.amplitude
        return self.offset + a * s, a * w * c, -a * w * w * s


class Sampled:
    """A channel interpolated from samples by a cubic spline (C2: its acceleration is continuous).

    Args:
        t: sample times [s], strictly increasing, at least 4.
        values: samples in the channel's unit, same length.
        periodic: the samples cover one period (``values[-1] == values[0]``) and the channel repeats;
            otherwise evaluating outside ``[t[0], t[-1]]`` raises.

    Raises:
        InputError: bad shapes, non-increasing times, or ``periodic`` with different end values.
    """

    def __init__(self, t, values, *, periodic: bool = False):
        from scipy.interpolate import CubicSpline

        t = as_float_array(t, "t", (None,))
        v = as_float_array(values, "values", (None,))
        check_option(periodic, "periodic", (False, True))
        if t.size < 4 or v.shape != t.shape:
            raise InputError(f"a sampled channel needs >= 4 samples and as many values as times, got {t.size} times "
                             f"and {v.size} values", values)
        if np.any(np.diff(t) <= 0):
            i = int(np.flatnonzero(np.diff(t) <= 0)[0])
            raise InputError(f"sample times must increase strictly, got t[{i}]={float(t[i])!r} then t[{i + 1}]={float(t[i + 1])!r}",
                             t)
        if periodic and not np.isclose(v[0], v[-1], rtol=0, atol=1e-12 * max(1.0, np.abs(v).max())):
            raise InputError(f"a periodic channel must end where it starts, got values[0]={float(v[0])!r} and "
                             f"values[-1]={float(v[-1])!r}", values)
        if periodic:
            v = v.copy()
            v[-1] = v[0]
        self.t0, self.t1, self.periodic = float(t[0]), float(t[-1]), bool(periodic)
        self._spline = CubicSpline(t, v, bc_type="periodic" if periodic else "not-a-knot")

    def __call__(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Value, rate and acceleration at the times t [s] (any shape).

        Raises:
            InputError: non-numeric or non-finite t, or (not periodic) t outside the samples' span.
        """
        t = as_float_array(t, "t")
        if self.periodic:
            t = self.t0 + np.mod(t - self.t0, self.t1 - self.t0)
        elif np.any(t < self.t0) or np.any(t > self.t1):
            bad = t[(t < self.t0) | (t > self.t1)].ravel()[0]
            raise InputError(f"t={float(bad)!r} s is outside the sampled channel's span [{self.t0}, {self.t1}] s",
                             float(bad))
        s = self._spline
        return s(t), s(t, 1), s(t, 2)

    def __repr__(self) -> str:
        return f"Sampled(t=[{self.t0}, {self.t1}], periodic={self.periodic})"


class Channel:
    """A channel from user callables ``value(t)``, ``rate(t)``, ``accel(t)``, checked for consistency.

    The rate and acceleration are compared with central finite differences of ``value`` and ``rate``
    at ``check_samples`` times over ``check_span``; an inconsistent channel is refused.

    Args:
        value, rate, accel: vectorised callables of t [s] (channel unit, per s, per s^2).
        check_span: ``(t0, t1)`` [s] over which the derivatives are checked.
        check_samples: number of check times (>= 2).
        name: used in error messages.

    Raises:
        InputError: a callable returns the wrong shape or non-finite values, or ``rate``/``accel`` is
            not the derivative of ``value``/``rate`` (the message names the time and the mismatch).
    """

    def __init__(self, value: Callable, rate: Callable, accel: Callable, *, check_span=(0.0, 1.0),
                 check_samples: int = 64, name: str = "channel"):
        for fname, f in (("value", value), ("rate", rate), ("accel", accel)):
            if not callable(f):
                raise InputError(f"{name}: {fname} must be a callable of t, got {f!r}", f)
        self.value, self.rate, self.accel, self.name = value, rate, accel, name
        span = as_float_array(check_span, "check_span", (2,))
        if not span[1] > span[0]:
            raise InputError(f"check_span must be (t0, t1) with t1 > t0, got {span.tolist()}", check_span)
        t = np.linspace(span[0], span[1], as_count(check_samples, "check_samples", 2))
        _check_derivative(self, t, name)

    def __call__(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        t = np.asarray(t, dtype=float)
        out = []
        for fname, f in (("value", self.value), ("rate", self.rate), ("accel", self.accel)):
            v = np.broadcast_to(np.asarray(f(t), dtype=float), t.shape)
            if not np.all(np.isfinite(v)):
                raise InputError(f"{self.name}: {fname}(t) is not finite at t={float(t.ravel()[0])!r}", v)
            out.append(v)
        return tuple(out)


def _check_derivative(f: Callable, t: np.ndarray, name: str) -> None:
    """Raise InputError if f's rate/accel are not the derivatives of its value/rate at times t."""
    scale = max(1.0, float(np.abs(t).max()))
    h = 1e-4 * scale
    v, r, a = f(t)
    vp, rp, _ = f(t + h)
    vm, rm, _ = f(t - h)
    for what, got, fd in (("rate", r, (vp - vm) / (2 * h)), ("accel", a, (rp - rm) / (2 * h))):
        tol = 1e2 * CONSISTENCY_RTOL * (1.0 + np.abs(fd).max()) + 1e-8
        err = np.abs(got - fd)
        if err.max() > tol:
            i = int(np.argmax(err))
            raise InputError(f"inconsistent body trajectory: {name} {what} is {float(got[i]):.6g} at t={float(t[i]):.6g} s "
                             f"but the derivative of its {'value' if what == 'rate' else 'rate'} is {float(fd[i]):.6g}",
                             float(t[i]))


def as_count(value, name: str, minimum: int) -> int:
    """``value`` as an int if it is an integer (not a bool) in [``minimum``, :data:`MAX_SAMPLES`], else
    :class:`InputError` (the shared :func:`stridyn._validation.as_count`)."""
    return _as_count(value, name, low=minimum, cap=MAX_SAMPLES, what="samples")


def check_foot_path(stride, name: str = "stride") -> None:
    """Raise :class:`InputError` unless ``stride`` has a ``foot(t)`` method like :class:`Stride`'s."""
    if not callable(getattr(stride, "foot", None)):
        raise InputError(f"{name} must be a Stride (or an object with a foot(t) method like it), got "
                         f"{type(stride).__name__}: {stride!r:.100}", stride)


def _as_channel(value, name: str):
    if isinstance(value, (Harmonic, Sampled, Channel)):
        return value
    if isinstance(value, Sequence) and value and all(isinstance(h, Harmonic) for h in value):
        return _Sum(tuple(value))
    try:
        x = float(as_float_array(value, name, ()))
    except InputError:
        raise InputError(f"{name} must be a number, a Harmonic (or list of them), a Sampled or a Channel; got "
                         f"{value!r}", value) from None
    return Harmonic(0.0, 0.0, 0.0, x)


@dataclass(frozen=True)
class _Sum:
    terms: tuple[Harmonic, ...]

    def __call__(self, t):
        parts = [h(t) for h in self.terms]
        return tuple(sum(p[k] for p in parts) for k in range(3))


# --------------------------------------------------------------------------------------------- body
def euler_rates_to_omega(euler: np.ndarray, euler_rate: np.ndarray) -> np.ndarray:
    """Body angular velocity omega_0 from the Euler angles of eq 11 and their rates.

    ``[A]_0I = R1(phi) R2(theta) R3(psi)``, so omega_0 = phi' e01 + theta' R1(phi) e2 +
    psi' R1(phi) R2(theta) e3 (each rate about its own intermediate axis).

    Args:
        euler: (..., 3) angles (psi, theta, phi) [rad].
        euler_rate: (..., 3) their rates [rad/s].

    Returns:
        omega_0, (..., 3), components in body frame e0 [rad/s].
    """
    _, th, ph = np.moveaxis(euler, -1, 0)
    psid, thd, phd = np.moveaxis(euler_rate, -1, 0)
    st, ct, sp, cp = np.sin(th), np.cos(th), np.sin(ph), np.cos(ph)
    return np.stack([phd - psid * st, thd * cp + psid * sp * ct, -thd * sp + psid * cp * ct], axis=-1)


def _alpha(euler, rate, acc):
    """alpha_0 = d omega_0/dt: the Euler-rate map differentiated along the motion (exact)."""
    _, th, ph = np.moveaxis(euler, -1, 0)
    psid, thd, phd = np.moveaxis(rate, -1, 0)
    psidd, thdd, phdd = np.moveaxis(acc, -1, 0)
    st, ct, sp, cp = np.sin(th), np.cos(th), np.sin(ph), np.cos(ph)
    return np.stack([
        phdd - psidd * st - psid * ct * thd,
        thdd * cp - thd * sp * phd + psidd * sp * ct + psid * (cp * ct * phd - sp * st * thd),
        -thdd * sp - thd * cp * phd + psidd * cp * ct + psid * (-sp * ct * phd - cp * st * thd),
    ], axis=-1)


def body_rotation(euler: np.ndarray) -> np.ndarray:
    """[A]_0I of eq 11 for a batch: (..., 3) Euler angles (psi, theta, phi) [rad] -> (..., 3, 3)
    mapping inertial (E) components to body (e0) components."""
    psi, th, ph = np.moveaxis(np.asarray(euler, dtype=float), -1, 0)
    z, o = np.zeros_like(psi), np.ones_like(psi)

    def mat(rows):
        return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)

    c, s = np.cos(ph), np.sin(ph)
    R_phi = mat([[o, z, z], [z, c, s], [z, -s, c]])
    c, s = np.cos(th), np.sin(th)
    R_theta = mat([[c, z, -s], [z, o, z], [s, z, c]])
    c, s = np.cos(psi), np.sin(psi)
    R_psi = mat([[c, s, z], [-s, c, z], [z, z, o]])
    return R_phi @ R_theta @ R_psi  # eq 11


@dataclass(frozen=True)
class BodySamples:
    """A body trajectory evaluated at times ``t`` (leading axis T).

    Attributes:
        t: times [s], (T,) (or any batch shape B).
        position: body CM R_0 in inertial components (E1, E2, E3; E3 points down) [m], (T, 3) (B + (3,)).
        euler: (psi, theta, phi) of eq 11 [rad], (T, 3).
        omega, alpha: omega_0 [rad/s] and alpha_0 [rad/s^2], body components e0, (T, 3).
        accel: d^2 R_0/dt^2 in body components e0 [m/s^2], (T, 3).
    """

    t: np.ndarray
    position: np.ndarray
    euler: np.ndarray
    omega: np.ndarray
    alpha: np.ndarray
    accel: np.ndarray

    def motions(self) -> list[BaseMotion]:
        """One :class:`BaseMotion` per time."""
        return [BaseMotion(euler=e, omega=w, alpha=a, accel=c)
                for e, w, a, c in zip(self.euler, self.omega, self.alpha, self.accel)]


class BodyTrajectory:
    """The vehicle body's motion: six channels of time giving consistent :class:`BaseMotion`.

    Args:
        surge, sway, heave: the body CM's position along E1, E2, E3 [m] (E3 points down, the
            paper's vertical: a positive heave lowers the body).
        yaw, pitch, roll: the Euler angles psi, theta, phi of eq 11 [rad].

        Each is a number (constant), a :class:`Harmonic` (or a list of them, summed), a
        :class:`Sampled` spline or a checked :class:`Channel`. Default 0.

    Calling it, ``body(t)``, gives the :class:`BaseMotion` at time t [s]: Euler angles, omega_0 from
    the Euler rates, alpha_0 = d omega_0/dt, and the CM acceleration rotated into body components
    — each the exact derivative of the other, whatever the channels.

    Raises:
        InputError: a channel that is none of the accepted types or is inconsistent.
    """

    def __init__(self, *, surge=0.0, sway=0.0, heave=0.0, yaw=0.0, pitch=0.0, roll=0.0):
        given = dict(surge=surge, sway=sway, heave=heave, yaw=yaw, pitch=pitch, roll=roll)
        self.channels = {name: _as_channel(v, name) for name, v in given.items()}

    @classmethod
    def gait(cls, scale: float = 1.0, frequency: float = 1.0, *, sagittal: bool = False) -> BodyTrajectory:
        """A walking vehicle's body motion at stride frequency ``frequency`` [Hz], scaled by ``scale``.

        At ``scale=1``: heave 20 mm and surge 10 mm at twice the stride frequency (one bob per step of
        a two-beat gait), pitch 0.05 rad, roll 0.04 rad and yaw 0.02 rad at the stride frequency, with
        phases that keep the channels out of step.

        Args:
            scale: amplitude factor (>= 0).
            frequency: stride frequency [Hz] (>= 0).
            sagittal: only heave, surge and pitch (straight walking: no roll, no yaw).

        Raises:
            InputError: a negative or non-finite scale or frequency; UnknownOptionError: ``sagittal`` not a bool.
        """
        s = as_positive(scale, "scale", allow_zero=True)
        f = as_positive(frequency, "frequency", allow_zero=True)
        check_option(sagittal, "sagittal", (False, True))
        lateral = 0.0 if sagittal else s
        return cls(heave=Harmonic(0.020 * s, 2 * f), surge=Harmonic(0.010 * s, 2 * f, np.pi / 2),
                   pitch=Harmonic(0.05 * s, f, np.pi / 3), roll=Harmonic(0.04 * lateral, f, np.pi / 2),
                   yaw=Harmonic(0.02 * lateral, f))

    def sample(self, t, *, scale=1.0, time_scale=1.0) -> BodySamples:
        """The trajectory at the times ``t`` [s], vectorised.

        With ``scale`` and ``time_scale`` it samples the scaled and sped-up trajectory
        ``scale * c(time_scale * t)`` of every channel c (rates times ``scale * time_scale``,
        accelerations times ``scale * time_scale^2``): the same gait at another amplitude and pace
        without building a new trajectory. They broadcast against ``t`` (e.g. (R, 1) against (T,)
        for R variants at once).

        Args:
            t: times [s], scalar, (T,) or any shape.
            scale: amplitude factor(s) of every channel (positions and angles).
            time_scale: pace factor(s) (2 = twice as fast).

        Returns:
            :class:`BodySamples` whose fields have the broadcast shape of t, scale and time_scale
            (1-D for a scalar t) plus (3,).

        Raises:
            InputError: non-finite times or factors, or a channel that cannot be evaluated there.
        """
        t = as_float_array(t, "t", None)
        k = as_float_array(scale, "scale", None)
        w = as_float_array(time_scale, "time_scale", None)
        t, k, w = np.broadcast_arrays(np.atleast_1d(t), k, w)
        val = {}
        for name, ch in self.channels.items():
            v, r, a = ch(w * t)
            val[name] = (k * v, k * w * r, k * w * w * a)
        pos = np.stack([val[c][0] for c in ("surge", "sway", "heave")], -1)
        acc_E = np.stack([val[c][2] for c in ("surge", "sway", "heave")], -1)
        euler = np.stack([val[c][0] for c in ("yaw", "pitch", "roll")], -1)
        rate = np.stack([val[c][1] for c in ("yaw", "pitch", "roll")], -1)
        eacc = np.stack([val[c][2] for c in ("yaw", "pitch", "roll")], -1)
        accel = np.einsum("...ij,...j->...i", body_rotation(euler), acc_E)
        return BodySamples(np.array(t), pos, euler, euler_rates_to_omega(euler, rate), _alpha(euler, rate, eacc),
                           accel)

    def __call__(self, t: float) -> BaseMotion:
        s = self.sample(float(as_float_array(t, "t", ())))
        return BaseMotion(euler=s.euler[0], omega=s.omega[0], alpha=s.alpha[0], accel=s.accel[0])

    def __repr__(self) -> str:
        active = {k: v for k, v in self.channels.items() if not (isinstance(v, Harmonic) and v.amplitude == 0
                                                                   and v.offset == 0)}
        return f"BodyTrajectory({', '.join(f'{k}={v!r}' for k, v in active.items())})"


def check_base_motion(body: Callable[[float], BaseMotion], times) -> None:
    """Check that a callable body motion is self-consistent at the given times.

    omega_0 must follow from the Euler-angle rates (central finite differences of ``euler``) and
    alpha_0 must be the rate of omega_0. (The acceleration cannot be checked: a :class:`BaseMotion`
    carries no position.)

    Args:
        body: ``t -> BaseMotion``.
        times: check times [s], (T,).

    Raises:
        InputError: ``body(t)`` is not a BaseMotion, or omega/alpha disagree with the derivatives (the
            message names the time and both values).
    """
    times = np.atleast_1d(as_float_array(times, "times", None)).ravel()
    h = 1e-5 * max(1.0, float(np.abs(times).max()))

    def at(t):
        m = body(float(t))
        if not isinstance(m, BaseMotion):
            raise InputError(f"body(t) must return a BaseMotion, got {m!r} at t={float(t)!r}", m)
        return m

    for t in times:
        m, mp, mm = at(t), at(t + h), at(t - h)
        rate = _wrap_diff(mp.euler, mm.euler) / (2 * h)
        omega_fd = euler_rates_to_omega(m.euler, rate)
        alpha_fd = (mp.omega - mm.omega) / (2 * h)
        for name, got, want in (("omega", m.omega, omega_fd), ("alpha", m.alpha, alpha_fd)):
            tol = 1e3 * CONSISTENCY_RTOL * (1.0 + np.abs(want).max())
            if np.abs(got - want).max() > tol:
                src = "the Euler-angle rates" if name == "omega" else "the rate of omega"
                raise InputError(f"inconsistent body motion at t={float(t):.6g} s: {name} = {got.tolist()} but "
                                 f"{src} give {np.round(want, 9).tolist()} (use a BodyTrajectory)", float(t))


def _wrap_diff(a, b):
    return np.remainder(a - b + np.pi, 2 * np.pi) - np.pi


# --------------------------------------------------------------------------------------------- stride
def _quintic(p0, v0, p1, v1):
    """Coefficients (low to high) of the quintic on u in [0, 1] with the given end values and slopes and
    zero second derivative at both ends."""
    M = np.array([[1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, 2, 0, 0, 0],
                  [1, 1, 1, 1, 1, 1], [0, 1, 2, 3, 4, 5], [0, 0, 2, 6, 12, 20]], dtype=float)
    return np.linalg.solve(M, np.array([p0, v0, 0.0, p1, v1, 0.0]))


def _poly(c, u):
    """Value, first and second derivative in u of the polynomial with coefficients c."""
    from numpy.polynomial import polynomial as P

    return P.polyval(u, c), P.polyval(u, P.polyder(c)), P.polyval(u, P.polyder(c, 2))


_BUMP = np.array([0.0, 0.0, 0.0, 64.0, -192.0, 192.0, -64.0])  # 64 u^3 (1 - u)^3: 1 at u = 1/2, C2-flat ends


@dataclass(frozen=True)
class Stride:
    """A periodic foot path in body coordinates: stance at constant speed, then a C2 swing.

    During stance (the first ``duty`` of each period) the foot moves backwards along ``direction`` at
    constant speed, from ``center + length/2 direction`` to ``center - length/2 direction``; during
    swing it returns on a quintic (matching the stance velocity with zero acceleration at both ends)
    lifted by ``lift`` along -e03 (up), so that position, velocity and acceleration are continuous.
    The foot angle is ``foot_angle`` plus, in swing, ``foot_swing`` times the same bump as the lift.

    Args:
        center: mid-stance foot point relative to the shoulder joint, body components e0 [m], (3,).
        period: stride period [s] (> 0).
        duty: stance fraction of the period, in (0, 1).
        length: stance length [m] (>= 0).
        lift: swing height [m] (>= 0).
        foot_angle: foot angle phi = q2 + q3 + q4 during stance [rad] (see
            :func:`stridyn.wright.foot_angle`).
        foot_swing: extra foot angle at mid-swing [rad].
        direction: horizontal walking direction in body components (normalised; default e01).

    Raises:
        InputError: non-finite values, period <= 0, duty outside (0, 1), negative length or lift.
    """

    center: np.ndarray
    period: float = 1.0
    duty: float = 0.6
    length: float = 0.15
    lift: float = 0.04
    foot_angle: float = 0.0
    foot_swing: float = 0.0
    direction: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0]))

    def __post_init__(self):
        center = as_float_array(self.center, "center", (3,))
        direction = as_float_array(self.direction, "direction", (3,))
        direction = direction - direction[2] * np.array([0.0, 0.0, 1.0])
        if np.linalg.norm(direction) == 0:
            raise InputError(f"direction must have a horizontal (e01, e02) part, got {self.direction!r}",
                             self.direction)
        duty = float(as_float_array(self.duty, "duty", ()))
        if not 0 < duty < 1:
            raise InputError(f"duty must be in (0, 1), got {duty!r}", duty)
        object.__setattr__(self, "center", center)
        object.__setattr__(self, "direction", direction / np.linalg.norm(direction))
        object.__setattr__(self, "period", as_positive(self.period, "period"))
        object.__setattr__(self, "duty", duty)
        object.__setattr__(self, "length", as_positive(self.length, "length", allow_zero=True))
        object.__setattr__(self, "lift", as_positive(self.lift, "lift", allow_zero=True))
        for name in ("foot_angle", "foot_swing"):
            object.__setattr__(self, name, float(as_float_array(getattr(self, name), name, ())))

    @classmethod
    def nominal(cls, params: LegParameters, **kwargs) -> Stride:
        """A stride centred where the leg stands at the nominal pose q = (0, 1.2, -1.5, 0) rad (foot spring
        at rest, foot angle -0.3 rad), sized to the leg: ``length`` 0.1875 (L2 + L3) and ``lift`` 0.05 (L2 + L3)
        unless given (0.15 m and 0.04 m for 0.4 m links); other arguments as :class:`Stride`'s."""
        q = np.array([0.0, 1.2, -1.5, 0.0])
        kwargs.setdefault("foot_angle", float(foot_angle(params, q)))
        kwargs.setdefault("length", 0.1875 * float(params.L[1] + params.L[2]))
        kwargs.setdefault("lift", 0.05 * float(params.L[1] + params.L[2]))
        return cls(center=foot_position(params, q), **kwargs)

    def foot(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Foot position, velocity, acceleration (body components e0 [m], [m/s], [m/s^2]; (T, 3)) and foot
        angle, rate, acceleration ([rad], [rad/s], [rad/s^2]; (T,)) at times t [s]."""
        t = np.atleast_1d(as_float_array(t, "t", None)).ravel()
        T, duty, Lh = self.period, self.duty, self.length / 2
        s = np.mod(t, T) / T
        stance = s < duty
        v = -self.length / (duty * T)  # stance speed along direction [m/s]
        T_sw = (1 - duty) * T
        u = np.where(stance, 0.0, (s - duty) / (1 - duty))
        cx = _quintic(-Lh, v * T_sw, Lh, v * T_sw)
        px, vx, ax = _poly(cx, u)
        x = np.where(stance, Lh + v * s * T, px)
        xd = np.where(stance, v, vx / T_sw)
        xdd = np.where(stance, 0.0, ax / T_sw**2)
        b, bd, bdd = _poly(_BUMP, u)
        b, bd, bdd = (np.where(stance, 0.0, y) for y in (b, bd / T_sw, bdd / T_sw**2))
        up = np.array([0.0, 0.0, -1.0])  # e03 points down
        X = self.center + x[:, None] * self.direction + self.lift * b[:, None] * up
        Xd = xd[:, None] * self.direction + self.lift * bd[:, None] * up
        Xdd = xdd[:, None] * self.direction + self.lift * bdd[:, None] * up
        phi = self.foot_angle + self.foot_swing * b
        return X, Xd, Xdd, phi, self.foot_swing * bd, self.foot_swing * bdd


# --------------------------------------------------------------------------------------------- joints
def foot_bias_acceleration(params: LegParameters, q, qd) -> np.ndarray:
    """J̇ q̇ of :func:`stridyn.wright.foot_jacobian`: the IK task's acceleration at q̈ = 0, in closed form.

    In frame 1 the foot is ``a e11 + b e12`` with ``a = L1 + L2 c2 + L3 c23 + L4 c234`` and
    ``b = L2 s2 + L3 s23 + L4 s234`` (eqs 13-15, 42), so ``X_d = (-b s1, b c1, a)``; differentiating twice
    with q̈ = 0 gives the velocity-product terms below. The foot angle q2 + q3 + q4 has none.

    Args:
        params: the leg.
        q: joint angles [rad], (..., 4).
        qd: joint rates [rad/s], (..., 4).

    Returns:
        (..., 4): foot-point acceleration in body components e0 [m/s^2] (rows 0-2) and foot-angle
        acceleration [rad/s^2] (row 3, zero), at zero joint acceleration.

    Raises:
        InputError: bad shapes or non-finite values.
    """
    params, q, qd, batch = check_state(params, q, qd)
    L1, L2, L3, L4 = params.L
    th = np.cumsum(q[..., 1:], axis=-1)  # q2, q2+q3, q2+q3+q4
    w = np.cumsum(qd[..., 1:], axis=-1)
    Ls = np.array([L2, L3, L4])
    c, s = np.cos(th), np.sin(th)
    b = (Ls * s).sum(-1)
    bd = (Ls * c * w).sum(-1)
    add0 = -(Ls * c * w**2).sum(-1)  # a'' at qdd = 0
    bdd0 = -(Ls * s * w**2).sum(-1)
    s1, c1, w1 = np.sin(q[..., 0]), np.cos(q[..., 0]), qd[..., 0]
    out = np.zeros(q.shape)
    out[..., 0] = -bdd0 * s1 - 2 * bd * c1 * w1 + b * s1 * w1**2
    out[..., 1] = bdd0 * c1 - 2 * bd * s1 * w1 - b * c1 * w1**2
    out[..., 2] = add0
    return out.reshape(batch + (4,))


class JointMotion:
    """The joint motion of a stride: ``motion(t) -> (q, q̇, q̈)`` [rad, rad/s, rad/s^2].

    Built by :func:`joint_motion`. Calling it with a scalar t gives three (4,) arrays; :meth:`sample`
    evaluates a batch of times at once.
    """

    def __init__(self, params: LegParameters, stride, branch: int, q_ref: np.ndarray):
        self.params, self.stride, self.branch, self._q_ref = params, stride, int(branch), q_ref

    @property
    def period(self) -> float | None:
        """The stride period [s] (``None`` if the foot path has none)."""
        return getattr(self.stride, "period", None)

    def sample(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q, q̇, q̈ at the times t [s], each (T, 4).

        Raises:
            UnreachableError: the foot target is out of reach at some time (names it and the gap [m]).
            SingularityError: the joint rates are undefined at some time (knee stretched or folded).
        """
        t = np.atleast_1d(as_float_array(t, "t", None)).ravel()
        X, Xd, Xdd, phi, phid, phidd = self.stride.foot(t)
        sol = inverse_kinematics_all(self.params, X, phi)
        k = self.branch
        ok = sol.reached[:, k]
        if not ok.all():
            i = int(np.flatnonzero(~ok)[0])
            gap = float(sol.gap[i, k]) if sol.gap[i, k] > 0 else float(sol.position_error[i, k])
            raise UnreachableError(f"the stride is unreachable at t={t[i]:.6g} s: foot target {np.round(X[i], 6).tolist()} m "
                                   f"with foot angle {phi[i]:.6g} rad is missed by {gap:.6g} m on branch "
                                   f"{BRANCHES[k]!r}", {"t": float(t[i]), "gap": gap, "branch": k})
        q = sol.q[:, k]
        q = self._q_ref + np.remainder(q - self._q_ref + np.pi, 2 * np.pi) - np.pi  # continuous, no 2 pi jumps
        J = foot_jacobian(self.params, q)
        det = np.linalg.det(J)
        scale = float(self.params.L.sum()) ** 3
        if np.any(np.abs(det) < 1e-9 * scale):
            i = int(np.argmin(np.abs(det)))
            raise SingularityError(f"the stride passes a singular pose at t={t[i]:.6g} s (foot Jacobian determinant "
                                   f"{det[i]:.3g}; knee stretched or folded, or foot on the shoulder axis): "
                                   f"q = {np.round(q[i], 6).tolist()} rad", {"t": float(t[i]), "q": q[i]})
        xd = np.concatenate([Xd, phid[:, None]], axis=1)
        qd = np.linalg.solve(J, xd[..., None])[..., 0]
        xdd = np.concatenate([Xdd, phidd[:, None]], axis=1) - foot_bias_acceleration(self.params, q, qd)
        qdd = np.linalg.solve(J, xdd[..., None])[..., 0]
        return q, qd, qdd

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q, q̇, q̈ (each (4,)) at one time t [s]: eq 43's lines for the kept branch only (the cheap path
        a controller calls at every step; :meth:`sample` solves every branch and checks them by FK).

        Raises:
            UnreachableError: the foot target is out of reach at t (names it and the gap [m]).
        """
        t = float(as_float_array(t, "t", ()))
        X, Xd, Xdd, phi, phid, phidd = self.stride.foot(t)
        X, phi = X[0], float(phi[0])
        L = self.params.L
        q1 = q1_corrected(X[0], X[1]) + (0.0 if self.branch < 2 else np.pi)  # BRANCHES order: reach+, reach+, ...
        rho1, rho2 = rho1_line(L, X[2], phi), rho2_corrected(L, q1, X[0], X[1], phi)
        c3 = cos_q3_line(L, rho1, rho2)
        if abs(c3) > 1.0:
            dist = float(np.hypot(rho1, rho2))
            gap = max(dist - (L[1] + L[2]), abs(L[1] - L[2]) - dist)
            raise UnreachableError(f"the stride is unreachable at t={t:.6g} s: foot target {np.round(X, 6).tolist()} m "
                                   f"with foot angle {phi:.6g} rad is missed by {gap:.6g} m on branch "
                                   f"{BRANCHES[self.branch]!r}", {"t": t, "gap": gap, "branch": self.branch})
        q3 = (1.0 if self.branch % 2 == 0 else -1.0) * np.arccos(c3)  # knee+ / knee-
        q2 = np.arctan2(*tan_q2_terms(L, q3, rho1, rho2))
        q = np.array([q1, q2, q3, phi - q2 - q3])
        q = self._q_ref + np.remainder(q - self._q_ref + np.pi, 2 * np.pi) - np.pi
        J = foot_jacobian(self.params, q)
        qd = np.linalg.solve(J, np.append(Xd[0], phid[0]))
        qdd = np.linalg.solve(J, np.append(Xdd[0], phidd[0]) - foot_bias_acceleration(self.params, q, qd))
        return q, qd, qdd

    def __repr__(self) -> str:
        return f"JointMotion(branch={BRANCHES[self.branch]!r}, stride={self.stride!r})"


def joint_motion(params: LegParameters, stride: Stride, *, branch: int | None = None,
                 check_samples: int = 200) -> JointMotion:
    """The joint motion that moves the foot along ``stride``, through the corrected eq 43.

    Args:
        params: the leg.
        stride: a :class:`Stride` (or any object with ``foot(t)`` like it and a ``period`` [s]).
        branch: inverse-kinematics branch (index into :data:`stridyn.wright.kinematics.BRANCHES`) kept
            over the whole stride; ``None`` = of the branches reaching the stride's first point, the one
            whose foot joint is nearest the spring's rest q4 = 0 (the passive foot's natural pose).
        check_samples: the stride is checked reachable and non-singular at this many times per period (>= 1).

    Returns:
        A :class:`JointMotion`.

    Raises:
        UnreachableError: the stride leaves the workspace (the message names the first such time [s]
            and the gap [m]).
        SingularityError: the stride passes a singular pose (names the time).
        UnknownOptionError: bad ``branch``.
        InputError: ``stride`` without a ``foot(t)``, bad ``check_samples``.
    """
    if not isinstance(params, LegParameters):
        raise ParameterError(f"params must be a LegParameters, got {type(params).__name__}: {params!r}", params)
    check_foot_path(stride)
    if branch is not None:
        check_option(branch, "branch", tuple(range(len(BRANCHES))))
    check_samples = as_count(check_samples, "check_samples", 1)
    X0, _, _, phi0, _, _ = stride.foot(0.0)
    sol = inverse_kinematics_all(params, X0[0], phi0[0])
    if branch is None:
        if not sol.reached.any():
            gap = float(sol.gap.min())
            raise UnreachableError(f"the stride is unreachable at t=0 s: foot target {np.round(X0[0], 6).tolist()} m "
                                   f"is missed by {gap:.6g} m on every branch", {"t": 0.0, "gap": gap})
        # the passive foot's natural pose: the branch whose q4 is nearest the spring's rest (q4 = 0)
        branch = int(np.argmin(np.where(sol.reached, np.abs(sol.q[:, 3]), np.inf)))
    motion = JointMotion(params, stride, branch, sol.q[branch])
    period = getattr(stride, "period", 1.0)
    motion.sample(np.linspace(0.0, period, check_samples, endpoint=False))
    return motion
