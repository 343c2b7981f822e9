"""Design of Wright's leg: the torques a stride needs on a moving body, and leg parameters that lower them.

:func:`required_torques` is eq 18 solved for the motor torques by the corrected closed form
(:func:`stridyn.wright.eom`): ``tau = H q̈ + B·products + g G·direction - A F_G - d - spring``. ``eom``
takes one body motion per call, but a stride on a moving body has a different one at every sample;
d is exactly linear in the body's acceleration and alpha_0, quadratic in omega_0 plus bilinear in
(omega_0, q̇), and the gravity term is linear in the gravity direction, so a few ``eom`` calls with
unit body motions give every sample's torque at once (polarisation; only the body-motion components
that are non-zero somewhere cost a call). :func:`torque_envelope` reduces a stride's torques to peak,
RMS and energy per joint; :func:`optimise` searches chosen lengths, masses and CM offsets
(scipy.optimize, the stride kept reachable) and re-checks the optimum with Pinocchio's RNEA
(:func:`pinocchio_torques`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from stridyn._validation import as_float_array, as_positive, check_option
from stridyn.errors import InputError, ParameterError, SolverError, UnreachableError
from stridyn.wright.equations import eom
from stridyn.wright.kinematics import BRANCHES, cos_q3_line, q1_corrected, rho1_line, rho2_corrected
from stridyn.wright.params import BaseMotion, LegParameters
from stridyn.wright.trajectory import (BodySamples, BodyTrajectory, JointMotion, Stride, as_count, check_foot_path,
                                       joint_motion)

OBJECTIVES = ("peak", "energy")
#: Leg parameters :func:`optimise` can vary: link lengths, CM offsets and masses (1-based link index).
DESIGN_VARIABLES = tuple(f"{k}{i}" for k in ("L", "xc", "m") for i in range(1, 5))


# --------------------------------------------------------------------------------------------- torques
def _base_rows(base, batch: tuple[int, ...]):
    """(euler, omega, alpha, accel) each batch + (3,), or None for one body motion shared by all rows."""
    if base is None or isinstance(base, BaseMotion):
        return None
    if isinstance(base, BodySamples):
        fields = (base.euler, base.omega, base.alpha, base.accel)
    elif isinstance(base, Sequence) and base and all(isinstance(b, BaseMotion) for b in base):
        fields = tuple(np.array([getattr(b, f) for b in base]) for f in ("euler", "omega", "alpha", "accel"))
    else:
        raise InputError(f"base must be None, a BaseMotion, a BodySamples or a list of BaseMotion, got {base!r:.100}",
                         base)
    out = []
    for name, f in zip(("euler", "omega", "alpha", "accel"), fields):
        arr = as_float_array(f, f"base.{name}", (3,), batch=True)
        try:
            out.append(np.broadcast_to(arr, batch + (3,)).reshape(-1, 3))
        except ValueError:
            raise InputError(f"base.{name} has batch shape {arr.shape[:-1]}, q has {batch} (one body motion per "
                             "configuration)", arr.shape) from None
    return out


def required_torques(params: LegParameters, q, qd, qdd, *, base=None, ground_force=None) -> np.ndarray:
    """Joint torques that produce the motion (q, q̇, q̈) on a moving body: eq 18 solved for tau.

    ``tau = H q̈ + B·products + g G·direction - A F_G - d - spring`` with the corrected closed form.
    Entry 4 is the torque joint 4 would need on top of its spring (zero when the foot is passive and
    the motion is one it can follow).

    Args:
        params: the leg.
        q, qd, qdd: joint angles [rad], rates [rad/s], accelerations [rad/s^2], (..., 4) each.
        base: body motion: ``None`` (at rest, level), one :class:`BaseMotion` for every row, or one per
            row — a :class:`~stridyn.wright.trajectory.BodySamples` (fields (..., 3)) or a list of
            BaseMotion (Euler angles of eq 11 [rad]; omega_0 [rad/s], alpha_0 [rad/s^2], CM
            acceleration [m/s^2], body components e0).
        ground_force: F_G on the foot, foot-frame components (e41, e42, e43) [N], (3,) or (..., 3).

    Returns:
        tau (..., 4) [N m].

    Raises:
        ParameterError: ``params`` is not a LegParameters.
        InputError: shapes that disagree, non-finite values, a ``base`` of another type.
    """
    if not isinstance(params, LegParameters):
        raise ParameterError(f"params must be a LegParameters, got {type(params).__name__}: {params!r}", params)
    q = as_float_array(q, "q", (4,), batch=True)
    batch = q.shape[:-1]
    arrs = []
    for name, v in (("qd", qd), ("qdd", qdd)):
        a = as_float_array(v, name, (4,), batch=True)
        if a.shape != q.shape:
            raise InputError(f"{name} must have the shape of q {q.shape}, got {a.shape}", a.shape)
        arrs.append(a.reshape(-1, 4))
    q2, qd2, qdd2 = q.reshape(-1, 4), *arrs
    n = q2.shape[0]
    F = np.zeros((n, 3)) if ground_force is None else _rows(ground_force, "ground_force", batch)
    rows = _base_rows(base, batch)
    if rows is None:
        e = eom(params, q2, qd2, base)
        rhs = np.einsum("nij,nj->ni", e.A, F) + e.d + e.spring
        return (np.einsum("nij,nj->ni", e.H, qdd2) + e.coriolis + e.gravity - rhs).reshape(batch + (4,))
    euler, omega, alpha, accel = rows
    return (_polarised(params, q2, qd2, qdd2, F, euler, omega, alpha, accel)).reshape(batch + (4,))


def _rows(value, name, batch):
    arr = as_float_array(value, name, (3,), batch=True)
    try:
        return np.broadcast_to(arr, batch + (3,)).reshape(-1, 3)
    except ValueError:
        raise InputError(f"{name} has batch shape {arr.shape[:-1]}, q has {batch}", arr.shape) from None


_E = np.eye(3)
#: Euler angles (psi, theta, phi) whose gravity direction in e0 is e01, e02, e03: u0 = (-s th, s ph c th, c ph c th).
_GRAVITY_EULER = (np.array([0.0, -np.pi / 2, 0.0]), np.array([0.0, 0.0, np.pi / 2]), np.zeros(3))


def _polarised(params, q, qd, qdd, F, euler, omega, alpha, accel) -> np.ndarray:
    """Torques with a different body motion per row, from eom calls with unit body motions."""
    from stridyn.wright.trajectory import body_rotation

    u0 = body_rotation(euler)[..., :, 2]  # gravity unit vector (E3, down) in body components
    active = lambda x: [k for k in range(3) if np.any(x[:, k] != 0)]  # noqa: E731
    act_a, act_al, act_w = active(accel), active(alpha), active(omega)
    calls: list[tuple[str, tuple, BaseMotion]] = []  # (kind, key, motion); gravity bases ride along
    for k in act_a:
        calls.append(("accel", (k,), dict(accel=_E[k])))
    for k in act_al:
        calls.append(("alpha", (k,), dict(alpha=_E[k])))
    for k in act_w:
        calls.append(("omega+", (k,), dict(omega=_E[k])))
        calls.append(("omega-", (k,), dict(omega=-_E[k])))
    for i, j in ((i, j) for i in act_w for j in act_w if i < j):
        calls.append(("omega2", (i, j), dict(omega=_E[i] + _E[j])))
    grav_needed = [k for k in (0, 1) if np.any(u0[:, k] != 0)] + [2]
    while len(calls) < len(grav_needed):
        calls.append(("none", (), {}))
    d_of: dict[tuple, np.ndarray] = {}
    gravity = np.zeros((q.shape[0], 4))
    base_eq = None
    for c, (kind, key, motion) in enumerate(calls):
        g_axis = grav_needed[c] if c < len(grav_needed) else None
        euler_c = _GRAVITY_EULER[g_axis] if g_axis is not None else np.zeros(3)
        e = eom(params, q, qd, BaseMotion(euler=euler_c, **motion))
        if base_eq is None:
            base_eq = e
        if g_axis is not None:
            gravity += e.gravity * u0[:, g_axis, None]
        d_of[(kind,) + key] = e.d
    d = np.zeros_like(gravity)
    for k in act_a:
        d += accel[:, k, None] * d_of[("accel", k)]
    for k in act_al:
        d += alpha[:, k, None] * d_of[("alpha", k)]
    for k in act_w:
        dp, dm = d_of[("omega+", k)], d_of[("omega-", k)]
        d += omega[:, k, None] ** 2 * (dp + dm) / 2 + omega[:, k, None] * (dp - dm) / 2
    for i, j in ((i, j) for i in act_w for j in act_w if i < j):
        cross = d_of[("omega2", i, j)] - d_of[("omega+", i)] - d_of[("omega+", j)]
        # d(e_i + e_j) - d(e_i) - d(e_j) = 2 Q_ij - C(qd)·0: the bilinear-in-qd parts cancel exactly
        d += omega[:, i, None] * omega[:, j, None] * cross
    e = base_eq
    return (np.einsum("nij,nj->ni", e.H, qdd) + e.coriolis + gravity - np.einsum("nij,nj->ni", e.A, F) - d
            - e.spring)


def pinocchio_torques(params: LegParameters, q, qd, qdd, *, base=None, ground_force=None) -> np.ndarray:
    """The same torques from Pinocchio's RNEA on the Xacro model with the body moving (the reference).

    ``tau = RNEA(q_full, [v_body, q̇], [a_body, q̈])_leg + k q4 e4 - J_foot^T F_G``, the body's state from
    :func:`stridyn.wright.model.base_state`. Arguments and result as :func:`required_torques`.
    """
    import pinocchio as pin

    from stridyn.wright.model import base_state, wright_model

    if not isinstance(params, LegParameters):
        raise ParameterError(f"params must be a LegParameters, got {type(params).__name__}: {params!r}", params)
    q = as_float_array(q, "q", (4,), batch=True)
    batch = q.shape[:-1]
    q2 = q.reshape(-1, 4)
    qd2 = as_float_array(qd, "qd", (4,), batch=True).reshape(-1, 4)
    qdd2 = as_float_array(qdd, "qdd", (4,), batch=True).reshape(-1, 4)
    if not (qd2.shape == qdd2.shape == q2.shape):
        raise InputError(f"q, qd, qdd must have the same shape, got {q.shape}, {np.shape(qd)}, {np.shape(qdd)}",
                         (q.shape, np.shape(qd), np.shape(qdd)))
    n = q2.shape[0]
    F = np.zeros((n, 3)) if ground_force is None else _rows(ground_force, "ground_force", batch)
    rows = _base_rows(base, batch)
    wm = wright_model(params)
    model, data = wm.model, wm.model.createData()
    out = np.empty((n, 4))
    for i in range(n):
        b = BaseMotion.resolve(base) if rows is None else BaseMotion(*(r[i] for r in rows))
        qb, vb, ab = base_state(wm, b)
        qf = np.concatenate([qb, q2[i]])
        tau = pin.rnea(model, data, qf, np.concatenate([vb, qd2[i]]), np.concatenate([ab, qdd2[i]]))[6:]
        pin.computeJointJacobians(model, data, qf)
        pin.updateFramePlacements(model, data)
        Jf = pin.getFrameJacobian(model, data, wm.foot, pin.LOCAL)[:3, 6:]
        out[i] = tau - Jf.T @ F[i]
        out[i, 3] += wm.k * q2[i, 3]
    return out.reshape(batch + (4,))


# --------------------------------------------------------------------------------------------- envelope
@dataclass(frozen=True)
class TorqueEnvelope:
    """The torques of one stride period.

    Attributes:
        t: sample times [s], (T,), uniform over one period.
        tau: torques [N m], (T, 4) (entry 4: beyond the foot spring).
        peak: max |tau| per joint [N m], (4,).
        rms: root mean square of tau per joint [N m], (4,).
        energy: positive mechanical work of the motors (joints 1-3) over the period,
            ``∫ sum_i max(tau_i q̇_i, 0) dt`` [J] (an array for a batch of strides).
    """

    t: np.ndarray
    tau: np.ndarray
    peak: np.ndarray
    rms: np.ndarray
    energy: float

    def objective(self, kind: str) -> float:
        """``"peak"``: largest motor peak (joints 1-3) [N m]; ``"energy"``: :attr:`energy` [J]."""
        check_option(kind, "objective", OBJECTIVES)
        return float(self.peak[:3].max()) if kind == "peak" else self.energy


def envelope_of(t: np.ndarray, tau: np.ndarray, qd: np.ndarray) -> TorqueEnvelope:
    """Reduce sampled torques (..., T, 4) [N m] and rates (..., T, 4) [rad/s] at uniform times t (..., T)
    [s] over one period to a :class:`TorqueEnvelope` (periodic rectangle rule for the energy); leading
    axes are a batch of strides (then peak, rms are (..., 4) and energy (...,))."""
    t = np.asarray(t, dtype=float)
    dt = t[..., 1] - t[..., 0] if t.shape[-1] > 1 else np.zeros(t.shape[:-1])
    power = np.maximum(tau[..., :3] * qd[..., :3], 0.0).sum(-1)
    energy = power.sum(-1) * dt
    return TorqueEnvelope(t, tau, np.abs(tau).max(axis=-2), np.sqrt(np.mean(tau**2, axis=-2)),
                          float(energy) if np.ndim(energy) == 0 else energy)


def torque_envelope(params: LegParameters, stride: Stride | JointMotion, body=None, *, samples: int = 64,
                    ground_force=None) -> TorqueEnvelope:
    """Peak, RMS and energy of the torques a stride needs on a moving body (corrected closed form).

    Args:
        params: the leg.
        stride: a :class:`~stridyn.wright.trajectory.Stride` (its joint motion is built for ``params``) or
            a :class:`~stridyn.wright.trajectory.JointMotion`.
        body: ``None`` (at rest), a :class:`BaseMotion` or a
            :class:`~stridyn.wright.trajectory.BodyTrajectory` sampled at the same times.
        samples: samples per stride period (>= 4).
        ground_force: F_G [N] in foot-frame components, (3,) or (samples, 3).

    Returns:
        :class:`TorqueEnvelope`.

    Raises:
        UnreachableError: the stride leaves this leg's workspace (names the time and the gap).
        InputError: bad ``samples``, ``body`` or ``stride`` (not a Stride or JointMotion).
    """
    motion = stride if isinstance(stride, JointMotion) else joint_motion(params, stride)
    samples = as_count(samples, "samples", 4)
    period = motion.period or 1.0
    t = np.arange(samples) * (period / samples)
    q, qd, qdd = motion.sample(t)
    if isinstance(body, BodyTrajectory):
        base = body.sample(t)
    elif body is None or isinstance(body, BaseMotion):
        base = body
    else:
        raise InputError(f"body must be None, a BaseMotion or a BodyTrajectory, got {body!r:.100}", body)
    tau = required_torques(params, q, qd, qdd, base=base, ground_force=ground_force)
    return envelope_of(t, tau, qd)


# --------------------------------------------------------------------------------------------- optimise
def _box(params: LegParameters):
    """Per link: squared cross-section sizes (w^2, h^2) and squared effective length of the box whose
    principal moments are the link's (I11 = m (w^2 + h^2)/12, I22 = m (l^2 + h^2)/12, I33 = m (l^2 + w^2)/12)."""
    I, m = params.inertia, params.m
    s = 12 * I / m[:, None]
    h2 = (s[:, 0] + s[:, 1] - s[:, 2]) / 2
    w2 = s[:, 0] - h2
    l2 = s[:, 1] - h2
    return np.maximum(w2, 0), np.maximum(h2, 0), np.maximum(l2, 0)


def with_design(params: LegParameters, **values: float) -> LegParameters:
    """``params`` with some lengths, CM offsets or masses changed (names of :data:`DESIGN_VARIABLES`).

    Each link keeps its cross-section: its inertia is that of the same box with the new mass and its
    length scaled with the link's, so the result is always a physical body.

    Raises:
        UnknownOptionError: a name not in :data:`DESIGN_VARIABLES`.
        ParameterError: the new values are not physical (non-positive length or mass, ...).
    """
    for name in values:
        check_option(name, "design variable", DESIGN_VARIABLES)
    L, xc, m = params.L.copy(), params.xc.copy(), params.m.copy()
    for name, v in values.items():
        arr = {"L": L, "xc": xc, "m": m}[name[:-1]]
        arr[int(name[-1]) - 1] = float(v)
    w2, h2, l2 = _box(params)
    l2 = l2 * (L / params.L) ** 2
    inertia = np.stack([m * (w2 + h2), m * (l2 + h2), m * (l2 + w2)], axis=1) / 12
    return LegParameters(L=L, xc=xc, m=m, inertia=inertia, k=params.k, X0=params.X0, g=params.g)


@dataclass(frozen=True)
class DesignResult:
    """An optimised leg.

    Attributes:
        params: the optimum leg; start: the starting leg.
        variables: the varied names; x0, x: their start and optimum values ([m] or [kg]).
        objective: ``"peak"`` [N m] or ``"energy"`` [J]; f0, f: its start and optimum values (closed form).
        f0_pinocchio, f_pinocchio: the same from Pinocchio's RNEA (:func:`pinocchio_torques`).
        envelope0, envelope: torque envelopes of start and optimum (closed form).
        reach_margin: smallest ``1 - |cos q3|`` over the stride at the optimum (> 0: reachable).
        nfev: objective evaluations; message: the optimiser's.
    """

    params: LegParameters
    start: LegParameters
    variables: tuple[str, ...]
    x0: np.ndarray
    x: np.ndarray
    objective: str
    f0: float
    f: float
    f0_pinocchio: float
    f_pinocchio: float
    envelope0: TorqueEnvelope
    envelope: TorqueEnvelope
    reach_margin: float
    nfev: int
    message: str = field(default="")


def reach_margin(params: LegParameters, stride: Stride, branch: int, t: np.ndarray) -> np.ndarray:
    """``1 - |cos q3|`` of the branch's knee over the stride samples (eq 43 lines 1, 3-5 unclipped):
    positive while the knee can reach, negative by how far it cannot."""
    X, _, _, phi, _, _ = stride.foot(t)
    q1 = q1_corrected(X[:, 0], X[:, 1]) + (0.0 if BRANCHES[branch].startswith("reach+") else np.pi)
    rho1 = rho1_line(params.L, X[:, 2], phi)
    rho2 = rho2_corrected(params.L, q1, X[:, 0], X[:, 1], phi)
    return 1.0 - np.abs(cos_q3_line(params.L, rho1, rho2))


def optimise(params: LegParameters, stride: Stride, body=None, *, variables: Sequence[str] = ("L2", "L3", "xc2", "xc3"),
             bounds: Mapping[str, tuple[float, float]] | None = None, objective: str = "peak", samples: int = 48,
             min_margin: float = 0.02, maxiter: int = 200) -> DesignResult:
    """Leg parameters that minimise the stride's peak motor torque or energy, the stride staying reachable.

    COBYLA (scipy.optimize, derivative-free: the peak is not smooth) on the chosen variables scaled to
    [0, 1] within their bounds, with the constraints ``1 - |cos q3| >= min_margin`` at every stride
    sample (the knee neither stretched nor folded) and ``0.05 L <= xc <= 0.95 L`` for each varied CM.
    The optimum's objective is then recomputed with Pinocchio's RNEA.

    Args:
        params: the starting leg (its IK branch at the stride's start is kept).
        stride: the foot path, body coordinates (:class:`~stridyn.wright.trajectory.Stride`).
        body: body motion during the stride (None, BaseMotion or BodyTrajectory).
        variables: names from :data:`DESIGN_VARIABLES`.
        bounds: name -> (low, high) [m or kg]; default ±40 % of the starting value.
        objective: ``"peak"`` (largest |tau| of joints 1-3 [N m]) or ``"energy"`` (positive motor work
            per stride [J]).
        samples: stride samples per evaluation (>= 4).
        min_margin: required ``1 - |cos q3|`` (0 < margin < 1).
        maxiter: optimiser iterations (>= 1).

    Returns:
        :class:`DesignResult`.

    Raises:
        ParameterError: ``params`` is not a LegParameters.
        UnknownOptionError: unknown objective or variable.
        InputError: bad bounds (low >= high, or a start outside them), samples, min_margin or maxiter, a
            ``stride`` without ``foot(t)``.
        UnreachableError: the stride is not reachable by the starting leg.
        SolverError: the optimiser ends on an infeasible design.
    """
    from scipy.optimize import minimize

    if not isinstance(params, LegParameters):
        raise ParameterError(f"params must be a LegParameters, got {type(params).__name__}: {params!r}", params)
    check_foot_path(stride)
    check_option(objective, "objective", OBJECTIVES)
    samples, maxiter = as_count(samples, "samples", 4), as_count(maxiter, "maxiter", 1)
    min_margin = as_positive(min_margin, "min_margin")
    if min_margin >= 1:
        raise InputError(f"min_margin must be < 1 (a margin on 1 - |cos q3|), got {min_margin!r}", min_margin)
    if isinstance(variables, str) or not isinstance(variables, Sequence):
        raise InputError(f"variables must be a sequence of names from {DESIGN_VARIABLES}, got {variables!r}", variables)
    variables = tuple(variables)
    if not variables:
        raise InputError("optimise needs at least one variable, got none", variables)
    for v in variables:
        check_option(v, "design variable", DESIGN_VARIABLES)
    start = dict(zip(("L", "xc", "m"), (params.L, params.xc, params.m)))
    x0 = np.array([start[v[:-1]][int(v[-1]) - 1] for v in variables])
    if bounds is not None and not isinstance(bounds, Mapping):
        raise InputError(f"bounds must be None or a mapping name -> (low, high), got {bounds!r}", bounds)
    bounds = dict(bounds or {})
    for v in bounds:
        check_option(v, "bounds variable", variables)
    bounds = {v: as_float_array(b, f"bounds[{v!r}]", (2,)) for v, b in bounds.items()}
    lo = np.array([bounds.get(v, (0.6 * x, 1.4 * x))[0] for v, x in zip(variables, x0)], dtype=float)
    hi = np.array([bounds.get(v, (0.6 * x, 1.4 * x))[1] for v, x in zip(variables, x0)], dtype=float)
    bad = np.flatnonzero(~(lo < hi) | (x0 < lo) | (x0 > hi) | (lo <= 0))
    if bad.size:
        i = int(bad[0])
        raise InputError(f"bounds of {variables[i]} must satisfy 0 < low < high with the start {float(x0[i])!r} inside, "
                         f"got ({float(lo[i])!r}, {float(hi[i])!r})", (float(lo[i]), float(hi[i])))
    motion0 = joint_motion(params, stride)
    branch = motion0.branch
    period = motion0.period or 1.0  # as torque_envelope's samples
    t = np.arange(samples) * (period / samples)
    env0 = torque_envelope(params, motion0, body, samples=samples)
    f0 = env0.objective(objective)
    scale = f0 if f0 > 0 else 1.0
    cache: dict[bytes, tuple] = {}

    def leg(z):
        return with_design(params, **dict(zip(variables, lo + np.clip(z, 0, 1) * (hi - lo))))

    def evaluate(z):
        key = np.asarray(z).tobytes()
        if key not in cache:
            try:
                p = leg(z)
                margin = float(reach_margin(p, stride, branch, t).min())
                cm = [min(p.xc[i] - 0.05 * p.L[i], 0.95 * p.L[i] - p.xc[i]) for i in range(4)
                      if f"xc{i + 1}" in variables or f"L{i + 1}" in variables]
                feasible = margin >= min_margin and min(cm, default=1.0) >= 0
                f = torque_envelope(p, JointMotion(p, stride, branch, motion0._q_ref), body,
                                    samples=samples).objective(objective) / scale if feasible else np.inf
            except (ParameterError, UnreachableError):
                margin, cm, f = -1.0, [-1.0], np.inf
            cache[key] = (f, margin, min(cm, default=1.0))
        return cache[key]

    def fun(z):
        f = evaluate(z)[0]
        return f if np.isfinite(f) else 1e3  # COBYLA probes infeasible points; the constraints steer it back

    cons = [{"type": "ineq", "fun": lambda z: evaluate(z)[1] - min_margin},
            {"type": "ineq", "fun": lambda z: evaluate(z)[2]}]
    z0 = (x0 - lo) / (hi - lo)
    res = minimize(fun, z0, method="COBYLA", constraints=cons, bounds=[(0.0, 1.0)] * len(variables),
                   options={"maxiter": maxiter, "rhobeg": 0.15, "tol": 1e-4})
    z = np.clip(res.x, 0, 1)
    if not np.isfinite(evaluate(z)[0]) or evaluate(z)[0] > 1.0:  # not better than the start: keep the start
        z = z0
    best = leg(z)
    motion = JointMotion(best, stride, branch, motion0._q_ref)
    motion.sample(np.linspace(0, period, 200, endpoint=False))
    env = torque_envelope(best, motion, body, samples=samples)
    margin = float(reach_margin(best, stride, branch, t).min())
    if margin < 0:
        raise SolverError(f"optimise ended on a leg that cannot reach the stride (margin {margin:.3g})", margin)

    def pin_objective(p, m):
        q, qd, qdd = m.sample(t)
        base = body.sample(t) if isinstance(body, BodyTrajectory) else body
        return envelope_of(t, pinocchio_torques(p, q, qd, qdd, base=base), qd).objective(objective)

    return DesignResult(best, params, variables, x0, lo + z * (hi - lo), objective, f0, env.objective(objective),
                        pin_objective(params, motion0), pin_objective(best, motion), env0, env, margin,
                        int(res.nfev), str(res.message))
