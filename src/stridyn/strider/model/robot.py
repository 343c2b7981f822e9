"""STriDER as a Pinocchio free-flyer model built from ``robots/urdf/strider.urdf.xacro``.

:class:`Strider` keeps the description, the immutable ``model``, a scratch ``data``, the matching
:class:`~stridyn.strider.model.kinematics.StriderGeometry`, and the index maps between the paper's (3, 3)
joint-angle array (rows legs 1-3, columns Θ2, Θ3, Θ4) and Pinocchio's configuration ``q``
(``q[:3]`` body position [m] in the ground frame, ``q[3:7]`` its quaternion (x, y, z, w)).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pinocchio as pin

from stridyn import descriptions
from stridyn._validation import as_angles, as_float_array
from stridyn.errors import ParameterError, XacroArgumentError
from stridyn.strider.model.kinematics import LEGS, StriderGeometry
from stridyn.strider.model.pose import BodyPose, as_pose

GEOMETRY_ARGS = ("L0", "L1", "L2", "L3", "L4", "theta1")
#: Xacro arguments that must be > 0: assumed masses [kg] and shape sizes [m].
POSITIVE_ARGS = ("m_body", "m_pelvis", "m_thigh", "m_shank", "body_radius", "body_height", "link_radius")


class Strider:
    """The STriDER robot with a free-flyer root.

    Args:
        **overrides: ``<xacro:arg>`` values of the description: ``L0 .. L4`` [m], ``theta1`` [rad],
            ``m_body, m_pelvis, m_thigh, m_shank`` [kg], ``body_radius, body_height, link_radius`` [m].

    Attributes:
        description: the :class:`~stridyn.descriptions.RobotDescription`.
        model, data: Pinocchio model (nq = 16, nv = 15) and a scratch data.
        geometry: :class:`StriderGeometry` with the same lengths.
        foot_frame_ids: frame ids of ``leg1_foot``, ``leg2_foot``, ``leg3_foot``.
        idx_q, idx_v: (3, 3) int arrays, q / v index of joint ``leg{i}_J{j}`` at ``[i-1, j-2]``.

    Raises:
        XacroArgumentError: unknown or invalid override.
        ParameterError: lengths that :class:`StriderGeometry` rejects, non-positive masses or sizes.
    """

    def __init__(self, **overrides: Any):
        for name in POSITIVE_ARGS:
            if name in overrides:
                value = overrides[name]
                try:
                    x = float(value)
                except (TypeError, ValueError):
                    raise XacroArgumentError(f"xacro argument {name}={value!r} must be a number", value) from None
                if not x > 0 or not np.isfinite(x):
                    raise ParameterError(f"{name} must be a finite number > 0, got {value!r}", value)
        declared = descriptions.xacro_arguments("strider")
        values = {}
        for name in GEOMETRY_ARGS:
            text = overrides.get(name, declared[name])
            try:
                values[name] = float(text)
            except (TypeError, ValueError):
                raise XacroArgumentError(f"xacro argument {name}={text!r} must be a number", text) from None
        self.geometry = StriderGeometry(**values)  # lengths checked here first: ParameterError names them
        self.description = descriptions.load("strider", overrides)
        self.model: pin.Model = self.description.model
        self.data: pin.Data = self.model.createData()
        self.foot_frame_ids = tuple(self.model.getFrameId(f"leg{leg}_foot") for leg in LEGS)
        self.body_frame_id = self.model.getFrameId("body")
        self.idx_q = np.zeros((3, 3), dtype=int)
        self.idx_v = np.zeros((3, 3), dtype=int)
        for leg in LEGS:
            for j in (2, 3, 4):
                jid = self.model.getJointId(f"leg{leg}_J{j}")
                self.idx_q[leg - 1, j - 2] = self.model.joints[jid].idx_q
                self.idx_v[leg - 1, j - 2] = self.model.joints[jid].idx_v

    @property
    def overrides(self) -> Mapping[str, Any]:
        """The xacro overrides this robot was built with."""
        return dict(self.description.overrides)

    def q_from(self, pose: BodyPose, angles) -> np.ndarray:
        """Configuration from a body pose and the nine joint angles.

        Args:
            pose: body frame in the ground frame: a :class:`BodyPose`, a ``pin.SE3`` or a (4, 4)
                homogeneous matrix (translation [m]).
            angles: (3, 3) rows legs 1-3, columns Θ2, Θ3, Θ4 [rad].

        Returns:
            q (nq,): body position [m], quaternion (x, y, z, w), joint angles [rad] (Pinocchio's layout:
            ``pin.SE3ToXYZQUAT`` of the pose, then the joints).

        Raises:
            InputError: a pose of another type or an invalid one, angles of the wrong shape.
        """
        pose = as_pose(pose)
        angles = as_angles(angles, "angles", (3, 3))
        q = np.zeros(self.model.nq)
        q[:7] = pin.SE3ToXYZQUAT(pose.to_se3())
        q[self.idx_q] = angles
        return q

    def angles_from(self, q) -> np.ndarray:
        """(3, 3) joint angles [rad] (rows legs 1-3, columns Θ2, Θ3, Θ4) of a configuration ``q``."""
        q = as_float_array(q, "q", (self.model.nq,))
        return q[self.idx_q].copy()

    def pose_from(self, q) -> BodyPose:
        """Body pose (body frame in the ground frame) of a configuration ``q``."""
        q = as_float_array(q, "q", (self.model.nq,))
        base = q[:7].copy()
        base[3:] /= np.linalg.norm(base[3:])
        return BodyPose(pin.XYZQUATToSE3(base))

    def feet_world(self, q) -> np.ndarray:
        """(3, 3) foot contact points P_1..P_3 in the ground frame [m] at configuration ``q`` (Pinocchio FK)."""
        q = as_float_array(q, "q", (self.model.nq,))
        pin.framesForwardKinematics(self.model, self.data, q)
        return np.array([self.data.oMf[f].translation for f in self.foot_frame_ids])

    def center_of_mass(self, q) -> np.ndarray:
        """(3,) whole-robot centre of mass in the ground frame [m] (Pinocchio ``centerOfMass``)."""
        q = as_float_array(q, "q", (self.model.nq,))
        return pin.centerOfMass(self.model, self.data, q).copy()

    def __repr__(self):
        return f"Strider({', '.join(f'{k}={v!r}' for k, v in self.overrides.items())})"


def as_strider(robot, name: str = "robot") -> Strider:
    """``robot`` itself if it is a :class:`Strider` (what every function taking the robot checks first).

    Raises:
        ParameterError: anything else (the message names its type).
    """
    if not isinstance(robot, Strider):
        raise ParameterError(f"{name} must be a stridyn.strider.Strider, got {type(robot).__name__}: {robot!r}",
                             robot)
    return robot
