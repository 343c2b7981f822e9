"""Batched leg kinematics read from the Pinocchio model: feet in the body frame for many joint sets.

The multi-start solvers evaluate every leg for hundreds of joint-value sets at once, which
Pinocchio's one-configuration-at-a-time algorithms cannot do quickly from Python. A :class:`Chain`
holds one leg's joint placements (``model.jointPlacements``), joint axes and foot placement, and
composes them with numpy over a leading batch axis; the body frame is the free-flyer joint frame
(the URDF root link). The foot's derivative with respect to joint k is ``a_k x (foot - o_k)`` for a
revolute joint (axis a_k through point o_k) and ``a_k`` for a prismatic one. Pinocchio itself
(:mod:`stridyn.stance.contacts`) polishes and verifies every result.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from stridyn.stance.legs import Leg, joint_axis


def _skew(a: np.ndarray) -> np.ndarray:
    K = np.zeros(a.shape[:-1] + (3, 3))
    K[..., 0, 1], K[..., 0, 2], K[..., 1, 2] = -a[..., 2], a[..., 1], -a[..., 0]
    K[..., 1, 0], K[..., 2, 0], K[..., 2, 1] = a[..., 2], -a[..., 1], a[..., 0]
    return K


def rotation_exp(w: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) of rotation vectors ``w`` (..., 3) [rad] (scipy's ``from_rotvec``)."""
    from scipy.spatial.transform import Rotation  # a heavy import: only when a solver runs

    w = np.asarray(w, dtype=float)
    return Rotation.from_rotvec(w.reshape(-1, 3)).as_matrix().reshape(w.shape[:-1] + (3, 3))


def rigid_fit(body: np.ndarray, ground: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares rigid motion with ``ground ~ R body + p``, for every point set of a batch (..., n, 3).

    The translation maps the body centroid onto the ground centroid; the rotation is scipy's Kabsch
    solution (``Rotation.align_vectors``) for the centred points, one fit per set (scipy does not batch
    it; measured at 1.5-1.7x the time of a batched numpy Kabsch in the forward solve, kept).

    Args:
        body: (..., n, 3) points in the body frame [m], n >= 3 not collinear for a unique rotation.
        ground: (..., n, 3) the same points in the ground frame [m].

    Returns:
        ``(R (..., 3, 3), p (..., 3) [m])``, a proper rotation (det +1).
    """
    from scipy.spatial.transform import Rotation  # a heavy import: only when a solver runs

    body = np.asarray(body, dtype=float)
    ground = np.broadcast_to(np.asarray(ground, dtype=float), body.shape)
    cb, cg = body.mean(axis=-2), ground.mean(axis=-2)
    b = (body - cb[..., None, :]).reshape(-1, *body.shape[-2:])
    g = (ground - cg[..., None, :]).reshape(b.shape)
    R = np.array([Rotation.align_vectors(gi, bi)[0].as_matrix() for gi, bi in zip(g, b)])
    R = R.reshape(body.shape[:-2] + (3, 3))
    return R, cg - np.einsum("...ij,...j->...i", R, cb)


class Chain:
    """Body-frame kinematics of one :class:`~stridyn.stance.legs.Leg`, batched.

    Args:
        model: the Pinocchio model the leg belongs to.
        leg: the leg.
    """

    def __init__(self, model: pin.Model, leg: Leg):
        self.leg = leg
        self.dof = leg.dof
        self.rot = np.array([model.jointPlacements[j].rotation for j in leg.joint_ids])      # (n, 3, 3)
        self.trans = np.array([model.jointPlacements[j].translation for j in leg.joint_ids])  # (n, 3)
        axes = [joint_axis(model, j) for j in leg.joint_ids]
        self.axes = np.array([a for a, _ in axes])
        self.revolute = np.array([r for _, r in axes])
        self.K = _skew(self.axes)
        self.K2 = self.K @ self.K
        foot = model.frames[leg.frame_id]
        # a frame may hang off a fixed joint further down: its placement is relative to parentJoint
        self.foot = np.asarray(foot.placement.translation, dtype=float).copy()
        self.foot_rotation = np.asarray(foot.placement.rotation, dtype=float).copy()

    def kinematics(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Foot and its derivatives for a batch of joint-value sets.

        Args:
            values: (S, dof) joint values, base to foot ([rad] revolute, [m] prismatic).

        Returns:
            ``(foot (S, 3) [m], dfoot (S, dof, 3))`` in the body frame: ``dfoot[:, k]`` = d foot / d value_k.
        """
        foot, _, dfoot, _ = self.frame_kinematics(values)
        return foot, dfoot

    def frame_kinematics(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Foot frame (position and orientation) and its derivatives for a batch of joint-value sets.

        Args:
            values: (S, dof) joint values, base to foot ([rad] revolute, [m] prismatic).

        Returns:
            ``(foot (S, 3) [m], rotation (S, 3, 3), dfoot (S, dof, 3), omega (S, dof, 3))`` in the body
            frame: ``dfoot[:, k]`` = d foot / d value_k, ``omega[:, k]`` the foot frame's angular velocity
            per unit rate of joint k (its axis for a revolute joint, 0 for a prismatic one), so
            d rotation / d value_k = [omega_k]x rotation.
        """
        S = values.shape[0]
        R = np.broadcast_to(np.eye(3), (S, 3, 3))
        p = np.zeros((S, 3))
        origins = np.empty((S, self.dof, 3))
        dirs = np.empty((S, self.dof, 3))
        s, c = np.sin(values), np.cos(values)
        for k in range(self.dof):
            p = p + R @ self.trans[k]
            R = R @ self.rot[k]
            origins[:, k] = p
            dirs[:, k] = R @ self.axes[k]
            if self.revolute[k]:
                Rk = np.eye(3) + s[:, k, None, None] * self.K[k] + (1.0 - c[:, k])[:, None, None] * self.K2[k]
                R = R @ Rk
            else:
                p = p + dirs[:, k] * values[:, k, None]
        foot = p + R @ self.foot
        dfoot = np.where(self.revolute[None, :, None], np.cross(dirs, foot[:, None] - origins), dirs)
        omega = np.where(self.revolute[None, :, None], dirs, 0.0)
        return foot, R @ self.foot_rotation, dfoot, omega

    def feet(self, values: np.ndarray) -> np.ndarray:
        """(S, 3) foot positions in the body frame [m] for (S, dof) joint values."""
        return self.kinematics(values)[0]

    def reach(self) -> float:
        """An upper bound [m] on the distance from the first joint's origin to the foot (sum of the
        link offsets; prismatic travel at its start range's largest magnitude)."""
        links = np.linalg.norm(self.trans[1:], axis=1).sum() + np.linalg.norm(self.foot)
        travel = sum(max(abs(self.leg.lower[k]), abs(self.leg.upper[k])) for k in range(self.dof)
                     if not self.revolute[k])
        return float(links + travel)

    def hip(self) -> np.ndarray:
        """(3,) origin of the leg's first joint in the body frame [m]."""
        return self.trans[0].copy()
