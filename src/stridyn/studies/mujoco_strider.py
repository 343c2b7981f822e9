"""STriDER in MuJoCo: a posture change observed by the PoseTracker (:class:`~stridyn.strider.PoseTracker`) from noisy encoders.

STriDER (its Xacro, as Pinocchio reads it) stands on its three feet in MuJoCo: by default each foot
a ball joint on the ground (a MuJoCo ``connect`` equality, the paper's 3-SRRR), or (``contact``) a
sphere on the ground with friction, which rolls and creeps by millimetres under load and so moves
the footholds the estimator assumes fixed. It pushes its centre of gravity forward (paper FIG. 2 (b)) along
:func:`stridyn.strider.posture_path`: the planned joint angles of the inverse displacement, in time
by a minimum-jerk profile, are tracked by joint-space PD plus the static torques of the planned
posture (Pinocchio gravity balanced by vertical foot forces,
:func:`~stridyn.studies.mujoco_plant.static_torques`). One encoder per
leg is dropped (2-2-2, :data:`UNSENSED`); the other six are read from MuJoCo
with Gaussian noise and quantisation (:class:`~stridyn.studies.mujoco_plant.Encoders`), and the
tracker estimates the body pose every control cycle. The PD loop of an unsensed joint closes on the
tracker's previous estimate of it. The footholds the tracker uses are surveyed once, after the feet
have settled into the compliant ground.

Compared with MuJoCo's true body pose: the error and its first-order 3σ band from
:meth:`Solution.covariance` at the encoders' effective σ (noise and quantisation), branch losses and
the time per update.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

from stridyn.errors import SolverError
from stridyn.strider import PAPER_FEET, PAPER_POSE, BodyPose, PoseTracker, Strider, Tripod, posture_path
from stridyn.studies.mujoco_plant import (Contact, Encoders, Plant, add_seed_arguments, add_sweep_arguments, figure,
                                         pose_error, seeded_study, sigma_bounds, static_torques)

#: The 2-2-2 sensing: the unsensed (leg, joint) pairs. The knee-to-foot joint J4 of every leg: of the 27
#: 2-2-2 patterns the best conditioned along this path (smallest σ_min 0.45, :func:`posture_path`'s
#: map). The paper's pattern (:data:`PAPER_UNSENSED`, J2 / J3 / J4 of legs 1 / 2 / 3) passes within
#: σ_min 0.006 of a singularity on it: two of its real solutions are 3 cm apart at the start pose and
#: encoder noise makes them merge into a complex pair (no real pose near the truth).
UNSENSED = ((1, 4), (2, 4), (3, 4))
PAPER_UNSENSED = ((1, 2), (2, 3), (3, 4))
#: The posture change's goal body position [m] (Table 3's orientation kept): the body pushed toward -x,
#: over the edge P2-P3 of the support triangle, short of where it would tip.
GOAL = (-0.2, 0.0, 1.5)
#: Path samples of :func:`stridyn.strider.posture_path`.
PATH_STEPS = 40
#: Encoder noise [deg] and counts per turn.
NOISE_DEG = 0.01
COUNTS = 2 ** 16
#: PD gains [N m/rad], [N m s/rad]; an unsensed joint's PD (on the tracker's estimate) scaled by UNSENSED_GAIN.
KP, KD = 300.0, 10.0
UNSENSED_GAIN = 0.0
#: Physics step, control (and estimation) period [s].
TIMESTEP, CONTROL_DT = 5e-4, 2e-3
#: Settling before, duration of, and hold after the posture change [s].
SETTLE, MOVE, HOLD = 0.5, 2.0, 0.3
FIGURE = "mujoco_strider.png"


def _joint_names() -> list[str]:
    return [f"leg{leg}_J{j}" for leg in (1, 2, 3) for j in (2, 3, 4)]


def min_jerk(s: float) -> float:
    """Minimum-jerk time scaling of ``s`` in [0, 1] (zero velocity and acceleration at both ends)."""
    s = min(max(s, 0.0), 1.0)
    return s ** 3 * (10.0 - 15.0 * s + 6.0 * s * s)


@dataclass
class StriderRun:
    """What :func:`run` measured, one entry per control cycle (after settling).

    Attributes:
        t: time [s] since the posture change started.
        position_error, rotation_error: |error| of the tracker's body pose vs MuJoCo's, [m] and [rad].
        position_sigma, rotation_sigma: first-order σ of those norms (:func:`sigma_bounds`), [m], [rad].
        body: MuJoCo's true body position [m] (n, 3).
        branch_lost: per cycle, the tracker's ``branch_lost``.
        update_s: time of each ``PoseTracker.update`` [s] (this machine).
        foot_drift: largest distance [m] of a MuJoCo foot from its surveyed foothold, per cycle.
        sigma: the encoders' effective σ [rad].
        footholds: the surveyed footholds (3, 3) [m].
        full_solves: the tracker's full solves.
        statuses: the distinct statuses of updates that were not plainly "tracked".
        failures: ``(t, message)`` of updates where no pose fit the readings (no estimate that cycle).
    """

    t: np.ndarray
    position_error: np.ndarray
    rotation_error: np.ndarray
    position_sigma: np.ndarray
    rotation_sigma: np.ndarray
    body: np.ndarray
    branch_lost: np.ndarray
    update_s: np.ndarray
    foot_drift: np.ndarray
    sigma: float
    footholds: np.ndarray
    full_solves: int
    statuses: list = field(default_factory=list)
    failures: list = field(default_factory=list)

    @property
    def within_3sigma(self) -> float:
        """Share of cycles whose position and rotation errors are both inside 3σ."""
        ok = (self.position_error <= 3 * self.position_sigma) & (self.rotation_error <= 3 * self.rotation_sigma)
        return float(ok.mean())

    def summary(self) -> dict:
        """JSON-ready numbers."""
        return {"cycles": int(len(self.t)), "within_3sigma": self.within_3sigma,
                "branch_losses": int(self.branch_lost.sum()), "full_solves": int(self.full_solves),
                "failed_updates": len(self.failures),
                "max_position_error_mm": 1e3 * float(self.position_error.max()),
                "median_position_sigma_mm": 1e3 * float(np.median(self.position_sigma)),
                "max_rotation_error_mdeg": 1e3 * math.degrees(float(self.rotation_error.max())),
                "max_foot_drift_mm": 1e3 * float(self.foot_drift.max()),
                "body_travel_m": float(np.linalg.norm(self.body[-1] - self.body[0])),
                "median_update_ms": 1e3 * float(np.median(self.update_s[1:]))}


def run(*, goal=GOAL, move: float = MOVE, settle: float = SETTLE, hold: float = HOLD, unsensed=UNSENSED, noise_deg: float = NOISE_DEG, counts: int = COUNTS, seed: int = 0,
        contact: Contact = Contact(pivot=True, radius=0.02, timeconst=0.002)) -> StriderRun:
    """Simulate the posture change in MuJoCo and track it.

    Args:
        goal: goal body position [m] (orientation of paper Table 3 kept).
        unsensed: the (leg, joint) pairs without encoder (default :data:`UNSENSED`).
        move: duration of the posture change [s].
        settle, hold: standing still before (the feet settle, then the footholds are surveyed) and after it [s].
        noise_deg: encoder noise σ [deg].
        counts: encoder counts per turn.
        seed: noise seed.
        contact: the feet's MuJoCo contact.

    Returns:
        The :class:`StriderRun`.

    Raises:
        SolverError: the planned path is infeasible (its first failure named).
    """
    robot = Strider()
    model = robot.model
    names = _joint_names()
    path = posture_path(robot, PAPER_FEET, PAPER_POSE, BodyPose(PAPER_POSE.rotation, np.asarray(goal, float)),
                        steps=PATH_STEPS)
    if not path.feasible:
        raise SolverError(f"posture change to {list(goal)} infeasible: {path.first_failure}", path.first_failure)
    plan = path.angles.reshape(len(path.t), 9)
    tripod = Tripod(robot, PAPER_FEET)
    idx_v = np.asarray(robot.idx_v).ravel()
    ff = []
    for p, a in zip(path.poses, plan):
        q = robot.q_from(p, a.reshape(3, 3))
        ff.append(static_torques(model, tripod.jacobian(q), q, idx_v)[0])
    ff = np.array(ff)
    plant = Plant(robot.description, [f"leg{i}_foot" for i in (1, 2, 3)], contact=contact,
                  ground_height=-contact.radius, timestep=TIMESTEP)
    plant.set_configuration(robot.q_from(PAPER_POSE, plan[0].reshape(3, 3)))
    enc = Encoders(math.radians(noise_deg), counts, seed)
    unsensed = tuple((int(leg), int(j)) for leg, j in unsensed)
    sensed_idx = [k for k, n in enumerate(names) if (int(n[3]), int(n[-1])) not in unsensed]
    unsensed_idx = [k for k in range(9) if k not in sensed_idx]
    per_cycle = int(round(CONTROL_DT / TIMESTEP))

    def desired(t: float) -> tuple[np.ndarray, np.ndarray]:
        s = min_jerk(t / move) * (len(plan) - 1)
        i = min(int(s), len(plan) - 2)
        w = s - i
        return (1 - w) * plan[i] + w * plan[i + 1], (1 - w) * ff[i] + w * ff[i + 1]

    estimate = plan[0].copy()
    gain = np.where(np.isin(np.arange(9), sensed_idx), 1.0, UNSENSED_GAIN)

    def servo(steps: int, target: np.ndarray, tau_ff: np.ndarray) -> None:
        """The joint drives at the physics rate: PD on the readings (an unsensed joint's on the estimate),
        damping on the drive's velocity, plus the planned static torques."""
        for _ in range(steps):
            angles = estimate.copy()
            angles[sensed_idx] = enc.read(plant.joint_positions(names))[sensed_idx]
            pd = KP * (target - angles) - KD * plant.joint_velocities(names)
            plant.apply_torques(dict(zip(names, tau_ff + gain * pd)))
            plant.step()
    tracker = None
    rows, failures = [], []
    t_total = settle + move + hold
    n_cycles = int(round(t_total / CONTROL_DT))
    for k in range(n_cycles):
        t = k * CONTROL_DT - settle
        reading = enc.read(plant.joint_positions(names))
        target, tau_ff = desired(max(t, 0.0))
        if t >= 0.0:
            if tracker is None:   # survey the footholds once the feet have settled
                footholds = plant.foot_positions()
                tracker = PoseTracker(robot, footholds, unsensed, initial=PAPER_POSE)
            sensed = {(int(names[i][3]), int(names[i][-1])): float(reading[i]) for i in sensed_idx}
            t0 = time.perf_counter()
            try:
                sol = tracker.update(sensed)
            except SolverError as err:     # no pose fits: recorded, the controller keeps its last estimate
                failures.append((t, str(err)))
                servo(per_cycle, target, tau_ff)
                continue
            dt = time.perf_counter() - t0
            estimate = np.asarray(sol.q)[np.asarray(robot.idx_q).ravel()]
            true = plant.body_pose()
            est = pin.XYZQUATToSE3(sol.q[:7])
            e = pose_error(model, true, est)
            sp, sr = sigma_bounds(sol.covariance(enc.effective_sigma))
            drift = float(np.linalg.norm(plant.foot_positions() - footholds, axis=1).max())
            rows.append((t, np.linalg.norm(e[:3]), np.linalg.norm(e[3:]), sp, sr, *true.translation,
                         tracker.branch_lost, dt, drift))
            if tracker.status != "tracked":
                statuses_append = tracker.status
                rows[-1] = rows[-1] + (statuses_append,)
        servo(per_cycle, target, tau_ff)
    a = np.array([r[:11] for r in rows], dtype=float)
    statuses = sorted({r[11] for r in rows if len(r) > 11})
    return StriderRun(a[:, 0], a[:, 1], a[:, 2], a[:, 3], a[:, 4], a[:, 5:8], a[:, 8].astype(bool), a[:, 9],
                      a[:, 10], enc.effective_sigma, footholds, tracker.full_solves, statuses, failures)


def write_figure(res: StriderRun, path) -> str:
    """Position and rotation error with the 3σ bands, and the feet's drift, against time."""
    return figure(path, res.t, [("position error", "mm", 1e3 * res.position_error, 3e3 * res.position_sigma),
                                ("rotation error", "mdeg", 1e3 * np.degrees(res.rotation_error),
                                 3e3 * np.degrees(res.rotation_sigma)),
                                ("foot drift from survey", "mm", 1e3 * res.foot_drift, None)],
                  title=f"STriDER in MuJoCo, 2-2-2, PoseTracker vs MuJoCo truth ({res.within_3sigma:.1%} inside 3σ)")


def register(subparsers) -> None:
    """Add ``mujoco-strider`` to ``stridyn study``'s sub-commands."""
    p = subparsers.add_parser("mujoco-strider", help="STriDER posture change in MuJoCo, PoseTracker vs truth",
                              description="STriDER in MuJoCo: a posture change observed by PoseTracker from noisy encoders.")
    p.add_argument("--move", type=float, default=MOVE, metavar="S",
                   help=f"duration of the posture change [s] (default {MOVE})")
    p.add_argument("--noise-deg", type=float, default=NOISE_DEG, metavar="DEG",
                   help=f"encoder noise σ [deg] (default {NOISE_DEG})")
    add_seed_arguments(p)
    add_sweep_arguments(p)
    p.add_argument("-o", "--output", default="figures", metavar="DIR",
                   help=f"folder for the figure {FIGURE} (default: figures)")
    p.set_defaults(func=_cli)


def _summary(seed: int, **kwargs) -> dict:
    """One run's :meth:`StriderRun.summary` (numbers only: a sweep point)."""
    return run(seed=int(seed), **kwargs).summary()


def _cli(args) -> int:
    return seeded_study(args, "mujoco-strider", run, _summary, write_figure, FIGURE,
                        move=args.move, noise_deg=args.noise_deg)
