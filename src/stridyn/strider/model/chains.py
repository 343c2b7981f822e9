"""Vectorised leg kinematics read from the Pinocchio model itself (body frame), for batched solvers.

The forward solvers evaluate the three feet and the J2-J4 axes for thousands of joint-angle sets at
once, which Pinocchio's one-configuration-at-a-time algorithms cannot do quickly from Python. This
module reads each leg's chain from the Pinocchio model (joint placements, revolute axes, foot-frame
placement) and composes it with numpy over a leading batch axis. It is the model's own kinematics:
nothing here comes from the DH table, so the numeric solver follows whatever the URDF describes.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from stridyn.errors import DescriptionError
from stridyn.strider.model.chains_jit import body_coms, foot_jacobians, leg_kinematics

_AXES = {"JointModelRX": (1.0, 0.0, 0.0), "JointModelRY": (0.0, 1.0, 0.0), "JointModelRZ": (0.0, 0.0, 1.0)}


def _axis(joint: pin.JointModel, name: str) -> np.ndarray:
    kind = joint.shortname()
    if kind in _AXES:
        return np.array(_AXES[kind])
    if kind == "JointModelRevoluteUnaligned":
        a = np.asarray(joint.extract().axis, dtype=float)
        return a / np.linalg.norm(a)
    raise DescriptionError(f"joint {name!r} is a {kind}; the STriDER leg chains need revolute joints", name)


class LegChains:
    """Feet and joint axes of the three legs in the body frame, batched, from a Pinocchio model.

    Args:
        robot: a :class:`~stridyn.strider.model.robot.Strider` (its model: a free-flyer root joint carrying the
            body frame, and per leg the revolute joints ``leg{i}_J2 -> J3 -> J4`` and the frame ``leg{i}_foot``).

    Raises:
        DescriptionError: the model's legs are not such chains.
    """

    def __init__(self, robot):
        model = robot.model
        body = model.frames[robot.body_frame_id]
        root_in_body = body.placement.inverse().homogeneous          # body frame <- root joint frame
        self.placements = np.empty((3, 4, 4, 4))                      # per leg: J2, J3, J4, foot placements
        self.axes = np.empty((3, 3, 3))                               # per leg: unit axes of J2, J3, J4 (local)
        for leg in range(3):
            parent = body.parentJoint
            for k, j in enumerate((2, 3, 4)):
                name = f"leg{leg + 1}_J{j}"
                jid = model.getJointId(name)
                if jid >= model.njoints or model.parents[jid] != parent:
                    raise DescriptionError(f"{name} is missing or not a child of the previous leg joint", name)
                M = model.jointPlacements[jid].homogeneous
                self.placements[leg, k] = root_in_body @ M if k == 0 else M
                self.axes[leg, k] = _axis(model.joints[jid], name)
                parent = jid
            foot = model.frames[robot.foot_frame_ids[leg]]
            if foot.parentJoint != parent:
                raise DescriptionError(f"leg{leg + 1}_foot does not hang off leg{leg + 1}_J4", foot.name)
            self.placements[leg, 3] = foot.placement.homogeneous
        # inertias: each leg link's mass and centre of mass (in its joint's frame), the body's (body frame)
        self.masses = np.array([[model.inertias[model.getJointId(f"leg{leg + 1}_J{j}")].mass for j in (2, 3, 4)]
                                for leg in range(3)])
        self.levers = np.array([[model.inertias[model.getJointId(f"leg{leg + 1}_J{j}")].lever for j in (2, 3, 4)]
                                for leg in range(3)])
        root = model.inertias[body.parentJoint]
        self.root_mass = float(root.mass)
        self.root_com = root_in_body[:3, :3] @ root.lever + root_in_body[:3, 3]
        others = [model.names[j] for j in range(1, model.njoints)
                  if j != body.parentJoint and not model.names[j].startswith(("leg1_J", "leg2_J", "leg3_J"))]
        self._complete = not others                                   # every body of the model counted
        # Rodrigues: R(a, t) = I + sin t K + (1 - cos t) K^2, K = [a]x
        K = np.zeros((3, 3, 3, 3))
        a = self.axes
        K[..., 0, 1], K[..., 0, 2], K[..., 1, 2] = -a[..., 2], a[..., 1], -a[..., 0]
        K[..., 1, 0], K[..., 2, 0], K[..., 2, 1] = a[..., 2], -a[..., 1], a[..., 0]
        self._K, self._K2 = K, K @ K
        #: every joint axis is +z (the URDF's revolute-about-z joints): the kernels' fast path
        self.all_z = bool(np.all(self.axes == (0.0, 0.0, 1.0)))
        for arr in (self.placements, self.axes, self._K, self._K2, self.masses, self.levers, self.root_com):
            arr.flags.writeable = False

    def kinematics(self, angles: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Feet and joint axes for a batch of angle sets, compiled
        (:func:`stridyn.strider.model.chains_jit.leg_kinematics`); :meth:`kinematics_reference` is the
        same composition in numpy.

        Args:
            angles: (S, 3, 3) rows legs 1-3, columns Θ2, Θ3, Θ4 [rad] (not validated: hot path).

        Returns:
            ``(feet (S, 3, 3), axis_points (S, 3, 3, 3), axis_dirs (S, 3, 3, 3))`` in the body frame [m]:
            ``feet[s, leg]``; ``axis_points[s, leg, k]`` / ``axis_dirs[s, leg, k]`` a point on and the
            unit direction of joint J(k+2) of that leg.
        """
        return leg_kinematics(self.placements, self.axes, self.all_z, np.ascontiguousarray(angles, dtype=float))

    def kinematics_reference(self, angles: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`kinematics` composed with numpy, its readable reference: the same arguments [rad] and
        results (body frame [m])."""
        S = angles.shape[0]
        s, c = np.sin(angles), np.cos(angles)
        P = self.placements
        R = np.broadcast_to(P[:, 0, :3, :3], (S, 3, 3, 3))            # rotation of the current frame
        p = np.broadcast_to(P[:, 0, :3, 3], (S, 3, 3))                 # its origin
        points = np.empty((S, 3, 3, 3))
        dirs = np.empty((S, 3, 3, 3))
        for k in range(3):
            if k:
                p = p + np.einsum("slij,lj->sli", R, P[:, k, :3, 3])
                R = R @ P[:, k, :3, :3]
            points[:, :, k] = p
            ck, sk = c[..., k, None], s[..., k, None]
            if self.all_z:   # R Rz(t): columns x, y turn in their plane, z stays
                dirs[:, :, k] = R[..., :, 2]
                x, y = R[..., :, 0], R[..., :, 1]
                R = np.stack([ck * x + sk * y, ck * y - sk * x, R[..., :, 2]], axis=-1)
            else:
                dirs[:, :, k] = np.einsum("slij,lj->sli", R, self.axes[:, k])
                Rk = np.eye(3) + sk[..., None] * self._K[:, k] + (1.0 - ck)[..., None] * self._K2[:, k]
                R = R @ Rk
        feet = p + np.einsum("slij,lj->sli", R, P[:, 3, :3, 3])
        return feet, points, dirs

    def centers_of_mass(self, angles: np.ndarray) -> np.ndarray:
        """(S, 3) whole-robot centres of mass in the body frame [m] for (S, 3, 3) angles [rad]
        (:func:`stridyn.strider.model.chains_jit.body_coms` on the model's inertias; in the ground frame:
        ``R @ c + p`` for the body pose (R, p)); equals Pinocchio's ``centerOfMass``.

        Raises:
            DescriptionError: the model has bodies outside the body and the three leg chains.
        """
        if not self._complete:
            raise DescriptionError("the model has joints outside the body and the three leg chains; use "
                                   "pinocchio.centerOfMass", None)
        return body_coms(self.placements, self.axes, self.all_z, np.ascontiguousarray(angles, dtype=float),
                         self.masses, self.levers, self.root_mass, self.root_com)

    def feet(self, angles: np.ndarray) -> np.ndarray:
        """(S, 3, 3) feet in the body frame [m] for (S, 3, 3) angles [rad]."""
        return self.kinematics(angles)[0]

    def foot_jacobian(self, angles: np.ndarray) -> np.ndarray:
        """The tripod Jacobian: d(feet)/d(body twist, Θ2..Θ4 of legs 1-3), compiled
        (:func:`stridyn.strider.model.chains_jit.foot_jacobians`).

        The one tripod Jacobian of the package: the workspace's singularity measure
        (:func:`stridyn.strider.workspace.singularity.tripod_jacobian`, a column subset) and the batch
        verification read it. It is Pinocchio's tripod constraint Jacobian
        (:meth:`stridyn.strider.model.tripod.Tripod.jacobian`) with its rows rotated into the body
        frame, which changes neither its singular values nor its null space.

        Args:
            angles: (S, 3, 3) rows legs 1-3, columns Θ2, Θ3, Θ4 [rad] (not validated: hot path).

        Returns:
            (S, 9, 15): rows x, y, z of feet 1-3 in the body frame; columns the body twist (linear
            [m/m], angular [m/rad], body frame, as Pinocchio's free-flyer velocity ``v[:6]``), then
            Θ2..Θ4 of legs 1-3 [m/rad].
        """
        feet, points, dirs = self.kinematics(angles)
        return foot_jacobians(feet, points, dirs)


def leg_chains(robot) -> LegChains:
    """The :class:`LegChains` of ``robot`` (built once per robot and kept on it)."""
    chains = getattr(robot, "_stridyn_chains", None)
    if chains is None:
        chains = LegChains(robot)
        robot._stridyn_chains = chains
    return chains
