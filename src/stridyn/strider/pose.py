"""Body pose of STriDER in the ground frame, and the pose that carries body-frame feet onto footholds.

A :class:`BodyPose` is the body frame {x_B, y_B, z_B} expressed in the ground frame {X0, Y0, Z0}
(rotation R and translation p: ``x_ground = R x_body + p``). :func:`pose_from_feet` is the 3-3-3
construction of paper eqs 9-10: a frame at the centroid of each foot triangle, one from the feet in the
body frame and one from the footholds, composed into the body pose.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from stridyn._validation import as_float_array
from stridyn.errors import DegenerateGeometryError, InputError

#: Triangles whose side lengths differ by more than this [m] are fitted by least squares (Kabsch).
CONGRUENCE_TOL = 1e-9


def rot_x(angle: float) -> np.ndarray:
    """Rotation matrix about x by ``angle`` [rad]."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(angle: float) -> np.ndarray:
    """Rotation matrix about y by ``angle`` [rad]."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(angle: float) -> np.ndarray:
    """Rotation matrix about z by ``angle`` [rad]."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def check_rotation(rotation, name: str = "rotation", tol: float = 1e-9) -> np.ndarray:
    """Return ``rotation`` as a (..., 3, 3) array after checking it is orthonormal with det +1.

    Raises:
        InputError: wrong shape, non-finite, not orthonormal or a reflection (message shows the matrix).
    """
    R = as_float_array(rotation, name, (3, 3), batch=True)
    err = np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max(axis=(-2, -1))
    det = np.linalg.det(R)
    bad = (err > tol) | (det < 0)
    if np.any(bad):
        idx = np.unravel_index(np.argmax(bad), bad.shape) if bad.ndim else ()
        Rb = R[idx]
        why = "a reflection (det -1)" if np.linalg.det(Rb) < 0 else f"not orthonormal (|R^T R - I| = {err[idx]:.3g})"
        raise InputError(f"{name} must be a rotation matrix, got {why}: {np.array2string(Rb, precision=6)}", Rb)
    return R


def rotation_angle(Ra, Rb) -> np.ndarray:
    """Angle [rad] of the rotation between Ra and Rb, (..., 3, 3) each, accurate for small angles."""
    f = np.linalg.norm(np.asarray(Ra) - np.asarray(Rb), axis=(-2, -1)) / (2 * math.sqrt(2))
    return 2 * np.arcsin(np.clip(f, 0.0, 1.0))


@dataclass(frozen=True, eq=False)
class BodyPose:
    """Body frame in the ground frame.

    Args:
        rotation: (3, 3) orientation of the body axes in the ground frame (columns x_B, y_B, z_B).
        translation: (3,) position of the body centre in the ground frame [m].

    Raises:
        InputError: ``rotation`` not orthonormal with det +1, bad shapes, non-finite values.
    """

    rotation: np.ndarray
    translation: np.ndarray

    def __post_init__(self):
        R = check_rotation(self.rotation, "rotation").copy()
        p = as_float_array(self.translation, "translation", (3,)).copy()
        R.flags.writeable = False
        p.flags.writeable = False
        object.__setattr__(self, "rotation", R)
        object.__setattr__(self, "translation", p)

    @classmethod
    def from_rotations(cls, x: float, y: float, z: float, translation) -> BodyPose:
        """Pose from Table 3's "X/Y/Z Rotation" and translation.

        The rotations are about the fixed ground axes, applied X first, then Y, then Z:
        ``R = Rz(z) Ry(y) Rx(x)`` (equivalently roll-pitch-yaw, intrinsic z-y'-x''). This order is
        the one that reproduces Table 5; ``Rx(x) Ry(y)`` misses it by 8-12 mm at the feet.

        Args:
            x, y, z: rotation angles [rad].
            translation: (3,) body centre in the ground frame [m].
        """
        ang = as_float_array([x, y, z], "rotations (x, y, z)", (3,))
        return cls(rot_z(ang[2]) @ rot_y(ang[1]) @ rot_x(ang[0]), translation)

    @classmethod
    def _trusted(cls, rotation: np.ndarray, translation: np.ndarray) -> BodyPose:
        """Internal: wrap a rotation known to be orthonormal (e.g. from a unit quaternion) unchecked."""
        obj = object.__new__(cls)
        R, p = np.array(rotation, dtype=float), np.array(translation, dtype=float)
        R.flags.writeable = False
        p.flags.writeable = False
        object.__setattr__(obj, "rotation", R)
        object.__setattr__(obj, "translation", p)
        return obj

    @classmethod
    def identity(cls) -> BodyPose:
        """Body frame coincident with the ground frame."""
        return cls(np.eye(3), np.zeros(3))

    def homogeneous(self) -> np.ndarray:
        """(4, 4) homogeneous transform H_0^B (body -> ground)."""
        H = np.eye(4)
        H[:3, :3], H[:3, 3] = self.rotation, self.translation
        return H

    def to_ground(self, points_body) -> np.ndarray:
        """Map (..., 3) points [m] from the body frame to the ground frame."""
        P = as_float_array(points_body, "points_body", (3,), batch=True)
        return P @ self.rotation.T + self.translation

    def to_body(self, points_ground) -> np.ndarray:
        """Map (..., 3) points [m] from the ground frame to the body frame."""
        P = as_float_array(points_ground, "points_ground", (3,), batch=True)
        return (P - self.translation) @ self.rotation

    def distance(self, other: BodyPose) -> float:
        """A pose distance: |Δp| [m] + rotation angle between the two [rad].

        The angle comes from ``||R_a - R_b||_F = 2 sqrt(2) sin(angle / 2)``, accurate near 0 (the
        arccos of the trace loses half the digits there)."""
        return float(np.linalg.norm(self.translation - other.translation)) + rotation_angle(self.rotation,
                                                                                            other.rotation)

    def __eq__(self, other):
        if not isinstance(other, BodyPose):
            return NotImplemented
        return bool(np.array_equal(self.rotation, other.rotation) and np.array_equal(self.translation, other.translation))

    __hash__ = None

    def __repr__(self):
        return (f"BodyPose(rotation={np.array2string(self.rotation, precision=6)}, "
                f"translation={np.array2string(self.translation, precision=6)})")


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product over the last axis (np.cross without its per-call axis bookkeeping)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def triangle_frame(points) -> np.ndarray:
    """Frame of a foot triangle, paper eqs 9-10 (normalised), batched.

    Origin at the centroid P_c (eq 9); u_x toward P_1; u_z normal, along u_x × (P_2 - P_c); u_y = u_z × u_x.
    Eq 10 as printed labels the first vector u_z (it is u_x) and does not normalise u_z (its norm is
    sin of the angle P_1 P_c P_2, 0.866 for an equilateral base); both are fixed here.

    Args:
        points: (..., 3, 3) rows P_1, P_2, P_3 [m].

    Returns:
        (..., 4, 4) homogeneous transform of the triangle frame in the points' frame.

    Raises:
        DegenerateGeometryError: coincident or collinear points.
    """
    P = as_float_array(points, "feet", (3, 3), batch=True)
    Pc = P.mean(axis=-2)                                                        # eq 9
    e1 = P[..., 0, :] - Pc
    e2 = P[..., 1, :] - Pc
    n1 = np.linalg.norm(e1, axis=-1)
    normal = cross(e1, e2)
    nn = np.linalg.norm(normal, axis=-1)
    scale = np.maximum(np.abs(P - Pc[..., None, :]).max(axis=(-2, -1)), 1e-300)
    bad = (n1 <= 1e-9 * scale) | (nn <= 1e-9 * scale**2) | (scale < 1e-12)
    if np.any(bad):
        idx = np.unravel_index(np.argmax(bad), bad.shape) if bad.ndim else ()
        raise DegenerateGeometryError(
            f"feet are coincident or collinear: {np.array2string(P[idx], precision=6)}", P[idx])
    ux = e1 / n1[..., None]                                                     # eq 10 (first line)
    uz = normal / nn[..., None]                                                 # eq 10, normalised
    uy = cross(uz, ux)                                                       # eq 10 (third line)
    H = np.zeros(P.shape[:-2] + (4, 4))
    H[..., :3, 0], H[..., :3, 1], H[..., :3, 2], H[..., :3, 3] = ux, uy, uz, Pc
    H[..., 3, 3] = 1.0
    return H


def _side_lengths(P: np.ndarray) -> np.ndarray:
    return np.linalg.norm(P[..., [1, 2, 0], :] - P, axis=-1)


def kabsch(body_points: np.ndarray, ground_points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares rigid transform (R, p) with ``ground ≈ R body + p``, batched over (..., n, 3)."""
    cb, cg = body_points.mean(axis=-2), ground_points.mean(axis=-2)
    Hm = np.swapaxes(body_points - cb[..., None, :], -1, -2) @ (ground_points - cg[..., None, :])
    U, _, Vt = np.linalg.svd(Hm)
    d = np.sign(np.linalg.det(np.swapaxes(Vt, -1, -2) @ np.swapaxes(U, -1, -2)))
    D = np.zeros(Hm.shape)
    D[..., 0, 0] = 1.0
    D[..., 1, 1] = 1.0
    D[..., 2, 2] = np.where(d == 0, 1.0, d)
    R = np.swapaxes(Vt, -1, -2) @ D @ np.swapaxes(U, -1, -2)
    p = cg - np.einsum("...ij,...j->...i", R, cb)
    return R, p


def rigid_fit(body_feet, ground_feet, *, ground_frames: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Batched body pose (R (..., 3, 3), p (..., 3)) carrying body-frame feet onto ground footholds.

    Congruent triangles (sides equal to :data:`CONGRUENCE_TOL`) use the eqs 9-10 construction
    ``H_0^B = F_ground F_body^-1``; others the least-squares (Kabsch) fit, which the caller should verify.

    ``ground_frames`` may pass precomputed :func:`triangle_frame` s of ``ground_feet``.

    Raises:
        DegenerateGeometryError: coincident or collinear feet in either triangle.
    """
    B = as_float_array(body_feet, "body_feet", (3, 3), batch=True)
    G = as_float_array(ground_feet, "ground_feet", (3, 3), batch=True)
    Fb = triangle_frame(B)
    Fg = triangle_frame(G) if ground_frames is None else ground_frames
    R = Fg[..., :3, :3] @ np.swapaxes(Fb[..., :3, :3], -1, -2)
    p = Fg[..., :3, 3] - np.einsum("...ij,...j->...i", R, Fb[..., :3, 3])
    mismatch = np.abs(_side_lengths(B) - _side_lengths(G)).max(axis=-1)
    if np.any(mismatch > CONGRUENCE_TOL):
        Rk, pk = kabsch(np.broadcast_to(B, np.broadcast_shapes(B.shape, G.shape)),
                        np.broadcast_to(G, np.broadcast_shapes(B.shape, G.shape)))
        sel = mismatch > CONGRUENCE_TOL
        R = np.where(sel[..., None, None], Rk, R)
        p = np.where(sel[..., None], pk, p)
    return R, p


def pose_from_feet(body_feet, ground_feet) -> BodyPose:
    """The body pose that puts the feet, known in the body frame, on their ground footholds.

    Args:
        body_feet: (3, 3) rows P_1, P_2, P_3 in the body frame [m].
        ground_feet: (3, 3) the same feet in the ground frame [m].

    Returns:
        The :class:`BodyPose` (exact for congruent triangles, eqs 9-10; otherwise the least-squares fit).

    Raises:
        DegenerateGeometryError: coincident or collinear feet.
        InputError: bad shapes or non-finite values.
    """
    R, p = rigid_fit(body_feet, ground_feet)
    if R.shape != (3, 3):
        raise InputError(f"pose_from_feet takes one (3, 3) pair; got batch shape {R.shape[:-2]}", R.shape)
    return BodyPose(R, p)
