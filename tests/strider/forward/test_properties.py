"""Property-based tests of STriDER forward displacement (numeric, any sensing pattern).

Each example draws a random feasible stance and a sensing pattern (class and leg relabelling):
inverse then forward recovers the pose; the solution set does not depend on the ground frame's
heading or on the labels of the legs; every solution closes the Pinocchio tripod constraints.
"""

import numpy as np
from hypothesis import example, given
from hypothesis import strategies as st

from stridyn.strider import BodyPose, Strider, forward_displacement
from scipy.spatial.transform import Rotation
from stridyn.strider.forward.sensing import sensed_from_angles
from stridyn.strider.model.tripod import Tripod
from strider.strider_poses import BOUNDS, PATTERNS, random_stance, relabel

ROBOT = Strider()
seeds = st.integers(0, 2**32 - 1)
patterns = st.sampled_from(sorted(PATTERNS))
shifts = st.sampled_from([0, 1, 2])


def _solve(sensed, feet):
    return forward_displacement(ROBOT, sensed, feet, method="numeric").solutions


def _same_sets(a, b, tol=1e-7):
    """Angle sets equal up to order: each solution of a has one of b within tol (and equal counts)."""
    if len(a) != len(b):
        return False
    return all(min(np.abs(np.angle(np.exp(1j * (x - y)))).max() for y in b) < tol for x in a)


@given(seeds, patterns, shifts)
def test_inverse_then_forward_recovers_pose_and_closes_the_tripod(seed, name, shift):
    pose, feet, angles = random_stance(ROBOT, np.random.default_rng(seed))
    sols = _solve(sensed_from_angles(angles, relabel(PATTERNS[name], shift)), feet)
    assert 1 <= len(sols) <= BOUNDS[name]
    assert min(s.pose.distance(pose) for s in sols) < 1e-9
    tri = Tripod(ROBOT, feet)
    for s in sols:
        q = ROBOT.q_from(s.pose, s.angles)
        assert s.residual <= 1e-10 and tri.residual(q) <= 1e-10


@given(seeds, patterns, st.floats(-np.pi, np.pi), st.floats(-1.0, 1.0), st.floats(-1.0, 1.0))
def test_invariant_under_ground_rotation_about_vertical(seed, name, psi, dx, dy):
    pose, feet, angles = random_stance(ROBOT, np.random.default_rng(seed))
    sensed = sensed_from_angles(angles, PATTERNS[name])
    Rz, t = Rotation.from_euler("z", psi).as_matrix(), np.array([dx, dy, 0.0])
    a = _solve(sensed, feet)
    b = _solve(sensed, feet @ Rz.T + t)
    assert _same_sets([s.angles for s in a], [s.angles for s in b])
    for s in a:   # each pose maps to the moved ground frame
        moved = BodyPose(Rz @ s.pose.rotation, Rz @ s.pose.translation + t)
        assert min(moved.distance(x.pose) for x in b) < 1e-7


@given(seeds, patterns, st.sampled_from([1, 2]))
@example(68913, "3-2-1 plane", 1)      # found by hypothesis: a joint-space twin was missed in one labelling
def test_invariant_under_cyclic_relabelling_of_legs(seed, name, shift):
    """The legs are identical and 120 deg apart: calling leg k leg k + shift (feet and sensed joints
    permuted with it) permutes the angle rows of every solution and turns the body frame by
    -120 deg x shift about z_B."""
    pose, feet, angles = random_stance(ROBOT, np.random.default_rng(seed))
    unsensed = PATTERNS[name]
    perm = [(k - shift) % 3 for k in range(3)]             # new row k holds old leg perm[k] + 1
    a = _solve(sensed_from_angles(angles, unsensed), feet)
    b = _solve(sensed_from_angles(angles[perm], relabel(unsensed, shift)), feet[perm])
    assert _same_sets([s.angles[perm] for s in a], [s.angles for s in b])
    turn = Rotation.from_euler("z", -2 * np.pi / 3 * shift).as_matrix()
    for s in a:
        moved = BodyPose(s.pose.rotation @ turn, s.pose.translation)
        assert min(moved.distance(x.pose) for x in b) < 1e-7
