"""Body pose of STriDER in the ground frame, and the pose that carries body-frame feet onto footholds.

A :class:`BodyPose` is the body frame {x_B, y_B, z_B} expressed in the ground frame {X0, Y0, Z0}
(rotation R and translation p: ``x_ground = R x_body + p``), interchangeable with Pinocchio's
``pin.SE3`` (``BodyPose(se3)``, :meth:`BodyPose.to_se3`) and with a 4x4 homogeneous matrix
(``BodyPose(H)``, :attr:`BodyPose.homogeneous`). :func:`pose_from_feet` is the 3-3-3 construction of
paper eqs 9-10: a frame at the centroid of each foot triangle, one from the feet in the
body frame and one from the footholds, composed into the body pose.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from stridyn._validation import as_float_array
from stridyn.errors import DegenerateGeometryError, InputError
from stridyn.strider.model.pose_jit import fit_frames, rotation_angles, triangle_frames

#: Triangles whose side lengths differ by more than this [m] are fitted by least squares (Kabsch).
CONGRUENCE_TOL = 1e-9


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
    """Angle [rad] of the rotation between Ra and Rb, (..., 3, 3) each (broadcast), in [0, pi]:
    ``|log3(Ra^T Rb)|``, through the quaternion, 2 atan2(|v|, |w|) (accurate near 0, where the arccos
    of the trace loses half the digits; compiled, :func:`stridyn.strider.model.pose_jit.rotation_angles`)."""
    Ra, Rb = np.asarray(Ra, dtype=float), np.asarray(Rb, dtype=float)
    shape = np.broadcast_shapes(Ra.shape, Rb.shape)
    a = np.ascontiguousarray(np.broadcast_to(Ra, shape).reshape(-1, 3, 3))
    b = np.ascontiguousarray(np.broadcast_to(Rb, shape).reshape(-1, 3, 3))
    return rotation_angles(a, b).reshape(shape[:-2])


@dataclass(frozen=True, eq=False)
class BodyPose:
    """Body frame in the ground frame.

    Args:
        rotation: (3, 3) orientation of the body axes in the ground frame (columns x_B, y_B, z_B);
            or, with no ``translation``, the whole pose as a ``pin.SE3`` (body -> ground) or a (4, 4)
            homogeneous matrix ``[[R, p], [0, 0, 0, 1]]``.
        translation: (3,) position of the body centre in the ground frame [m].

    Raises:
        InputError: ``rotation`` not orthonormal with det +1, bad shapes, non-finite values, a
            homogeneous matrix whose last row is not (0, 0, 0, 1), or a translation given twice.
    """

    rotation: np.ndarray
    translation: np.ndarray | None = None

    def __post_init__(self):
        R, p = _split_pose(self.rotation, self.translation)
        R = check_rotation(R, "rotation").copy()
        p = as_float_array(p, "translation", (3,)).copy()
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
        return cls(pin.rpy.rpyToMatrix(*ang), translation)  # Rz(z) Ry(y) Rx(x)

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

    @property
    def homogeneous(self) -> np.ndarray:
        """(4, 4) homogeneous transform H_0^B (body -> ground), as ``pin.SE3.homogeneous``."""
        H = np.eye(4)
        H[:3, :3], H[:3, 3] = self.rotation, self.translation
        return H

    def to_se3(self) -> pin.SE3:
        """The pose as Pinocchio's ``pin.SE3`` (body -> ground; ``oMb`` in Pinocchio's naming)."""
        return pin.SE3(np.array(self.rotation), np.array(self.translation))

    def to_ground(self, points_body) -> np.ndarray:
        """Map (..., 3) points [m] from the body frame to the ground frame."""
        P = as_float_array(points_body, "points_body", (3,), batch=True)
        return P @ self.rotation.T + self.translation

    def to_body(self, points_ground) -> np.ndarray:
        """Map (..., 3) points [m] from the ground frame to the body frame."""
        P = as_float_array(points_ground, "points_ground", (3,), batch=True)
        return (P - self.translation) @ self.rotation

    def distance(self, other: BodyPose) -> float:
        """A pose distance: |Δp| [m] + rotation angle between the two [rad] (:func:`rotation_angle`).

        ``other`` may be a :class:`BodyPose`, a ``pin.SE3`` or a (4, 4) homogeneous matrix."""
        other = as_pose(other, "other")
        return float(np.linalg.norm(self.translation - other.translation)
                     + rotation_angle(self.rotation, other.rotation))

    def __eq__(self, other):
        if not isinstance(other, BodyPose):
            return NotImplemented
        return bool(np.array_equal(self.rotation, other.rotation) and np.array_equal(self.translation, other.translation))

    __hash__ = None

    def __repr__(self):
        return (f"BodyPose(rotation={np.array2string(self.rotation, precision=6)}, "
                f"translation={np.array2string(self.translation, precision=6)})")


def _split_pose(rotation, translation):
    """(R, p) of a BodyPose's arguments: (R, p), a ``pin.SE3`` or a (4, 4) homogeneous matrix."""
    if isinstance(rotation, pin.SE3):
        if translation is not None:
            raise InputError(f"a pin.SE3 pose carries its translation; got another one: {translation!r}", translation)
        return rotation.rotation, rotation.translation
    if translation is not None:
        return rotation, translation
    H = as_float_array(rotation, "pose", (None, None))
    if H.shape != (4, 4):
        raise InputError(f"a pose without translation must be a pin.SE3 or a (4, 4) homogeneous matrix; got "
                         f"shape {H.shape}", rotation)
    if not np.allclose(H[3], [0.0, 0.0, 0.0, 1.0], atol=1e-12):
        raise InputError(f"the last row of a homogeneous pose must be (0, 0, 0, 1), got {H[3].tolist()}", H[3])
    return H[:3, :3], H[:3, 3]


def as_pose(value, name: str = "pose") -> BodyPose:
    """``value`` as a :class:`BodyPose`: a BodyPose (returned as is), a ``pin.SE3`` or a (4, 4)
    homogeneous matrix (body -> ground, translation [m]); what every function taking one pose accepts.

    Raises:
        InputError: anything else, or an invalid rotation / homogeneous matrix (the message shows it).
    """
    if isinstance(value, BodyPose):
        return value
    if isinstance(value, pin.SE3) or (isinstance(value, (np.ndarray, list, tuple)) and np.shape(value) == (4, 4)):
        return BodyPose(value)
    what = f"shape {np.shape(value)}" if isinstance(value, (np.ndarray, list, tuple)) else repr(value)
    raise InputError(f"{name} must be a BodyPose, a pin.SE3 or a (4, 4) homogeneous matrix; got "
                     f"{type(value).__name__} ({what})", value)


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
    flat = np.ascontiguousarray(P.reshape(-1, 3, 3))
    R, c, bad = triangle_frames(flat)                                  # eqs 9-10, compiled
    if bad >= 0:
        raise DegenerateGeometryError(
            f"feet are coincident or collinear: {np.array2string(flat[bad], precision=6)}", flat[bad])
    H = np.zeros((len(flat), 4, 4))
    H[:, :3, :3], H[:, :3, 3] = R, c
    H[:, 3, 3] = 1.0
    return H.reshape(P.shape[:-2] + (4, 4))


def least_squares_fit(body_points: np.ndarray, ground_points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares rigid transform (R, p) with ``ground ≈ R body + p``, batched over (..., n, 3):
    the centred points aligned by ``scipy.spatial.transform.Rotation.align_vectors`` (Kabsch)."""
    from scipy.spatial.transform import Rotation

    B = np.asarray(body_points, dtype=float)
    G = np.asarray(ground_points, dtype=float)
    cb, cg = B.mean(axis=-2), G.mean(axis=-2)
    batch = B.shape[:-2]
    Bc = (B - cb[..., None, :]).reshape(-1, *B.shape[-2:])
    Gc = (G - cg[..., None, :]).reshape(-1, *G.shape[-2:])
    R = np.empty((Bc.shape[0], 3, 3))
    for k in range(Bc.shape[0]):
        R[k] = Rotation.align_vectors(Gc[k], Bc[k])[0].as_matrix()  # R with Gc ≈ R Bc
    R = R.reshape(batch + (3, 3))
    p = cg - np.einsum("...ij,...j->...i", R, cb)
    return R, p


def rigid_fit(body_feet, ground_feet, *, ground_frames: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Batched body pose (R (..., 3, 3), p (..., 3)) carrying body-frame feet onto ground footholds.

    Congruent triangles (sides equal to :data:`CONGRUENCE_TOL`) use the eqs 9-10 construction
    ``H_0^B = F_ground F_body^-1``; others the least-squares fit (:func:`least_squares_fit`), which the
    caller should verify.

    ``ground_frames`` may pass precomputed :func:`triangle_frame` s of ``ground_feet``.

    Raises:
        DegenerateGeometryError: coincident or collinear feet in either triangle.
        InputError: bad shapes, non-finite values, or batch shapes of the two that do not broadcast.
    """
    B = as_float_array(body_feet, "body_feet", (3, 3), batch=True)
    G = as_float_array(ground_feet, "ground_feet", (3, 3), batch=True)
    try:
        np.broadcast_shapes(B.shape[:-2], G.shape[:-2])
    except ValueError:
        raise InputError(f"body_feet (batch {B.shape[:-2]}) and ground_feet (batch {G.shape[:-2]}) have batch "
                         "shapes that do not match", (B.shape, G.shape)) from None
    shape = np.broadcast_shapes(B.shape, G.shape)
    Bs = np.ascontiguousarray(np.broadcast_to(B, shape).reshape(-1, 3, 3))
    Gs = np.ascontiguousarray(np.broadcast_to(G, shape).reshape(-1, 3, 3))
    if ground_frames is None:
        Rg, cg, bad = triangle_frames(Gs)
        if bad >= 0:
            raise DegenerateGeometryError(
                f"feet are coincident or collinear: {np.array2string(Gs[bad], precision=6)}", Gs[bad])
    else:
        Fg = np.broadcast_to(ground_frames, shape[:-2] + (4, 4)).reshape(-1, 4, 4)
        Rg, cg = np.ascontiguousarray(Fg[:, :3, :3]), np.ascontiguousarray(Fg[:, :3, 3])
    R, p, mismatch, bad = fit_frames(Bs, Rg, cg, Gs)                   # H_0^B = F_ground F_body^-1
    if bad >= 0:
        raise DegenerateGeometryError(
            f"feet are coincident or collinear: {np.array2string(Bs[bad], precision=6)}", Bs[bad])
    sel = mismatch > CONGRUENCE_TOL
    if np.any(sel):  # fitted only where needed: one scipy call per stance
        R[sel], p[sel] = least_squares_fit(Bs[sel], Gs[sel])
    return R.reshape(shape[:-2] + (3, 3)), p.reshape(shape[:-2] + (3,))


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
