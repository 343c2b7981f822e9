"""solo12 in MuJoCo: body pose from ten working encoders, a foot slip detected and re-anchored.

solo12 stands on four sphere feet on MuJoCo's ground and sways its body (a few cm and degrees),
tracking the joints of :meth:`Stance.inverse_displacement` for the planned body poses with joint-space
PD plus the static torques of the planned posture (:func:`~stridyn.studies.mujoco_plant.static_torques`).
Two encoders are broken (:data:`BROKEN`); the other ten are read from MuJoCo with noise and
quantisation. Every :data:`ESTIMATE_DT` the body pose is :meth:`Stance.forward_displacement` of the
readings: 8 unknowns (6 body + 2 unsensed) against 12 contact constraints, so the readings are
redundant and the least-squares pose is returned within ``residual_tol`` = :data:`RESIDUAL_TOL`.

Halfway, an external push makes one planted foot (:data:`SLIP_FOOT`) slide on the ground. The readings
then no longer close the contacts on the old footholds: the forward displacement returns no pose and
its ``reason`` says by how much the readings are inconsistent, instead of a silently wrong pose. The
study then finds the foot that moved (the only foot whose removal lets the other three close their
contacts) and re-anchors its foothold where the three-foot estimate puts it, and goes on.

The predicted σ combines the encoders' (:meth:`Solution.covariance`) with the footholds' own
uncertainty, :data:`FOOTHOLD_SIGMA` per axis (sphere feet roll and sink into the compliant ground):
to first order the pose moves by ``-J_u^+ dF`` for foothold errors ``dF``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

from stridyn import Stance, load
from stridyn.studies.mujoco_plant import (Contact, Encoders, Plant, add_seed_arguments, add_sweep_arguments, figure,
                                         pose_error, seeded_study, sigma_bounds, static_torques)

FEET = ("FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT")
#: Broken encoders.
BROKEN = ("FL_KFE", "HR_HAA")
#: The foot pushed to slip, and the push: force [N] (ground frame), start and duration [s].
SLIP_FOOT = "FR_FOOT"
PUSH = (0.0, -8.0, 0.0)
PUSH_AT, PUSH_FOR = 1.0, 0.05
#: A re-anchored foothold must be this close [m] to the ground plane of the other footholds (a foot
#: still in the air is not a foothold: wait for the next estimate).
LANDED = 3e-3
#: Accepted least-squares residual of the forward displacement [m] (noise and rolling: below 1 mm).
RESIDUAL_TOL = 3e-3
#: Foothold uncertainty per axis [m] in the predicted σ: a sphere foot of radius r rolling by the shank's
#: swing (~0.07 rad in this sway) moves its centre by ~r x 0.07 = 1 mm; ground compliance adds less.
FOOTHOLD_SIGMA = 1e-3
NOISE_DEG, COUNTS = 0.01, 2 ** 16
KP, KD = 6.0, 0.2
TIMESTEP, CONTROL_DT, ESTIMATE_DT = 5e-4, 1e-3, 5e-2
#: Multi-start points of each forward displacement (the library's default for two unsensed joints is 96).
STARTS = 24
SETTLE, DURATION = 0.3, 2.0
#: Body sway: amplitudes [m] (x, y) and [rad] (roll, pitch), period [s].
SWAY, TILT, PERIOD = (0.02, 0.03), (0.05, 0.04), 2.0
FIGURE = "mujoco_solo.png"


def body_path(start: pin.SE3, t: np.ndarray) -> list[pin.SE3]:
    """Planned body poses (ground frame) at times ``t`` [s]: a sway about ``start``, from rest."""
    out = []
    for ti in np.atleast_1d(t):
        s = math.sin(2 * math.pi * ti / PERIOD) * min(ti / (0.25 * PERIOD), 1.0)
        c = (1 - math.cos(2 * math.pi * ti / PERIOD)) * 0.5
        R = start.rotation @ pin.rpy.rpyToMatrix(TILT[0] * s, TILT[1] * c, 0.0)
        out.append(pin.SE3(R, start.translation + np.array([SWAY[0] * c, SWAY[1] * s, 0.0])))
    return out


def foothold_covariance(stance: Stance, sol, sigma_f: float) -> np.ndarray:
    """First-order (6, 6) body-twist covariance [m^2, m rad, rad^2] from independent foothold errors of
    σ ``sigma_f`` [m] per axis: the contact error moves by -dF, so the unknowns by J_u^+ dF."""
    e, J = stance.contacts.errors_and_jacobian(sol.q)
    unknown = [stance.joints.index(n) for n in stance.joints if n not in sol.sensed_joints]
    idx_v = np.concatenate([leg.idx_v for leg in stance.legs])
    cols = np.concatenate([np.arange(6), idx_v[unknown]]).astype(int)
    P = np.linalg.pinv(J[:, cols])[:6]
    return sigma_f ** 2 * P @ P.T


@dataclass
class SoloRun:
    """What :func:`run` measured, one entry per estimate.

    Attributes:
        t: time [s] since the sway started.
        position_error, rotation_error: |estimate - MuJoCo truth| [m], [rad] (NaN without an estimate).
        position_sigma, rotation_sigma: predicted σ of those norms (encoders and footholds) [m], [rad].
        residual: least-squares residual of the estimate [m] (NaN without one).
        slip: MuJoCo's distance [m] of :data:`SLIP_FOOT` from its original foothold.
        reasons: ``(t, reason)`` of every estimate without a pose.
        reanchored: ``(t, foot, old foothold, new foothold, MuJoCo's foot then)`` of every re-anchoring [m].
        solve_s: time per forward displacement [s] (this machine).
    """

    t: np.ndarray
    position_error: np.ndarray
    rotation_error: np.ndarray
    position_sigma: np.ndarray
    rotation_sigma: np.ndarray
    residual: np.ndarray
    slip: np.ndarray
    reasons: list = field(default_factory=list)
    reanchored: list = field(default_factory=list)
    solve_s: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def within_3sigma(self) -> float:
        """Share of estimates (with a pose) whose errors are both inside 3σ."""
        ok = np.isfinite(self.position_error)
        inside = (self.position_error <= 3 * self.position_sigma) & (self.rotation_error <= 3 * self.rotation_sigma)
        return float(inside[ok].mean()) if ok.any() else float("nan")

    def summary(self) -> dict:
        """JSON-ready numbers."""
        ok = np.isfinite(self.position_error)
        return {"estimates": int(len(self.t)), "with_pose": int(ok.sum()), "within_3sigma": self.within_3sigma,
                "max_position_error_mm": 1e3 * float(np.nanmax(self.position_error)),
                "max_rotation_error_mdeg": 1e3 * math.degrees(float(np.nanmax(self.rotation_error))),
                "slip_mm": 1e3 * float(self.slip.max()),
                "refused": [(round(t, 3), r) for t, r in self.reasons[:3]],
                "reanchored": [(round(t, 3), f, np.round(o, 4).tolist(), np.round(n, 4).tolist())
                               for t, f, o, n, _ in self.reanchored],
                "median_solve_ms": 1e3 * float(np.median(self.solve_s))}


def find_slipped(robot, footholds: dict, sensed: dict, residual_tol: float, previous: pin.SE3):
    """The foot whose removal lets the other feet close their contacts best on these readings.

    Each foot is left out in turn and the others' forward displacement solved (still redundant: 9
    constraints for 7-8 unknowns); the foot whose removal leaves the smallest least-squares residual is
    the one that moved, and of that stance's poses the one nearest ``previous`` (the last estimate) is
    taken (a three-foot stance may have several).

    Returns:
        ``(foot, solution on the other feet)`` or ``(None, None)`` when no three feet fit.
    """
    best = None
    for foot in footholds:
        others = {f: p for f, p in footholds.items() if f != foot}
        st = Stance(robot, others)
        legs = set(st.joints)
        res = st.forward_displacement({n: v for n, v in sensed.items() if n in legs}, residual_tol=residual_tol,
                                      starts=STARTS)
        if res.solutions and (best is None or min(s.residual for s in res.solutions) < best[0]):
            near = min(res.solutions, key=lambda s: np.linalg.norm(pin.log6(previous.inverse() * s.pose).vector))
            best = (min(s.residual for s in res.solutions), foot, near)
    return (None, None) if best is None else best[1:]


def run(*, duration: float = DURATION, push_at: float = PUSH_AT, settle: float = SETTLE, noise_deg: float = NOISE_DEG, seed: int = 0,
        contact: Contact = Contact(radius=0.015, friction=(1.0, 0.05, 0.05), timeconst=0.002,
                                     noslip_iterations=20)) -> SoloRun:
    """Simulate the sway with a push on :data:`SLIP_FOOT` at ``push_at`` [s]; estimate every
    :data:`ESTIMATE_DT`.

    Args:
        duration: the sway's duration [s] (after ``settle`` [s] of standing).
        push_at: time of the push [s] (beyond ``duration``: no slip).
        noise_deg: encoder noise σ [deg].
        seed: noise seed.
        contact: the feet's MuJoCo contact.

    Returns:
        The :class:`SoloRun`.
    """
    robot = load("solo12")
    model = robot.model
    data = model.createData()
    probe = Stance(robot, {f: np.zeros(3) for f in FEET})
    q0 = probe.reference.copy()
    pin.framesForwardKinematics(model, data, q0)
    low = min(data.oMf[model.getFrameId(f)].translation[2] for f in FEET)
    q0[2] -= low                                          # feet on z = 0
    pin.framesForwardKinematics(model, data, q0)
    footholds = {f: data.oMf[model.getFrameId(f)].translation.copy() for f in FEET}
    stance = Stance(robot, footholds)
    names = list(stance.joints)
    sensed_names = [n for n in names if n not in BROKEN]
    start = pin.XYZQUATToSE3(q0[:7])
    # the plan: joints by inverse displacement every 50 ms, static torques at each
    t_plan = np.arange(0.0, duration + 0.05, 0.05)
    plan, ff = [], []
    v_idx = [model.joints[model.getJointId(n)].idx_v for n in names]
    for pose in body_path(start, t_plan):
        inv = stance.inverse_displacement(pose)
        plan.append([inv.angles[n] for n in names])
        ff.append(static_torques(model, stance.contacts.errors_and_jacobian(inv.q)[1], inv.q, v_idx)[0])
    plan, ff = np.array(plan), np.array(ff)

    plant = Plant(robot, FEET, contact=contact, ground_height=-contact.radius, timestep=TIMESTEP)
    plant.set_configuration(stance.inverse_displacement(start).q)
    enc = Encoders(math.radians(noise_deg), COUNTS, seed)
    sensed_idx = [names.index(n) for n in sensed_names]
    per_cycle = int(round(CONTROL_DT / TIMESTEP))
    every = int(round(ESTIMATE_DT / CONTROL_DT))
    estimate = plan[0].copy()
    prev = estimate.copy()
    anchored = dict(footholds)
    last_pose = start
    slip_origin = footholds[SLIP_FOOT].copy()
    rows, reasons, reanchored, solve_s = [], [], [], []
    n_cycles = int(round((settle + duration) / CONTROL_DT))
    for k in range(n_cycles):
        t = k * CONTROL_DT - settle
        reading = enc.read(plant.joint_positions(names))
        angles = estimate.copy()
        angles[sensed_idx] = reading[sensed_idx]
        rate = (angles - prev) / CONTROL_DT
        prev = angles
        s = min(max(t, 0.0) / 0.05, len(plan) - 1.000001)
        i, w = int(s), s - int(s)
        target = (1 - w) * plan[i] + w * plan[min(i + 1, len(plan) - 1)]
        tau = (1 - w) * ff[i] + w * ff[min(i + 1, len(plan) - 1)]
        plant.apply_torques(dict(zip(names, tau + KP * (target - angles) - KD * rate)))
        plant.push_foot(SLIP_FOOT, PUSH if push_at <= t < push_at + PUSH_FOR else (0.0, 0.0, 0.0))
        if t >= 0.0 and k % every == 0:
            sensed = {n: float(reading[names.index(n)]) for n in sensed_names}
            t0 = time.perf_counter()
            res = stance.forward_displacement(sensed, residual_tol=RESIDUAL_TOL, starts=STARTS)
            solve_s.append(time.perf_counter() - t0)
            slip = float(np.linalg.norm(plant.foot_positions()[FEET.index(SLIP_FOOT)] - slip_origin))
            true = plant.body_pose()
            if res.solutions:
                # several poses may fit: the one continuing the last estimate
                sol = min(res.solutions, key=lambda c: np.abs([c.angles[n] for n in names] - estimate).max())
                e = pose_error(model, true, sol.pose)
                cov = sol.covariance(enc.effective_sigma) + foothold_covariance(stance, sol, FOOTHOLD_SIGMA)
                sp, sr = sigma_bounds(cov)
                estimate = np.array([sol.angles[n] for n in names])
                last_pose = sol.pose
                rows.append((t, np.linalg.norm(e[:3]), np.linalg.norm(e[3:]), sp, sr, sol.residual, slip))
            else:
                reasons.append((t, res.reason))
                rows.append((t, np.nan, np.nan, np.nan, np.nan, np.nan, slip))
                foot, sol3 = find_slipped(robot, anchored, sensed, RESIDUAL_TOL, last_pose)
                if foot is not None:
                    q = sol3.q.copy()
                    for n in names:           # the slipped leg's joints: readings, else the last estimate
                        if n not in sol3.angles:
                            j = model.joints[model.getJointId(n)]
                            q[j.idx_q] = sensed.get(n, estimate[names.index(n)])
                    pin.framesForwardKinematics(model, data, q)
                    new = data.oMf[model.getFrameId(foot)].translation.copy()
                    ground = np.mean([p[2] for f, p in anchored.items() if f != foot])
                    if abs(new[2] - ground) <= LANDED:
                        reanchored.append((t, foot, anchored[foot].copy(), new,
                                           plant.foot_positions()[FEET.index(foot)]))
                        anchored[foot] = new
                        stance = Stance(robot, anchored)
        plant.step(per_cycle)
    a = np.array(rows, dtype=float)
    return SoloRun(a[:, 0], a[:, 1], a[:, 2], a[:, 3], a[:, 4], a[:, 5], a[:, 6], reasons, reanchored,
                   np.array(solve_s))


def write_figure(res: SoloRun, path) -> str:
    """Position and rotation error with 3σ bands, residual, and the slipping foot's displacement."""
    return figure(path, res.t, [("position error", "mm", 1e3 * res.position_error, 3e3 * res.position_sigma),
                                ("rotation error", "mdeg", 1e3 * np.degrees(res.rotation_error),
                                 3e3 * np.degrees(res.rotation_sigma)),
                                ("least-squares residual", "mm", 1e3 * res.residual, None),
                                (f"{SLIP_FOOT} slip", "mm", 1e3 * res.slip, None)],
                  title=f"solo12 in MuJoCo, {len(BROKEN)} broken encoders: Stance vs MuJoCo truth "
                        f"(gaps: no pose, slip detected)")


def register(subparsers) -> None:
    """Add ``mujoco-solo`` to ``stridyn study``'s sub-commands."""
    p = subparsers.add_parser("mujoco-solo", help="solo12 in MuJoCo: Stance pose vs truth, a foot slip detected",
                              description=__doc__.split("\n\n")[0])
    p.add_argument("--duration", type=float, default=DURATION, metavar="S",
                   help=f"duration of the sway [s] (default {DURATION})")
    p.add_argument("--push-at", type=float, default=PUSH_AT, metavar="S",
                   help=f"time of the push on {SLIP_FOOT} [s] (default {PUSH_AT})")
    add_seed_arguments(p)
    add_sweep_arguments(p)
    p.add_argument("-o", "--output", default="figures", metavar="DIR",
                   help=f"folder for the figure {FIGURE} (default: figures)")
    p.set_defaults(func=_cli)


def _summary(seed: int, **kwargs) -> dict:
    """One run's :meth:`SoloRun.summary`, numbers only (a sweep point): the refusals and re-anchorings
    as counts."""
    res = run(seed=int(seed), **kwargs)
    numbers = {k: v for k, v in res.summary().items() if isinstance(v, (int, float))}
    return {**numbers, "refused": len(res.reasons), "reanchored": len(res.reanchored)}


def _cli(args) -> int:
    return seeded_study(args, "mujoco-solo", run, _summary, write_figure, FIGURE,
                        duration=args.duration, push_at=args.push_at)
