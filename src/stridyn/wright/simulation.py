"""Forward simulation of Wright's leg: eq 18 integrated in time, closed form or with Pinocchio's ABA.

``method="closed-form"`` solves the corrected eq 18 for the joint accelerations,
``qdd = H^-1 (A F_G + d + [tau1, tau2, tau3, -k q4] - B . products - g G . gravity_direction)``, and
integrates it with :func:`scipy.integrate.solve_ivp`. ``method="aba"`` integrates the same system with
Pinocchio's articulated-body algorithm on the Xacro model, so the two trajectories check each other.
The body's motion is prescribed (it is an input of eq 18, not a state).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from stridyn._validation import as_float_array, as_positive, check_option
from stridyn.errors import InputError, ParameterError, SolverError
from stridyn.wright.equations import eom
from stridyn.wright.model import base_state, wright_model
from stridyn.wright.params import BaseMotion, LegParameters

METHODS = ("closed-form", "aba")


# --- accelerations ---------------------------------------------------------------------------


def _pad(tau: np.ndarray) -> np.ndarray:
    """Motor torques [tau1, tau2, tau3, 0] of eq 18 (a 4th entry, if given, acts on joint 4 too)."""
    out = np.zeros(4)
    out[: tau.shape[0]] = tau
    return out


def _qdd_closed_form(params, q, qd, base, tau, F_G):
    eq = eom(params, q, qd, base, form="corrected")
    # eq 18 solved for qdd: H qdd = A F_G + d + [tau1, tau2, tau3, -k q4] - B . products - g G . direction
    rhs = eq.A @ F_G + eq.d + _pad(tau) + eq.spring - eq.coriolis - eq.gravity
    return np.linalg.solve(eq.H, rhs)


class _Aba:
    """Leg accelerations from Pinocchio's ABA with the body's acceleration prescribed.

    ABA gives the accelerations of all joints, the free flyer included, for given joint torques and
    body wrench. The acceleration is affine in the body wrench w with slope M^-1 (computeMinverse), so
    the wrench that produces the prescribed body acceleration a_b is ``w = (M^-1)_bb^-1 (a_b - a0_b)``
    and the leg accelerations are ``a0_l + (M^-1)_lb w``.
    """

    def __init__(self, params: LegParameters):
        import pinocchio as pin

        self.pin = pin
        self.wm = wright_model(params)
        model = self.wm.model
        self.data = model.createData()
        self.joint4 = model.getJointId("q4")
        self.foot_in_joint4 = np.array(model.frames[self.wm.foot].placement.translation)
        self.fext = [pin.Force.Zero() for _ in range(model.njoints)]
        self.tau = np.zeros(model.nv)

    def qdd(self, q, qd, base, tau, F_G):
        pin, model, data = self.pin, self.wm.model, self.data
        qb, vb, ab = base_state(self.wm, base)
        qf, vf = np.concatenate([qb, q]), np.concatenate([vb, qd])
        self.tau[6:] = _pad(tau)
        self.tau[9] -= self.wm.k * q[3]  # foot spring (k from the URDF's <stridyn:foot_spring>)
        self.fext[self.joint4] = self._foot_force(F_G)
        a0 = pin.aba(model, data, qf, vf, self.tau, self.fext)
        Minv = pin.computeMinverse(model, data, qf)
        Minv = np.triu(Minv) + np.triu(Minv, 1).T
        w = np.linalg.solve(Minv[:6, :6], ab - a0[:6])
        return a0[6:] + Minv[6:, :6] @ w

    def _foot_force(self, F_G):
        """Ground force F_G at the foot point as a spatial force in the joint-4 (link 4) frame.

        F_G components are in the foot frame e41, e42, e43 (the frame of eq 23's [A], whose last row
        (0, L4, 0) is the moment of F_G about e43); its moment about joint 4 is foot x F_G.
        """
        f = np.asarray(F_G, dtype=float)
        return self.pin.Force(f, np.cross(self.foot_in_joint4, f))


# --- public API -----------------------------------------------------------------------------


@dataclass(frozen=True)
class SimulationResult:
    """A simulated leg trajectory.

    Attributes:
        t: times [s], shape (n,).
        q: joint angles [rad], shape (n, 4).
        qd: joint rates [rad/s], shape (n, 4).
        params: the leg.
        base: the prescribed body motion (``None``, a :class:`BaseMotion` or a callable of t).
        method: ``"closed-form"`` or ``"aba"``.
        nfev: number of right-hand-side evaluations.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    params: LegParameters
    base: Any
    method: str
    nfev: int

    def energy(self) -> np.ndarray:
        """Total energy [J] at each time (:func:`total_energy`); needs a body at rest.

        Raises:
            InputError: the body moves (the leg's energy is then not conserved nor well defined alone).
        """
        if callable(self.base) or not BaseMotion.resolve(self.base).at_rest:
            raise InputError("energy() needs a body at rest (base=None or a constant BaseMotion with zero omega, "
                             f"alpha, accel); got base={self.base!r}", self.base)
        return total_energy(self.params, self.q, self.qd, self.base)


def total_energy(params: LegParameters, q, qd, base: BaseMotion | None = None) -> np.ndarray:
    """Kinetic + gravitational potential + foot-spring energy of the leg on a body at rest.

    Computed with Pinocchio on the Xacro model (``computeKineticEnergy``, ``computePotentialEnergy``).
    The potential is zero with the leg's CMs at the body CM's height; the spring energy is
    ``0.5 k q4^2``.

    Args:
        params: the leg.
        q: joint angles [rad], shape (4,) or (n, 4).
        qd: joint rates [rad/s], same shape.
        base: body orientation (``euler``, eq 11); must be at rest. ``None`` = level.

    Returns:
        Energy [J], shape () or (n,).

    Raises:
        InputError: bad shapes, non-finite values, or a moving body.
    """
    import pinocchio as pin

    if not isinstance(params, LegParameters):
        raise ParameterError(f"params must be a LegParameters, got {type(params).__name__}: {params!r}", params)
    base = BaseMotion.resolve(base)
    if not base.at_rest:
        raise InputError(f"total_energy needs a body at rest, got {base!r}", base)
    q = as_float_array(q, "q", (4,), batch=True)
    qd = as_float_array(qd, "qd", (4,), batch=True)
    if q.shape != qd.shape:
        raise InputError(f"q and qd must have the same shape, got {q.shape} and {qd.shape}", qd.shape)
    wm = wright_model(params)
    data = wm.model.createData()
    qb, vb, _ = base_state(wm, base)
    flat_q, flat_qd = q.reshape(-1, 4), qd.reshape(-1, 4)
    out = np.empty(len(flat_q))
    for i, (qi, qdi) in enumerate(zip(flat_q, flat_qd)):
        qf, vf = np.concatenate([qb, qi]), np.concatenate([vb, qdi])
        out[i] = pin.computeKineticEnergy(wm.model, data, qf, vf) + pin.computePotentialEnergy(wm.model, data, qf) \
            + 0.5 * wm.k * qi[3] ** 2
    return out.reshape(q.shape[:-1])


def _source(value, name: str, shape: tuple[int, ...]) -> Callable:
    """A constant or callable f(t, q, qd) -> array of ``shape``, as a callable with checked output."""
    if value is None:
        zero = np.zeros(3)
        return lambda t, q, qd: zero
    if callable(value):
        def f(t, q, qd):
            out = np.asarray(value(t, q, qd), dtype=float)
            if out.shape != shape and not (name == "torque" and out.shape == (4,)):
                raise InputError(f"{name}(t, q, qd) must return shape {shape}, got {out.shape} at t={t}", out)
            if not np.all(np.isfinite(out)):
                raise InputError(f"{name}(t, q, qd) returned a non-finite value {out.tolist()} at t={t}", out)
            return out
        return f
    if name == "torque":
        arr = as_float_array(value, name, None)
        if arr.shape not in ((3,), (4,)):
            raise InputError(f"torque must have shape (3,) (tau1..tau3) or (4,), got shape {arr.shape}: {arr}",
                             value)
    else:
        arr = as_float_array(value, name, shape)
    return lambda t, q, qd: arr


def _base_source(base) -> Callable[[float], BaseMotion]:
    if callable(base) and not isinstance(base, BaseMotion):
        def f(t):
            out = base(t)
            if not isinstance(out, BaseMotion):
                raise InputError(f"base(t) must return a BaseMotion, got {out!r} at t={t}", out)
            return out
        return f
    resolved = BaseMotion.resolve(base)
    return lambda t: resolved


def simulate(params: LegParameters, q0, qd0, t_span, *, torque=None, base=None, ground_force=None,
             method: str = "closed-form", rtol: float = 1e-9, atol: float = 1e-9, t_eval=None,
             integrator: str = "DOP853") -> SimulationResult:
    """Integrate the leg's equations of motion (eq 18, corrected form) over ``t_span``.

    Args:
        params: the leg (``params.k`` is the foot spring, torque ``-k q4`` on joint 4).
        q0: initial joint angles [rad], shape (4,).
        qd0: initial joint rates [rad/s], shape (4,).
        t_span: ``(t0, t1)`` [s], t1 > t0.
        torque: motor torques ``(tau1, tau2, tau3)`` [N m] (a 4th entry adds to the spring torque), a
            constant or a callable ``f(t, q, qd)``; ``None`` = zero.
        base: prescribed body motion: ``None`` (at rest, level), a :class:`BaseMotion` (constant) or a
            callable ``f(t) -> BaseMotion``. Its fields enter eq 18 as given (Euler angles through
            the gravity direction; omega, alpha, accel through d) and need not be mutually consistent.
        ground_force: F_G [N] at the foot point, components in the foot (link 4) frame (e41, e42,
            e43), constant or callable ``f(t, q, qd)``; ``None`` = zero.
        method: ``"closed-form"`` (eq 18 with :func:`stridyn.wright.eom`) or ``"aba"`` (Pinocchio's
            ABA on the Xacro model, the body's acceleration imposed through its wrench; see
            :class:`_Aba`).
        rtol, atol: integrator tolerances (> 0).
        t_eval: times [s] at which to store the solution (inside ``t_span``); ``None`` = integrator steps.
        integrator: :func:`scipy.integrate.solve_ivp` method (``"DOP853"``, ``"RK45"``, ``"Radau"``, ...).

    Returns:
        :class:`SimulationResult`.

    Raises:
        InputError: bad shapes, non-finite values, bad ``t_span`` / ``t_eval`` / tolerances, or a
            callable returning a bad value.
        UnknownOptionError: unknown ``method`` or ``integrator``.
        SolverError: the integrator failed.
    """
    from scipy.integrate import solve_ivp

    if not isinstance(params, LegParameters):
        raise ParameterError(f"params must be a LegParameters, got {type(params).__name__}: {params!r}", params)
    check_option(method, "method", METHODS)
    check_option(integrator, "integrator", ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA"))
    q0 = as_float_array(q0, "q0", (4,))
    qd0 = as_float_array(qd0, "qd0", (4,))
    span = as_float_array(t_span, "t_span", (2,))
    if not span[1] > span[0]:
        raise InputError(f"t_span must be (t0, t1) with t1 > t0, got {span.tolist()}", t_span)
    rtol, atol = as_positive(rtol, "rtol"), as_positive(atol, "atol")
    if t_eval is not None:
        t_eval = as_float_array(t_eval, "t_eval", (None,))
        if np.any(t_eval < span[0]) or np.any(t_eval > span[1]) or np.any(np.diff(t_eval) < 0):
            raise InputError(f"t_eval must be sorted and inside t_span {span.tolist()}, got {t_eval}", t_eval)
    tau_f = _source(torque, "torque", (3,))
    force_f = _source(ground_force, "ground_force", (3,))
    base_f = _base_source(base)
    if method == "closed-form":
        def accel(t, q, qd):
            return _qdd_closed_form(params, q, qd, base_f(t), tau_f(t, q, qd), force_f(t, q, qd))
    else:
        aba = _Aba(params)

        def accel(t, q, qd):
            return aba.qdd(q, qd, base_f(t), tau_f(t, q, qd), force_f(t, q, qd))

    def rhs(t, y):
        q, qd = y[:4], y[4:]
        return np.concatenate([qd, accel(t, q, qd)])

    sol = solve_ivp(rhs, tuple(span), np.concatenate([q0, qd0]), method=integrator, rtol=rtol, atol=atol,
                    t_eval=t_eval)
    if not sol.success:
        raise SolverError(f"solve_ivp ({integrator}) failed at t={sol.t[-1]:.6g} s: {sol.message}", sol.message)
    return SimulationResult(t=sol.t, q=sol.y[:4].T.copy(), qd=sol.y[4:].T.copy(), params=params, base=base,
                            method=method, nfev=int(sol.nfev))
