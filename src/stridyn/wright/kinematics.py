"""Forward and inverse kinematics of Wright's four-link leg (eqs 11-17, 40-43).

The foot point is the end of link 4, ``x1 + x2 + x3 + x4`` (eq 40), written in body components e0 by
eq 42. Eq 43 inverts it given a fourth, orientation-like input; it is kept here exactly as printed
(``form="published"``) next to a corrected form that agrees with the frames of eqs 13/15 and with
Pinocchio. Every function takes a batch of configurations or targets along the leading axis.

Conventions (eqs 13-16): joint 1 turns about e11 = e03 (the body's vertical, pointing down, as the
equations use it; see ``docs/wright-kinematics.md``); joints 2-4 turn about e13 = e23 = e33 = e43, the
normal of the *leg plane* spanned by e11 and e12. In frame 1 the foot is
``(L1 + L2 c2 + L3 c23 + L4 c234, L2 s2 + L3 s23 + L4 s234, 0)``.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from stridyn._validation import as_angles, as_float_array, check_option
from stridyn.errors import (InputError, ParameterError, SingularityError, SolverError, UnknownOptionError,
                            UnreachableError)
from stridyn.wright.params import LegParameters

FORMS = ("corrected", "published")

#: Branch labels of the corrected inverse kinematics, in the order ``branch=None`` tries them.
#: ``reach+`` / ``reach-``: q1 = atan2(-X_d1, X_d2) (the foot on the +e12 side of the shoulder axis,
#: ``b = L2 s2 + L3 s23 + L4 s234 >= 0``) or that angle + pi (``b <= 0``); ``knee+`` / ``knee-``: the
#: sign of q3 (the two roots of the cos(q3) line of eq 43).
BRANCHES = ("reach+ knee+", "reach+ knee-", "reach- knee+", "reach- knee-")

#: Published eq 43 reads tan(q1) and tan(q2), whose solutions repeat every pi: its candidates are all
#: combinations q1 in {arctan, arctan + pi} x q3 in {+arccos, -arccos} x q2 in {arctan, arctan + pi}.
PUBLISHED_BRANCHES = tuple(f"q1{a} q3{b} q2{c}" for a in ("", "+pi") for b in ("+", "-") for c in ("", "+pi"))

#: Position [m] and foot-angle [rad] tolerance under which a branch "reaches" its target.
REACH_TOL = 1e-9
#: |sin q3| below this flags the knee as (nearly) stretched or folded: q3 is then ill-conditioned.
KNEE_SINGULAR_TOL = 1e-6


class SingularityWarning(UserWarning):
    """An inverse-kinematics solution lies at (or next to) a singular configuration."""


def _wrap(angle: np.ndarray) -> np.ndarray:
    """Angles wrapped to (-pi, pi] [rad]."""
    out = np.remainder(angle + np.pi, 2 * np.pi) - np.pi
    return np.where(out == -np.pi, np.pi, out)


def _q(q) -> np.ndarray:
    return as_angles(q, "q", (4,), batch=True)


def _params(params) -> LegParameters:
    if not isinstance(params, LegParameters):
        raise ParameterError(f"params must be a LegParameters, got {type(params).__name__}: {params!r}", params)
    return params


# --- frames of eqs 13 and 15 -------------------------------------------------------------------


def _A10(q1: np.ndarray) -> np.ndarray:
    """[A]_10 of eq 13, shape (..., 3, 3): body components -> frame-1 components."""
    s, c = np.sin(q1), np.cos(q1)
    A = np.zeros(np.shape(q1) + (3, 3))
    A[..., 0, 2] = 1.0
    A[..., 1, 0], A[..., 1, 1] = -s, c
    A[..., 2, 0], A[..., 2, 1] = -c, -s  # eq 13
    return A


def _Ai(qi: np.ndarray) -> np.ndarray:
    """[A]_{i,i-1} of eq 15 (i = 2, 3, 4), shape (..., 3, 3)."""
    s, c = np.sin(qi), np.cos(qi)
    A = np.zeros(np.shape(qi) + (3, 3))
    A[..., 0, 0], A[..., 0, 1] = c, s
    A[..., 1, 0], A[..., 1, 1] = -s, c
    A[..., 2, 2] = 1.0  # eq 15
    return A


def _T(a: np.ndarray) -> np.ndarray:
    return np.swapaxes(a, -1, -2)


def _mv(a: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.einsum("...ij,...j->...i", a, v)


# --- forward kinematics -------------------------------------------------------------------------


def foot_position(params: LegParameters, q) -> np.ndarray:
    """Foot point (end of link 4) relative to the shoulder joint, by eq 42.

    Eq 42 is consistent with the frames of eqs 13 and 15 (checked against Pinocchio's ``foot``
    frame in ``tests/wright/test_kinematics.py`` and recorded as ``ik:eq42`` in the errata), so it
    has a single form.

    Args:
        params: the leg.
        q: joint angles ``(q1, q2, q3, q4)`` [rad], shape (4,) or (..., 4).

    Returns:
        ``X_d = x1 + x2 + x3 + x4`` in body components e0 [m], shape (3,) or (..., 3).

    Raises:
        InputError: ``q`` has the wrong shape or is not finite.
    """
    return _fk(_params(params), _q(q))


def _fk(p: LegParameters, q: np.ndarray) -> np.ndarray:
    """Eq 42 on validated input."""
    A10, A21, A32, A43 = _A10(q[..., 0]), _Ai(q[..., 1]), _Ai(q[..., 2]), _Ai(q[..., 3])
    L1, L2, L3, L4 = p.L
    # eq 42: [A]_10^T ( L1 e + [A]_21^T L2 e + [A]_21^T [A]_32^T L3 e + [A]_21^T [A]_32^T [A]_43^T L4 e ),
    # e = (1, 0, 0): [A]^T e is the first row of [A]
    R21 = _T(A21)
    R31 = R21 @ _T(A32)
    R41 = R31 @ _T(A43)
    inner = R21[..., :, 0] * L2 + R31[..., :, 0] * L3 + R41[..., :, 0] * L4
    inner[..., 0] += L1
    return _mv(_T(A10), inner)  # eq 42


def foot_orientation(params: LegParameters, q) -> np.ndarray:
    """Orientation of the foot (link 4) frame: columns e41, e42, e43 in body components e0.

    Args:
        params: the leg.
        q: joint angles [rad], shape (4,) or (..., 4).

    Returns:
        Rotation matrix ``R_04 = ([A]_43 [A]_32 [A]_21 [A]_10)^T`` (eqs 13, 15), shape (..., 3, 3).
        Its column 0 is the foot axis ``n_d = e41``; the paper's ``n_d3`` is ``R_04[..., 2, 0]``.

    Raises:
        InputError: ``q`` has the wrong shape or is not finite.
    """
    _params(params)
    q = _q(q)
    A40 = _Ai(q[..., 3]) @ _Ai(q[..., 2]) @ _Ai(q[..., 1]) @ _A10(q[..., 0])
    return _T(A40)


def foot_jacobian(params: LegParameters, q) -> np.ndarray:
    """Jacobian of the IK task (foot position, foot angle) with respect to the joint angles.

    Column j of the position rows is the geometric Jacobian ``z_j x (X_d - p_j)``: z_1 = e11, z_2..4 =
    e13 (eqs 14, 16), p_j the position of joint j relative to the shoulder. The foot-angle row is
    ``d(q2 + q3 + q4)/dq = (0, 1, 1, 1)``. Its determinant vanishes where the inverse kinematics is
    singular: knee stretched or folded (sin q3 = 0) or foot on the shoulder axis.

    Args:
        params: the leg.
        q: joint angles [rad], shape (4,) or (..., 4).

    Returns:
        (..., 4, 4): rows d X_d1, d X_d2, d X_d3 [m/rad] (body components e0) and d phi [rad/rad].

    Raises:
        InputError: ``q`` has the wrong shape or is not finite.
    """
    p = _params(params)
    q = _q(q)
    R10 = _T(_A10(q[..., 0]))
    R20 = R10 @ _T(_Ai(q[..., 1]))
    R30 = R20 @ _T(_Ai(q[..., 2]))
    R40 = R30 @ _T(_Ai(q[..., 3]))
    L = p.L
    joints = [np.zeros(q.shape[:-1] + (3,))]
    for i, R in enumerate((R10, R20, R30, R40)):
        joints.append(joints[-1] + L[i] * R[..., :, 0])  # joint i+2 (or the foot) is L_{i+1} along e_{i+1,1}
    foot = joints[4]
    axes = (R10[..., :, 0], R10[..., :, 2], R10[..., :, 2], R10[..., :, 2])
    J = np.zeros(q.shape[:-1] + (4, 4))
    for j in range(4):
        J[..., :3, j] = np.cross(axes[j], foot - joints[j])
    J[..., 3, 1:] = 1.0
    return J


def foot_angle(params: LegParameters, q) -> np.ndarray:
    """The foot angle phi = q2 + q3 + q4, the fourth input of the inverse kinematics.

    Definition: phi is the angle from e11 (= e03, the shoulder axis) to the foot axis e41, measured
    about the leg-plane normal e13 (eqs 13, 15), wrapped to (-pi, pi]; equivalently
    ``phi = atan2(e41 . e12, e41 . e11)``. It is the angle that lines 3-4 of eq 43 use (through
    cos and sin of q2 + q3 + q4), and the paper's "global angle of the foot" ``n_d3`` is its
    cosine, ``n_d3 = cos(phi) = e41 . e03`` (the third body component of the foot axis). Eq 43
    prints that line as ``cos(q1 + q2 + q3) = n_d3``, which mixes q1 (about e11) with q2, q3 (about
    e13) and is no component of any frame: a typo for ``q2 + q3 + q4`` (see the ``ik:cos(q1+q2+q3)``
    errata record). Taking phi rather than its cosine fixes the sign of sin(phi) that ``n_d3`` leaves
    open, so that position + phi give a finite set of branches (:data:`BRANCHES`).

    Args:
        params: the leg.
        q: joint angles [rad], shape (4,) or (..., 4).

    Returns:
        phi [rad], shape () or (...,).

    Raises:
        InputError: ``q`` has the wrong shape or is not finite.
    """
    _params(params)
    q = _q(q)
    return _wrap(q[..., 1] + q[..., 2] + q[..., 3])


# --- inverse kinematics -------------------------------------------------------------------------


@dataclass(frozen=True)
class IKSolutions:
    """Every branch of the inverse kinematics for a batch of targets.

    Attributes:
        q: joint angles [rad], shape (..., n_branches, 4), each wrapped to (-pi, pi]. A branch that
            cannot reach the target holds the closest configuration of that branch (knee clipped to
            stretched or folded), flagged by ``reached``.
        reached: (..., n_branches) bool: FK of ``q`` matches the target position within
            :data:`REACH_TOL` [m] and the foot angle within :data:`REACH_TOL` [rad].
        position_error: (..., n_branches) distance [m] between FK of ``q`` and the target position.
        angle_error: (..., n_branches) wrapped difference [rad] between the foot angle of ``q`` and
            the target.
        gap: (..., n_branches) distance [m] by which the knee (links 2-3) falls short of (or
            overshoots) the point it has to reach on that branch; 0 when reachable.
        singular: (..., n_branches) bool: knee nearly stretched or folded (|sin q3| <
            :data:`KNEE_SINGULAR_TOL`) or the target on the shoulder axis (q1 undetermined; the
            solution then uses q1 = 0 or pi).
        branches: labels of the branches (:data:`BRANCHES` or :data:`PUBLISHED_BRANCHES`).
        form: ``"corrected"`` or ``"published"``.
    """

    q: np.ndarray
    reached: np.ndarray
    position_error: np.ndarray
    angle_error: np.ndarray
    gap: np.ndarray
    singular: np.ndarray
    branches: tuple[str, ...]
    form: str


@dataclass(frozen=True)
class IKResult:
    """Per-target result of :func:`inverse_kinematics` with ``strict=False``: one solution per target
    and which targets it reaches, instead of an exception for the whole batch.

    Attributes:
        q: joint angles [rad], shape (..., 4), each in (-pi, pi]; NaN where ``reached`` is False.
        reached: (...,) bool: the chosen branch reaches the target (see :class:`IKSolutions`).
        gap: (...,) distance [m] by which the target lies outside the workspace (of the chosen
            branch if one was asked for); 0 where reached. A published-form miss inside the
            workspace has ``reached`` False and gap 0.
        branch: (...,) int index of the branch used (:data:`BRANCHES` / :data:`PUBLISHED_BRANCHES`);
            -1 where not reached.
    """

    q: np.ndarray
    reached: np.ndarray
    gap: np.ndarray
    branch: np.ndarray


def _target(foot_position, foot_angle):
    X = as_float_array(foot_position, "foot_position", (3,), batch=True)
    phi = as_angles(foot_angle, "foot_angle", None)
    try:
        X, phi = np.broadcast_arrays(X, phi[..., None])
    except ValueError:
        raise InputError(f"foot_angle of shape {phi.shape} does not match foot_position of shape {X.shape} "
                         "(one angle per target)", foot_angle) from None
    return np.array(X), np.array(phi[..., 0])


# --- eq 43, line by line (the solvers below and stridyn.wright.ik_errata evaluate these) ------------
# phi = q2 + q3 + q4 is the foot angle (see foot_angle); X1, X2, X3 are X_d's body components.


def tan_q1_published(X1, X2):
    """Eq 43 line 1 as printed, the right-hand side of tan(q1) = -(X_d1 / X_d2)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return -(X1 / X2)  # eq 43 line 1


def q1_corrected(X1, X2):
    """Eq 43 line 1 with its quadrant: q1 = atan2(-X_d1, X_d2), the foot on the +e12 side (b >= 0)."""
    return np.arctan2(-X1, X2)


def nd3_published(q1, q2, q3):
    """Eq 43 line 2 as printed: n_d3 = cos(q1 + q2 + q3)."""
    return np.cos(q1 + q2 + q3)  # eq 43 line 2


def nd3_corrected(q2, q3, q4):
    """Eq 43 line 2 corrected: n_d3 = e41 . e03 = cos(q2 + q3 + q4) = cos(phi)."""
    return np.cos(q2 + q3 + q4)


def rho1_line(L, X3, phi):
    """Eq 43 line 3 (correct as printed): rho1 = X_d3 - L1 - L4 cos(q2 + q3 + q4) [m]."""
    return X3 - L[0] - L[3] * np.cos(phi)  # eq 43 line 3


def rho2_published(L, q1, X1, X2, phi):
    """Eq 43 line 4 as printed: rho2 = cos(q1) X_d1 - sin(q1) X_d2 - L4 sin(q2 + q3 + q4) [m]."""
    return np.cos(q1) * X1 - np.sin(q1) * X2 - L[3] * np.sin(phi)  # eq 43 line 4


def rho2_corrected(L, q1, X1, X2, phi):
    """Eq 43 line 4 corrected (X_d1 and X_d2 swapped): rho2 = cos(q1) X_d2 - sin(q1) X_d1 - L4 sin(phi) [m]."""
    return np.cos(q1) * X2 - np.sin(q1) * X1 - L[3] * np.sin(phi)


def cos_q3_line(L, rho1, rho2):
    """Eq 43 line 5 (correct as printed): cos(q3) = (rho1^2 + rho2^2 - L2^2 - L3^2) / (2 L2 L3)."""
    return (rho1**2 + rho2**2 - L[1] ** 2 - L[2] ** 2) / (2 * L[1] * L[2])  # eq 43 line 5


def tan_q2_terms(L, q3, rho1, rho2):
    """Eq 43 line 6 (correct as printed): numerator and denominator of tan(q2)."""
    k1, k2 = L[2] * np.cos(q3) + L[1], L[2] * np.sin(q3)
    return k1 * rho2 - k2 * rho1, k1 * rho1 + k2 * rho2  # eq 43 line 6


def _knee(p: LegParameters, rho1, rho2, sign3):
    """q3 of the given sign from line 5 (cos clipped to [-1, 1]) and the gap [m] of links 2-3."""
    L2, L3 = p.L[1], p.L[2]
    dist = np.hypot(rho1, rho2)
    gap = np.maximum(np.maximum(dist - (L2 + L3), abs(L2 - L3) - dist), 0.0)
    return sign3 * np.arccos(np.clip(cos_q3_line(p.L, rho1, rho2), -1.0, 1.0)), gap


def _solve_corrected(p: LegParameters, X, phi):
    X1, X2, X3 = X[..., 0, None, None], X[..., 1, None, None], X[..., 2, None, None]
    phi = phi[..., None, None]
    on_axis = np.hypot(X1, X2) <= REACH_TOL * max(1.0, float(p.L.sum()))
    # axes (..., reach, knee) broadcast over the 2 x 2 branches, in the order of BRANCHES
    # atan2 stays accurate however close the foot is to the shoulder axis (its error in position is
    # ~eps, not ~the distance to the axis), so q1 is not replaced by 0 there: on_axis only flags it
    q1 = q1_corrected(X1, X2) + np.array([0.0, np.pi])[:, None]
    rho1 = rho1_line(p.L, X3, phi)
    rho2 = rho2_corrected(p.L, q1, X1, X2, phi)
    q3, gap = _knee(p, rho1, rho2, np.array([1.0, -1.0]))
    q2 = np.arctan2(*tan_q2_terms(p.L, q3, rho1, rho2))  # atan2 fixes the quadrant tan leaves open
    q4 = phi - q2 - q3  # phi = q2 + q3 + q4 (corrected line 2)
    q = np.stack(np.broadcast_arrays(q1, q2, q3, q4), -1)
    singular = on_axis | (np.abs(np.sin(q3)) < KNEE_SINGULAR_TOL)
    shape = q.shape[:-3]
    return (q.reshape(shape + (4, 4)), np.broadcast_to(gap, shape + (2, 2)).reshape(shape + (4,)),
            np.broadcast_to(singular, shape + (2, 2)).reshape(shape + (4,)))


def _solve_published(p: LegParameters, X, phi):
    X1, X2, X3 = X[..., 0], X[..., 1], X[..., 2]
    if np.any((X1 == 0) & (X2 == 0)):
        raise SingularityError("published eq 43 divides X_d1 by X_d2 = 0 with X_d1 = 0 (target on the shoulder "
                               "axis): tan(q1) is 0/0", X)
    t1 = tan_q1_published(X1, X2)
    # Line 2, cos(q1 + q2 + q3) = n_d3, constrains an angle no other line uses, and lines 3-4 need
    # q2 + q3 + q4, which the printed system never determines: they are fed the foot angle phi
    # (n_d3 = cos(phi)) and q4 = phi - q2 - q3. The errata show line 2 is then violated.
    out, gaps, sing = [], [], []
    rho1 = rho1_line(p.L, X3, phi)
    for q1 in (np.arctan(t1), np.arctan(t1) + np.pi):
        rho2 = rho2_published(p.L, q1, X1, X2, phi)
        for sign3 in (1.0, -1.0):
            q3, gap = _knee(p, rho1, rho2, sign3)
            num, den = tan_q2_terms(p.L, q3, rho1, rho2)
            with np.errstate(divide="ignore", invalid="ignore"):
                t2 = num / den
            t2 = np.where(np.isnan(t2), 0.0, t2)  # 0/0 only for rho = 0 (knee folded onto joint 2): q2 free
            for q2 in (np.arctan(t2), np.arctan(t2) + np.pi):
                out.append(np.stack([q1, q2, q3, phi - q2 - q3], -1))
                gaps.append(gap)
                sing.append(np.abs(np.sin(q3)) < KNEE_SINGULAR_TOL)
    return np.stack(out, -2), np.stack(gaps, -1), np.stack(sing, -1)


def inverse_kinematics_all(params: LegParameters, foot_position, foot_angle, *,
                           form: str = "corrected") -> IKSolutions:
    """All joint-angle solutions that place the foot at a target (eq 43), branch by branch.

    Args:
        params: the leg.
        foot_position: target ``X_d``, foot point relative to the shoulder joint in body components e0
            [m], shape (3,) or (..., 3).
        foot_angle: target foot angle phi = q2 + q3 + q4 [rad] (see :func:`foot_angle`), shape () or
            (...,) matching the batch of ``foot_position``.
        form: ``"corrected"`` (default; 4 branches :data:`BRANCHES`) or ``"published"`` (eq 43 as
            printed; 8 candidates :data:`PUBLISHED_BRANCHES`, most of which miss the target).

    Returns:
        :class:`IKSolutions`; ``reached`` says which branches hit the target.

    Raises:
        InputError: wrong shapes or non-finite targets.
        UnknownOptionError: unknown ``form``.
        SingularityError: ``form="published"`` with a target on the shoulder axis (0/0 in line 1).
    """
    p = _params(params)
    check_option(form, "form", FORMS)
    X, phi = _target(foot_position, foot_angle)
    return _all(p, X, phi, form)


def _per_target(p: LegParameters, X, phi, sol: IKSolutions, ok, pick, branch, form: str) -> IKResult:
    """The :class:`IKResult` of a non-strict :func:`inverse_kinematics` call."""
    n_br = len(sol.branches)
    rows = np.arange(ok.shape[0])
    q = sol.q.reshape(-1, n_br, 4)[rows, pick]
    q = np.where(ok[:, None], q, np.nan)
    # the workspace is that of the corrected form (the published one can miss reachable targets)
    reach = sol if form == "corrected" else _all(p, X, phi, "corrected")
    gaps = reach.gap.reshape(-1, len(BRANCHES))
    gap = gaps.min(axis=1) if (branch is None or form == "published") else gaps[:, branch]
    gap = np.where(ok, 0.0, np.maximum(gap, 0.0))
    shape = sol.q.shape[:-2]
    return IKResult(q=q.reshape(shape + (4,)), reached=ok.reshape(shape), gap=gap.reshape(shape),
                    branch=np.where(ok, pick, -1).reshape(shape))


def _all(p: LegParameters, X: np.ndarray, phi: np.ndarray, form: str) -> IKSolutions:
    q, gap, singular = (_solve_corrected if form == "corrected" else _solve_published)(p, X, phi)
    q = _wrap(q)
    pos_err = np.linalg.norm(_fk(p, q) - X[..., None, :], axis=-1)
    ang_err = np.abs(_wrap(q[..., 1] + q[..., 2] + q[..., 3] - phi[..., None]))
    # absolute, as documented: a branch that only grazes the workspace boundary within a length-scaled
    # tolerance (found by hypothesis: 1.09e-9 m outside on a 1.1 m leg) is not "reached"
    reached = (pos_err <= REACH_TOL) & (ang_err <= REACH_TOL)
    return IKSolutions(q=q, reached=reached, position_error=pos_err, angle_error=ang_err, gap=gap,
                       singular=singular, branches=BRANCHES if form == "corrected" else PUBLISHED_BRANCHES,
                       form=form)


def inverse_kinematics(params: LegParameters, foot_position, foot_angle, *, branch: int | None = None,
                       form: str = "corrected", q_ref=None, strict: bool = True) -> np.ndarray | IKResult:
    """Joint angles that place the foot at ``foot_position`` with foot angle ``foot_angle`` (eq 43).

    Args:
        params: the leg.
        foot_position: target foot point relative to the shoulder joint, body components e0 [m],
            shape (3,) or (..., 3).
        foot_angle: target foot angle phi = q2 + q3 + q4 [rad] (:func:`foot_angle`), shape () or (...,).
        branch: index into :data:`BRANCHES` (corrected) or :data:`PUBLISHED_BRANCHES` (published);
            ``None`` (default) returns, per target, the first branch in that order that reaches it.
            An explicit branch that does not reach the target raises (see Raises).
        form: ``"corrected"`` (default) or ``"published"`` (eq 43 verbatim).
        q_ref: optional reference joint angles [rad], shape (4,) or matching the batch (..., 4). With
            ``branch=None``, each target gets the reaching branch closest to it (largest wrapped joint
            difference smallest; ties by branch order): the choice that keeps a trajectory on one
            branch. Ignored with an explicit ``branch``.
        strict: ``True`` (default): every target must be reached, else the call raises (see Raises).
            ``False``: per-target results, for sweeps: an :class:`IKResult` with NaN angles, a
            ``reached`` mask and the ``gap`` of the targets out of reach; the others are solved as
            in the strict call.

    Returns:
        q = (q1, q2, q3, q4) [rad], each in (-pi, pi], shape (4,) or (..., 4); with ``strict=False``
        an :class:`IKResult` of the same batch shape.

    Raises:
        InputError: wrong shapes or non-finite targets.
        UnknownOptionError: unknown ``form`` or ``branch``.
        UnreachableError: the target is outside the workspace (of the chosen branch); the message
            gives the gap [m] and ``.value`` holds the gaps. In a batch, one such target raises for
            the whole call (the message names its index); ``strict=False`` gives per-target results
            instead (:func:`inverse_kinematics_all`: every branch).
        SolverError: ``form="published"``, the target is reachable but the printed eq 43 misses it
            on every candidate (or on the requested one); the message gives the miss [m]. Use
            :func:`inverse_kinematics_all` to inspect the published candidates anyway.
        SingularityError: ``form="published"`` with a target on the shoulder axis.

    Warns:
        SingularityWarning: the returned solution is at a singularity (knee stretched/folded or the
            target on the shoulder axis); it is still exact in position and foot angle.
    """
    p = _params(params)
    check_option(form, "form", FORMS)
    n_br = len(BRANCHES) if form == "corrected" else len(PUBLISHED_BRANCHES)
    if branch is not None and (isinstance(branch, (bool, np.bool_)) or not isinstance(branch, (int, np.integer))
                               or not 0 <= branch < n_br):
        raise UnknownOptionError(f"branch must be None or an integer 0..{n_br - 1} (form={form!r}); got {branch!r}",
                                 branch)
    if not isinstance(strict, (bool, np.bool_)):
        raise InputError(f"strict must be True or False, got {strict!r}", strict)
    X, phi = _target(foot_position, foot_angle)
    sol = _all(p, X, phi, form)
    flat = sol.reached.reshape(-1, n_br)
    if branch is None:
        ok = flat.any(axis=1)
        if q_ref is None:
            pick = np.argmax(flat, axis=1)
        else:
            ref = as_angles(q_ref, "q_ref", (4,), batch=True)
            try:
                ref = np.broadcast_to(ref, sol.q.shape[:-2] + (4,)).reshape(-1, 1, 4)
            except ValueError:
                raise InputError(f"q_ref of shape {ref.shape} does not match the batch of targets "
                                 f"{sol.q.shape[:-2]}", q_ref) from None
            dist = np.abs(_wrap(sol.q.reshape(-1, n_br, 4) - ref)).max(axis=-1)
            pick = np.argmin(np.where(flat, dist, np.inf), axis=1)
    else:
        ok = flat[:, branch]
        pick = np.full(flat.shape[0], int(branch))
    if not strict:
        return _per_target(p, X, phi, sol, ok, pick, branch, form)
    if not ok.all():
        i = int(np.flatnonzero(~ok)[0])
        Xi, phi_i = X.reshape(-1, 3)[i], phi.reshape(-1)[i]
        where = "" if sol.q.ndim == 2 else \
            f" (target {tuple(int(k) for k in np.unravel_index(i, sol.q.shape[:-2]))})"
        # the workspace is that of the corrected form; the published form can miss reachable targets
        reach = sol if form == "corrected" else _all(p, Xi, phi_i, "corrected")
        gaps = reach.gap.reshape(-1, len(BRANCHES))[i if form == "corrected" else 0]
        gap_i = gaps.min() if (branch is None or form == "published") else gaps[branch]
        if gap_i > REACH_TOL * max(1.0, float(p.L.sum())):
            which = "any branch" if branch is None else f"branch {branch} ({sol.branches[branch]})"
            raise UnreachableError(f"foot position {Xi.tolist()} [m] with foot angle {float(phi_i):.6g} rad is "
                                   f"unreachable on {which}{where}: the knee falls short by {gap_i:.6g} m", reach.gap)
        miss = sol.position_error.reshape(-1, n_br)[i].min() if branch is None else \
            sol.position_error.reshape(-1, n_br)[i, branch]
        raise SolverError(f"{form} eq 43 does not reach foot position {Xi.tolist()}{where} on "
                          f"{'any branch' if branch is None else f'branch {branch}'}: best miss {miss:.6g} m"
                          + (" (form='corrected' does)" if form == "published" else ""), miss)
    rows = np.arange(flat.shape[0])
    q = sol.q.reshape(-1, n_br, 4)[rows, pick]
    if sol.singular.reshape(-1, n_br)[rows, pick].any():
        warnings.warn("inverse kinematics: solution at a singular configuration (knee stretched/folded or "
                      "target on the shoulder axis); neighbouring targets may need large joint motions",
                      SingularityWarning, stacklevel=2)
    return q.reshape(sol.q.shape[:-2] + (4,))
