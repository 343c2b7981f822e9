"""Shared helpers for the STriDER tests: random feasible stances and rotations, the sensing patterns of §3.2."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from stridyn.strider.workspace.sampling import random_stance  # noqa: F401  (re-exported for the tests)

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


def random_rotations(rng: np.random.Generator, n: int) -> np.ndarray:
    """(n, 3, 3) rotation matrices: exp3 of random directions, angles uniform in [0, 3) rad."""
    return np.array([pin.exp3(rng.normal(size=3) * rng.uniform(0, 3)) for _ in range(n)])
