"""Shared helpers for the STriDER tests: random feasible stances and the sensing patterns of §3.2."""

from __future__ import annotations

import numpy as np

from stridyn.errors import UnreachableError
from stridyn.strider import BodyPose, inverse_displacement

#: One representative unsensed set per sensing class (leg 3 is the least-sensed leg, leg 2 next).
PATTERNS = {
    "3-3-3": (),
    "3-3-2": ((3, 4),),
    "3-3-1 sphere": ((3, 2), (3, 3)),
    "3-3-1 torus": ((3, 2), (3, 4)),
    "3-3-1 plane": ((3, 3), (3, 4)),
    "3-2-2": ((2, 2), (3, 3)),
    "3-2-1 sphere": ((2, 4), (3, 2), (3, 3)),
    "3-2-1 torus": ((2, 3), (3, 2), (3, 4)),
    "3-2-1 plane": ((2, 2), (3, 3), (3, 4)),
    "2-2-2": ((1, 2), (2, 3), (3, 4)),
    "2-2-2 knees": ((1, 4), (2, 4), (3, 4)),
}
#: The paper's upper bounds on the number of real solutions (§3.2).
BOUNDS = {"3-3-3": 1, "3-3-2": 2, "3-3-1 sphere": 2, "3-3-1 torus": 4, "3-3-1 plane": 2, "3-2-2": 4,
          "3-2-1 sphere": 4, "3-2-1 torus": 8, "3-2-1 plane": 4, "2-2-2": 16, "2-2-2 knees": 16}


def relabel(unsensed, shift: int):
    """Move each unsensed joint to leg ``(leg - 1 + shift) % 3 + 1``."""
    return tuple(((leg - 1 + shift) % 3 + 1, j) for leg, j in unsensed)


def random_stance(robot, rng, *, max_tilt_deg: float = 15.0):
    """A random feasible stance: footholds on flat ground (z = 0) near an equilateral triangle of side
    1.0-1.4 m, body 1.2-1.7 m up, tilted up to ``max_tilt_deg``, any yaw; elbow-down angles.

    Returns:
        (pose, feet (3, 3) [m], angles (3, 3) [rad]).
    """
    while True:
        side = rng.uniform(1.0, 1.4)
        heading = rng.uniform(0, 2 * np.pi)
        ang = np.array([0, 2 * np.pi / 3, 4 * np.pi / 3]) + rng.normal(0, 0.08, 3) + heading
        rad = side / np.sqrt(3) * rng.uniform(0.9, 1.1, 3)
        feet = np.stack([rad * np.cos(ang), rad * np.sin(ang), np.zeros(3)], axis=1)
        tilt, az = np.radians(rng.uniform(0, max_tilt_deg)), rng.uniform(0, 2 * np.pi)
        pose = BodyPose.from_rotations(tilt * np.cos(az), tilt * np.sin(az), heading + rng.normal(0, 0.15),
                                       [rng.normal(0, 0.05), rng.normal(0, 0.05), rng.uniform(1.2, 1.7)])
        try:
            return pose, feet, inverse_displacement(robot, pose, feet)
        except UnreachableError:
            continue
