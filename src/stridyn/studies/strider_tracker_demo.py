"""``make demo`` step: a tracked posture change with one sensor switched off halfway (paper §3.2's case).

STriDER lowers and tilts its body on fixed footholds while a :class:`~stridyn.strider.forward.tracker.PoseTracker`
estimates the pose from encoder readings with 0.01° of noise. It starts with seven sensed joints
(3-2-2: redundant, the least-squares pose) and halfway one more encoder is switched off (2-2-2: six
readings, the degree-16 case). Reported: the tracker's error against the true pose at every cycle
beside its first-order 3σ bound from :meth:`Solution.covariance`, what the tracker said, and the time
per update.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

from stridyn.strider.inverse import inverse_displacement
from stridyn.strider.model.pose import BodyPose
from stridyn.strider.model.robot import Strider
from stridyn.strider.workspace.sampling import random_stance
from stridyn.strider.forward.sensing import sensed_from_angles
from stridyn.strider.forward.tracker import PoseTracker

#: Unsensed joints before and after the switch-off (encoder of Θ31, leg 1 knee J3, lost halfway).
BEFORE = ((2, 3), (3, 4))
AFTER = ((1, 3), (2, 3), (3, 4))
#: Encoder noise [deg].
NOISE_DEG = 0.01
#: Figure written in the figures folder.
FIGURE = "tracker_posture_change.png"


def trajectory(robot, n: int, seed: int = 12) -> tuple[np.ndarray, list[BodyPose]]:
    """Footholds (3, 3) [m] and ``n`` body poses (ground frame): a 4 cm descent with a 3° tilt."""
    pose, feet, _ = random_stance(robot, np.random.default_rng(seed))
    poses = []
    for s in np.linspace(0.0, 1.0, n):
        tilt = pin.exp3(np.array([math.radians(3.0) * s, 0.0, 0.0]))
        poses.append(BodyPose(pose.rotation @ tilt, pose.translation + np.array([0.0, 0.0, -0.04 * s])))
    return feet, poses


def demo(out_dir: Path, figures_dir: Path, *, quick: bool) -> tuple[dict, str]:
    """Run the tracked posture change; write the error figure; return (report, text).

    Args:
        out_dir: output folder (unused: no scene).
        figures_dir: folder for :data:`FIGURE` (created).
        quick: 40 cycles instead of 120.
    """
    robot = Strider()
    n = 40 if quick else 120
    feet, poses = trajectory(robot, n)
    rng = np.random.default_rng(7)
    sigma = math.radians(NOISE_DEG)
    tracker = PoseTracker(robot, feet, BEFORE, initial=poses[0])
    errors, bounds, cases, statuses, times = [], [], [], [], []
    for k, pose in enumerate(poses):
        uns = BEFORE if k < n // 2 else AFTER
        th = inverse_displacement(robot, pose, feet)
        sensed = sensed_from_angles(th + rng.normal(0.0, sigma, (3, 3)), uns)
        t0 = time.perf_counter()
        sol = tracker.update(sensed)
        times.append(time.perf_counter() - t0)
        err = pin.difference(robot.model, robot.q_from(pose, th), sol.q)[:6]
        cov = sol.covariance(sigma)
        errors.append(float(np.linalg.norm(err[:3])))
        bounds.append(float(3.0 * math.sqrt(np.trace(cov[:3, :3]))))
        cases.append(tracker.pattern.case)
        statuses.append(tracker.status)
    errors_mm = 1e3 * np.array(errors)
    bounds_mm = 1e3 * np.array(bounds)
    switch = n // 2
    _figure(Path(figures_dir) / FIGURE, errors_mm, bounds_mm, switch)
    report = {
        "cycles": n, "noise_deg": NOISE_DEG, "switch_cycle": switch,
        "cases": [cases[0], cases[-1]],
        "max_error_mm": {"before": float(errors_mm[:switch].max()), "after": float(errors_mm[switch:].max())},
        "within_3sigma": int(np.sum(errors_mm <= bounds_mm)),
        "branch_lost": int(sum(s.startswith("branch lost") or "; branch lost" in s for s in statuses)),
        "full_solves": tracker.full_solves,
        "statuses": sorted(set(s.split(" (")[0] for s in statuses)),
        "figure": FIGURE,
    }
    text = (f"tracked posture change ({n} cycles, {NOISE_DEG} deg encoder noise): {cases[0]} then, from cycle "
            f"{switch}, {cases[-1]} (encoder of Θ31 off)\n"
            f"  position error max {report['max_error_mm']['before']:.3f} mm before, "
            f"{report['max_error_mm']['after']:.3f} mm after; within the 3σ bound in "
            f"{report['within_3sigma']}/{n} cycles; branch lost {report['branch_lost']} times; "
            f"{tracker.full_solves} full solves\n"
            f"  wrote figure: {Path(figures_dir) / FIGURE}")
    # the time per update varies with the machine: printed, not put in the (reproducible) report
    text += f"\n  median update {1e3 * float(np.median(times[1:])):.2f} ms (this machine, now)"
    return report, text


def _figure(path: Path, errors_mm: np.ndarray, bounds_mm: np.ndarray, switch: int) -> None:
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    path.parent.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(6.4, 3.2))
    k = np.arange(len(errors_mm))
    ax.plot(k, errors_mm, ".-", color="#1f5fa8", label="tracker position error")
    ax.plot(k, bounds_mm, "--", color="#8c8c8c", label="first-order 3σ bound")
    ax.axvline(switch, color="#d1432e", lw=1)
    ax.text(switch, ax.get_ylim()[1] * 0.95, " encoder Θ31 off", color="#d1432e", va="top", fontsize=8)
    ax.set_xlabel("control cycle")
    ax.set_ylabel("|Δ body position| [mm]")
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)


__all__ = ["demo", "trajectory", "BEFORE", "AFTER", "NOISE_DEG", "FIGURE"]
