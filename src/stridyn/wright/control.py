"""Computed-torque control of Wright's leg on a moving body: the paper's claim about d, measured.

The leg has three motors (q1-q3) and a sprung, passive foot joint q4 (torque -k q4). The controller
is collocated partial feedback linearisation through the full four-joint model
``H q̈ = [tau, 0] + r`` (``r = A F_G + d + spring - B·products - gravity``, eq 18): it asks the motor
joints for ``v = q̈_ref + kd (q̇_ref - q̇) + kp (q_ref - q)``, predicts the passive joint's response
``q̈4 = (r4 - H_4a v) / H_44`` and applies ``tau = H_aa v + H_a4 q̈4 - r_a``. With an exact model the
motor joints then obey ``ë + kd ė + kp e = 0`` whatever the body does, so a run started on the
reference tracks it exactly; q4 follows passively. The model is ``"corrected"`` (eq 18 corrected),
``"published"`` (as printed) or ``"no-disturbance"`` (corrected without d, the controller the paper
criticises); the plant is Pinocchio's ABA on the Xacro model with the body motion imposed
(:class:`stridyn.wright.simulation._Aba`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from stridyn._validation import as_float_array, as_positive, check_option
from stridyn.errors import InputError, ParameterError, SolverError
from stridyn.wright.equations import eom
from stridyn.wright.params import BaseMotion, LegParameters
from stridyn.wright.simulation import _Aba
from stridyn.wright.trajectory import BodyTrajectory, JointMotion, Stride, as_count, check_base_motion, joint_motion

MODELS = ("corrected", "published", "no-disturbance")
#: Default gains: critically damped motor-joint error dynamics at 5 Hz, kp = (2 pi 5)^2 [1/s^2], kd = 2 (2 pi 5) [1/s].
KP_DEFAULT = (2 * np.pi * 5.0) ** 2
KD_DEFAULT = 2 * (2 * np.pi * 5.0)


@dataclass(frozen=True)
class TrackingResult:
    """A closed-loop run.

    Attributes:
        t: sample times [s], (T,).
        q, qd: joint angles [rad] and rates [rad/s] of the plant, (T, 4).
        q_ref, qd_ref: the reference, (T, 4).
        error: ``q - q_ref`` [rad], (T, 4) (column 4: the passive foot joint, not controlled).
        tau: motor torques applied (tau1, tau2, tau3) [N m], (T, 3).
        max_error: largest |error| of the motor joints q1-q3 over the run [rad].
        model: the controller's model; kp [1/s^2], kd [1/s]: its gains (3,).
        nfev: right-hand-side evaluations of the integrator.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_ref: np.ndarray
    qd_ref: np.ndarray
    error: np.ndarray
    tau: np.ndarray
    max_error: float
    model: str
    kp: np.ndarray
    kd: np.ndarray
    nfev: int


def _reference(motion) -> Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]]:
    if callable(motion):
        def ref(t):
            out = motion(t)
            if not (isinstance(out, tuple) and len(out) == 3):
                raise InputError(f"motion(t) must return (q, qd, qdd), got {out!r:.100} at t={t}", out)
            return tuple(as_float_array(x, name, (4,)) for x, name in zip(out, ("q", "qd", "qdd")))
        return ref
    raise InputError(f"motion must be a JointMotion, a Stride or a callable t -> (q, qd, qdd), got {motion!r:.100}",
                     motion)


def _body(body, t_final: float) -> Callable[[float], BaseMotion]:
    if body is None:
        rest = BaseMotion()
        return lambda t: rest
    if isinstance(body, BaseMotion):
        if body.omega.any() or body.alpha.any():
            raise InputError("a constant BaseMotion with non-zero omega or alpha is inconsistent (its Euler angles "
                             f"would change): omega={body.omega.tolist()}, alpha={body.alpha.tolist()}; describe the "
                             "motion with a BodyTrajectory", body)
        return lambda t: body
    if isinstance(body, BodyTrajectory):
        return body
    if callable(body):
        check_base_motion(body, np.linspace(0.0, t_final, 9))
        return body
    raise InputError(f"body must be None, a BaseMotion, a BodyTrajectory or a callable t -> BaseMotion, got "
                     f"{body!r:.100}", body)


def _force(ground_force):
    if ground_force is None:
        zero = np.zeros(3)
        return lambda t, q, qd: zero
    if callable(ground_force):
        def f(t, q, qd):
            return as_float_array(ground_force(t, q, qd), "ground_force(t, q, qd)", (3,))
        return f
    F = as_float_array(ground_force, "ground_force", (3,))
    return lambda t, q, qd: F


def _gains(value, default, name):
    if value is None:
        return np.full(3, default)
    arr = as_float_array(value, name)
    arr = np.broadcast_to(arr, (3,)) if arr.ndim == 0 else as_float_array(arr, name, (3,))
    if np.any(arr <= 0):
        raise InputError(f"{name} must be > 0 (one gain or one per motor joint), got {np.asarray(value).tolist()}", value)
    return np.array(arr, dtype=float)


def control_law(params: LegParameters, model: str, q, qd, q_ref, qd_ref, qdd_ref, base: BaseMotion, F_G,
                kp: np.ndarray, kd: np.ndarray) -> np.ndarray:
    """Motor torques (tau1, tau2, tau3) [N m] of the partial-feedback-linearising computed-torque law.

    Args:
        params: the leg; model: one of :data:`MODELS`.
        q, qd: measured joint angles [rad] and rates [rad/s], (4,).
        q_ref, qd_ref, qdd_ref: reference [rad, rad/s, rad/s^2], (4,) (only entries 1-3 are tracked).
        base: the body motion now; F_G: ground force [N], foot-frame components.
        kp, kd: gains (3,) [1/s^2], [1/s].
    """
    e = eom(params, q, qd, base, form="published" if model == "published" else "corrected")
    d = np.zeros(4) if model == "no-disturbance" else e.d
    r = e.A @ F_G + d + e.spring - e.coriolis - e.gravity
    H = e.H
    v = qdd_ref[:3] + kd * (qd_ref[:3] - qd[:3]) + kp * (q_ref[:3] - q[:3])
    qdd4 = (r[3] - H[3, :3] @ v) / H[3, 3]  # the passive foot joint's response to v
    return H[:3, :3] @ v + H[:3, 3] * qdd4 - r[:3]


def track(params: LegParameters, motion, body=None, *, model: str = "corrected", kp=None, kd=None,
          t_final: float | None = None, ground_force=None, samples: int = 201, rtol: float = 1e-9,
          atol: float = 1e-10) -> TrackingResult:
    """Run computed-torque control of q1-q3 (q4 passive, sprung) on the ABA plant with the body moving.

    Args:
        params: the leg (plant and controller).
        motion: the reference: a :class:`~stridyn.wright.trajectory.JointMotion`, a
            :class:`~stridyn.wright.trajectory.Stride` (its joint motion for ``params``) or any callable
            ``t -> (q, q̇, q̈)`` [rad, rad/s, rad/s^2].
        body: ``None`` (at rest), a constant :class:`BaseMotion` (omega = alpha = 0: a tilted or
            uniformly accelerating body), a :class:`~stridyn.wright.trajectory.BodyTrajectory`, or a
            callable ``t -> BaseMotion`` (checked for consistency at 9 times).
        model: the controller's model, one of :data:`MODELS`.
        kp, kd: gains [1/s^2], [1/s], one or one per motor joint; default :data:`KP_DEFAULT`,
            :data:`KD_DEFAULT`.
        t_final: run length [s] (> 0); default one stride period (or 1 s).
        ground_force: F_G [N] at the foot, foot-frame components: constant (3,) or ``f(t, q, q̇)``; the
            controller knows it (a measured force).
        samples: number of stored samples (uniform over [0, t_final], >= 2).
        rtol, atol: integrator (DOP853) tolerances (> 0).

    Returns:
        :class:`TrackingResult`; the run starts on the reference (q(0) = q_ref(0), q̇(0) = q̇_ref(0)).

    Raises:
        UnknownOptionError: unknown ``model``.
        InputError: bad gains, t_final, samples or tolerances, an inconsistent body motion, a bad reference.
        UnreachableError: a stride outside this leg's workspace (names the time and gap).
        SolverError: the integrator failed.
    """
    from scipy.integrate import solve_ivp

    if not isinstance(params, LegParameters):
        raise ParameterError(f"params must be a LegParameters, got {type(params).__name__}: {params!r}", params)
    check_option(model, "model", MODELS)
    if isinstance(motion, Stride):
        motion = joint_motion(params, motion)
    period = motion.period if isinstance(motion, JointMotion) else None
    t_final = as_positive(t_final if t_final is not None else (period or 1.0), "t_final")
    samples = as_count(samples, "samples", 2)
    rtol, atol = as_positive(rtol, "rtol"), as_positive(atol, "atol")
    kp_, kd_ = _gains(kp, KP_DEFAULT, "kp"), _gains(kd, KD_DEFAULT, "kd")
    ref, base_at, force = _reference(motion), _body(body, t_final), _force(ground_force)
    plant = _Aba(params)

    def torque(t, q, qd):
        q_r, qd_r, qdd_r = ref(t)
        F = force(t, q, qd)
        b = base_at(t)
        return control_law(params, model, q, qd, q_r, qd_r, qdd_r, b, F, kp_, kd_), b, F

    def rhs(t, y):
        q, qd = y[:4], y[4:]
        tau, b, F = torque(t, q, qd)
        return np.concatenate([qd, plant.qdd(q, qd, b, tau, F)])

    q0, qd0, _ = ref(0.0)
    t_eval = np.linspace(0.0, t_final, samples)
    sol = solve_ivp(rhs, (0.0, t_final), np.concatenate([q0, qd0]), method="DOP853", t_eval=t_eval, rtol=rtol,
                    atol=atol)
    if not sol.success:
        raise SolverError(f"track: solve_ivp (DOP853) failed at t={sol.t[-1]:.6g} s: {sol.message}", sol.message)
    q, qd = sol.y[:4].T.copy(), sol.y[4:].T.copy()
    refs = [ref(float(t)) for t in sol.t]
    q_ref = np.array([r[0] for r in refs])
    qd_ref = np.array([r[1] for r in refs])
    tau = np.array([torque(float(t), qi, qdi)[0] for t, qi, qdi in zip(sol.t, q, qd)])
    error = q - q_ref
    return TrackingResult(sol.t, q, qd, q_ref, qd_ref, error, tau, float(np.abs(error[:, :3]).max()), model, kp_, kd_,
                          int(sol.nfev))
