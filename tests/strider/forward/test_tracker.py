"""PoseTracker: one forward-displacement branch followed across control cycles (references: the true
poses of the trajectory from inverse displacement, the full solution sets of forward_displacement,
the Pinocchio tripod residual)."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from stridyn.errors import InputError, SensingError, SolverError
from stridyn.strider import PoseTracker, Strider, forward_displacement, inverse_displacement
from stridyn.strider.forward.sensing import sensed_from_angles
from stridyn.strider.forward.tracker import TRACK_SINGULAR_TOL
from stridyn.studies.strider_tracker_demo import trajectory
from stridyn.strider.model.tripod import Tripod
from strider.strider_poses import PATTERNS, random_stance, relabel

GENERIC = ((1, 3), (2, 3), (3, 4))
#: On the seed-12 posture change this pattern's true branch runs into a singularity (sigma_min -> 0).
SINGULAR = ((1, 2), (2, 3), (3, 4))


@pytest.fixture(scope="module")
def robot():
    return Strider()


def _run(robot, feet, poses, uns, sigma, seed):
    rng = np.random.default_rng(seed)
    tracker = PoseTracker(robot, feet, uns, initial=poses[0])
    out = []
    for pose in poses:
        th = inverse_displacement(robot, pose, feet)
        sol = tracker.update(sensed_from_angles(th + rng.normal(0, sigma, (3, 3)), uns))
        err = pin.difference(robot.model, robot.q_from(pose, th), sol.q)[:6]
        out.append((sol, err, tracker.status, tracker.branch_lost))
    return tracker, out


def test_tracker_follows_a_smooth_trajectory_on_the_true_branch(robot):
    """A posture change with 0.01 deg of noise, well observed: every cycle tracked by Newton (one full
    solve, the start), each estimate on the Pinocchio tripod and within 5 sigma of the true pose."""
    feet, poses = trajectory(robot, 30, seed=5)
    sigma = math.radians(0.01)
    tracker, out = _run(robot, feet, poses, GENERIC, sigma, 1)
    tri = Tripod(robot, feet)
    assert tracker.full_solves == 1
    for k, (sol, err, status, lost) in enumerate(out):
        assert not lost and (k == 0 or status == "tracked")
        assert tri.residual(sol.q) <= 1e-10
        assert np.all(np.abs(err) <= 5 * np.sqrt(np.diag(sol.covariance(sigma))))


def test_tracker_through_a_near_singular_region_stays_on_the_true_branch_or_reports(robot):
    """The same kind of posture change where the true branch runs into a singularity: at every cycle the
    estimate is the true pose (within 5 sigma + 1e-6) unless the tracker has reported a branch loss."""
    feet, poses = trajectory(robot, 40, seed=12)
    sigma = math.radians(1e-4)
    tracker, out = _run(robot, feet, poses, SINGULAR, sigma, 2)
    assert min(sol.min_singular_value for sol, *_ in out) < TRACK_SINGULAR_TOL    # the region is reached
    reported = False
    for sol, err, status, lost in out:
        reported |= lost
        bound = 5 * np.sqrt(np.diag(sol.covariance(sigma))) + 1e-6
        assert reported or np.all(np.abs(err) <= bound), status


def test_tracker_says_so_when_its_branch_vanishes(robot):
    """Readings swept through a fold where two solutions merge and vanish (4 -> 2 real solutions):
    while the pair exists the tracker stays on its member; once it is gone the update reports the
    branch loss and continues on a real solution of the full set."""
    rng = np.random.default_rng(21)
    for _ in range(6):
        pose, feet, th = random_stance(robot, rng)
    uns = relabel(PATTERNS["2-2-2"], 2)
    base = sensed_from_angles(th, uns)
    key = next(iter(base))
    tracker = PoseTracker(robot, feet, uns, initial=pose)
    lost_at = None
    for k, d in enumerate(np.linspace(-1e-3, 1e-3, 21)):
        sensed = dict(base)
        sensed[key] += d
        sol = tracker.update(sensed)
        full = forward_displacement(robot, sensed, feet).solutions
        assert min(s.pose.distance(sol.pose) for s in full) < 1e-8          # always a real solution
        if tracker.branch_lost and lost_at is None:
            lost_at = k
            assert tracker.status.startswith("branch lost")
        if len(full) == 2 and lost_at is None:
            pytest.fail(f"pair gone at step {k} but no branch loss reported: {tracker.status}")
    assert lost_at is not None


def test_tracker_switches_pattern_when_a_sensor_goes_off(robot):
    """Readings lose one joint mid-way: the tracker says the pattern changed and stays on the pose."""
    feet, poses = trajectory(robot, 6, seed=5)
    tracker = PoseTracker(robot, feet, ((2, 3), (3, 4)), initial=poses[0])
    for k, pose in enumerate(poses):
        uns = ((2, 3), (3, 4)) if k < 3 else GENERIC
        sol = tracker.update(sensed_from_angles(inverse_displacement(robot, pose, feet), uns))
        assert sol.pose.distance(pose) < 1e-9
        if k == 3:
            assert tracker.status.startswith("sensing changed from 3-2-2 to 2-2-2")
    assert tracker.pattern.case == "2-2-2"


def test_tracker_rejects_bad_input_and_impossible_readings(robot):
    feet, poses = trajectory(robot, 2, seed=5)
    with pytest.raises(SensingError):
        PoseTracker(robot, feet, ((1, 2), (1, 3), (1, 4)))
    with pytest.raises(InputError, match="BodyPose"):
        PoseTracker(robot, feet, GENERIC, initial=np.eye(4))
    tracker = PoseTracker(robot, feet, GENERIC)
    far = feet.copy()
    far[2] += np.array([10.0, 0, 0])
    with pytest.raises(SolverError, match="out of reach"):
        PoseTracker(robot, far, GENERIC).update(
            sensed_from_angles(inverse_displacement(robot, poses[0], feet), GENERIC))
    th = inverse_displacement(robot, poses[0], feet)
    bad = sensed_from_angles(th, GENERIC)
    bad[(1, 2)] = float("nan")
    with pytest.raises(SensingError):
        tracker.update(bad)
