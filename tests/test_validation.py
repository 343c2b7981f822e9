"""stridyn._validation: the one layer that checks types, units and sizes for every public function.

References: numpy's own conversions (what a float array is), the per-pose path for the batch path,
Pinocchio's rotation of the body for the upright verdict.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import stridyn
from stridyn import _validation as v
from stridyn.errors import InputError, SensingError


@pytest.mark.parametrize("bad", [np.array(["0.5", "1"]), np.array([True, False]), np.array([1 + 2j]),
                                 np.array([b"1"]), np.array([object()]), "0.5", True, None, [1.0, "2"]])
def test_only_real_numbers_are_arrays(bad):
    with pytest.raises(InputError):
        v.as_float_array(bad, "x")


@pytest.mark.parametrize("good", [[1, 2], np.arange(3, dtype=np.int16), np.float32(0.5), np.uint8(3), 2.5])
def test_integers_and_floats_convert_as_numpy_does(good):
    assert np.array_equal(v.as_float_array(good, "x"), np.asarray(good, dtype=float))


def test_angles_beyond_two_pi_are_refused_as_degrees_unless_multi_turn():
    assert v.as_angle(2 * math.pi, "a") == 2 * math.pi and v.as_angle(-6.0, "a") == -6.0
    with pytest.raises(InputError, match=r"a = 90.0 rad is beyond ±2π: degrees\? use np.radians"):
        v.as_angle(90.0, "a")
    with stridyn.multi_turn():
        assert v.as_angle(90.0, "a") == 90.0 and v.as_angles([1e3, -1e3], "a").tolist() == [1e3, -1e3]
        with stridyn.angle_bound(1.0):                                # nested: the innermost bound
            with pytest.raises(InputError, match=r"±1 rad"):
                v.as_angle(1.5, "a")
        assert v.as_angle(1.5, "a") == 1.5
    with pytest.raises(InputError, match="degrees"):                # restored after the block
        v.as_angle(90.0, "a")
    with pytest.raises(InputError, match="bound"):
        with stridyn.angle_bound(-1.0):
            pass


@pytest.mark.parametrize("value, fragment", [(True, "bool"), (2.0, "float 2.0"), ("3", "str"), (0, ">= 1"),
                                             (10**7, "above the cap of 1000")])
def test_counts_are_integers_within_their_cap(value, fragment):
    with pytest.raises(InputError) as info:
        v.as_count(value, "n", cap=1000)
    assert fragment in str(info.value)
    assert v.as_count(np.int64(7), "n", cap=1000) == 7


def test_joint_pairs_are_integers_never_truncated():
    assert v.as_joint_pairs([(1, 2), np.array([3, 4])], "u") == [(1, 2), (3, 4)]
    for bad in ([(1.7, 2.2)], [(1, True)], [(1, 2, 3)], ["12"], 5):
        with pytest.raises(SensingError):
            v.as_joint_pairs(bad, "u")


@pytest.mark.parametrize("value", [True, "10", 0, -1.0, float("inf"), None])
def test_timeouts_are_positive_numbers_of_seconds(value):
    with pytest.raises(InputError):
        v.as_seconds(value, "t")


def test_multi_turn_per_pose_and_batch_agree_on_a_huge_angle():
    """1e12 rad is refused by default on both paths; opted in, both give the same solutions."""
    from stridyn.strider import (PAPER_FEET, PAPER_POSE, Strider, forward_displacement, forward_displacement_batch,
                                 inverse_displacement, sensed_from_angles)

    robot = Strider()
    sensed = sensed_from_angles(inverse_displacement(robot, PAPER_POSE, PAPER_FEET), [(1, 2), (2, 2), (3, 2)])
    turned = {k: val + 2 * math.pi * 1e3 for k, val in sensed.items()}      # a thousand whole turns
    with pytest.raises(SensingError):
        forward_displacement(robot, turned, PAPER_FEET)
    with pytest.raises(InputError):
        forward_displacement_batch(robot, {k: np.array([x]) for k, x in turned.items()}, PAPER_FEET)
    with stridyn.multi_turn():
        one = forward_displacement(robot, turned, PAPER_FEET)
        many = forward_displacement_batch(robot, {k: np.array([x]) for k, x in turned.items()}, PAPER_FEET)
    ref = forward_displacement(robot, sensed, PAPER_FEET)
    assert len(one.solutions) == len(many[0].solutions) == len(ref.solutions) > 0
    for s in ref.solutions:
        assert min(s.pose.distance(t.pose) for t in one.solutions) < 1e-6
        assert min(s.pose.distance(t.pose) for t in many[0].solutions) < 1e-6


def test_empty_batches_give_empty_results_of_the_right_shape_everywhere():
    """One rule (the module docstring): N = 0 in, N = 0 out, the trailing shape kept."""
    from stridyn import wright
    from stridyn.strider import PAPER_FEET, Strider, feet_in_body, inverse_displacement_all, pose_map

    P = wright.LegParameters.example()
    robot = Strider()
    assert wright.eom(P, np.zeros((0, 4)), np.zeros((0, 4))).H.shape == (0, 4, 4)
    assert wright.foot_position(P, np.zeros((0, 4))).shape == (0, 3)
    assert inverse_displacement_all(robot, (np.zeros((0, 3, 3)), np.zeros((0, 3))), PAPER_FEET).angles.shape == (0, 3, 3)
    assert feet_in_body(robot.geometry, np.zeros((0, 3, 3))).shape == (0, 3, 3)
    empty = pose_map(robot, PAPER_FEET, [])
    assert empty.reachable.shape == (0,) and empty.angles.shape == (0, 3, 3) and empty.n_real.shape == (0,)
