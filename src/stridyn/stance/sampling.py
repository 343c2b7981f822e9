"""Random stances with a known answer, for tests, benchmarks and recall studies.

A random stance is a joint configuration near the reference (standing) posture and a random body
pose; its footholds are where that configuration puts the feet (Pinocchio forward kinematics), so the
true body pose and joints are known. Footholds need not be coplanar (uneven ground). Joints may be
kept inside their limits (``clip=True``; a robot like talos has knee limits one spread from its
reference posture). For flat feet the footholds are the foot frames' poses (``poses=True``).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from stridyn.descriptions import load
from stridyn.stance.chains import rotation_exp
from stridyn.stance.legs import get_joints, legs_of, set_joints
from stridyn.stance.reference import reference_posture


def random_stance(source, feet, rng: np.random.Generator, *, joint_spread: float = 0.25,
                  tilt: float = 0.15, shift: float = 0.05, reference=None,
                  poses: bool = False, clip: bool = False) -> tuple[np.ndarray, dict]:
    """A random configuration and the footholds it produces.

    Args:
        source: robot (any :func:`stridyn.load` source).
        feet: foot frame names.
        rng: numpy random generator.
        joint_spread: each stance-leg joint is the reference value + U(-spread, spread) [rad].
        tilt: body rotation vector components ~ U(-tilt, tilt) [rad] (any heading: yaw uniform).
        shift: body position components ~ U(-shift, shift) [m] about the reference position.
        reference: reference configuration (nq,) (default :func:`~stridyn.stance.reference.reference_posture`).
        clip: clip every non-periodic stance-leg joint into its limits.
        poses: return each foot frame's pose (``pin.SE3``, a flat foot's foothold) instead of its position.

    Returns:
        ``(q (nq,), {foot frame: foothold (3,) in the ground frame [m], or pin.SE3 with poses})``.
    """
    model = load(source).model
    legs = legs_of(model, list(feet))
    q = np.array(reference_posture(model) if reference is None else reference, dtype=float)
    for leg in legs:   # (a continuous joint's q is (cos, sin): go through the joint values)
        v = get_joints(q, leg) + rng.uniform(-joint_spread, joint_spread, leg.dof)
        if clip:
            v = np.where(leg.periodic, v, np.clip(v, leg.lower, leg.upper))
        set_joints(q, [(leg, v)])
    w = rng.uniform(-tilt, tilt, 3)
    R = rotation_exp(np.array([0.0, 0.0, rng.uniform(-np.pi, np.pi)])) @ rotation_exp(w)
    q[:3] += rng.uniform(-shift, shift, 3)
    q[3:7] = pin.Quaternion(R).coeffs()
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    if poses:
        return q, {leg.foot: data.oMf[leg.frame_id].copy() for leg in legs}
    return q, {leg.foot: data.oMf[leg.frame_id].translation.copy() for leg in legs}
