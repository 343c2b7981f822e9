"""The Wright leg's Xacro model in Pinocchio, built once per parameter set.

``robots/urdf/wright_leg.urdf.xacro`` is expanded with a :class:`LegParameters`' arguments and loaded
with a free-flyer root (the vehicle body). This module also maps the paper's body motion (Euler
angles of eq 11, omega_0, alpha_0, d^2R0/dt^2 in e0 components) to the free-flyer state.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import pinocchio as pin

from stridyn import descriptions
from stridyn.errors import DescriptionError, ParameterError
from stridyn.wright.equations import body_orientation
from stridyn.wright.params import BaseMotion, LegParameters

#: World unit vector along gravity: the URDF world is z up; the paper's E3 (its vertical in the
#: equations) points down.
DOWN = np.array([0.0, 0.0, -1.0])


@dataclass(frozen=True)
class WrightModel:
    """A loaded Wright leg.

    Attributes:
        description: the :class:`~stridyn.descriptions.RobotDescription` (URDF text, geometry).
        model: Pinocchio model (free flyer ``root_joint``, nq = 11, nv = 10) with gravity
            ``g * DOWN`` [m/s^2] in the world frame.
        k: foot-spring stiffness read from the URDF's ``<stridyn:foot_spring>`` [N m/rad].
        R_body_e0: orientation of the paper's body frame e0 in the body link (columns e01, e02, e03).
        link1, foot: frame ids of link 1 (axes e11, e12, e13) and of the foot point (axes e4i).
    """

    description: descriptions.RobotDescription
    model: pin.Model
    k: float
    R_body_e0: np.ndarray
    link1: int
    foot: int


def foot_spring_stiffness(urdf: str) -> float:
    """The ``stiffness`` of the ``<stridyn:foot_spring>`` element of a Wright URDF [N m/rad]."""
    root = ET.fromstring(urdf)
    for el in root.iter():
        if el.tag.endswith("}foot_spring") or el.tag == "foot_spring":
            return float(el.attrib["stiffness"])
    raise DescriptionError("the Wright URDF has no <stridyn:foot_spring> element (foot-spring stiffness k)", urdf[:80])


@lru_cache(maxsize=64)
def _load(overrides: tuple[tuple[str, float], ...], g: float) -> WrightModel:
    desc = descriptions.load("wright", dict(overrides))
    model = desc.model
    model.gravity = pin.Motion(g * DOWN, np.zeros(3))
    R_body_e0 = model.frames[model.getFrameId("e0")].placement.rotation.copy()
    R_body_e0.setflags(write=False)
    return WrightModel(desc, model, foot_spring_stiffness(desc.urdf), R_body_e0,
                       model.getFrameId("link1"), model.getFrameId("foot"))


def wright_model(params: LegParameters) -> WrightModel:
    """The Xacro model of ``params`` (cached: the same parameters give the same object).

    Raises:
        ParameterError: ``params`` is not a :class:`LegParameters`.
    """
    if not isinstance(params, LegParameters):
        raise ParameterError(f"params must be a LegParameters, got {type(params).__name__}: {params!r}", params)
    return _load(tuple(params.xacro_overrides().items()), float(params.g))


def base_state(wm: WrightModel, base: BaseMotion) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Free-flyer configuration, velocity and spatial acceleration for a body motion.

    The paper's inertial frame E is the world rotated as e0 is in the body (so a level body at zero
    Euler angles has e0 = E); the body origin is its CM R0. The linear velocity is set to zero (the
    leg's dynamics do not depend on it), so Pinocchio's spatial linear acceleration, which is the
    classical one minus omega x v, equals d^2R0/dt^2.

    Args:
        wm: the loaded model.
        base: body motion (Euler angles eq 11 [rad]; omega, alpha, accel in e0 components).

    Returns:
        ``q_base`` (7,) position [m] and quaternion (x, y, z, w); ``v_base`` (6,) linear [m/s] and angular
        [rad/s] velocity in the body-link frame; ``a_base`` (6,) their derivatives.
    """
    Rb = wm.R_body_e0
    R_world_body = Rb @ body_orientation(base.euler).T @ Rb.T  # R_wE = Rb; R_Ee0 = A_0I^T; R_e0b = Rb^T
    q_base = np.concatenate([np.zeros(3), pin.Quaternion(R_world_body).coeffs()])
    v_base = np.concatenate([np.zeros(3), Rb @ base.omega])
    a_base = np.concatenate([Rb @ base.accel, Rb @ base.alpha])
    return q_base, v_base, a_base
