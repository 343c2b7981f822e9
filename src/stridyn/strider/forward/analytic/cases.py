"""Analytic forward displacement for every sensing case of paper §3.2, for any legs and joints.

Each case is solved in the body frame as the paper does: the feet of fully sensed legs are points,
a leg with one unsensed joint puts its foot on a circle, one with two on a sphere / torus / annulus,
and the footholds fix the three distances between the feet. 3-3-2 intersects a circle with the circle
C_ij (two distance equations in one angle, solved as the stationary points of their sum of squares so
that tangency and slightly inconsistent data still give the intersection); 3-3-1 solves two bilinear
distance equations in the two unsensed angles; 3-2-2 and 3-2-1 solve the one-angle loop of the
two-sensed leg with the fully sensed one first and reduce to 3-3-2 and 3-3-1; 2-2-2 is the
degree-16 elimination of :mod:`.degree16`. The caller turns each angle set into a pose and verifies it.
The numpy functions here are the readable reference; :func:`solve` runs the same algorithm compiled
(:mod:`.cases_jit`, :mod:`.degree16_jit`) unless asked for ``compiled=False``.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np

from stridyn._validation import as_float_array
from stridyn.errors import SensingError, SingularityError
from stridyn.strider.model import kinematics as kin
from stridyn.strider.inverse import wrap_angle as wrap
from stridyn.strider.forward.sensing import SensingPattern
from stridyn.strider.forward.analytic import cases_jit, degree16, degree16_jit, loci, loops
from stridyn.strider.forward.analytic.trig import (
    SINGULAR_PAIR_MESSAGE, bilinear_eval, solve_bilinear_pair, stationary_angles, univariate_real_roots)

#: Candidate angle sets whose feet miss the foothold distances by more than this [m] after the final
#: polish are not solutions (a complex pair a hair off the real axis lands here, a real root does not).
CANDIDATE_TOL = 1e-10
#: Looser mismatch [m] that a root must meet before the final polish.
ROOT_TOL = 1e-6
#: 3-3-1 / 3-2-1: the two distance equations of the one-sensed leg's foot count as one (a continuum of
#: poses) when their normalised coefficient vectors differ by less than this (the kernel's constant).
CONTINUUM_TOL = cases_jit.CONTINUUM_TOL
#: 2-2-2: a candidate that stands for two merged roots (a fold, :func:`.degree16.fold_multiplicity`) is
#: kept only if it closes the loops to this [m] (or ``tol`` if smaller). A conjugate pair ~sqrt(ε) off
#: the real axis, ε from the fold, has a real part that misses by ~ε: with the loose ``tol`` it was kept
#: once (an odd real count), and the Pinocchio path, whose Gauss-Newton runs above 1e-12 m
#: (:func:`~stridyn.strider.forward.verify.verify_batch`) and diverges at a near-singular point, dropped
#: it again. Below 1e-12 m both paths take it as it is: one solution, multiplicity 2.
FOLD_TOL = 1e-12


@dataclass
class Candidates:
    """Angle sets that solve the loop equations, before pose recovery and verification.

    Attributes:
        angles: list of (3, 3) joint angles [rad] in (-π, π], rows legs 1-3, columns Θ2, Θ3, Θ4 (sensed
            values copied, unsensed ones solved).
        n_total: number of all complex solutions, real ones included, where the method counts them
            (2-2-2: the roots of the degree-16 polynomial; 3-3-3: 1); else ``None``.
        info: case-specific diagnostics (e.g. ``"coeffs"``, ``"roots"`` for 2-2-2).
        multiplicity: how many roots each angle set stands for (2-2-2: 2 for a pair merged at a fold),
            one per entry of ``angles``; ``None``: 1 each.
        nearest_miss: when no root was accepted, the smallest foot-distance miss [m] of a real root
            after the polish (the best rejected candidate, for the reason of an empty result);
            ``None`` if there was no real root or some root was accepted.
    """

    angles: list
    n_total: int | None = None
    info: dict = field(default_factory=dict)
    multiplicity: list | None = None
    nearest_miss: float | None = None


def _distances(feet: np.ndarray) -> np.ndarray:
    """d[i, j] = |G_i - G_j| [m] between footholds."""
    return np.linalg.norm(feet[:, None, :] - feet[None, :, :], axis=-1)


def base_angles(pattern) -> np.ndarray:
    """(3, 3) array of the sensed angles [rad], 0 where unsensed."""
    A = np.zeros((3, 3))
    for (leg, joint), value in pattern.sensed.items():
        A[leg - 1, joint - 2] = value
    return A


def _degenerate_circle(leg: int, joint: int, r: float) -> SingularityError:
    return SingularityError(f"leg {leg}: the foot lies on the axis of its unsensed joint J{joint} "
                            f"(circle radius {r:.3g} m), so Θ{joint}{leg} is undetermined", r)


def _check_circle(U, V, leg, joint, scale):
    r = np.sqrt(0.5 * (U @ U + V @ V))
    if r <= 1e-9 * scale:
        raise _degenerate_circle(leg, joint, r)


def _with_angle(A: np.ndarray, leg: int, joint: int, value: float) -> np.ndarray:
    B = A.copy()
    B[leg - 1, joint - 2] = value
    return B


def _three_three_two(geom, A, legs_known, leg, joint, d, tol, near: list) -> list:
    """Foot of ``leg`` on its circle about ``joint``; the other two feet known (paper §3.2.2). The
    roots above ``tol`` are appended to ``near``."""
    Pi, Pj = (kin.foot_in_body(geom, k, A[k - 1]) for k in legs_known)
    Q, U, V = loci.circle(geom, leg, A[leg - 1], joint)
    _check_circle(U, V, leg, joint, geom.L3 + geom.L4)
    i, j = legs_known
    g = np.stack([loci.point_circle(Pi, Q, U, V, d[i - 1, leg - 1]) / (2 * d[i - 1, leg - 1]),
                  loci.point_circle(Pj, Q, U, V, d[j - 1, leg - 1]) / (2 * d[j - 1, leg - 1])])
    out = []
    for th in stationary_angles(g):
        miss = np.abs(g @ np.array([1.0, np.cos(th), np.sin(th)])).max()
        (out if miss <= tol else near).append(_with_angle(A, leg, joint, th))
    return out


def _three_three_one(geom, A, legs_known, leg, joints, d, tol, near: list) -> list:
    """Foot of ``leg`` on its sphere / torus / annulus (two unsensed ``joints``), the other two feet
    known (paper §3.2.3): two bilinear distance equations in the two unsensed angles (roots above
    ``tol`` appended to ``near``)."""
    i, j = legs_known
    Pi, Pj = (kin.foot_in_body(geom, k, A[k - 1]) for k in legs_known)
    samples = loci.surface_samples(geom, leg, A[leg - 1], joints)
    G1 = loci.point_surface(Pi, samples, d[i - 1, leg - 1]) / (2 * d[i - 1, leg - 1])
    G2 = loci.point_surface(Pj, samples, d[j - 1, leg - 1]) / (2 * d[j - 1, leg - 1])
    real, _ = solve_bilinear_pair(G1, G2)
    out = []
    for ta, tb in real:
        miss = max(abs(bilinear_eval(G1, ta, tb)), abs(bilinear_eval(G2, ta, tb)))
        (out if miss <= tol else near).append(_with_angle(_with_angle(A, leg, joints[0], ta), leg, joints[1], tb))
    return out


def _leg_sensing(pattern, count: int) -> int:
    """The (first) leg of ``pattern`` with ``count`` sensed joints, 1-3."""
    return next(leg for leg in (1, 2, 3) if pattern.counts[leg - 1] == count)


def _coincidence_gap(geom, A, known: tuple, k: int, joints: tuple, d: np.ndarray) -> float:
    """How far the distance equations of foot ``k`` (two unsensed ``joints``) to the two ``known`` feet
    are from being one equation: the smaller distance between their normalised coefficient vectors
    (0: the same equation, a curve of common solutions)."""
    samples = loci.surface_samples(geom, k, A[k - 1], joints)
    g = [loci.point_surface(kin.foot_in_body(geom, m, A[m - 1]), samples, d[m - 1, k - 1]).ravel() for m in known]
    g1, g2 = (x / np.linalg.norm(x) for x in g)
    return float(min(np.linalg.norm(g1 - g2), np.linalg.norm(g1 + g2)))


def check_331_continuum(geom, A, pattern, feet) -> None:
    """3-3-1: raise when the foot of the one-sensed leg k is held by one equation, not two.

    Its distances to the two known feet i, j are two bilinear equations in k's unsensed angles; when
    feet i, j are collinear with the centre of k's sphere (Θ2, Θ3 of k unsensed) the two are the same
    equation and every point of a curve solves both: the body turns freely about the line through
    feet i, j. Floating point then scatters the bilinear solver's roots (or loses them all), so the
    case is named instead. The test is algebraic (the two coefficient vectors, normalised, agree to
    :data:`CONTINUUM_TOL`), so it catches any subcase whose equations coincide (the annulus: feet i, j
    on one line parallel to k's J3, J4 axes).

    Raises:
        SingularityError: the equations coincide; the value is their normalised difference.
    """
    i, j = (leg for leg in (1, 2, 3) if pattern.counts[leg - 1] == 3)
    k = _leg_sensing(pattern, 1)
    gap = _coincidence_gap(geom, A, (i, j), k, tuple(pattern.unsensed[k]), _distances(feet))
    if gap <= CONTINUUM_TOL:
        raise SingularityError(f"3-3-1 continuum: the distances of foot {k} to feet {i} and {j} are one equation "
                               f"(feet {i}, {j} collinear with the centre of leg {k}'s {pattern.subcase}): the body "
                               f"turns about the line through feet {i}, {j}, infinitely many poses; normalised "
                               f"difference of the two equations {gap:.2g}", gap)


def continuum_321_error(pattern, joint_leg: int, joint: int, theta: float, gap: float) -> SingularityError:
    """The :class:`SingularityError` of the 3-2-1 continuum (see :func:`check_321_continuum`)."""
    i, k, j = _leg_sensing(pattern, 3), _leg_sensing(pattern, 1), joint_leg
    return SingularityError(
        f"3-2-1 continuum: at Θ{joint}{j} = {np.degrees(theta):.6g} deg (a root of leg {j}'s loop with foot {i}) "
        f"the distances of foot {k} to feet {i} and {j} are one equation (feet {i}, {j} collinear with the centre "
        f"of leg {k}'s {pattern.subcase}): the body turns about the line through feet {i}, {j}, infinitely many "
        f"poses; normalised difference of the two equations {gap:.2g}", gap)


def check_321_continuum(geom, A, pattern, feet) -> None:
    """3-2-1: the 3-3-1 continuum at a root of the first loop (the numpy reference; the compiled
    kernel makes the same test on the coefficients it builds anyway, ``cases_jit.CONTINUUM``).

    Leg i is fully sensed (a point P_i), leg j has one unsensed joint (a circle C_j), leg k two (a
    sphere / torus / annulus S_k). The first loop |P_j(θ) - P_i| = d_ij has finitely many roots θ_j
    (unless C_j lies on the sphere about P_i: a singular pair); at each the problem is 3-3-1 for leg k
    with the two points P_i, P_j(θ_j). The distance equations of the circle C_j and of P_i to S_k then
    hold together along a curve exactly when, at some root, they are one equation: P_i and P_j(θ_j)
    collinear with k's sphere centre (or on one line parallel to k's annulus axes). The body turns
    about the line through feet i, j with Θ_j fixed, a continuum (tested by self-motion continuation).

    Raises:
        SingularityError: naming the locus, at the first root where the equations coincide.
    """
    i, j, k = (_leg_sensing(pattern, c) for c in (3, 2, 1))
    d = _distances(feet)
    joint = pattern.unsensed[j][0]
    for th in _first_loop(geom, A, i, j, joint, d):
        gap = _coincidence_gap(geom, _with_angle(A, j, joint, th), (i, j), k, tuple(pattern.unsensed[k]), d)
        if gap <= CONTINUUM_TOL:
            raise continuum_321_error(pattern, j, joint, th, gap)


def _first_loop(geom, A, full_leg, leg, joint, d) -> list:
    """Angles of the single unsensed ``joint`` of ``leg`` that put its foot at d from the fully sensed
    leg's foot (the one-angle loop of 3-2-2 / 3-2-1)."""
    P = kin.foot_in_body(geom, full_leg, A[full_leg - 1])
    Q, U, V = loci.circle(geom, leg, A[leg - 1], joint)
    _check_circle(U, V, leg, joint, geom.L3 + geom.L4)
    g = loci.point_circle(P, Q, U, V, d[full_leg - 1, leg - 1]) / (2 * d[full_leg - 1, leg - 1])
    return list(univariate_real_roots(g))


def loop_matrices(geom, A: np.ndarray, joints: tuple[int, int, int], feet: np.ndarray):
    """Circles and corrected eq-15 coefficients of the 2-2-2 case, batched.

    Args:
        geom: the geometry.
        A: (..., 3, 3) angles [rad] (unsensed entries ignored).
        joints: the unsensed joint of legs 1, 2, 3.
        feet: (..., 3, 3) footholds [m].

    Returns:
        ``(circles, (G12, G23, G31))``: circles a list of (Q, U, V) per leg; G (..., 3, 3).
    """
    Q, U, V = loci.circles(geom, A, joints)                                   # (..., 3 legs, 3)
    circles = [(Q[..., k, :], U[..., k, :], V[..., k, :]) for k in range(3)]
    nxt = [1, 2, 0]
    d = np.linalg.norm(feet[..., nxt, :] - feet, axis=-1)                      # d_12, d_23, d_31
    # the three loops (i, i+1) in one batched call of eq 15
    G = loops.eq15_matrix(loops.q_coefficients(Q, U, V, Q[..., nxt, :], U[..., nxt, :], V[..., nxt, :], d))
    G = G / (2 * d[..., None, None])
    return circles, (G[..., 0, :, :], G[..., 1, :, :], G[..., 2, :, :])


def two_two_two(geom, A: np.ndarray, joints, feet: np.ndarray, tol: float = ROOT_TOL, *, compiled: bool = True) -> dict:
    """The 2-2-2 solve, batched over the leading axes of ``A`` (..., 3, 3) and ``feet`` (..., 3, 3).

    ``compiled`` runs the loop coefficients and the degree-16 stage in the numba kernels of
    :mod:`.loops_jit` and :mod:`.degree16_jit` (the same algorithm, no per-call numpy overhead);
    ``False`` runs the readable numpy references :func:`loop_matrices` and :func:`.degree16.solve_loops`.

    Returns:
        the dict of :func:`degree16.solve_loops` plus ``miss`` (..., 64) (the largest loop error [m] of
        each real start), ``accept`` (..., 64) (real and loops closed to ``tol`` [m], to
        :data:`FOLD_TOL` for a start of multiplicity 2) and ``circles``.
    """
    scale = geom.L3 + geom.L4
    if compiled:
        from stridyn.strider.forward.analytic import loops_jit     # (here: the file's imports belong to all cases)

        Q, U, V, G, radius = loops_jit.loop_matrices(geom, A, joints, feet)
        circles = [(Q[..., k, :], U[..., k, :], V[..., k, :]) for k in range(3)]
        G12, G23, G31 = G[..., 0, :, :], G[..., 1, :, :], G[..., 2, :, :]
    else:
        circles, (G12, G23, G31) = loop_matrices(geom, A, joints, feet)
        radius = np.stack([np.sqrt(0.5 * (np.sum(U * U, -1) + np.sum(V * V, -1))) for _, U, V in circles], -1)
    if np.any(radius <= 1e-9 * scale):
        for leg, (Q, U, V) in enumerate(circles, start=1):
            r = radius[..., leg - 1]
            if np.any(r <= 1e-9 * scale):
                _check_circle(U.reshape(-1, 3)[np.argmin(r)], V.reshape(-1, 3)[np.argmin(r)], leg, joints[leg - 1],
                              scale)
    if compiled:
        out = degree16_jit.solve_stacked(G)
        miss = out["miss"]
    else:
        out = degree16.solve_loops(G12, G23, G31)
        miss = out["miss"] = np.abs(degree16.loop_residuals(G12, G23, G31, out["real_theta"])).max(-1)
    out["accept"] = out["real"] & (miss <= np.where(out["multiplicity"] > 1, min(tol, FOLD_TOL), tol))
    out["circles"] = circles
    out["G"] = (G12, G23, G31)
    return out


def polish(geom, angles: np.ndarray, unsensed: list, d: np.ndarray, iterations: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Newton on the three foot distances over the unsensed angles, batched over candidates.

    The per-case solvers reach each root through one or two eliminations; this last step refines all
    unknowns together on the equations that define a solution, |P_i - P_j| = d_ij (eq 12).

    Args:
        geom: the geometry.
        angles: (M, 3, 3) candidate angles [rad].
        unsensed: the unknown (leg, joint) pairs.
        d: (3, 3) foothold distances [m].
        iterations: Gauss-Newton steps at most (the best iterate is kept; stops once every candidate
            is exact to 1e-14 relative).

    Returns:
        ``(angles (M, 3, 3), miss (M,))``: polished angles and the largest |distance error| [m].
    """
    pairs = ((0, 1), (1, 2), (2, 0))
    scale = float(np.max(d))
    A = np.array(angles, dtype=float)
    best, best_miss = A.copy(), np.full(A.shape[0], np.inf)
    for it in range(iterations + 1):
        W = wrap(A)  # Newton may step past ±2π; the kinematics are 2π-periodic (and bound user input there)
        frames = [kin.leg_frames(geom, leg, W[:, leg - 1]) for leg in (1, 2, 3)]
        P = np.stack([f[:, 3, :3, 3] for f in frames], axis=1)                   # (M, 3 legs, 3)
        diff = np.stack([P[:, j] - P[:, i] for i, j in pairs], axis=1)           # (M, 3 pairs, 3)
        dist = np.linalg.norm(diff, axis=-1)
        r = dist - np.array([d[i, j] for i, j in pairs])
        miss = np.abs(r).max(axis=-1)
        take = miss < best_miss
        best[take], best_miss[take] = A[take], miss[take]
        if it == iterations or not unsensed or best_miss.max() <= 1e-14 * scale:
            break
        unit = diff / dist[..., None]
        J = np.zeros((A.shape[0], 3, len(unsensed)))
        for c, (leg, joint) in enumerate(unsensed):
            f = frames[leg - 1]
            axis, point = f[:, joint - 2, :3, 2], f[:, joint - 2, :3, 3]
            dP = np.cross(axis, P[:, leg - 1] - point)                            # dP_leg/dΘ
            for k, (i, j) in enumerate(pairs):
                sign = (leg - 1 == j) - (leg - 1 == i)
                if sign:
                    J[:, k, c] = sign * np.sum(unit[:, k] * dP, axis=-1)
        step = np.einsum("mck,mk->mc", np.linalg.pinv(J), r)
        for c, (leg, joint) in enumerate(unsensed):
            A[:, leg - 1, joint - 2] -= step[:, c]
    return best, best_miss


_CASE_CODES = {"3-3-2": cases_jit.CASE_332, "3-3-1": cases_jit.CASE_331,
               "3-2-2": cases_jit.CASE_322, "3-2-1": cases_jit.CASE_321}


@functools.lru_cache(maxsize=256)
def _case_spec(case: str, unsensed: tuple) -> np.ndarray:
    """The ``spec`` of :func:`.cases_jit.solve_case` for a case and the unsensed joints of legs 1-3:
    the legs in the roles of :func:`solve` (i, j, k), their unsensed columns, the unknowns."""
    by_count = {n: [leg for leg in (1, 2, 3) if len(unsensed[leg - 1]) == 3 - n] for n in (1, 2, 3)}
    i = by_count[3][0]
    j = (by_count[3] + by_count[2])[1]
    k = by_count[1][0] if by_count[1] else by_count[2][-1]
    cols = ([c - 2 for leg in (j, k) for c in unsensed[leg - 1]] + [0, 0])[:3]
    unknown = [x for leg in (1, 2, 3) for c in unsensed[leg - 1] for x in (leg - 1, c - 2)]
    spec = np.array([_CASE_CODES[case], i - 1, j - 1, k - 1, *cols, *unknown], dtype=np.int64)
    spec.flags.writeable = False
    return spec


def _solve_compiled(geom, pattern, A, feet, root_tol, tol) -> list:
    """The per-pose cases in :func:`.cases_jit.solve_case` (the same algorithm as the numpy functions
    above, polish, ``tol`` filter and wrap included); degenerate loci raise as the reference does."""
    spec = _case_spec(pattern.case, tuple(pattern.unsensed[leg] for leg in (1, 2, 3)))
    H, dh = kin.chain_constants(geom)
    # contiguous float64 arrays and float tolerances only: any other layout or type would compile a
    # new specialisation of the kernel in the caller's process
    out, status, leg, col, value, nearest = cases_jit.solve_case(spec, H, dh, A, np.ascontiguousarray(feet), geom.L3 + geom.L4,
                                                        float(root_tol), float(tol))
    if status == cases_jit.DEGENERATE_CIRCLE:
        raise _degenerate_circle(leg + 1, col + 2, value)
    if status == cases_jit.SINGULAR_PAIR:
        raise SingularityError(SINGULAR_PAIR_MESSAGE, value)
    if status == cases_jit.CONTINUUM:
        if pattern.case == "3-3-1":              # (checked before the kernel ran; rounding may differ)
            raise SingularityError("3-3-1 continuum: the distances of the one-sensed leg's foot to the two known "
                                   "feet are one equation: infinitely many poses", value)
        i, k = _leg_sensing(pattern, 3), _leg_sensing(pattern, 1)
        gap = _coincidence_gap(geom, _with_angle(A, leg + 1, col + 2, value), (i, leg + 1), k,
                               tuple(pattern.unsensed[k]), _distances(feet))
        raise continuum_321_error(pattern, leg + 1, col + 2, value, gap)
    return Candidates(list(out), nearest_miss=float(nearest) if np.isfinite(nearest) else None)


def solve(geometry: kin.StriderGeometry, pattern, feet, *, tol: float = CANDIDATE_TOL,
          compiled: bool = True) -> Candidates:
    """All real analytic forward-displacement candidates for a sensing pattern.

    Args:
        geometry: the robot's :class:`~stridyn.strider.model.kinematics.StriderGeometry`.
        pattern: a :class:`~stridyn.strider.forward.sensing.SensingPattern` (from ``classify``).
        feet: (3, 3) footholds P_1, P_2, P_3 in the ground frame [m] (only their distances matter here).
        tol: foot-distance mismatch [m], after the final polish, above which a root is not a solution
            (raise it for noisy redundant sensing, where no exact solution exists).
        compiled: run 3-3-2, 3-3-1, 3-2-2 and 3-2-1 in the numba kernels of :mod:`.cases_jit` (and 2-2-2
            in :mod:`.degree16_jit`); ``False`` runs the numpy reference (the same algorithm).

    Returns:
        :class:`Candidates` (angles [rad] in (-π, π]; the caller recovers poses and verifies).

    Raises:
        SingularityError: a degenerate locus (foot on an unsensed axis, circle on a surface, the 3-3-1
            and 3-2-1 continua of :func:`check_331_continuum`, :func:`check_321_continuum`).
        SensingError: ``pattern`` is not a :class:`~stridyn.strider.forward.sensing.SensingPattern`.
        InputError: bad ``feet``.
    """
    if not isinstance(pattern, SensingPattern):
        raise SensingError(f"pattern must be a SensingPattern (from sensing.classify), got {pattern!r}", pattern)
    feet = as_float_array(feet, "feet", (3, 3))
    A = base_angles(pattern)
    root_tol = max(ROOT_TOL, tol)       # noisy redundant data: keep the least-squares roots too
    if pattern.case == "3-3-1":
        check_331_continuum(geometry, A, pattern, feet)
    elif pattern.case == "3-2-1" and not compiled:
        check_321_continuum(geometry, A, pattern, feet)
    if compiled and pattern.case in _CASE_CODES:
        return _solve_compiled(geometry, pattern, A, feet, root_tol, tol)
    d = _distances(feet)
    uns = pattern.unsensed
    counts = pattern.counts
    legs = (1, 2, 3)
    full = [leg for leg in legs if counts[leg - 1] == 3]
    info: dict = {}
    n_total = None
    near: list = []                        # the real roots not accepted (2-2-2: their misses [m])
    if pattern.case == "3-3-3":
        cands, n_total = [A], 1
    elif pattern.case == "3-3-2":
        k = next(leg for leg in legs if counts[leg - 1] == 2)
        cands = _three_three_two(geometry, A, tuple(full), k, uns[k][0], d, root_tol, near)
    elif pattern.case == "3-3-1":
        k = next(leg for leg in legs if counts[leg - 1] == 1)
        cands = _three_three_one(geometry, A, tuple(full), k, uns[k], d, root_tol, near)
    elif pattern.case == "3-2-2":
        i = full[0]
        j, k = (leg for leg in legs if counts[leg - 1] == 2)
        cands = []
        for th in _first_loop(geometry, A, i, j, uns[j][0], d):
            cands += _three_three_two(geometry, _with_angle(A, j, uns[j][0], th), (i, j), k, uns[k][0], d, root_tol,
                                      near)
    elif pattern.case == "3-2-1":
        i = full[0]
        j = next(leg for leg in legs if counts[leg - 1] == 2)
        k = next(leg for leg in legs if counts[leg - 1] == 1)
        cands = []
        for th in _first_loop(geometry, A, i, j, uns[j][0], d):
            cands += _three_three_one(geometry, _with_angle(A, j, uns[j][0], th), (i, j), k, uns[k], d, root_tol,
                                      near)
    elif pattern.case == "2-2-2":
        joints = tuple(uns[leg][0] for leg in legs)
        out = two_two_two(geometry, A, joints, feet, tol, compiled=compiled)
        cands = []
        for th in out["real_theta"][out["accept"]]:
            B = A.copy()
            for leg in legs:
                B[leg - 1, joints[leg - 1] - 2] = th[leg - 1]
            cands.append(B)
        mult = [int(m) for m in out["multiplicity"][out["accept"]]]
        near = list(out["miss"][out["real"] & ~out["accept"]])
        n_total = int(out["n_roots"])
        info = {"coeffs": out["coeffs"], "roots": out["theta"], "alias": float(out["alias"]),
                "real": out["real"], "G": out["G"]}
    else:  # classify() only produces the cases above
        raise AssertionError(pattern.case)
    if pattern.case == "2-2-2":
        return Candidates([wrap(c) for c in cands], n_total, info, mult, float(min(near)) if near else None)
    nearest = None
    if pattern.case not in ("3-3-3", "2-2-2"):      # 2-2-2: Newton-polished on the loops already
        unknown = [(leg, j) for leg in legs for j in uns[leg]]
        misses = []
        if cands:
            polished, misses = polish(geometry, np.array(cands), unknown, d)
            cands = [polished[m] for m in range(len(cands)) if misses[m] <= tol]
        if not cands and (near or len(misses)):   # none accepted: the nearest miss of every real root, polished
            nearest = float(min([*misses, *(polish(geometry, np.array(near), unknown, d)[1] if near else [])]))
    return Candidates([wrap(c) for c in cands], n_total, info, nearest_miss=nearest)
