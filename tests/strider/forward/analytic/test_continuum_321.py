"""The 3-2-1 continuum (issue 24): leg 1 fully sensed, leg 2 one joint unsensed, leg 3's sphere (Θ2, Θ3
unsensed). At a root of leg 2's loop with foot 1, the distances of foot 3 to feet 1 and 2 are one
equation when feet 1, 2 are collinear with leg 3's sphere centre: the body turns about their line.
The construction is checked by self-motion continuation on the Pinocchio tripod (independent of the
solver); the solver must name the locus there and solve normally just off it."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from scipy.optimize import least_squares

from stridyn.errors import SingularityError
from stridyn.strider import Strider, forward_displacement, sensed_from_angles
from stridyn.strider.forward.analytic import solve
from stridyn.strider.forward.sensing import classify
from stridyn.strider.model import kinematics as kin
from stridyn.strider.model.pose import BodyPose
from stridyn.strider.workspace.singularity import self_motion

ROBOT = Strider()
UNSENSED = ((2, 4), (3, 2), (3, 3))            # 3-2-1 sphere
POSE = BodyPose(pin.rpy.rpyToMatrix(-0.04, 0.06, 0.3), np.array([-0.1, 0.15, 1.45]))


def collinear_feet_angles() -> np.ndarray:
    """Angles (3, 3) [rad] putting feet 1 and 2 on a tilted line through leg 3's sphere centre (the
    J2-J3 intersection), each leg fitted by least squares on its own foot."""
    geom = ROBOT.geometry
    ang = np.zeros((3, 3))
    ang[2] = [-0.2, 0.7, -0.9]
    pts, dirs = kin.joint_axes_in_body(geom, 3, ang[2][None])
    centre = pts[0, 0] + (dirs[0, 0] @ (pts[0, 1] - pts[0, 0])) * dirs[0, 0]
    line = np.array([0.25, -0.2, -1.0]) / np.linalg.norm([0.25, -0.2, -1.0])
    for leg, depth in ((1, 1.0), (2, 1.5)):
        target = centre + depth * line
        fits = [least_squares(lambda x: kin.foot_in_body(geom, leg, np.angle(np.exp(1j * x))) - target, s, xtol=1e-15, ftol=1e-15,
                              gtol=1e-15) for s in np.random.default_rng(10 + leg).uniform(-2, 2, (40, 3))]
        ang[leg - 1] = np.angle(np.exp(1j * min(fits, key=lambda r: r.cost).x))      # in (-π, π]
    f1, f2 = (kin.foot_in_body(geom, leg, ang[leg - 1]) for leg in (1, 2))
    assert np.linalg.norm(np.cross(f1 - centre, f2 - centre)) < 1e-12
    return ang


def test_321_collinear_configuration_is_a_continuum_and_a_singularity_error():
    ang = collinear_feet_angles()
    feet = ROBOT.feet_world(ROBOT.q_from(POSE, ang))
    motion = self_motion(ROBOT, feet, POSE, ang, UNSENSED)
    assert motion.continuum and motion.kind == "body"                  # the body turns: infinitely many poses
    sensed = sensed_from_angles(ang, UNSENSED)
    for compiled in (True, False):
        with pytest.raises(SingularityError, match="3-2-1 continuum.*sphere"):
            solve(ROBOT.geometry, classify(sensed), feet, compiled=compiled)
    with pytest.raises(SingularityError, match="3-2-1 continuum"):
        forward_displacement(ROBOT, sensed, feet)


@pytest.mark.parametrize("shift", [0.05, 1e-3])
def test_321_just_off_the_line_solves_with_the_true_pose(shift):
    """Leg 1's sensed Θ21 moved: feet 1, 2 leave the line, the pose is isolated (no self-motion) and
    the solver returns it, each solution on the Pinocchio tripod."""
    ang = collinear_feet_angles()
    ang[0, 0] += shift
    feet = ROBOT.feet_world(ROBOT.q_from(POSE, ang))
    assert not self_motion(ROBOT, feet, POSE, ang, UNSENSED).continuum
    res = forward_displacement(ROBOT, sensed_from_angles(ang, UNSENSED), feet)
    assert any(np.allclose(s.pose.rotation, POSE.rotation, atol=1e-8) and
               np.allclose(s.pose.translation, POSE.translation, atol=1e-8) for s in res.solutions)
    assert all(s.residual <= 1e-10 for s in res.solutions)
