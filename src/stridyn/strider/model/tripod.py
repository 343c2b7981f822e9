"""The closed-loop tripod: each STriDER foot held on its ground point by a Pinocchio constraint.

With all three feet down STriDER is a 3-SRRR parallel manipulator: each foot contact is a spherical
joint on the ground. Here each is a Pinocchio 4 ``PointAnchorConstraintModel`` between the world
(anchor at the foothold) and the foot frame, so the constraint position error is ``foot - foothold`` in
the ground frame [m] and its Jacobian (``getConstraintsJacobian``) is d(error)/dv. The forward solvers
use them to polish and verify every solution and to detect singular configurations.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from stridyn._validation import as_float_array
from stridyn.stance.contacts import Contacts
from stridyn.strider.model.pose import triangle_frame
from stridyn.strider.model.robot import as_strider


class Tripod(Contacts):
    """Three point-anchor constraints (feet on footholds) on a :class:`~stridyn.strider.model.robot.Strider`:
    the :class:`~stridyn.stance.contacts.Contacts` of its three feet (``errors``, ``residual``,
    ``errors_and_jacobian``, ``center_of_mass`` come from there), with the tripod's own checks.

    Args:
        robot: the robot (its ``model`` is used; a private ``data`` is created).
        feet: (3, 3) footholds P_1..P_3 in the ground frame [m].

    Raises:
        DegenerateGeometryError: coincident or collinear footholds.
        InputError: bad shape or non-finite footholds.
        ParameterError: ``robot`` is not a :class:`~stridyn.strider.model.robot.Strider`.
    """

    def __init__(self, robot, feet):
        self.robot = robot = as_strider(robot)
        feet = as_float_array(feet, "feet", (3, 3))
        triangle_frame(feet)  # rejects coincident / collinear footholds
        super().__init__(robot.model, robot.foot_frame_ids, feet)
        self._anchor_models = [cm.extract() for cm in self.constraint_models]

    @property
    def feet(self) -> np.ndarray:
        """(3, 3) footholds P_1..P_3 in the ground frame [m]."""
        return self.footholds

    def set_feet(self, feet, *, check: bool = True) -> None:
        """Move the three ground anchors to new footholds (3, 3) [m] in place (no new constraints).

        Raises:
            DegenerateGeometryError: coincident or collinear footholds (unless ``check=False``).
        """
        feet = as_float_array(feet, "feet", (3, 3))
        if check:
            triangle_frame(feet)
        self.footholds = feet.copy()
        for leg, cm in enumerate(self._anchor_models):
            cm.joint1_placement = pin.SE3(np.eye(3), self.footholds[leg])

    def jacobian(self, q) -> np.ndarray:
        """Constraint Jacobian (9, nv) at ``q``: rows feet x/y/z, columns Pinocchio velocity v."""
        return self.errors_and_jacobian(q)[1]

    def min_singular_value(self, q, unknown_v) -> float:
        """Smallest singular value of the constraint Jacobian restricted to the columns ``unknown_v``.

        With ``unknown_v`` = the 6 free-flyer columns and the unsensed joints, this is the distance to
        a forward-displacement singularity of that sensing pattern (0 = the sensed joints no longer
        determine the pose locally). Units mix [m] and [m/rad] as the Jacobian does.
        """
        J = self.jacobian(q)[:, np.asarray(unknown_v)]
        return float(np.linalg.svd(J, compute_uv=False).min())

    def solve(self, q0, unknown_v, *, tol: float = 1e-13, max_iter: int = 20,
              step_limit: float = 0.5) -> tuple[np.ndarray, float, int]:
        """Gauss-Newton on the tripod constraints, moving only the velocity columns ``unknown_v``.

        Args:
            q0: start configuration (nq,).
            unknown_v: v indices that may move (free flyer 0..5 and unsensed joints); others stay locked.
            tol: stop when the largest foot error is below this [m].
            max_iter: iteration limit.
            step_limit: largest step norm per iteration (keeps far starts from jumping branches).

        Returns:
            ``(q, residual [m], iterations)``.
        """
        return self.gauss_newton(q0, unknown_v, tol=tol, max_iter=max_iter, step_limit=step_limit,
                                 stop_on_stall=False)
