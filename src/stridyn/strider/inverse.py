"""Inverse displacement of STriDER (paper §3.1, eqs 1-8): joint angles from body pose and footholds.

Each leg, from its rotator frame 1i, is an elbow manipulator: the foothold is expressed in frame 1i
(eqs 1-4), the rotator angle Θ2 points the leg plane at it (eq 5), the knee Θ4 follows from the law of
cosines (eqs 6-7) and the flexure Θ3 from the planar two-link geometry (eq 8). The published eqs 5, 6, 8
write ``Arctan2(a, b)`` in Mathematica's ``ArcTan[x, y]`` order, i.e. ``atan2(b, a)``; read with the
usual ``atan2(y, x)`` they are wrong. ``form="published"`` keeps them verbatim, ``"corrected"`` (default)
swaps the arguments.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from stridyn._validation import as_float_array, check_option
from stridyn.errors import InputError, UnreachableError
from stridyn.strider.model.kinematics import LEGS, StriderGeometry, rotator_frame
from stridyn.strider.model.pose import BodyPose, as_pose, check_rotation

#: Slack on |D| <= 1 (eq 7) before a foothold counts as unreachable (round-off at full stretch).
REACH_TOL = 1e-12


def wrap_angle(angle):
    """Wrap angles [rad] into (-pi, pi]."""
    a = np.mod(np.asarray(angle, dtype=float) + np.pi, 2 * np.pi) - np.pi
    return np.where(a <= -np.pi, a + 2 * np.pi, a)


def _geometry(robot) -> StriderGeometry:
    if isinstance(robot, StriderGeometry):
        return robot
    geom = getattr(robot, "geometry", None)
    if not isinstance(geom, StriderGeometry):
        raise InputError(f"robot must be a Strider or a StriderGeometry, got {type(robot).__name__}", robot)
    return geom


def _poses(pose) -> tuple[np.ndarray, np.ndarray]:
    """(R (..., 3, 3), p (..., 3)) from one pose (a BodyPose, a ``pin.SE3`` or a (4, 4) homogeneous
    matrix), a sequence of them, an (N, 4, 4) array, or a (rotations, translations) pair of arrays."""
    one = (BodyPose, pin.SE3)
    if isinstance(pose, tuple) and len(pose) == 2 and not isinstance(pose[0], one):
        R = check_rotation(pose[0], "pose rotation")
        p = as_float_array(pose[1], "pose translation", (3,), batch=True)
        return R, p
    if isinstance(pose, one) or (isinstance(pose, np.ndarray) and pose.shape == (4, 4)):
        body = as_pose(pose)
        return body.rotation, body.translation
    if isinstance(pose, np.ndarray) and pose.ndim == 3 and pose.shape[1:] == (4, 4) and len(pose):
        pose = list(pose)
    if isinstance(pose, Sequence) and len(pose) > 0 and all(
            isinstance(x, one) or (isinstance(x, np.ndarray) and x.shape == (4, 4)) for x in pose):
        bodies = [as_pose(x, f"pose[{i}]") for i, x in enumerate(pose)]
        return np.stack([x.rotation for x in bodies]), np.stack([x.translation for x in bodies])
    raise InputError(f"pose must be a BodyPose, a pin.SE3, a (4, 4) homogeneous matrix, a list of them, an "
                     f"(N, 4, 4) array, or a (rotations, translations) pair; got {type(pose).__name__}", pose)


def feet_in_rotator_frames(geom: StriderGeometry, R: np.ndarray, p: np.ndarray, feet: np.ndarray) -> np.ndarray:
    """Eqs 1-4: footholds in each leg's rotator frame 1i, (..., 3, 3) rows legs [m]."""
    out = np.empty(np.broadcast_shapes(R.shape[:-2] + (3, 3), feet.shape))
    for leg in LEGS:
        H_B1 = rotator_frame(geom, leg)
        R1 = R @ H_B1[:3, :3]                                   # eq 1: H_0^1i = H_0^B H_B^0i H_0i^1i
        d1 = np.einsum("...ij,j->...i", R, H_B1[:3, 3]) + p
        # eqs 2-4: d_1i^Pi = R_1i^0 d_0^Pi + d_1i^0 with R_1i^0 = (R_0^1i)^T, d_1i^0 = -R_1i^0 d_0^1i
        out[..., leg - 1, :] = np.einsum("...ji,...j->...i", R1, feet[..., leg - 1, :] - d1)
    return out


def _elbow(geom: StriderGeometry, xyz: np.ndarray, sign: float, form: str) -> np.ndarray:
    x, y, z = xyz[..., 0], xyz[..., 1], xyz[..., 2]
    L2, L3, L4 = geom.L2, geom.L3, geom.L4
    D = (x**2 + y**2 + (z - L2) ** 2 - L3**2 - L4**2) / (2 * L3 * L4)            # eq 7
    s = sign * np.sqrt(np.clip(1.0 - D**2, 0.0, None))
    Dc = np.clip(D, -1.0, 1.0)
    if form == "published":
        th2 = np.arctan2(x, y) + np.pi / 2                                       # eq 5 (as printed)
        th4 = np.arctan2(Dc, s)                                                  # eq 6 (as printed)
        th3 = np.arctan2(np.hypot(x, y), z - L2) - np.arctan2(L3 + L4 * np.cos(th4), L4 * np.sin(th4))  # eq 8
    else:
        th2 = np.arctan2(y, x) + np.pi / 2                                       # eq 5, atan2(y, x)
        th4 = np.arctan2(s, Dc)                                                  # eq 6, atan2(±sqrt(1-D²), D)
        th3 = np.arctan2(z - L2, np.hypot(x, y)) - np.arctan2(L4 * np.sin(th4), L3 + L4 * np.cos(th4))  # eq 8
    return D, wrap_angle(np.stack([th2, th3, th4], axis=-1))


@dataclass(frozen=True)
class InverseDisplacement:
    """The inverse displacement of a batch of poses, leg by leg, with the legs that cannot reach.

    Attributes:
        angles: (..., 3, 3) joint angles [rad] in (-pi, pi]; rows legs 1-3, columns Θ2, Θ3, Θ4. The row
            of a leg that cannot reach its foothold is NaN.
        reached: (..., 3) bool: leg i reaches its foothold (eq 7: |D| <= 1 + :data:`REACH_TOL`).
        gap: (..., 3) distance [m] by which the foothold lies outside the leg's reach, i.e. outside
            ``[|L3 - L4|, L3 + L4]`` from the flexure joint J3; 0 when reached.
        distance: (..., 3) distance [m] from the flexure joint J3 to the foothold.
        axis_distance: (..., 3) distance [m] from the foothold to the leg's rotator axis J2 (z_1i).
        elbow: ``"down"`` or ``"up"``.
    """

    angles: np.ndarray
    reached: np.ndarray
    gap: np.ndarray
    distance: np.ndarray
    axis_distance: np.ndarray
    elbow: str

    @property
    def reachable(self) -> np.ndarray:
        """(...,) bool: every leg reaches its foothold."""
        return self.reached.all(axis=-1)


def _batch_shapes(R: np.ndarray, feet: np.ndarray) -> None:
    """Reject pose and foothold batches that do not broadcast, naming both shapes (numpy would only
    say "operands could not be broadcast")."""
    try:
        np.broadcast_shapes(R.shape[:-2], feet.shape[:-2])
    except ValueError:
        raise InputError(f"pose batch shape {R.shape[:-2]} and feet batch shape {feet.shape[:-2]} (feet array "
                         f"{feet.shape}) do not match: give one foothold set (3, 3), or one per pose",
                         (R.shape[:-2], feet.shape)) from None


def inverse_displacement_all(robot, pose, feet, *, elbow: str = "down", form: str = "corrected") -> InverseDisplacement:
    """Inverse displacement of every pose of a batch, without raising for the legs that cannot reach.

    The same equations as :func:`inverse_displacement` (which calls this and raises on the first leg
    that cannot reach); here an unreachable leg gets NaN angles, ``reached = False`` and its ``gap``.

    Args:
        robot: a :class:`~stridyn.strider.model.robot.Strider` (or its :class:`StriderGeometry`).
        pose: body frame in the ground frame: a :class:`BodyPose`, a ``pin.SE3`` or a (4, 4) homogeneous
            matrix (body -> ground, [m]), a list of them, an (N, 4, 4) array, or a pair
            ``(rotations (..., 3, 3), translations (..., 3) [m])``.
        feet: (3, 3) or (..., 3, 3) footholds P_1..P_3 in the ground frame [m]; the batch shape must
            broadcast with the poses'.
        elbow: ``"down"`` (Θ4 <= 0) or ``"up"`` (Θ4 >= 0).
        form: ``"corrected"`` (default) or ``"published"``.

    Returns:
        The :class:`InverseDisplacement`.

    Raises:
        InputError: bad pose, feet or robot, or pose and feet batches of different sizes;
            UnknownOptionError: bad ``elbow`` or ``form``.
    """
    check_option(elbow, "elbow", ("down", "up"))
    check_option(form, "form", ("corrected", "published"))
    geom = _geometry(robot)
    R, p = _poses(pose)
    feet = as_float_array(feet, "feet", (3, 3), batch=True)
    _batch_shapes(R, feet)
    xyz = feet_in_rotator_frames(geom, R, p, feet)
    D, angles = _elbow(geom, xyz, -1.0 if elbow == "down" else 1.0, form)
    reached = np.abs(D) <= 1.0 + REACH_TOL
    angles = np.where(reached[..., None], angles, np.nan)
    axis_distance = np.hypot(xyz[..., 0], xyz[..., 1])
    distance = np.sqrt(axis_distance**2 + (xyz[..., 2] - geom.L2) ** 2)
    gap = np.where(reached, 0.0, np.maximum(distance - (geom.L3 + geom.L4), abs(geom.L3 - geom.L4) - distance))
    return InverseDisplacement(angles, reached, np.maximum(gap, 0.0), distance, axis_distance, elbow)


def inverse_displacement(robot, pose, feet, *, elbow: str = "down", form: str = "corrected") -> np.ndarray:
    """Joint angles that put each foot on its foothold for a given body pose.

    Args:
        robot: a :class:`~stridyn.strider.model.robot.Strider` (or its :class:`StriderGeometry`).
        pose: body frame in the ground frame: a :class:`BodyPose`, a ``pin.SE3`` or a (4, 4) homogeneous
            matrix (body -> ground, [m]), a list of them, an (N, 4, 4) array, or a pair
            ``(rotations (..., 3, 3), translations (..., 3) [m])`` for a batch.
        feet: (3, 3) or (..., 3, 3) footholds P_1..P_3 in the ground frame [m].
        elbow: ``"down"`` (Θ4 <= 0, the branch of Table 5) or ``"up"`` (Θ4 >= 0).
        form: ``"corrected"`` (default) or ``"published"`` (eqs 5, 6, 8 verbatim, numpy argument order).

    Returns:
        (..., 3, 3) angles [rad] in (-pi, pi]; rows legs 1-3, columns Θ2, Θ3, Θ4.

    Raises:
        UnreachableError: a foothold is farther from (or nearer to) the leg's flexure joint J3 than the
            thigh and shank can reach; the message names the leg and the distance [m]. For a batch
            that should not stop at the first such pose use :func:`inverse_displacement_all`.
        InputError: bad pose, feet or robot, or pose and feet batches of different sizes;
            UnknownOptionError: bad ``elbow`` or ``form``.
    """
    result = inverse_displacement_all(robot, pose, feet, elbow=elbow, form=form)
    bad = ~result.reached
    if np.any(bad):
        geom = _geometry(robot)
        feet = np.broadcast_to(as_float_array(feet, "feet", (3, 3), batch=True), result.angles.shape)
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        leg = idx[-1] + 1
        dist = float(result.distance[idx])
        where = f" (pose {idx[:-1]})" if len(idx) > 1 else ""
        raise UnreachableError(
            f"leg {leg}{where}: foothold {np.array2string(feet[idx[:-1] + (leg - 1,)], precision=4)} "
            f"is {dist:.6g} m from its flexure joint J3; the leg reaches "
            f"[{abs(geom.L3 - geom.L4):.6g}, {geom.L3 + geom.L4:.6g}] m", dist)
    return result.angles
