"""Random feasible STriDER stances for tests, benchmarks and recall studies.

A stance is three footholds on flat ground (z = 0) near an equilateral triangle, a body pose above
them, and the elbow-down joint angles that realise it (inverse displacement); draws whose footholds a
leg cannot reach are rejected and redrawn.
"""

from __future__ import annotations

import numpy as np

from stridyn.errors import UnreachableError
from stridyn.strider.inverse import inverse_displacement
from stridyn.strider.model.pose import BodyPose


def random_stance(robot, rng: np.random.Generator, *, max_tilt_deg: float = 15.0, side=(1.0, 1.4),
                  height=(1.2, 1.7)) -> tuple[BodyPose, np.ndarray, np.ndarray]:
    """A random feasible stance.

    Footholds: an equilateral triangle of side ``side`` [m] (uniform), each vertex perturbed (angle
    ~N(0, 0.08 rad), radius x U(0.9, 1.1)), any heading. Body: above the centroid (offset ~N(0, 0.05 m)),
    height U(``height``) [m], tilt up to ``max_tilt_deg`` in a random direction, heading of leg 1 toward
    foot 1 (±N(0, 0.15 rad)).

    Args:
        robot: the :class:`~stridyn.strider.model.robot.Strider`.
        rng: numpy random generator.
        max_tilt_deg: largest body tilt [deg].
        side: foothold-triangle side range [m].
        height: body-height range [m].

    Returns:
        ``(pose, feet (3, 3) [m] in the ground frame, angles (3, 3) [rad] elbow down)``.
    """
    while True:
        s = rng.uniform(*side)
        heading = rng.uniform(0, 2 * np.pi)
        ang = np.array([0, 2 * np.pi / 3, 4 * np.pi / 3]) + rng.normal(0, 0.08, 3) + heading
        rad = s / np.sqrt(3) * rng.uniform(0.9, 1.1, 3)
        feet = np.stack([rad * np.cos(ang), rad * np.sin(ang), np.zeros(3)], axis=1)
        tilt, az = np.radians(rng.uniform(0, max_tilt_deg)), rng.uniform(0, 2 * np.pi)
        pose = BodyPose.from_rotations(tilt * np.cos(az), tilt * np.sin(az), heading + rng.normal(0, 0.15),
                                       [rng.normal(0, 0.05), rng.normal(0, 0.05), rng.uniform(*height)])
        try:
            return pose, feet, inverse_displacement(robot, pose, feet)
        except UnreachableError:
            continue
