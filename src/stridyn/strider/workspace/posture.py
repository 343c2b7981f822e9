"""Posture changes of STriDER with its feet down: is the body path from one pose to another feasible?

A gait planner asks this before a posture change (e.g. pushing the centre of gravity forward before a
step, paper FIG. 2 (b)). The body follows the SE(3) geodesic between the two poses,
``M(t) = M_start exp6(t log6(M_start^-1 M_goal))`` (constant body twist, Pinocchio's ``log6`` /
``exp6``), sampled at ``steps + 1`` poses; each sample is mapped by :func:`stridyn.strider.workspace.maps.
pose_map` (reach, stability, conditioning of a sensing pattern), and the first sample where one of them
fails is reported with what failed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from stridyn._validation import as_count, as_float_array, as_positive
from stridyn.strider.model.pose import BodyPose
from stridyn.strider.model.stability import reports
from stridyn.strider.workspace.maps import PAPER_UNSENSED, PoseMap, pose_arrays, pose_map

#: Default conditioning threshold on σ_min (Jacobian units, [-] and [m]): the forward solver's own
#: ``near_singular`` flag (:data:`stridyn.strider.forward.displacement.SINGULAR_TOL`).
SIGMA_THRESHOLD = 1e-3
#: Most path segments one call samples (each sample is an inverse and a forward displacement).
MAX_STEPS = 100_000


@dataclass(frozen=True)
class PathFailure:
    """The first sample of a path where a check fails.

    Attributes:
        index: sample index (0 = start).
        t: path parameter in [0, 1].
        check: ``"reach"``, ``"stability"`` or ``"conditioning"``.
        legs: the legs (1-3) that cannot reach (``"reach"`` only; else empty).
        detail: one sentence: the gap per leg [m], the failed stability criteria, or σ_min.
    """

    index: int
    t: float
    check: str
    legs: tuple[int, ...]
    detail: str


@dataclass(frozen=True)
class PosturePath:
    """A sampled body path and its checks.

    Attributes:
        t: (n,) path parameter in [0, 1] of each sample.
        poses: the n :class:`BodyPose` s along the geodesic (body frame in the ground frame).
        map: the :class:`~stridyn.strider.workspace.maps.PoseMap` of the samples: ``angles`` (n, 3, 3) [rad]
            (NaN where unreachable), ``leg_margin`` [m], ``min_singular_value``, ``com_margin`` [m], ...
        sigma_threshold: σ_min under which a sample counts as ill conditioned.
        unreachable, unstable, ill_conditioned: the first failure of each check, or None.
    """

    t: np.ndarray
    poses: list
    map: PoseMap
    sigma_threshold: float
    unreachable: PathFailure | None
    unstable: PathFailure | None
    ill_conditioned: PathFailure | None

    @property
    def angles(self) -> np.ndarray:
        """(n, 3, 3) joint angles [rad] along the path (NaN where unreachable)."""
        return self.map.angles

    @property
    def first_failure(self) -> PathFailure | None:
        """The earliest failure of any check (reach before stability before conditioning on a tie)."""
        found = [f for f in (self.unreachable, self.unstable, self.ill_conditioned) if f is not None]
        return min(found, key=lambda f: f.index) if found else None

    @property
    def feasible(self) -> bool:
        """Every sample is reachable, stable and well conditioned."""
        return self.first_failure is None

    def __repr__(self) -> str:
        f = self.first_failure
        return (f"PosturePath(samples={len(self.t)}, feasible={self.feasible}"
                + (f", first failure at t={f.t:.3g} ({f.check}): {f.detail}" if f else "") + ")")


def geodesic(start: BodyPose, goal: BodyPose, t) -> list[BodyPose]:
    """Poses on the SE(3) geodesic ``start exp6(t log6(start^-1 goal))`` for parameters ``t`` in [0, 1].

    The body twist is constant in the body frame: the body centre moves on a helix (a straight line
    when the orientation does not change) and the orientation turns about one fixed axis.
    """
    t = as_float_array(t, "t", (None,))
    Ms, Mg = pin.SE3(start.rotation, start.translation), pin.SE3(goal.rotation, goal.translation)
    xi = pin.log6(Ms.inverse() * Mg)
    out = []
    for s in t:
        M = Ms * pin.exp6(pin.Motion(float(s) * xi.vector))
        out.append(BodyPose._trusted(M.rotation, M.translation))
    return out


def _as_pose(pose, name: str) -> BodyPose:
    if isinstance(pose, BodyPose):
        return pose
    R, p = pose_arrays(as_float_array(pose, name, (4, 4))[None])
    return BodyPose(R[0], p[0])


def posture_path(robot, feet, start, goal, *, steps: int = 50, elbow: str = "down", sensing=PAPER_UNSENSED,
                 sigma_threshold: float = SIGMA_THRESHOLD) -> PosturePath:
    """Check a posture change: the body on the SE(3) geodesic from ``start`` to ``goal``, feet fixed.

    Args:
        robot: the :class:`~stridyn.strider.model.robot.Strider`.
        feet: (3, 3) footholds in the ground frame [m].
        start, goal: body poses (:class:`BodyPose` or (4, 4) transforms, ground frame, [m]).
        steps: number of path segments (``steps + 1`` samples, both ends included), in
            [1, :data:`MAX_STEPS`] (10⁵).
        elbow: inverse displacement branch, ``"down"`` or ``"up"``.
        sensing: the unsensed ``(leg, joint)`` pairs of the sensing pattern whose conditioning is
            checked (default the paper's 2-2-2).
        sigma_threshold: a sample with σ_min below this is ill conditioned (> 0; Jacobian units).

    Returns:
        The :class:`PosturePath`: per-sample angles and margins, and the first failure of each check.

    Raises:
        InputError: bad poses, feet, steps or threshold; SensingError: bad ``sensing``.
    """
    steps = as_count(steps, "steps", low=1, cap=MAX_STEPS, what="path segments")
    sigma_threshold = as_positive(sigma_threshold, "sigma_threshold")
    start, goal = _as_pose(start, "start"), _as_pose(goal, "goal")
    t = np.linspace(0.0, 1.0, int(steps) + 1)
    poses = geodesic(start, goal, t)
    m = pose_map(robot, feet, poses, unsensed=sensing, elbow=elbow)

    unreachable = unstable = ill = None
    bad = np.flatnonzero(~m.reachable)
    if bad.size:
        i = int(bad[0])
        legs = tuple(int(k) + 1 for k in np.flatnonzero(~m.reached[i]))
        detail = "; ".join(f"leg {leg}: foothold {m.gap[i, leg - 1]:.4g} m outside its reach" for leg in legs)
        unreachable = PathFailure(i, float(t[i]), "reach", legs, detail)
    bad = np.flatnonzero(m.reachable & ~m.stable)
    if bad.size:
        i = int(bad[0])
        q = robot.q_from(poses[i], m.angles[i])
        rep = reports(poses[i].translation[None], robot.center_of_mass(q)[None], np.asarray(m.feet))[0]
        unstable = PathFailure(i, float(t[i]), "stability", (), "; ".join(rep.reasons))
    bad = np.flatnonzero(m.reachable & (m.min_singular_value < sigma_threshold))
    if bad.size:
        i = int(bad[0])
        ill = PathFailure(i, float(t[i]), "conditioning", (),
                          f"σ_min = {m.min_singular_value[i]:.3g} < {sigma_threshold:g} for unsensed {m.unsensed}")
    return PosturePath(t, poses, m, sigma_threshold, unreachable, unstable, ill)
