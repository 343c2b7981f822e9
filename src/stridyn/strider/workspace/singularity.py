"""Singularities of STriDER standing on three feet: the tripod's (forward) and each leg's own.

Forward singularity: with some joints sensed, the unknowns are the body twist and the unsensed angles;
the three feet staying on their footholds is 9 equations in them, and their Jacobian (the Pinocchio
tripod constraint Jacobian restricted to those columns) loses rank where the sensed joints stop
determining the pose: two assembly modes merge there. Its smallest singular value is the distance to
that singularity; when there are exactly 9 unknowns (6 sensed joints: 2-2-2, 3-2-1) the Jacobian is
square and the sign of its determinant tells the two sides of the singular surface apart. Leg
singularities are the elbow manipulator's: knee stretched or folded, foot on the rotator axis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from stridyn._validation import as_angles, as_float_array
from stridyn.errors import InputError
from stridyn.strider.model.chains import leg_chains
from stridyn.strider.inverse import InverseDisplacement, _geometry
from stridyn.strider.forward.sensing import JOINTS, LEGS


def check_unsensed(unsensed) -> tuple[tuple[int, int], ...]:
    """The unsensed joints as sorted ``(leg, joint)`` pairs.

    Raises:
        InputError: not pairs with leg in 1-3 and joint in 2-4, or repeated.
    """
    try:
        pairs = [tuple(int(x) for x in k) for k in unsensed]
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"unsensed must be (leg, joint) pairs, got {unsensed!r}", unsensed) from None
    for k in pairs:
        if len(k) != 2 or k[0] not in LEGS or k[1] not in JOINTS:
            raise InputError(f"unsensed entry {k!r} must be a (leg in 1-3, joint in 2-4) pair; got unsensed="
                             f"{unsensed!r}", unsensed)
    if len(set(pairs)) != len(pairs):
        raise InputError(f"unsensed joints repeated: {unsensed!r}", unsensed)
    return tuple(sorted(pairs))


def tripod_jacobian(robot, angles, unsensed) -> np.ndarray:
    """Jacobian of the three feet with respect to the unknowns of a sensing pattern, batched.

    Columns: the body twist (linear then angular velocity, in the body frame, as Pinocchio's
    free-flyer ``v[:6]``), then the unsensed joints in ``(leg, joint)`` order. Rows: feet 1-3, x/y/z.
    It is the columns of the one tripod Jacobian (:meth:`stridyn.strider.model.chains.LegChains.foot_jacobian`:
    Pinocchio's tripod constraint Jacobian with its rows rotated into the body frame, which changes
    neither its singular values nor its determinant), evaluated for all poses at once.

    Args:
        robot: the :class:`~stridyn.strider.model.robot.Strider`.
        angles: (..., 3, 3) joint angles [rad], rows legs 1-3, columns Θ2, Θ3, Θ4.
        unsensed: the unsensed ``(leg, joint)`` pairs.

    Returns:
        (..., 9, 6 + k) Jacobian: [m/m] = [-] in the linear columns, [m/rad] = [m] in the others.

    Raises:
        InputError: bad angles or unsensed joints.
    """
    unsensed = check_unsensed(unsensed)
    angles = as_angles(angles, "angles", (3, 3), batch=True)
    shape = angles.shape[:-2]
    cols = list(range(6)) + [6 + 3 * (leg - 1) + joint - 2 for leg, joint in unsensed]
    J = leg_chains(robot).foot_jacobian(angles.reshape(-1, 3, 3))[:, :, cols]
    return J.reshape(shape + (9, 6 + len(unsensed)))


def min_singular_value(robot, angles, unsensed) -> np.ndarray:
    """Smallest singular value of :func:`tripod_jacobian`, (...,): 0 at a forward singularity.

    Units are those of the Jacobian (mixed [-] and [m]); generic STriDER stances have 0.01-0.5.
    """
    return np.linalg.svd(tripod_jacobian(robot, angles, unsensed), compute_uv=False)[..., -1]


def signed_min_singular_value(robot, angles, unsensed) -> np.ndarray:
    """``sign(det J) * sigma_min(J)`` for a square Jacobian (exactly 9 unknowns: 3 unsensed joints).

    Continuous across a forward-singular surface and changing sign there, so the singular curves of
    a 2-D slice are its zero contours.

    Raises:
        InputError: the pattern does not have exactly 3 unsensed joints (the Jacobian is not square:
            rank loss then has codimension > 1 and shows no sign change).
    """
    if len(check_unsensed(unsensed)) != 3:
        raise InputError(f"a signed singular value needs exactly 3 unsensed joints (a square 9x9 Jacobian), got "
                         f"unsensed={tuple(unsensed)!r}", tuple(unsensed))
    J = tripod_jacobian(robot, angles, unsensed)
    sign, _ = np.linalg.slogdet(J)
    return np.where(sign == 0, 1.0, sign) * np.linalg.svd(J, compute_uv=False)[..., -1]


def leg_margins(robot, inverse: InverseDisplacement) -> np.ndarray:
    """Distance [m] of each foot from its leg's nearest singularity.

    ``min(L3 + L4 - r, r - |L3 - L4|, rho)`` with r the distance from the flexure joint J3 to the foot
    (knee stretched at r = L3 + L4, folded at r = |L3 - L4|) and rho the distance from the foot to the
    rotator axis J2 (Θ2 undetermined at rho = 0). Negative outside the leg's reach.

    Args:
        robot: the :class:`~stridyn.strider.model.robot.Strider` (or its geometry).
        inverse: the :func:`~stridyn.strider.inverse.inverse_displacement_all` result.

    Returns:
        (..., 3) margins [m], one per leg.
    """
    geom = _geometry(robot)
    r = inverse.distance
    return np.minimum(np.minimum(geom.L3 + geom.L4 - r, r - abs(geom.L3 - geom.L4)), inverse.axis_distance)


@dataclass(frozen=True)
class SelfMotion:
    """Whether a singular posture belongs to a continuum of solutions (the paper's "infinitely many
    solutions" case, when a foot's locus lies on another) or is an isolated double solution.

    Attributes:
        continuum: solutions exist at a distance ``step`` on both sides along the Jacobian's kernel.
        kind: ``"body"`` (the body can move with the sensed joints fixed), ``"joints"`` (only unsensed
            joints move, the body stays: e.g. a foot on its rotator axis with Θ2 unsensed) or None.
        sigma: σ_min of the tripod Jacobian at the posture.
        residual: (2,) largest foot error [m] reached on each side (0 up to round-off on a continuum).
    """

    continuum: bool
    kind: str | None
    sigma: float
    residual: np.ndarray


def self_motion(robot, feet, pose, angles, unsensed, *, step: float = 1e-2, tol: float = 1e-10,
                iterations: int = 30) -> SelfMotion:
    """Look for a continuum of solutions through a singular posture (kernel continuation).

    With the sensed joints locked, Gauss-Newton on the Pinocchio tripod constraints plus one more
    equation, ``n . delta = +-step`` (n the kernel direction of :func:`tripod_jacobian`, delta the
    accumulated move of the unknowns), looks for a solution ``step`` away along the kernel on each
    side. At an isolated (double) singular solution there is none: the foot error stalls at a positive
    value; on a continuum it goes to round-off.

    Args:
        robot: the :class:`~stridyn.strider.model.robot.Strider`.
        feet: (3, 3) footholds in the ground frame [m].
        pose: the body pose (:class:`~stridyn.strider.model.pose.BodyPose`).
        angles: (3, 3) joint angles [rad] of the posture (feet on the footholds).
        unsensed: the unsensed ``(leg, joint)`` pairs.
        step: distance along the kernel (unknowns' units: [m], [rad]).
        tol: foot error [m] under which a solution is found.
        iterations: Gauss-Newton iterations per side.

    Returns:
        The :class:`SelfMotion`.
    """
    from stridyn.strider.model.tripod import Tripod

    unsensed = check_unsensed(unsensed)
    angles = as_angles(angles, "angles", (3, 3))
    J = tripod_jacobian(robot, angles, unsensed)
    _, s, Vt = np.linalg.svd(J)
    n = Vt[-1]
    cols = np.array(list(range(6)) + [int(robot.idx_v[leg - 1, j - 2]) for leg, j in unsensed], dtype=int)
    tripod = Tripod(robot, feet)
    q0 = robot.q_from(pose, angles)
    res = np.empty(2)
    for side, h in enumerate((-step, step)):
        q, moved = q0.copy(), np.zeros(len(cols))
        for _ in range(iterations):
            e, Jq = tripod.errors_and_jacobian(q)
            A = np.vstack([Jq[:, cols], n[None]])
            b = -np.concatenate([e, [n @ moved - h]])
            d = np.linalg.lstsq(A, b, rcond=None)[0]
            dv = np.zeros(robot.model.nv)
            dv[cols] = d
            q = pin.integrate(robot.model, q, dv)
            moved += d
        res[side] = tripod.residual(q) + abs(n @ moved - h)
    continuum = bool(np.all(res <= tol))
    kind = None if not continuum else ("body" if np.linalg.norm(n[:6]) > 1e-6 else "joints")
    return SelfMotion(continuum, kind, float(s[-1]), res)
