"""Batched analytic forward displacement: many poses, one sensing pattern (a state estimator's cycle).

The expensive case, 2-2-2, runs its loop coefficients vectorised and its degree-16 stage in one
compiled loop over the poses (:mod:`.degree16_jit`: polynomial, companion eigenvalues,
back-substitution and Newton polish per pose). The other cases are closed form and run per pose.
Verification is either Pinocchio's (:func:`stridyn.strider.forward.verify.finalize_batch`, the pipeline of
``forward_displacement``, which is this function with N = 1) or ``"kinematic"``: the Pinocchio model's
leg chains, poses from eqs 9-10, foot residuals, constraint Jacobians and their smallest singular
values, the selection and the stability margins, all compiled (:mod:`stridyn.strider.forward.verify_jit`)
and batched over every candidate of every pose; both keep the per-pose path's solutions, order and
joint-space twins. The result is a :class:`~stridyn.strider.forward.solution.ForwardBatch` (arrays, with
``Solution`` objects built when a pose is read). Empty results say why (:attr:`ForwardResult.reason`).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from stridyn._validation import as_angles, as_float_array, as_positive, check_angles, check_option
from stridyn.errors import InputError, SensingError
from stridyn.strider.forward.analytic.cases import solve, two_two_two, wrap
from stridyn.strider.model.chains import leg_chains
from stridyn.strider.forward.verify_jit import accepted_solutions
from stridyn.strider.model.chains_jit import foot_jacobians
from stridyn.strider.model.pose_jit import candidate_poses, quaternions
from stridyn.strider.model.pose import CONGRUENCE_TOL, BodyPose, rigid_fit
from stridyn.strider.model.robot import as_strider
from stridyn.strider.forward.sensing import SensingPattern, classify
from stridyn.strider.forward.solution import DUPLICATE_TOL, RESIDUAL_TOL, ForwardBatch, ForwardResult, Solution, twins_of
from stridyn.strider.model.stability import reasons as stability_reasons
from stridyn.strider.forward.verify import (LS_CANDIDATE_TOL, NOISE_TOL, Rejected, empty_reason, is_redundant,
                                    sensed_mask, verify_batch)

VERIFY = ("pinocchio", "kinematic")
#: Poses solved at once by :func:`forward_displacement_batch`; a longer batch runs in chunks of this size.
CHUNK = 10_000


def _sensed_arrays(sensed) -> tuple[dict, int]:
    if isinstance(sensed, tuple) and len(sensed) == 2 and not isinstance(sensed[0], (int, np.integer)):
        joints, angles = sensed                       # the (joints, angles (N, k)) form
        joints = [tuple(j) for j in joints]
        angles = as_angles(angles, "angles", (None, len(joints)))
        sensed = {j: angles[:, c] for c, j in enumerate(joints)}
    if not isinstance(sensed, Mapping) or not sensed:
        raise SensingError(f"sensed must be a non-empty mapping {{(leg, joint): angles (N,)}}, got {sensed!r}", sensed)
    values = list(sensed.values())
    if all(type(v) is np.ndarray and v.dtype == np.float64 and v.ndim == 1 and v.shape == values[0].shape
           for v in values) and np.isfinite(values).all():
        for key, v in sensed.items():
            check_angles(v, f"sensed[{key!r}]")
        return dict(sensed), int(values[0].shape[0])       # already float (N,) arrays, finite: as is
    arrays = {}
    n = first = None
    for key, value in sensed.items():
        if isinstance(value, (str, bytes)):
            raise SensingError(f"sensed[{key!r}] must be angles (N,) [rad], got {value!r}", value)
        arr = as_angles(np.atleast_1d(value) if np.ndim(value) == 0 else value, f"sensed[{key!r}]", (None,))
        if n is None:
            n, first = arr.shape[0], key
        elif arr.shape[0] != n:
            raise InputError(f"every sensed array must have the same length N: sensed[{key!r}] has {arr.shape[0]} "
                             f"angles, sensed[{first!r}] has {n}", arr.shape)
        arrays[key] = arr
    return arrays, int(n)


def _unknown_columns(unsensed: list) -> np.ndarray:
    return np.array(list(range(6)) + [6 + 3 * (leg - 1) + joint - 2 for leg, joint in unsensed], dtype=int)


def explain(robot, pattern: SensingPattern, feet: np.ndarray, rejected: Rejected | None, n_total: int | None,
            nearest_miss: float | None, *, least_squares: bool, residual_tol: float, noise_tol: float) -> str:
    """:attr:`ForwardResult.reason` of an empty result, from what the stages already computed:
    out-of-reach footholds, inconsistent readings, the best candidate the verification rejected
    (``rejected``) or, when the candidate stage passed none on, the smallest miss [m] of the real roots
    it did not accept (``nearest_miss``, :attr:`Candidates.nearest_miss`; ``None``: no real root)."""
    if rejected is None and nearest_miss is not None:
        rejected = Rejected(nearest_miss, nearest_miss, float("nan"))        # not refined: no correction
    return empty_reason(robot, pattern, feet, rejected, least_squares=least_squares, residual_tol=residual_tol,
                        noise_tol=noise_tol, n_total=n_total)


def forward_displacement_batch(robot, sensed, feet, *, verify: str = "kinematic", residual_tol: float = RESIDUAL_TOL,
                               tol: float | None = None, least_squares: bool | None = None,
                               noise_tol: float = NOISE_TOL, pattern: SensingPattern | None = None,
                               jacobians: bool = False) -> list:
    """Analytic forward displacement for N poses with the same sensing pattern.

    Args:
        robot: the :class:`~stridyn.strider.model.robot.Strider`.
        sensed: ``{(leg, joint): angles (N,) [rad]}``, the same keys for every pose (>= 6 joints, >= 1 per
            leg); or a pair ``(joints, angles)`` with ``joints`` a sequence of k (leg, joint) and
            ``angles`` (N, k) [rad].
        feet: (3, 3) footholds in the ground frame [m] shared by all poses, or (N, 3, 3) per pose.
        verify: ``"kinematic"`` (batched eqs 9-10 pose, forward-kinematics residual, analytic Jacobian;
            fast) or ``"pinocchio"`` (:func:`~stridyn.strider.forward.displacement.finalize_batch` over all poses:
            Gauss-Newton polish and residual on the Pinocchio tripod constraints, as
            ``forward_displacement(method="analytic")``). Both pick and order the solutions and their
            joint-space ``twins`` with :func:`~stridyn.strider.forward.displacement.representatives`, as the
            per-pose path does.
        residual_tol: largest accepted foot error [m] (default 1e-10 m, as ``forward_displacement``).
        tol: foot-distance mismatch [m] above which a root is not a candidate (default ``residual_tol``,
            as ``forward_displacement`` passes it to :func:`~stridyn.strider.forward.analytic.solve`; in
            least-squares mode :data:`~stridyn.strider.forward.verify.LS_CANDIDATE_TOL`).
        least_squares: redundant noisy sensing: the pose nearest to the readings, as
            ``forward_displacement`` (Pinocchio verification only). Default ``None``: on for redundant
            sensing with ``verify="pinocchio"``, off otherwise.
        noise_tol: largest sensed-angle correction [rad] of a least-squares pose.
        pattern: the :class:`SensingPattern` of the first pose if the caller has it (skips one
            ``classify``).
        jacobians: kinematic verification: also keep each solution's (9, 15) foot Jacobian, so that
            ``Solution.covariance`` works (1 kB per solution; off by default for maps of many poses).
            Pinocchio verification always keeps it.

    Poses are solved :data:`CHUNK` at a time, so the memory is that of the result (~1.1 kB a pose
    with kinematic verification) whatever N; an empty batch (N = 0) gives an empty
    :class:`~stridyn.strider.solution.ForwardBatch` (arrays with 0 rows).

    Returns:
        a :class:`~stridyn.strider.forward.solution.ForwardBatch`: a sequence of N
        :class:`~stridyn.strider.forward.solution.ForwardResult` (method ``"analytic"``) in input order, which
        also holds every solution as arrays (``offsets``, ``angles`` [rad], ``rotations``,
        ``translations`` [m] in the ground frame, ``residual`` [m], ``min_singular_value``, ``stable``,
        margins [m]); a pose's ``Solution`` objects are built when its result is read;
        pose i's solutions are those of ``forward_displacement(robot, sensed_i, feet_i, method="analytic",
        residual_tol=residual_tol)`` (same order, angles and twins).

    Raises:
        SensingError: invalid pattern or mapping. InputError: bad shapes or non-finite angles / feet.
        UnknownOptionError: bad ``verify``. InputError: ``least_squares=True`` with kinematic verification.
    """
    robot = as_strider(robot)
    check_option(verify, "verify", VERIFY)
    arrays, n = _sensed_arrays(sensed)
    if n > CHUNK:
        # in chunks of CHUNK poses: the candidates' intermediates (Jacobians, polynomials: ~20 kB a pose)
        # exist for one chunk at a time, so the memory is the result's (~1.1 kB a pose, 2-2-2) whatever N
        feet_arr = as_float_array(feet, "feet", (3, 3), batch=True)
        if feet_arr.ndim == 3 and feet_arr.shape[0] != n:
            raise InputError(f"feet must be (3, 3) or (N, 3, 3) with N = {n}, got shape {feet_arr.shape}",
                             feet_arr.shape)
        parts = [forward_displacement_batch(robot, {k: v[a:a + CHUNK] for k, v in arrays.items()},
                                            feet_arr if feet_arr.ndim == 2 else feet_arr[a:a + CHUNK], verify=verify,
                                            residual_tol=residual_tol, tol=tol, least_squares=least_squares,
                                            noise_tol=noise_tol, jacobians=jacobians)
                 for a in range(0, n, CHUNK)]
        return ForwardBatch.concatenate(parts)
    sensed = arrays
    if least_squares is None and tol is None and verify == "pinocchio":
        # exact readings first (and unchanged); the least-squares pass only for the poses none fits
        arrays, n = _sensed_arrays(sensed)
        if pattern is None or n != 1:
            pattern = classify({k: float(v[0]) if n else 0.0 for k, v in arrays.items()})
        if is_redundant(pattern):
            first = _solve_batch(robot, arrays, feet, verify=verify, residual_tol=residual_tol, tol=None,
                                 least_squares=False, noise_tol=noise_tol, pattern=pattern, explain_empty=False,
                                 jacobians=jacobians)
            redo = [i for i, r in enumerate(first) if not r.solutions]
            if redo:
                feet_arr = np.asarray(feet, dtype=float)
                sub_feet = feet_arr if feet_arr.ndim == 2 else feet_arr[redo]
                again = _solve_batch(robot, {k: v[redo] for k, v in arrays.items()}, sub_feet, verify=verify,
                                     residual_tol=residual_tol, tol=None, least_squares=True, noise_tol=noise_tol,
                                     pattern=pattern if n == 1 else None, jacobians=jacobians)
                merged = list(first)
                for i, r in zip(redo, again):
                    merged[i] = r
                return ForwardBatch.from_results(merged)
            return first
    return _solve_batch(robot, sensed, feet, verify=verify, residual_tol=residual_tol, tol=tol,
                        least_squares=least_squares, noise_tol=noise_tol, pattern=pattern, jacobians=jacobians)


def _solve_batch(robot, sensed, feet, *, verify: str, residual_tol: float, tol: float | None,
                 least_squares: bool | None, noise_tol: float, pattern: SensingPattern | None,
                 explain_empty: bool = True, jacobians: bool = False) -> list:
    """The work of :func:`forward_displacement_batch` for one setting of ``least_squares``."""
    check_option(verify, "verify", VERIFY)
    residual_tol = as_positive(residual_tol, "residual_tol")
    noise_tol = as_positive(noise_tol, "noise_tol")
    arrays, n = _sensed_arrays(sensed)
    if pattern is None or n != 1:
        pattern = classify({k: float(v[0]) if n else 0.0 for k, v in arrays.items()})
    if least_squares and verify != "pinocchio":
        raise InputError("least_squares needs verify='pinocchio' (the refinement runs on the Pinocchio tripod)",
                         least_squares)
    ls = (is_redundant(pattern) and verify == "pinocchio") if least_squares is None else bool(least_squares)
    tol = (max(residual_tol, LS_CANDIDATE_TOL) if ls else residual_tol) if tol is None else as_positive(tol, "tol")
    feet = as_float_array(feet, "feet", (3, 3), batch=True)
    if feet.ndim > 3:
        raise InputError(f"feet must be (3, 3) or (N, 3, 3), got shape {feet.shape}", feet.shape)
    if feet.ndim == 2:
        feet = np.broadcast_to(feet, (n, 3, 3))
    elif feet.shape[0] != n:
        raise InputError(f"feet must be (3, 3) or (N, 3, 3) with N = {n}, got shape {feet.shape}", feet.shape)
    A = np.zeros((n, 3, 3))                                  # the sensed angles, 0 where unsensed
    for (leg, joint), arr in arrays.items():
        A[:, leg - 1, joint - 2] = arr
    geom = robot.geometry
    unsensed = [(leg, j) for leg in (1, 2, 3) for j in pattern.unsensed[leg]]

    pattern_cache: dict = {}

    def patterns_of(i: int) -> SensingPattern:
        """Pose i's sensing pattern (its sensed values), classified when first asked for."""
        if n == 1:
            return pattern
        if i not in pattern_cache:
            pattern_cache[i] = classify({k: float(v[i]) for k, v in arrays.items()})
        return pattern_cache[i]

    n_total: list[int | None] = []
    if pattern.case == "2-2-2":
        joints = tuple(pattern.unsensed[leg][0] for leg in (1, 2, 3))
        out = two_two_two(geom, A, joints, feet, tol)
        owner, root = np.nonzero(out["accept"])                   # pose by pose, roots in order
        flat = A[owner]
        for leg in (1, 2, 3):
            flat[:, leg - 1, joints[leg - 1] - 2] = out["real_theta"][owner, root, leg - 1]
        flat = wrap(flat)
        mult = out["multiplicity"][owner, root]
        n_total = [int(x) for x in out["n_roots"]]
        # each pose's nearest miss: the real roots the candidate test turned down (for an empty reason)
        nearest = np.where(out["real"] & ~out["accept"], out["miss"], np.inf).min(axis=-1, initial=np.inf)
    else:
        cands: list[list[np.ndarray]] = []
        nearest = np.full(n, np.inf)
        for i in range(n):
            c = solve(geom, patterns_of(i), feet[i], tol=tol)
            cands.append(c.angles)
            n_total.append(c.n_total)
            if c.nearest_miss is not None:
                nearest[i] = c.nearest_miss
        flat = np.array([a for c in cands for a in c]).reshape(-1, 3, 3)
        owner = np.repeat(np.arange(n), [len(c) for c in cands])
        mult = np.ones(len(flat), np.int64)
    settings = dict(least_squares=ls, residual_tol=residual_tol, noise_tol=noise_tol)

    def near(i: int) -> float | None:
        return float(nearest[i]) if np.isfinite(nearest[i]) else None
    if verify == "pinocchio":
        # the per-pose pipeline itself, its numpy work batched over every candidate of every pose
        # the analytic candidates are every angle set solving the distance equations, twins included
        # (tests/strider/forward/test_twins.py): no numerical twin search
        sols, rejected = verify_batch(robot, pattern, feet, flat, owner, residual_tol=residual_tol,
                                      least_squares=ls, noise_tol=noise_tol, search_twins=False, multiplicity=mult)
        return ForwardBatch.from_results(
            [ForwardResult(pattern.case, pattern.subcase, sols[i], n_total[i], "analytic", patterns_of(i),
                           None if sols[i] or not explain_empty else
                           explain(robot, patterns_of(i), np.asarray(feet[i]), rejected[i], n_total[i], near(i),
                                   **settings))
             for i in range(n)])

    return _kinematic_results(robot, pattern, patterns_of, flat, owner, mult, feet, n, n_total, residual_tol, jacobians,
                              (lambda i, rejected: explain(robot, patterns_of(i), np.asarray(feet[i]), rejected, n_total[i],
                                                           near(i), **settings)) if explain_empty else None)


def _kinematic_results(robot, pattern: SensingPattern, patterns_of, flat: np.ndarray, owner: np.ndarray,
                       mult: np.ndarray, feet: np.ndarray, n: int, n_total: list, residual_tol: float, jacobians: bool,
                       explain_empty) -> ForwardBatch:
    """Kinematic verification of the candidates ``flat`` (M, 3, 3) of N poses (``owner`` (M,)): poses
    from eqs 9-10, foot residuals and constraint Jacobians from the Pinocchio model's leg chains, all
    compiled and batched; the :class:`ForwardBatch` builds each pose's solutions when it is read."""
    model = robot.model
    feet = np.ascontiguousarray(feet, dtype=float)
    unsensed = [(leg, j) for leg in (1, 2, 3) for j in pattern.unsensed[leg]]
    m = len(flat)
    if m:
        body, points, dirs = leg_chains(robot).kinematics(flat)
        R, p, quat, mismatch, _, _ = candidate_poses(body, feet, owner)
        lsq = np.flatnonzero(mismatch > CONGRUENCE_TOL)
        if lsq.size:                                # not congruent: least-squares poses (checked below)
            R[lsq], p[lsq] = rigid_fit(body[lsq], feet[owner[lsq]])
            quat[lsq] = quaternions(R[lsq])
        res = np.linalg.norm(body @ np.swapaxes(R, -1, -2) + p[:, None, :] - feet[owner], axis=-1).max(axis=-1)
        jac = foot_jacobians(body, points, dirs)
    else:
        R, p, quat, res, jac = np.zeros((0, 3, 3)), np.zeros((0, 3)), np.zeros((0, 4)), np.zeros(0), np.zeros((0, 9, 15))
    # the centres of mass from the model's inertias along the leg chains (= pin.centerOfMass, tested)
    com = np.einsum("kij,kj->ki", R, leg_chains(robot).centers_of_mass(flat)) + p
    # sigma_min, one solution per pose with its order, and the stability margins: one compiled call
    ok = res <= residual_tol
    smin, reps, offsets, rep_of, height, body_margin, com_margin = accepted_solutions(
        ok, jac, _unknown_columns(unsensed), flat, R, p, owner, n,
        max(DUPLICATE_TOL, 10 * residual_tol), com, feet)
    twins = twins_of(flat, np.flatnonzero(ok), reps, rep_of)
    nq, idx_q = model.nq, robot.idx_q          # q is built per solution when read (16 floats less per row)
    arrays = {"angles": flat[reps], "rotations": R[reps], "translations": p[reps], "residual": res[reps],
              "min_singular_value": smin[reps], "stable": (height > 0) & (body_margin > 0) & (com_margin > 0),
              "body_height": height, "body_margin": body_margin, "com_margin": com_margin,
              "multiplicity": mult[reps]}
    for a in arrays.values():
        a.flags.writeable = False
    J = jac[reps] if jacobians else None
    mask = sensed_mask(pattern)
    row = np.empty(m, dtype=np.int64)
    row[reps] = np.arange(len(reps))
    twins_by_row = {int(row[k]): t for k, t in twins.items()}               # candidate -> solution row

    # the best residual of each pose's candidates, for the reason of an empty result (not the (M,) arrays)
    best_res = np.full(n, np.inf)
    np.minimum.at(best_res, owner, res)
    del height, body_margin, com_margin          # read from ``arrays`` (a concatenation may swap them for views)

    def build(i: int) -> ForwardResult:
        lo, hi = offsets[i], offsets[i + 1]
        sols = []
        for r in range(lo, hi):
            st = bool(arrays["stable"][r])
            h, b, c = (float(arrays[k][r]) for k in ("body_height", "body_margin", "com_margin"))
            q = np.zeros(nq)
            q[:3], q[idx_q] = arrays["translations"][r], arrays["angles"][r]
            q[3:7] = quaternions(np.ascontiguousarray(arrays["rotations"][r:r + 1]))[0]
            sols.append(Solution(arrays["angles"][r].copy(), BodyPose._trusted(arrays["rotations"][r], arrays["translations"][r]),
                                 float(arrays["residual"][r]), float(arrays["min_singular_value"][r]), st,
                                 [] if st else list(stability_reasons(h, b, c)), q,
                                 {"body_height": h, "body_margin": b, "com_margin": c}, twins_by_row.get(r, []),
                                 None if J is None else J[r].copy(), mask,
                                 multiplicity=int(arrays["multiplicity"][r])))
        reason = None
        if not sols and explain_empty is not None:
            best = float(best_res[i]) if np.isfinite(best_res[i]) else None
            reason = explain_empty(i, None if best is None else Rejected(best, best, float("nan")))
        count = int(n_total[i])
        return ForwardResult(pattern.case, pattern.subcase, sols, None if count < 0 else count, "analytic",
                             patterns_of(i), reason)

    n_total = np.array([-1 if t is None else t for t in n_total], dtype=np.int64)   # not a list of ints
    return ForwardBatch(n, build, offsets=offsets, arrays=arrays, n_total=n_total)
