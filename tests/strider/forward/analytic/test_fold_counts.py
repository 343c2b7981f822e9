"""2-2-2 solution counts next to a mode boundary (a fold, where two real solutions merge and turn into a
complex pair): even with multiplicity, the same on the per-pose and both batched paths, every pose on
the Pinocchio tripod constraints, the true pose among them (issue 24: 31 of 10^6 map poses were odd)."""

from __future__ import annotations

import functools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from stridyn.strider import Strider, forward_displacement, inverse_displacement, sensed_from_angles
from stridyn.strider.forward.analytic import degree16
from stridyn.strider.forward.analytic.batch import forward_displacement_batch
from stridyn.strider.forward.verify import tripod_for
from stridyn.strider.model.pose import BodyPose
from stridyn.strider.workspace.sampling import random_stance

ROBOT = Strider()
UNSENSED = ((1, 2), (2, 3), (3, 4))


def _sensed(stance, z):
    """The true angles and sensed readings of the stance's body raised by z [m]."""
    pose, feet, _ = stance
    true = BodyPose(pose.rotation, pose.translation + np.array([0.0, 0.0, z]))
    th = inverse_displacement(ROBOT, true, feet)
    return th, sensed_from_angles(th, UNSENSED)


def _count(stance, z):
    _, sensed = _sensed(stance, z)
    return sum(s.multiplicity for s in forward_displacement(ROBOT, sensed, stance[1]).solutions)


#: Stances (random_stance seeds) and the body-height walk [m] over which their count changes once:
#: seed 3 from 6 to 4 real solutions, seed 6 from 6 to 8.
WALKS = {3: (0.0, 0.1), 6: (-0.1, 0.0)}


@functools.lru_cache(maxsize=None)
def fold(seed: int):
    """A stance and the body height z* [m] (to ~1e-14 m) where the real count changes (bisection of
    the first change on a walk of the body height)."""
    stance = random_stance(ROBOT, np.random.default_rng(seed))
    zs = np.linspace(*WALKS[seed], 11)
    counts = [_count(stance, z) for z in zs]
    k = next(i for i in range(10) if counts[i] != counts[i + 1])
    lo, hi = zs[k], zs[k + 1]
    while hi - lo > 2e-14:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _count(stance, mid) == counts[k] else (lo, mid)
    return stance, 0.5 * (lo + hi)


@settings(max_examples=16, deadline=None)
@given(st.sampled_from(sorted(WALKS)), st.integers(3, 16), st.sampled_from([-1.0, 1.0]))
def test_counts_near_a_fold_are_even_and_agree_on_every_path(seed, decade, side):
    stance, z_fold = fold(seed)
    feet = stance[1]
    th, sensed = _sensed(stance, z_fold + side * 10.0 ** -decade)
    one = forward_displacement(ROBOT, sensed, feet)
    arrays = {k: np.array([v]) for k, v in sensed.items()}
    kin = forward_displacement_batch(ROBOT, arrays, feet)
    pin = forward_displacement_batch(ROBOT, arrays, feet, verify="pinocchio")
    n = sum(s.multiplicity for s in one.solutions)
    assert n % 2 == 0, [s.min_singular_value for s in one.solutions]
    assert int(kin.n_real[0]) == int(pin.n_real[0]) == n
    tripod = tripod_for(ROBOT, feet)
    for s in one.solutions + kin[0].solutions:
        assert tripod.residual(s.q) <= 1e-10                           # on the Pinocchio tripod
        if s.multiplicity > 1:                                         # a merged pair: at the fold
            assert s.near_singular
    assert any(np.abs(s.angles - th).max() < 1e-6 for s in one.solutions)


@pytest.mark.parametrize("seed", sorted(WALKS))
def test_a_pair_at_the_fold_counts_twice_and_a_resolved_complex_pair_not_at_all(seed):
    """On the complex side the pair's real part misses the loops by ~ε (the distance to the fold): not
    a solution at 1e-6 and 1e-10 (it was kept once before: an odd count). Within ~1e-13 of the fold,
    where it closes the loops to 1e-12 m and no floating-point test tells it from the double root, it is
    one near-singular solution of multiplicity 2."""
    stance, z_fold = fold(seed)
    far = {}
    for side in (-1.0, 1.0):
        _, sensed = _sensed(stance, z_fold + side * 1e-3)
        far[side] = len(forward_displacement(ROBOT, sensed, stance[1]).solutions)
    complex_side = min(far, key=far.get)
    for decade in (6, 10):
        _, sensed = _sensed(stance, z_fold + complex_side * 10.0 ** -decade)
        sols = forward_displacement(ROBOT, sensed, stance[1]).solutions
        assert [s.multiplicity for s in sols] == [1] * far[complex_side]
    doubles = 0
    for offset in (1e-13, 1e-14, 0.0, -1e-14, -1e-13):
        _, sensed = _sensed(stance, z_fold + offset)
        sols = forward_displacement(ROBOT, sensed, stance[1]).solutions
        n = sum(s.multiplicity for s in sols)
        assert n in (far[-1.0], far[1.0])
        doubles += sum(s.multiplicity == 2 for s in sols)
        assert all(s.near_singular for s in sols if s.multiplicity == 2)
    assert doubles >= 1


def test_fold_multiplicity_counts_each_root_once():
    """The rule on hand-made candidates: a conjugate pair's two best starts on one kept row count 2, a
    row reached only by a non-best start (two solutions sharing θ1) takes one of them back."""
    theta = np.zeros((64, 3))
    theta[4:8] = [0.5, 0.1, 0.2]                      # root 1: its best start (row 4)
    theta[8:12] = [0.5, 0.1, 0.2]                     # root 2 (its conjugate): best start row 8
    theta[13] = [0.5, 1.1, 0.2]                       # root 3: a second solution sharing θ1, non-best start
    cand = np.zeros(64, bool)
    cand[[4, 8]] = True
    best = np.zeros(64, bool)
    best[[4, 8, 12]] = True
    kept = np.zeros(64, bool)
    kept[4] = True
    score = np.zeros(64)
    assert degree16.fold_multiplicity(cand, kept, best, theta, score)[4] == 2
    cand[13] = kept[13] = True
    m = degree16.fold_multiplicity(cand, kept, best, theta, score)
    assert (m[4], m[13], m.sum()) == (1, 1, 2)
