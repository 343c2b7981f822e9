"""Forward displacement of STriDER: body pose(s) from sensed joint angles and known footholds (§3.2).

Every method produces candidate joint-angle sets; one shared pipeline, :func:`finalize`, turns them
into verified :class:`Solution` s: a loop-closure polish of the unsensed angles, pose from the body-frame
feet (eqs 9-10), evaluation on the Pinocchio tripod constraints (Gauss-Newton on them, sensed joints
locked, where needed), the constraint residual, the smallest singular value of the constraint Jacobian
over the unknowns, stability, de-duplication and a deterministic order. Methods: ``"3-3-3"`` (closed form, eqs 9-10), ``"numeric"`` (multi-start, any
pattern, :mod:`stridyn.strider.numeric`), ``"analytic"`` (:mod:`stridyn.strider.analytic`).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from stridyn._validation import as_float_array, as_positive, check_option
from stridyn.errors import InputError, SensingError, SolverError
from stridyn.strider import numeric
from stridyn.strider.inverse import wrap_angle
from stridyn.strider.chains import leg_chains
from stridyn.strider.pose import BodyPose, rigid_fit, rotation_angle, triangle_frame
from stridyn.strider.sensing import SensingPattern, classify
from stridyn.strider.stability import reports as stability_reports
from stridyn.strider.tripod import Tripod

METHODS = ("auto", "numeric", "analytic", "3-3-3")
#: A polished candidate is a solution when every foot is within this of its foothold [m] (the spec's
#: 1e-10 m; Pinocchio's Gauss-Newton brings exact solutions to ~1e-15 m).
RESIDUAL_TOL = 1e-10
#: A solution whose min_singular_value is below this is flagged ``near_singular`` (Jacobian units,
#: [m] and [m/rad]; generic stances have 0.05-0.5).
SINGULAR_TOL = 1e-3
#: Two solutions are the same pose when :meth:`BodyPose.distance` is below this ([m] + [rad]).
DUPLICATE_TOL = 1e-7


@dataclass(frozen=True, eq=False)
class Solution:
    """One forward displacement solution.

    Attributes:
        angles: (3, 3) all joint angles [rad] in (-pi, pi], rows legs 1-3, columns Θ2, Θ3, Θ4.
        pose: body frame in the ground frame.
        residual: largest foot-to-foothold distance from the Pinocchio tripod constraints [m].
        min_singular_value: smallest singular value of the constraint Jacobian restricted to the
            unknowns (free flyer + unsensed joints); near 0 = near a singular configuration.
        stable: all stability criteria hold (:mod:`stridyn.strider.stability`).
        reasons: the failed stability criteria, one sentence each.
        q: the Pinocchio configuration (nq,).
        margins: stability margins [m]: ``body_height``, ``body_margin``, ``com_margin``.
        twins: other (3, 3) joint-angle sets [rad] that give the same pose (e.g. elbow up and down of a
            leg whose parallel J3, J4 are both unsensed); ``angles`` is the least folded of them
            (smallest sum of |angle|).
    """

    angles: np.ndarray
    pose: BodyPose
    residual: float
    min_singular_value: float
    stable: bool
    reasons: list[str]
    q: np.ndarray
    margins: dict = field(default_factory=dict)
    twins: list = field(default_factory=list)

    @property
    def near_singular(self) -> bool:
        """True when ``min_singular_value < SINGULAR_TOL``: the sensed joints barely determine this pose
        (a nearby solution may merge with it; sensor noise moves it a lot)."""
        return self.min_singular_value < SINGULAR_TOL


@dataclass(frozen=True)
class ForwardResult:
    """All forward displacement solutions of one sensing pattern.

    Attributes:
        case: the pattern's case, e.g. ``"2-2-2"``.
        subcase: ``"sphere"``, ``"torus"``, ``"plane"`` for 3-3-1 / 3-2-1, else ``None``.
        solutions: the verified real solutions, deterministically ordered.
        n_total: number of complex solutions (real included) where the method counts them, else ``None``.
        method: the method that produced them.
        pattern: the :class:`SensingPattern`.
    """

    case: str
    subcase: str | None
    solutions: list[Solution]
    n_total: int | None
    method: str
    pattern: SensingPattern


def _unknown_v(robot, pattern: SensingPattern) -> np.ndarray:
    """Velocity columns that move while polishing: the free flyer and the unsensed joints."""
    return np.array(list(range(6)) + [int(robot.idx_v[leg - 1, j - 2]) for leg, j in numeric.unknowns(pattern)],
                    dtype=int)


def finalize(robot, pattern: SensingPattern, feet, candidate_angles, *, tripod: Tripod | None = None,
             residual_tol: float = RESIDUAL_TOL, polish_iter: int = 4) -> list[Solution]:
    """Verified, polished, de-duplicated solutions from candidate joint angles.

    Pipeline: the sensed angles are re-imposed, the unsensed ones polished by a few Gauss-Newton steps
    on the loop-closure (side-length) equations (:func:`stridyn.strider.numeric.newton`), the pose is
    recovered from the body-frame feet (eqs 9-10, :func:`~stridyn.strider.pose.rigid_fit`), and every
    candidate is then evaluated on the Pinocchio tripod constraints; one whose Pinocchio residual is
    still above 1e-12 m gets Gauss-Newton steps on those constraints (sensed joints locked) before the
    residual test. :func:`finalize_batch` does the same for many stances at once.

    Args:
        robot: the :class:`~stridyn.strider.robot.Strider`.
        pattern: the sensing pattern (its sensed joints stay locked while polishing).
        feet: (3, 3) footholds in the ground frame [m].
        candidate_angles: (n, 3, 3) or list of (3, 3) joint angles [rad] (sensed and solved).
        tripod: a :class:`Tripod` to reuse (its anchors are moved to ``feet``; built if omitted).
        residual_tol: largest accepted foot error after polishing [m]; raise it for noisy redundant
            sensing, where the feet cannot all be matched exactly.
        polish_iter: Gauss-Newton iterations at most per candidate (each stage).

    Returns:
        Solutions with ``residual <= residual_tol``, no two the same pose, sorted by angles then position.
        Joint-space twins (one pose reached by two sets of unsensed angles, e.g. (Θ2, Θ3) and
        (Θ2 + pi, ...) when the unsensed pair intersects) count once: the first in the sort order is kept.

    Raises:
        DegenerateGeometryError: collinear or coincident footholds (or candidate feet).
        InputError: bad shapes.
    """
    if isinstance(candidate_angles, (list, tuple)) and len(candidate_angles) == 0:
        cands = np.zeros((0, 3, 3))
    else:
        cands = as_float_array(candidate_angles, "candidate_angles", (3, 3), batch=True).reshape(-1, 3, 3)
    feet = as_float_array(feet, "feet", (3, 3))
    return finalize_batch(robot, pattern, feet[None], cands, np.zeros(len(cands), dtype=int), tripod=tripod,
                          residual_tol=residual_tol, polish_iter=polish_iter)[0]


def finalize_batch(robot, pattern: SensingPattern, feet, candidate_angles, owner, *, tripod: Tripod | None = None,
                   residual_tol: float = RESIDUAL_TOL, polish_iter: int = 4) -> list[list[Solution]]:
    """:func:`finalize` for many stances of one sensing pattern, numpy work batched over all candidates.

    Args:
        robot: the robot.
        pattern: the sensing pattern. It says which joints are sensed (locked); with one stance its
            sensed values are re-imposed on the candidates, with several each candidate's own sensed
            entries are used (the stances differ in their sensed values).
        feet: (N, 3, 3) footholds per stance, ground frame [m].
        candidate_angles: (M, 3, 3) candidates of all stances [rad].
        owner: (M,) stance index of each candidate.
        tripod, residual_tol, polish_iter: as :func:`finalize`.

    Returns:
        N lists of solutions, one per stance.
    """
    feet = as_float_array(feet, "feet", (3, 3), batch=True).reshape(-1, 3, 3)
    residual_tol = as_positive(residual_tol, "residual_tol")
    n_st = len(feet)
    cands = np.asarray(candidate_angles, dtype=float)
    if cands.size == 0:
        triangle_frame(feet)
        return [[] for _ in range(n_st)]
    cands = as_float_array(cands.reshape(-1, 3, 3), "candidate_angles", (3, 3), batch=True).copy()
    owner = np.asarray(owner, dtype=int).reshape(-1)
    if owner.shape != (len(cands),) or owner.min() < 0 or owner.max() >= n_st:
        raise InputError(f"owner must give a stance index in [0, {n_st}) for each of the {len(cands)} candidates, "
                         f"got {owner!r}", owner)
    ground_frames = triangle_frame(feet)                                   # rejects degenerate footholds
    if n_st == 1:
        for (leg, j), val in pattern.sensed.items():
            cands[:, leg - 1, j - 2] = val                                 # sensed joints are locked
    model = robot.model
    tr = tripod if tripod is not None else _tripod_for(robot, feet[0])
    unknown = numeric.unknowns(pattern)
    unknown_v = _unknown_v(robot, pattern)
    chains = leg_chains(robot)                                            # Pinocchio model's leg chains
    cands = wrap_angle(cands)
    body = chains.feet(cands)
    if unknown:
        # loop-closure polish of the candidates whose foot triangle misses the foothold sides by more
        # than numeric.ROOT_TOL (Gauss-Newton would leave the others unchanged: it stops there)
        sides = numeric.side_lengths(feet)[owner]
        todo = np.flatnonzero(np.abs(numeric.side_lengths(body) - sides).max(axis=1) >= numeric.ROOT_TOL)
        if todo.size:
            cols = [(leg - 1, j - 2) for leg, j in unknown]
            u = np.stack([cands[todo, i, j] for i, j in cols], axis=1)
            u, _ = numeric.newton(robot, pattern, sides[todo], u, max_iter=polish_iter, stall=False,
                                  sensed=cands[todo])
            for k, (i, j) in enumerate(cols):
                cands[todo, i, j] = u[:, k]
            cands[todo] = wrap_angle(cands[todo])
            body[todo] = chains.feet(cands[todo])
        # the joint-space twins of legs with two unsensed joints: same pose, other angles
        extra, src = numeric.twins(robot, pattern, cands)
        if len(extra):
            extra = wrap_angle(extra)
            cands = np.concatenate([cands, extra])
            owner = np.concatenate([owner, owner[src]])
            body = np.concatenate([body, chains.feet(extra)])
    R, p = rigid_fit(body, feet[owner], ground_frames=ground_frames[owner])  # eqs 9-10, batched
    m = len(cands)
    q = np.zeros((m, model.nq))
    q[:, :3] = p
    q[:, robot.idx_q] = cands
    errs = np.empty((m, 9))
    jacs = np.empty((m, 9, len(unknown_v)))
    coms = np.empty((m, 3))
    data = tr.data
    current = -1
    for k in np.argsort(owner, kind="stable"):
        if owner[k] != current:
            current = int(owner[k])
            if not np.array_equal(tr.feet, feet[current]):
                tr.set_feet(feet[current], check=False)
        q[k, 3:7] = pin.Quaternion(R[k]).coeffs()
        e, J = tr.errors_and_jacobian(q[k])
        if np.abs(e).max() > 1e-12:
            q[k], _, _ = tr.solve(q[k], unknown_v, max_iter=polish_iter)
            q[k, robot.idx_q] = wrap_angle(q[k, robot.idx_q])
            e, J = tr.errors_and_jacobian(q[k])
            quat = q[k, 3:7] / np.linalg.norm(q[k, 3:7])
            R[k] = pin.Quaternion(quat[3], *quat[:3]).toRotationMatrix()
            p[k] = q[k, :3]
        errs[k], jacs[k] = e, J[:, unknown_v]
        coms[k] = pin.centerOfMass(model, data, pin.KinematicLevel.POSITION, False)
    residual = np.linalg.norm(errs.reshape(m, 3, 3), axis=2).max(axis=1)
    ok = residual <= residual_tol
    smin = np.full(m, np.nan)
    if ok.any():
        smin[ok] = np.linalg.svd(jacs[ok], compute_uv=False).min(axis=1)
    dup_tol = max(DUPLICATE_TOL, 10 * residual_tol)
    out: list[list[Solution]] = [[] for _ in range(n_st)]
    angles = q[:, robot.idx_q]
    for st in range(n_st):
        idx = np.flatnonzero(ok & (owner == st))
        if idx.size == 0:
            continue
        ordered = representatives(angles, R, p, idx, dup_tol)
        reps_idx = np.array([k for k, _ in ordered], dtype=int)
        twins = dict(ordered)
        reports = stability_reports(p[reps_idx], coms[reps_idx], feet[st])
        out[st] = [Solution(q[k, robot.idx_q].copy(), BodyPose._trusted(R[k], p[k]), float(residual[k]),
                            float(smin[k]), rep.stable, list(rep.reasons), q[k].copy(),
                            {"body_height": rep.body_height, "body_margin": rep.body_margin,
                             "com_margin": rep.com_margin}, twins[int(k)])
                   for rep, k in zip(reports, reps_idx)]
    return out


def representatives(angles: np.ndarray, R: np.ndarray, p: np.ndarray, idx: np.ndarray,
                    tol: float = DUPLICATE_TOL) -> list[tuple[int, list[np.ndarray]]]:
    """One verified solution per distinct pose among the candidates ``idx``, in the order of
    :func:`finalize`; shared by every entry point so that they return the same solutions.

    Joint-space twins (one pose, several unsensed-angle sets) are grouped (poses closer than ``tol``,
    :meth:`BodyPose.distance`); the representative is the least folded set (smallest sum of |angles|,
    then the angles: independent of how the legs are numbered), the others are its twins. The
    representatives are ordered by angles, then position (rounded to 1e-9).

    Args:
        angles: (m, 3, 3) joint angles [rad] of all candidates.
        R, p: (m, 3, 3) rotations and (m, 3) positions [m] of their body poses in the ground frame.
        idx: indices of the candidates to consider (e.g. the verified ones of one stance).
        tol: pose distance [m] + [rad] under which two candidates are one pose.

    Returns:
        ``[(index of the representative, [twin angles (3, 3) [rad], ...]), ...]`` in solution order.
    """
    idx = np.asarray(idx, dtype=int)
    if idx.size == 0:
        return []
    groups = [idx[g] for g in _pose_groups(R[idx], p[idx], tol)]
    fold = np.abs(angles).sum(axis=(1, 2))
    rep_of = []
    for g in groups:
        if len(g) == 1:
            rep_of.append(int(g[0]))
            continue
        ang = np.round(angles[g].reshape(len(g), 9), 9)
        order = np.lexsort(np.vstack([ang.T[::-1], np.round(fold[g], 9)]))   # fold first, then angles
        rep_of.append(int(g[order[0]]))
    twins = {r: _distinct_angles(angles[r], [angles[k] for k in g if k != r]) if len(g) > 1 else []
             for r, g in zip(rep_of, groups)}
    reps = np.array(rep_of, dtype=int)
    keys = np.round(np.concatenate([angles[reps].reshape(-1, 9), p[reps]], axis=1), 9)
    return [(int(k), twins[int(k)]) for k in reps[np.lexsort(keys.T[::-1])]]


def _distinct_angles(first: np.ndarray, others: list[np.ndarray], tol: float = 1e-6) -> list[np.ndarray]:
    """``others`` without the angle sets (3, 3) [rad] that repeat ``first`` or an earlier one (mod 2 pi)."""
    kept: list[np.ndarray] = []
    for a in others:
        if all(np.abs(np.mod(a - b + np.pi, 2 * np.pi) - np.pi).max() > tol for b in [first, *kept]):
            kept.append(a.copy())
    return kept


def _pose_groups(R: np.ndarray, p: np.ndarray, tol: float = DUPLICATE_TOL) -> list[list[int]]:
    """Group poses (R (n, 3, 3), p (n, 3)) closer than ``tol`` (:meth:`BodyPose.distance`) to a group's
    first member; groups in order of their first member."""
    if len(R) < 2:
        return [[i] for i in range(len(R))]
    dist = np.linalg.norm(p[:, None] - p[None], axis=-1) + rotation_angle(R[:, None], R[None])
    groups: list[list[int]] = []
    for i in range(len(R)):
        for g in groups:
            if dist[i, g[0]] < tol:
                g.append(i)
                break
        else:
            groups.append([i])
    return groups


def _tripod_for(robot, feet: np.ndarray) -> Tripod:
    """The robot's cached :class:`Tripod`, its anchors moved to ``feet`` (checked for degeneracy)."""
    tr = getattr(robot, "_stridyn_tripod", None)
    if tr is None or tr.model is not robot.model:
        tr = Tripod(robot, feet)
        robot._stridyn_tripod = tr
    else:
        tr.set_feet(feet)
    return tr


def _analytic_module():
    try:
        return importlib.import_module("stridyn.strider.analytic")
    except ImportError:
        return None


def _analytic_supports(mod, pattern: SensingPattern) -> bool:
    if mod is None or not hasattr(mod, "solve"):
        return False
    supports = getattr(mod, "supports", None)
    return bool(supports(pattern)) if callable(supports) else True


def closed_form_333(robot, pattern: SensingPattern) -> np.ndarray:
    """The single candidate of 3-3-3 sensing: all nine angles as sensed, (1, 3, 3) [rad] (eqs 9-10
    then give the pose in :func:`finalize`)."""
    if pattern.case != "3-3-3":
        raise SensingError(f"method '3-3-3' needs all nine joints sensed, got case {pattern.case}", pattern.case)
    th = np.zeros((1, 3, 3))
    for (leg, j), val in pattern.sensed.items():
        th[0, leg - 1, j - 2] = val
    return th


def forward_displacement(robot, sensed, feet, *, method: str = "auto", residual_tol: float = RESIDUAL_TOL,
                         grid: int | None = None) -> ForwardResult:
    """Body pose(s) of STriDER from sensed joint angles, feet fixed on known footholds.

    Args:
        robot: the :class:`~stridyn.strider.robot.Strider`.
        sensed: ``{(leg, joint): angle [rad]}``, leg in {1, 2, 3}, joint in {2, 3, 4}; >= 6 joints,
            >= 1 per leg.
        feet: (3, 3) footholds P_1..P_3 in the ground frame [m].
        method: ``"auto"`` (3-3-3 closed form, else analytic where available, else numeric),
            ``"numeric"``, ``"analytic"`` or ``"3-3-3"``.
        residual_tol: largest accepted foot-to-foothold distance [m] of a solution on the Pinocchio
            tripod constraints (default :data:`RESIDUAL_TOL`, 1e-10 m). Every method uses it: the
            analytic solver keeps roots that miss the foothold distances by at most this
            (``analytic.solve(tol=)``), the numeric one minima of the side-length errors up to it, and
            :func:`finalize` verifies against it. Raise it (e.g. 1e-3 m) for noisy redundant sensing
            (3-3-3, 3-3-2, 3-3-1, 3-2-2), where no pose fits every sensed angle exactly: the
            least-squares poses within it are then returned.
        grid: numeric method only: starts per unsensed-angle axis (default
            :data:`stridyn.strider.numeric.GRID`).

    Returns:
        The :class:`ForwardResult`.

    Raises:
        SensingError: invalid sensing (or a method that cannot handle the pattern).
        DegenerateGeometryError: coincident or collinear footholds.
        UnknownOptionError: bad ``method``.
        InputError: ``residual_tol`` not > 0, ``grid`` not an integer >= 2, bad ``feet``.
        SolverError: the analytic method was asked for but is not available for this pattern.
    """
    check_option(method, "method", METHODS)
    residual_tol = as_positive(residual_tol, "residual_tol")
    if grid is not None and (isinstance(grid, bool) or not isinstance(grid, (int, np.integer)) or grid < 2):
        raise InputError(f"grid must be an integer >= 2 (starts per unsensed-angle axis), got {grid!r}", grid)
    pattern = classify(sensed)
    feet = as_float_array(feet, "feet", (3, 3))
    tripod = _tripod_for(robot, feet)
    mod = _analytic_module()
    if method == "auto":
        method = "3-3-3" if pattern.case == "3-3-3" else (
            "analytic" if _analytic_supports(mod, pattern) else "numeric")
    n_total = None
    if method == "3-3-3":
        cands, n_total = closed_form_333(robot, pattern), 1
    elif method == "numeric":
        cands = numeric.find_roots(robot, pattern, feet, grid=grid, accept=residual_tol)
    else:
        if not _analytic_supports(mod, pattern):
            raise SolverError(f"no analytic forward displacement for case {pattern.case}"
                              f"{'' if mod else ' (stridyn.strider.analytic is not available)'}", pattern.case)
        result = mod.solve(robot.geometry, pattern, feet, tol=residual_tol)
        cands, n_total = result.angles, result.n_total
    sols = finalize(robot, pattern, feet, cands, tripod=tripod, residual_tol=residual_tol)
    return ForwardResult(pattern.case, pattern.subcase, sols, n_total, method, pattern)
