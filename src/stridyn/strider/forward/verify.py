"""The verification pipeline every forward-displacement method shares: candidate angles -> Pinocchio-checked solutions.

A solver only proposes joint-angle sets. :func:`finalize_batch` re-imposes the sensed angles, polishes
the unsensed ones on the loop-closure equations, recovers each pose from the body-frame feet (eqs 9-10),
and then checks it on the Pinocchio tripod constraints (Gauss-Newton on them, sensed joints locked,
where needed); the constraint residual decides. With redundant sensing and noisy readings no pose fits
every reading, and ``least_squares=True`` moves to the pose that changes the sensed angles least
(a Gauss-Newton step in the null space of the constraint Jacobian). Joint-space twins, stability,
de-duplication and a deterministic order complete each :class:`~stridyn.strider.forward.solution.Solution`.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from stridyn._validation import as_float_array, as_positive
from stridyn.errors import InputError
from stridyn.strider.model import kinematics as kin
from stridyn.strider.forward import closure
from stridyn.strider.model.chains import leg_chains
from stridyn.strider.inverse import wrap_angle
from stridyn.strider.forward.min_singular_value_jit import min_singular_values
from stridyn.strider.forward.verify_jit import accepted_solutions, prepare_candidates
from stridyn.strider.model.pose_jit import candidate_poses, quaternions
from stridyn.strider.model.pose import CONGRUENCE_TOL, BodyPose, rigid_fit, triangle_frame
from stridyn.strider.forward.sensing import SensingPattern
from stridyn.strider.forward.solution import DUPLICATE_TOL, RESIDUAL_TOL, Solution, twins_of
from stridyn.strider.model.stability import margins
from stridyn.strider.model.stability import reasons as stability_reasons
from stridyn.strider.model.tripod import Tripod
from stridyn.strider.forward.twins import find_twins

#: Largest sensed-angle correction [rad] (1°) a least-squares pose may need: readings further from any
#: pose are reported as inconsistent instead (encoder noise is far below; a wrong reading is not).
NOISE_TOL = math.radians(1.0)
#: Foot-distance mismatch [m] up to which a solver's root is a least-squares candidate (the
#: correction test above then decides).
LS_CANDIDATE_TOL = 0.05
#: Gauss-Newton iterations of the least-squares refinement at most.
LS_ITER = 8
_ZERO33 = np.zeros((3, 3))
_ZERO33.flags.writeable = False


@dataclass(frozen=True)
class Rejected:
    """The best candidate of a stance that failed verification (for :attr:`ForwardResult.reason`).

    Attributes:
        residual: its foot-to-foothold distance on the Pinocchio constraints [m].
        misfit: with the sensed angles as measured [m] (least-squares mode), else ``residual``.
        correction: largest sensed-angle correction it needs [rad] (0 outside least-squares mode, NaN
            when the candidate was not refined).
    """

    residual: float
    misfit: float
    correction: float


def unknown_v(robot, pattern: SensingPattern) -> np.ndarray:
    """Velocity columns that move while polishing: the free flyer and the unsensed joints."""
    return np.array(list(range(6)) + [int(robot.idx_v[leg - 1, j - 2]) for leg, j in closure.unknowns(pattern)],
                    dtype=int)


def jacobian_columns(robot) -> np.ndarray:
    """The 15 velocity columns in the order of :attr:`Solution.jacobian`: free flyer, then Θ2..Θ4 of
    legs 1-3."""
    return np.concatenate([np.arange(6), np.asarray(robot.idx_v).reshape(-1)]).astype(int)


def sensed_mask(pattern: SensingPattern) -> np.ndarray:
    """(3, 3) bool, True for the sensed joints (rows legs, columns Θ2, Θ3, Θ4)."""
    mask = np.zeros((3, 3), dtype=bool)
    for leg, j in pattern.sensed:
        mask[leg - 1, j - 2] = True
    return mask


def is_redundant(pattern: SensingPattern) -> bool:
    """More than six sensed joints: more readings than the pose has degrees of freedom."""
    return len(pattern.sensed) > 6


def pattern_constants(robot, pattern: SensingPattern) -> tuple:
    """Per robot and set of sensed joints (kept on the robot): the unknowns, their velocity columns,
    :func:`jacobian_columns`, :func:`sensed_mask` and the unknowns' columns of :attr:`Solution.jacobian`."""
    cache = robot.__dict__.setdefault("_stridyn_pattern_constants", {})
    key = frozenset(pattern.sensed)
    if key not in cache:
        mask = sensed_mask(pattern)
        mask.flags.writeable = False
        cache[key] = (closure.unknowns(pattern), unknown_v(robot, pattern), jacobian_columns(robot), mask,
                      np.concatenate([np.arange(6), 6 + np.flatnonzero(~mask.reshape(-1))]))
    return cache[key]


_NO_LOCKS = (np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros(0))


def _locks(pattern: SensingPattern) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The sensed joints' rows (legs), columns (Θ2..Θ4) and readings [rad], to lock candidates to."""
    rows, cols = _lock_indices(tuple(pattern.sensed))
    return rows, cols, np.fromiter(pattern.sensed.values(), dtype=float, count=len(pattern.sensed))


@functools.lru_cache(maxsize=256)
def _lock_indices(keys: tuple) -> tuple[np.ndarray, np.ndarray]:
    rows = np.array([leg - 1 for leg, _ in keys], dtype=np.int64)
    cols = np.array([j - 2 for _, j in keys], dtype=np.int64)
    rows.flags.writeable = cols.flags.writeable = False
    return rows, cols


def _identity_columns(robot) -> bool:
    """The Jacobian columns of :func:`jacobian_columns` are Pinocchio's velocity order (no reindexing)."""
    same = robot.__dict__.get("_stridyn_identity_columns")
    if same is None:
        cols = jacobian_columns(robot)
        same = robot._stridyn_identity_columns = bool(np.array_equal(cols, np.arange(robot.model.nv)))
    return same



def tripod_for(robot, feet: np.ndarray) -> Tripod:
    """The robot's cached :class:`Tripod`, its anchors moved to ``feet`` (checked for degeneracy)."""
    tr = getattr(robot, "_stridyn_tripod", None)
    if tr is None or tr.model is not robot.model:
        tr = Tripod(robot, feet)
        robot._stridyn_tripod = tr
    elif not np.array_equal(tr.feet, feet):      # the same footholds were checked when they were set
        tr.set_feet(feet)
    return tr


def least_squares_step(robot, tr: Tripod, q: np.ndarray, measured: np.ndarray, mask: np.ndarray, cols: np.ndarray,
                       *, max_iter: int = LS_ITER, tol: float = 1e-13) -> np.ndarray:
    """The configuration on the tripod constraints nearest to the readings, from ``q`` (nq,).

    Gauss-Newton on ``min |θ_sensed - measured|²`` subject to the nine constraints: each step closes
    the linearised constraints with the least change (``-J⁺ e``) and then moves in their null space
    to fit the readings. Sensed and unsensed joints and the free flyer all move.

    Args:
        robot: the robot. tr: its tripod on the stance's footholds.
        q: start (nq,). measured: (3, 3) readings [rad] (unsensed entries ignored).
        mask: (3, 3) sensed joints. cols: :func:`jacobian_columns`.
        max_iter: iterations at most. tol: stop when the step is below this ([m] + [rad]).

    Returns:
        the refined configuration (nq,).
    """
    sel = mask.reshape(-1)
    meas = measured.reshape(-1)[sel]
    dv = np.zeros(robot.model.nv)
    for _ in range(max_iter):
        e, J = tr.errors_and_jacobian(q)
        Jf = J[:, cols]
        U, s, Vt = np.linalg.svd(Jf)
        rank = int(np.sum(s > 1e-10 * s[0]))
        dq0 = -Vt[:rank].T @ ((U[:, :rank].T @ e) / s[:rank])            # least change closing c(q) = 0
        N = Vt[rank:].T
        r = wrap_angle(q[robot.idx_q].reshape(-1)[sel] - meas) + dq0[6:][sel]
        y = np.linalg.lstsq(N[6:][sel], -r, rcond=None)[0]
        step = dq0 + N @ y
        dv[cols] = step
        q = pin.integrate(robot.model, q, dv)
        if np.abs(step).max() <= tol:
            break
    return q


def finalize(robot, pattern: SensingPattern, feet, candidate_angles, *, tripod: Tripod | None = None,
             residual_tol: float = RESIDUAL_TOL, polish_iter: int = 4, least_squares: bool = False,
             noise_tol: float = NOISE_TOL) -> list[Solution]:
    """Verified, polished, de-duplicated solutions from candidate joint angles.

    Pipeline: the sensed angles are re-imposed, the unsensed ones polished by a few Gauss-Newton steps
    on the loop-closure (side-length) equations (:func:`stridyn.strider.forward.closure.newton`), the pose is
    recovered from the body-frame feet (eqs 9-10, :func:`~stridyn.strider.model.pose.rigid_fit`), and every
    candidate is then evaluated on the Pinocchio tripod constraints; one whose Pinocchio residual is
    still above 1e-12 m gets Gauss-Newton steps on those constraints (sensed joints locked) before the
    residual test. :func:`finalize_batch` does the same for many stances at once.

    Args:
        robot: the :class:`~stridyn.strider.model.robot.Strider`.
        pattern: the sensing pattern (its sensed joints stay locked while polishing).
        feet: (3, 3) footholds in the ground frame [m].
        candidate_angles: (n, 3, 3) or list of (3, 3) joint angles [rad] (sensed and solved).
        tripod: a :class:`Tripod` to reuse (its anchors are moved to ``feet``; built if omitted).
        residual_tol: largest accepted foot error after polishing [m]; raise it for noisy redundant
            sensing, where the feet cannot all be matched exactly (or use ``least_squares``).
        polish_iter: Gauss-Newton iterations at most per candidate (each stage).
        least_squares: noisy redundant sensing: refine each candidate to the pose nearest to the
            readings (:func:`least_squares_step`); the solution's ``angles`` then close the tripod to
            ``residual_tol`` and differ from the readings by ``correction``, at most ``noise_tol``.
        noise_tol: largest accepted sensed-angle correction [rad] in least-squares mode.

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
                          residual_tol=residual_tol, polish_iter=polish_iter, least_squares=least_squares,
                          noise_tol=noise_tol)[0]


def finalize_batch(robot, pattern: SensingPattern, feet, candidate_angles, owner, *, tripod: Tripod | None = None,
                   residual_tol: float = RESIDUAL_TOL, polish_iter: int = 4, least_squares: bool = False,
                   noise_tol: float = NOISE_TOL) -> list[list[Solution]]:
    """:func:`finalize` for many stances of one sensing pattern, numpy work batched over all candidates.

    Args:
        robot: the robot.
        pattern: the sensing pattern. It says which joints are sensed (locked); with one stance its
            sensed values are re-imposed on the candidates, with several each candidate's own sensed
            entries are used (the stances differ in their sensed values).
        feet: (N, 3, 3) footholds per stance, ground frame [m].
        candidate_angles: (M, 3, 3) candidates of all stances [rad].
        owner: (M,) stance index of each candidate.
        tripod, residual_tol, polish_iter, least_squares, noise_tol: as :func:`finalize`.

    Returns:
        N lists of solutions, one per stance.
    """
    return verify_batch(robot, pattern, feet, candidate_angles, owner, tripod=tripod, residual_tol=residual_tol,
                        polish_iter=polish_iter, least_squares=least_squares, noise_tol=noise_tol)[0]


def verify_batch(robot, pattern: SensingPattern, feet, candidate_angles, owner, *, tripod: Tripod | None = None,
                 residual_tol: float = RESIDUAL_TOL, polish_iter: int = 4, least_squares: bool = False,
                 noise_tol: float = NOISE_TOL, search_twins: bool = True,
                 multiplicity=None) -> tuple[list[list[Solution]], list[Rejected | None]]:
    """:func:`finalize_batch`, and per stance the best rejected candidate (``None`` if there was none or
    some candidate was accepted), from which the entry points say why a result is empty.

    ``search_twins=False`` skips the numerical twin search (:func:`~stridyn.strider.forward.twins.find_twins`):
    for candidates that already contain every angle set solving the distance equations (the analytic
    solvers'), whose twins are then grouped from the candidates themselves. ``multiplicity`` (M,): how
    many roots each candidate stands for (:attr:`Solution.multiplicity`; default 1 each)."""
    feet = as_float_array(feet, "feet", (3, 3), batch=True).reshape(-1, 3, 3)
    residual_tol = as_positive(residual_tol, "residual_tol")
    noise_tol = as_positive(noise_tol, "noise_tol")
    n_st = len(feet)
    cands = np.asarray(candidate_angles, dtype=float)
    if cands.size == 0:
        triangle_frame(feet)
        return [[] for _ in range(n_st)], [None] * n_st
    n_given = int(np.prod(cands.shape[:-2]))
    mult = np.ones(n_given, np.int64) if multiplicity is None else np.asarray(multiplicity, np.int64).reshape(-1)
    cands = as_float_array(cands.reshape(-1, 3, 3), "candidate_angles", (3, 3), batch=True).copy()
    owner = np.asarray(owner, dtype=int).reshape(-1)
    if owner.shape != (len(cands),) or owner.min() < 0 or owner.max() >= n_st:
        raise InputError(f"owner must give a stance index in [0, {n_st}) for each of the {len(cands)} candidates, "
                         f"got {owner!r}", owner)
    model = robot.model
    tr = tripod if tripod is not None else tripod_for(robot, feet[0])
    unknown, unk_v, cols, mask, uc = pattern_constants(robot, pattern)
    identity_cols = _identity_columns(robot)
    chains = leg_chains(robot)                                            # Pinocchio model's leg chains
    # one stance: its sensed joints are locked to the readings; then wrap, feet, eqs 9-10 and the
    # configurations of all candidates in one compiled call (mismatch: the loop-closure error)
    rows, cols_, vals = _locks(pattern) if n_st == 1 else _NO_LOCKS
    body, R, p, quat, mismatch, bad_stance, q = prepare_candidates(
        cands, rows, cols_, vals, chains.placements, chains.axes, chains.all_z, feet, owner, robot.idx_q, model.nq)
    if bad_stance >= 0:
        triangle_frame(feet[bad_stance])                                  # raises DegenerateGeometryError
    changed = False
    if unknown:
        # loop-closure polish of the candidates whose foot triangle misses the foothold sides by more
        # than closure.ROOT_TOL (Gauss-Newton would leave the others unchanged: it stops there)
        todo = np.flatnonzero(mismatch >= closure.ROOT_TOL)
        if todo.size:
            sides = closure.side_lengths(feet)[owner[todo]]
            ucols = [(leg - 1, j - 2) for leg, j in unknown]
            u = np.stack([cands[todo, i, j] for i, j in ucols], axis=1)
            u, _ = closure.newton(robot, pattern, sides, u, max_iter=polish_iter, stall=False,
                                  sensed=cands[todo])
            for k, (i, j) in enumerate(ucols):
                cands[todo, i, j] = u[:, k]
            cands[todo] = wrap_angle(cands[todo])
            body[todo] = chains.feet(cands[todo])
        # the joint-space twins of legs with two unsensed joints: same pose, other angles
        extra, src = find_twins(robot, pattern, cands) if search_twins else ((), None)
        if len(extra):
            extra = wrap_angle(extra)
            cands = np.concatenate([cands, extra])
            owner = np.concatenate([owner, owner[src]])
            mult = np.concatenate([mult, mult[src]])
            body = np.concatenate([body, chains.feet(extra)])
        changed = bool(todo.size or len(extra))
        if changed:
            R, p, quat, mismatch, _, _ = candidate_poses(body, feet, owner)
    bad_body = np.flatnonzero(mismatch > CONGRUENCE_TOL)
    if bad_body.size:              # not congruent: the least-squares fit (verified on Pinocchio below)
        R[bad_body], p[bad_body] = rigid_fit(body[bad_body], feet[owner[bad_body]])
        quat[bad_body] = quaternions(R[bad_body])
        changed = True
    m = len(cands)
    if changed:
        q = np.zeros((m, model.nq))
        q[:, :3], q[:, 3:7], q[:, robot.idx_q] = p, quat, cands
    measured = cands.copy()                                               # the readings, per candidate
    errs = np.empty((m, 9))
    jacs = np.empty((m, 9, 15))
    coms = np.empty((m, 3))
    misfit = np.zeros(m)
    data = tr.data
    current = -1
    order = np.arange(m) if n_st == 1 else np.argsort(owner, kind="stable")
    owners = owner.tolist()
    jfull = jacs if identity_cols else np.empty((m, 9, model.nv))
    for k in order.tolist():
        if owners[k] != current:
            current = owners[k]
            if not np.array_equal(tr.feet, feet[current]):
                tr.set_feet(feet[current], check=False)
        tr.errors_and_jacobian_into(q[k], errs[k], jfull[k])
        coms[k] = pin.centerOfMass(model, data, pin.KinematicLevel.POSITION, False)
    # the candidates Pinocchio does not find exact to 1e-12 m: Gauss-Newton on its tripod constraints
    for k in np.flatnonzero(np.abs(errs).max(axis=1) > 1e-12).tolist():
        if not np.array_equal(tr.feet, feet[owners[k]]):
            tr.set_feet(feet[owners[k]], check=False)
        q[k], _, _ = tr.solve(q[k], unk_v, max_iter=polish_iter)
        if least_squares:
            misfit[k] = tr.residual(q[k])                                 # readings as measured
            q[k] = least_squares_step(robot, tr, q[k], measured[k], mask, cols)
        q[k, robot.idx_q] = wrap_angle(q[k, robot.idx_q])
        tr.errors_and_jacobian_into(q[k], errs[k], jfull[k])
        coms[k] = pin.centerOfMass(model, data, pin.KinematicLevel.POSITION, False)
        qn = q[k, 3:7] / np.linalg.norm(q[k, 3:7])
        R[k] = pin.Quaternion(qn[3], *qn[:3]).toRotationMatrix()
        p[k] = q[k, :3]
    if not identity_cols:
        jacs[:] = jfull[:, :, cols]
    residual = np.linalg.norm(errs.reshape(m, 3, 3), axis=2).max(axis=1)
    angles = q[:, robot.idx_q]
    if least_squares:
        correction = np.where(mask, wrap_angle(angles - measured), 0.0)
        corr_max = np.abs(correction).reshape(m, 9).max(axis=1)
        ok = (residual <= residual_tol) & (corr_max <= noise_tol)
    else:                               # the sensed joints stayed locked: no correction
        correction = np.broadcast_to(_ZERO33, (m, 3, 3))
        corr_max = np.zeros(m)
        ok = residual <= residual_tol
    dup_tol = max(DUPLICATE_TOL, 10 * residual_tol)
    out: list[list[Solution]] = [[] for _ in range(n_st)]
    rejected: list[Rejected | None] = [None] * n_st
    accepted = ok
    if least_squares:
        # readings that some candidate fits exactly: the exact solutions only (the least-squares
        # refinement is for inconsistent readings; it must not add near-misses to exact data)
        exact = np.bincount(owner[ok & (misfit <= residual_tol)], minlength=n_st) > 0
        accepted = ok & (~exact[owner] | (misfit <= residual_tol))
    # sigma_min, one solution per pose with its order, and the stability margins: one compiled call
    smin, reps, offsets, rep_of, height, body_margin, com_margin = accepted_solutions(
        accepted, jacs, uc, np.ascontiguousarray(angles), R, p, owner, n_st, dup_tol, coms, feet)
    twins = twins_of(angles, np.flatnonzero(accepted), reps, rep_of)
    empty = np.flatnonzero(offsets[1:] == offsets[:-1])                # stances without a solution
    by_stance = np.argsort(owner, kind="stable") if empty.size else None
    bounds = np.searchsorted(owner[by_stance], np.arange(n_st + 1)) if empty.size else None
    for st in empty:
        bad = by_stance[bounds[st]:bounds[st + 1]]
        if bad.size:
            key = corr_max[bad] if least_squares else residual[bad]
            b = int(bad[np.argmin(key)])
            rejected[st] = Rejected(float(residual[b]), float(misfit[b] if least_squares else residual[b]),
                                    float(corr_max[b]))
    stable = (height > 0) & (body_margin > 0) & (com_margin > 0)
    sols = [Solution(angles[k].copy(), BodyPose._trusted(R[k], p[k]), float(residual[k]), float(smin[k]),
                     bool(stable[i]), [] if stable[i] else list(stability_reasons(height[i], body_margin[i], com_margin[i])),
                     q[k].copy(), {"body_height": float(height[i]), "body_margin": float(body_margin[i]),
                                   "com_margin": float(com_margin[i])}, twins.get(int(k), []), jacs[k], mask,
                     float(misfit[k]), correction[k] if least_squares else _ZERO33, int(mult[k]))
            for i, k in enumerate(reps)]
    for st in range(n_st):
        out[st] = sols[offsets[st]:offsets[st + 1]]
    return out, rejected


def verified_solution(robot, tr: Tripod, q: np.ndarray, pattern: SensingPattern, measured: np.ndarray, *,
                      residual_tol: float = RESIDUAL_TOL, noise_tol: float = NOISE_TOL,
                      misfit: float = 0.0, evaluated: tuple[np.ndarray, np.ndarray] | None = None) -> Solution | None:
    """One configuration already on the tripod (a tracker's Newton result) checked on Pinocchio and
    turned into a :class:`Solution`, without the candidate stages of :func:`verify_batch`.

    Args:
        robot, tr: the robot and its tripod on the footholds. q: (nq,) configuration.
        pattern: the sensing pattern. measured: (3, 3) readings [rad] (unsensed entries ignored).
        residual_tol, noise_tol: acceptance, as :func:`finalize`. misfit: the readings' foot misfit [m].
        evaluated: ``tr.errors_and_jacobian(q)`` if the caller has just computed it at this ``q`` (its
            Pinocchio data still hold this configuration).

    Returns:
        the solution, or ``None`` when the Pinocchio residual or the sensed-angle correction is too large.
    """
    e, J = tr.errors_and_jacobian(q) if evaluated is None else evaluated
    residual = math.sqrt(max(e[0] * e[0] + e[1] * e[1] + e[2] * e[2], e[3] * e[3] + e[4] * e[4] + e[5] * e[5],
                             e[6] * e[6] + e[7] * e[7] + e[8] * e[8]))
    unknown, _, cols, mask, uc = pattern_constants(robot, pattern)
    angles = q[robot.idx_q]
    correction = np.where(mask, wrap_angle(angles - measured), 0.0)
    if residual > residual_tol or np.abs(correction).max() > noise_tol:
        return None
    Jf = J.copy() if _identity_columns(robot) else J[:, cols]
    smin = float(min_singular_values(Jf[None], uc)[0])
    com = pin.centerOfMass(robot.model, tr.data, pin.KinematicLevel.POSITION, False)
    quat = q[3:7] / np.linalg.norm(q[3:7])
    R = pin.Quaternion(quat[3], *quat[:3]).toRotationMatrix()
    twins: list = []
    if len(unknown) > len(set(leg for leg, _ in unknown)):          # a leg with two unsensed joints
        extra, _ = find_twins(robot, pattern, angles[None])
        twins = [wrap_angle(t) for t in extra]
    h, b, c = (float(x[0]) for x in margins(q[None, :3], com[None], tr.feet))
    stable = h > 0 and b > 0 and c > 0
    return Solution(angles.copy(), BodyPose._trusted(R, q[:3]), residual, smin, stable,
                    [] if stable else list(stability_reasons(h, b, c)), q.copy(),
                    {"body_height": h, "body_margin": b, "com_margin": c}, twins, Jf, mask, float(misfit), correction)


def reach_limits(robot) -> np.ndarray:
    """(3, 3) largest distance [m] the feet of legs i and j can ever be apart, whatever the angles.

    Each foot stays within ρ_i = |O_2 - O_1| + |O_3 - O_2| + |P - O_3| of its hip point O_1 (on the J2
    axis, fixed in the body; each term is invariant under the joint rotations), so
    ``|P_i - P_j| <= |O_1i - O_1j| + ρ_i + ρ_j``.
    """
    geom = robot.geometry
    zero = np.zeros(3)
    hips, rho = [], []
    for leg in (1, 2, 3):
        pts, _ = kin.joint_axes_in_body(geom, leg, zero)
        foot = kin.foot_in_body(geom, leg, zero)
        hips.append(pts[0])
        rho.append(np.linalg.norm(pts[1] - pts[0]) + np.linalg.norm(pts[2] - pts[1]) + np.linalg.norm(foot - pts[2]))
    hips, rho = np.array(hips), np.array(rho)
    return np.linalg.norm(hips[:, None] - hips[None], axis=-1) + rho[:, None] + rho[None, :]


def out_of_reach(robot, feet: np.ndarray) -> str | None:
    """The sentence "footholds out of reach: ..." when two footholds are further apart than the two
    legs can ever place their feet (:func:`reach_limits`), else ``None``."""
    limit = getattr(robot, "_stridyn_reach", None)
    if limit is None:
        limit = robot._stridyn_reach = reach_limits(robot)
    d = np.linalg.norm(feet[:, None] - feet[None], axis=-1)
    over = d - limit
    i, j = np.unravel_index(np.argmax(over), over.shape)
    if over[i, j] <= 0:
        return None
    return (f"footholds out of reach: footholds {i + 1} and {j + 1} are {d[i, j]:.4g} m apart, legs {i + 1} and "
            f"{j + 1} can place their feet at most {limit[i, j]:.4g} m apart")


def empty_reason(robot, pattern: SensingPattern, feet: np.ndarray, rejected: Rejected | None, *,
                 least_squares: bool, residual_tol: float, noise_tol: float, n_total: int | None) -> str:
    """Why a stance has no solution, in one sentence (for :attr:`ForwardResult.reason`).

    Args:
        robot, pattern: the robot and sensing pattern. feet: (3, 3) footholds [m].
        rejected: the best rejected candidate (from :func:`verify_batch`) or ``None`` (no real candidate).
        least_squares, residual_tol, noise_tol: the settings it was judged with.
        n_total: the number of complex solutions, if known.
    """
    reach = out_of_reach(robot, feet)
    if reach is not None:
        return reach
    if rejected is None:
        total = f" of the {n_total} complex solutions" if n_total else ""
        return (f"no real solution: none{total} is real, so no pose puts the feet on these footholds with "
                f"these sensed angles")
    if is_redundant(pattern):
        if math.isnan(rejected.correction):
            return (f"the sensed angles are inconsistent by {rejected.misfit:.3g} m: the best candidate misses "
                    f"the footholds (or, if no pose was fitted, the distances between them) by that much")
        if least_squares:
            return (f"the sensed angles are inconsistent by {rejected.misfit:.3g} m: the nearest pose needs "
                    f"sensed-angle corrections up to {math.degrees(rejected.correction):.3g} deg, more than "
                    f"noise_tol = {math.degrees(noise_tol):.3g} deg")
        return (f"the sensed angles are inconsistent by {rejected.misfit:.3g} m (best candidate's foot residual, "
                f"residual_tol = {residual_tol:.3g} m; least_squares=True returns the least-squares pose)")
    return (f"no solution within residual_tol = {residual_tol:.3g} m: the best rejected candidate misses the "
            f"footholds by {rejected.residual:.3g} m")


__all__ = ["finalize", "finalize_batch", "verify_batch", "verified_solution", "least_squares_step", "tripod_for",
           "unknown_v", "pattern_constants",
           "jacobian_columns", "sensed_mask", "is_redundant", "reach_limits", "out_of_reach", "empty_reason",
           "Rejected", "NOISE_TOL", "LS_CANDIDATE_TOL"]
