"""Shared legs and states for the equation-generator tests: the same four legs (Wright's, anymal's LF,
solo12's FL and a skewed test leg) and random tilted, moving-body states, checked against Pinocchio."""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pytest

from stridyn.symbolic import BaseState, derive

SKEW_LEG = str(Path(__file__).parent / "data" / "skew_leg.urdf")
#: (id, source, tip, root)
LEGS = (("wright", "wright", "foot", None), ("anymal-LF", "anymal", "LF_FOOT", None),
        ("solo12-FL", "solo12", "FL_FOOT", None), ("skew", SKEW_LEG, "foot", None))


@functools.lru_cache(maxsize=None)
def derivation(source: str, tip: str, root: str | None = None, parameters: str = "numeric"):
    """One derivation per leg for the whole session."""
    return derive(source, tip, root=root, parameters=parameters)


def random_rotations(rng: np.random.Generator, n: int) -> np.ndarray:
    """n uniformly random rotation matrices (from unit quaternions)."""
    quat = rng.normal(size=(n, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    w, x, y, z = quat.T
    return np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                     2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                     2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=1).reshape(n, 3, 3)


def states(der, n: int, seed: int = 0):
    """Random joint states and a tilted, moving body (one BaseState per configuration)."""
    rng = np.random.default_rng(seed)
    lim = np.array([np.pi if j.kind == "revolute" else 0.1 for j in der.chain.joints])
    q = rng.uniform(-1, 1, (n, der.n)) * lim
    qd = rng.normal(0, 2.0, (n, der.n))
    base = BaseState(random_rotations(rng, n), rng.normal(0, 1.0, (n, 3)), rng.normal(0, 2.0, (n, 3)),
                     rng.normal(0, 3.0, (n, 3)))
    return q, qd, base


@pytest.fixture(params=LEGS, ids=[leg[0] for leg in LEGS])
def leg(request):
    """A (derivation, id) pair for each of the four legs."""
    _, source, tip, root = request.param
    return derivation(source, tip, root)
