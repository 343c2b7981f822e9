"""Forward displacement of STriDER: body pose(s) from sensed joint angles and known footholds (§3.2).

Every method produces candidate joint-angle sets; one shared pipeline, :func:`finalize`, turns them
into verified :class:`Solution` s: pose from the body-frame feet (eqs 9-10), a few Gauss-Newton steps on
the Pinocchio tripod constraints with the sensed joints locked, the constraint residual, the smallest
singular value of the constraint Jacobian over the unknowns, stability, de-duplication and a
deterministic order. Methods: ``"3-3-3"`` (closed form, eqs 9-10), ``"numeric"`` (multi-start, any
pattern, :mod:`stridyn.strider.numeric`), ``"analytic"`` (:mod:`stridyn.strider.analytic`).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from stridyn._validation import as_float_array, check_option
from stridyn.errors import SensingError, SolverError
from stridyn.strider import numeric
from stridyn.strider.inverse import wrap_angle
from stridyn.strider.kinematics import feet_in_body
from stridyn.strider.pose import BodyPose, rigid_fit
from stridyn.strider.sensing import SensingPattern, classify
from stridyn.strider.stability import evaluate
from stridyn.strider.tripod import Tripod

METHODS = ("auto", "numeric", "analytic", "3-3-3")
#: A polished candidate is a solution when every foot is within this of its foothold [m].
RESIDUAL_TOL = 1e-9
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
    """

    angles: np.ndarray
    pose: BodyPose
    residual: float
    min_singular_value: float
    stable: bool
    reasons: list[str]
    q: np.ndarray
    margins: dict = field(default_factory=dict)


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


class _Context:
    """Per-(robot, feet, pattern) scratch for :func:`finalize`: tripod constraints, index sets."""

    def __init__(self, robot, pattern: SensingPattern, feet: np.ndarray, tripod: Tripod | None = None):
        self.robot = robot
        self.tripod = tripod if tripod is not None else Tripod(robot, feet)
        self.feet = self.tripod.feet
        unsensed = [(leg, j) for leg in (1, 2, 3) for j in pattern.unsensed[leg]]
        self.unknown_v = np.array(list(range(6)) + [int(robot.idx_v[leg - 1, j - 2]) for leg, j in unsensed],
                                  dtype=int)


def _sort_key(sol: Solution):
    return tuple(np.round(sol.angles.ravel(), 9)) + tuple(np.round(sol.pose.translation, 9))


def finalize(robot, pattern: SensingPattern, feet, candidate_angles, *, tripod: Tripod | None = None,
             residual_tol: float = RESIDUAL_TOL, polish_iter: int = 8) -> list[Solution]:
    """Verified, polished, de-duplicated solutions from candidate joint angles.

    Args:
        robot: the :class:`~stridyn.strider.robot.Strider`.
        pattern: the sensing pattern (its sensed joints stay locked while polishing).
        feet: (3, 3) footholds in the ground frame [m].
        candidate_angles: (n, 3, 3) or list of (3, 3) joint angles [rad] (sensed and solved).
        tripod: a :class:`Tripod` on the same feet to reuse (built if omitted).
        residual_tol: largest accepted foot error after polishing [m]; raise it for noisy redundant
            sensing, where the feet cannot all be matched exactly.
        polish_iter: Gauss-Newton iterations at most per candidate.

    Returns:
        Solutions with ``residual <= residual_tol``, no two the same pose, sorted by angles then position.

    Raises:
        DegenerateGeometryError: collinear or coincident footholds (or candidate feet).
        InputError: bad shapes.
    """
    ctx = _Context(robot, pattern, as_float_array(feet, "feet", (3, 3)), tripod)
    cands = np.asarray(candidate_angles, dtype=float).reshape(-1, 3, 3)
    if cands.size == 0:
        return []
    cands = as_float_array(cands, "candidate_angles", (3, 3), batch=True)
    body = feet_in_body(robot.geometry, cands)
    R, p = rigid_fit(body, np.broadcast_to(ctx.feet, body.shape))          # eqs 9-10, batched
    nq = robot.model.nq
    q = np.zeros((len(cands), nq))
    q[:, :3] = p
    for k in range(len(cands)):
        q[k, 3:7] = pin.Quaternion(R[k]).coeffs()
    q[:, robot.idx_q] = cands
    out: list[Solution] = []
    tr = ctx.tripod
    for k in range(len(cands)):
        qk, res, _ = tr.solve(q[k], ctx.unknown_v, max_iter=polish_iter)
        if not res <= residual_tol:
            continue
        qk[robot.idx_q] = wrap_angle(qk[robot.idx_q])
        e, J = tr.errors_and_jacobian(qk)
        res = float(np.sqrt((e.reshape(3, 3) ** 2).sum(axis=1).max()))
        smin = float(np.linalg.svd(J[:, ctx.unknown_v], compute_uv=False).min())
        pose = BodyPose(pin.Quaternion(qk[6], *qk[3:6]).normalized().toRotationMatrix(), qk[:3])
        rep = evaluate(robot, qk, ctx.feet, data=tr.data)
        sol = Solution(qk[robot.idx_q].copy(), pose, res, smin, rep.stable, list(rep.reasons), qk,
                       {"body_height": rep.body_height, "body_margin": rep.body_margin,
                        "com_margin": rep.com_margin})
        out.append(sol)
    # joint-space twins (one pose reached by two sets of unsensed angles, e.g. (Θ2, Θ3) and
    # (Θ2 + pi, ...) in the sphere subcase) are one solution: keep the first in the sort order
    out.sort(key=_sort_key)
    unique: list[Solution] = []
    for sol in out:
        if all(u.pose.distance(sol.pose) >= DUPLICATE_TOL for u in unique):
            unique.append(sol)
    return unique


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
        residual_tol: accepted foot error [m] (see :func:`finalize`).
        grid: numeric method only: starts per unsensed-angle axis (default
            :data:`stridyn.strider.numeric.GRID`).

    Returns:
        The :class:`ForwardResult`.

    Raises:
        SensingError: invalid sensing (or a method that cannot handle the pattern).
        DegenerateGeometryError: coincident or collinear footholds.
        UnknownOptionError: bad ``method``.
        SolverError: the analytic method was asked for but is not available for this pattern.
    """
    check_option(method, "method", METHODS)
    pattern = classify(sensed)
    feet = as_float_array(feet, "feet", (3, 3))
    tripod = Tripod(robot, feet)
    mod = _analytic_module()
    if method == "auto":
        method = "3-3-3" if pattern.case == "3-3-3" else (
            "analytic" if _analytic_supports(mod, pattern) else "numeric")
    n_total = None
    if method == "3-3-3":
        cands, n_total = closed_form_333(robot, pattern), 1
    elif method == "numeric":
        cands = numeric.find_roots(robot.geometry, pattern, feet, grid=grid)
    else:
        if not _analytic_supports(mod, pattern):
            raise SolverError(f"no analytic forward displacement for case {pattern.case}"
                              f"{'' if mod else ' (stridyn.strider.analytic is not available)'}", pattern.case)
        result = mod.solve(robot.geometry, pattern, feet)
        cands, n_total = result.angles, result.n_total
    sols = finalize(robot, pattern, feet, cands, tripod=tripod, residual_tol=residual_tol)
    return ForwardResult(pattern.case, pattern.subcase, sols, n_total, method, pattern)
