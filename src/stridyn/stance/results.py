"""What the stance solvers return: forward displacement solutions and inverse displacement branches."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from stridyn.errors import InputError
from stridyn.stance.mobility import Mobility
from stridyn.stance.sensitivity import pose_covariance
from stridyn.stance.support import SupportReport

#: A solution whose min_singular_value is below this is flagged ``near_singular`` (Jacobian units,
#: [m] and [m/rad]).
SINGULAR_TOL = 1e-3


@dataclass(frozen=True, eq=False)
class Solution:
    """One forward displacement solution: a body pose and joint set closing every contact.

    Attributes:
        pose: the body (free-flyer / URDF root link) frame in the ground frame (position [m]).
        angles: every stance-leg joint value, sensed and solved ({name: [rad]}, [m] for prismatic).
        q: the Pinocchio configuration (nq,): base position [m], quaternion (x, y, z, w), joints.
        residual: largest foot-to-foothold distance on the Pinocchio contact constraints [m].
        min_singular_value: smallest singular value of the constraint Jacobian over the unknowns (free
            flyer and unsensed joints); near 0 = near a singular configuration of this sensing.
        support: the static stability report (centre of mass over the support polygon; body origin over
            it and above the ground).
        twins: other unsensed-joint sets ({name: value}) giving the same pose; ``angles`` is the one
            closest to the stance's reference posture.
        sensitivity: (6 + unsensed, sensed) first-order change of the unknowns per unit change of each
            reading (:func:`~stridyn.stance.sensitivity.sensitivity`): rows the body twist (linear
            [m], angular [rad], body frame) then the unsensed joints (``ForwardResult.unsensed``
            order); columns the sensed stance-leg joints, ``sensed_joints``. ``inf`` at a pose the
            readings do not determine.
        sensed_joints: names of the sensitivity's columns.
    """

    pose: pin.SE3
    angles: dict
    q: np.ndarray
    residual: float
    min_singular_value: float
    support: SupportReport
    twins: tuple = ()
    sensitivity: np.ndarray | None = None
    sensed_joints: tuple = ()

    def covariance(self, sigma: float) -> np.ndarray:
        """First-order covariance (6, 6) of the body pose for independent noise of deviation ``sigma``
        on every sensed joint ([rad]; [m] for a prismatic one).

        Rows and columns are the body twist, linear [m] then angular [rad], in the body frame: the
        Pinocchio free-flyer tangent, so ``pinocchio.difference(model, q_true, q)[:6]`` is the error it
        describes. Units [m^2], [m rad], [rad^2]. It is the covariance of what
        :meth:`~stridyn.stance.Stance.forward_displacement` returns for noisy readings (the exact pose
        of a determined sensing, the least-squares pose of a redundant one); ``inf`` where the readings
        do not determine the pose.

        Raises:
            InputError: ``sigma`` not a finite number >= 0, or a solution built without ``sensitivity``.
        """
        if self.sensitivity is None:
            raise InputError("this solution carries no sensitivity (built without one)", None)
        return pose_covariance(self.sensitivity, sigma)

    @property
    def near_singular(self) -> bool:
        """True when ``min_singular_value < SINGULAR_TOL``: the sensed joints barely determine this pose."""
        return self.min_singular_value < SINGULAR_TOL

    @property
    def stable(self) -> bool:
        """True when every criterion of the stance's verdict holds (by default: the centre of mass projects
        strictly inside the support polygon; see ``Stance(stability=...)``)."""
        return self.support.stable

    @property
    def margin(self) -> float:
        """Signed distance [m] of the projected centre of mass inside the support polygon."""
        return self.support.margin

    def __repr__(self) -> str:
        p = np.round(self.pose.translation, 4).tolist()
        return (f"Solution(position={p}, residual={self.residual:.2g}, min_singular_value="
                f"{self.min_singular_value:.3g}, stable={self.stable}, margin={self.margin:.3g}, "
                f"twins={len(self.twins)})")


@dataclass(frozen=True)
class ForwardResult:
    """All forward displacement solutions of one sensing.

    Attributes:
        solutions: verified solutions (one per distinct pose), deterministically ordered.
        sensed: the sensed joint values used ({name: [rad]}).
        unsensed: the stance-leg joints solved for.
        starts: number of multi-start points tried.
        mobility: the rank analysis of the sensing.
        reason: why there are no solutions, one sentence (``None`` when there are): a refused
            candidate (joints outside their limits, or its residual [m] above ``residual_tol``),
            "footholds out of reach" (naming the foot that misses most, by how much [m]), or "the
            sensed angles are inconsistent by X m" (the footholds are reachable with other angles).
    """

    solutions: list
    sensed: dict
    unsensed: tuple
    starts: int
    mobility: Mobility
    reason: str | None = None

    def __len__(self) -> int:
        return len(self.solutions)


@dataclass(frozen=True)
class LegBranches:
    """Every inverse displacement branch of one leg.

    Attributes:
        foot: the foot frame.
        joints: the leg's joints, base to foot.
        branches: (m, dof) joint values [rad] (or [m]), default first, then by distance from the
            reference posture.
        redundant: the leg has more joints than its contact has constraints (a continuum of solutions;
            only the one reached from the reference posture is given).
    """

    foot: str
    joints: tuple
    branches: np.ndarray
    redundant: bool = False

    @property
    def default(self) -> dict:
        """The default branch ({joint: value}): the one closest to the reference posture."""
        return dict(zip(self.joints, self.branches[0].tolist()))


@dataclass(frozen=True)
class InverseResult:
    """Inverse displacement of a stance: the joints of every leg for one body pose.

    Attributes:
        pose: the body frame in the ground frame.
        legs: foot frame -> :class:`LegBranches`.
        angles: every stance-leg joint on its default branch ({name: [rad]}).
        q: the Pinocchio configuration of the default branches (nq,).
        residual: largest foot-to-foothold distance of ``q`` on the Pinocchio contacts [m].
    """

    pose: pin.SE3
    legs: dict = field(default_factory=dict)
    angles: dict = field(default_factory=dict)
    q: np.ndarray | None = None
    residual: float = 0.0
