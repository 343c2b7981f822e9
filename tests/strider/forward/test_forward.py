"""Forward displacement: every sensing class over leg relabellings recovers the true pose (numeric
multi-start and the 3-3-3 closed form), verified on the Pinocchio tripod constraints."""

import numpy as np
import pytest

from stridyn.errors import DegenerateGeometryError, SensingError, StridynError, UnknownOptionError
from stridyn.strider import PAPER_FEET, PAPER_POSE, Strider, forward_displacement, inverse_displacement
from stridyn.strider.model.paper_data import TABLE6_PRINTED, TABLE6_STABLE, TABLE6_UNSENSED
from stridyn.strider.forward.sensing import sensed_from_angles
from stridyn.strider.model.tripod import Tripod
from strider.strider_poses import BOUNDS, PATTERNS, random_stance, relabel


@pytest.fixture(scope="module")
def robot():
    return Strider()


@pytest.fixture(scope="module")
def stances(robot):
    rng = np.random.default_rng(30)
    return [random_stance(robot, rng) for _ in range(2)]


@pytest.mark.parametrize("shift", [0, 1, 2])
@pytest.mark.parametrize("name", list(PATTERNS))
def test_numeric_finds_true_pose_in_every_class(robot, stances, name, shift):
    unsensed = relabel(PATTERNS[name], shift)
    for pose, feet, angles in stances:
        res = forward_displacement(robot, sensed_from_angles(angles, unsensed), feet, method="numeric")
        assert res.case == name.split()[0]
        assert res.subcase == (name.split()[1] if " " in name and "knees" not in name else None)
        sols = res.solutions
        assert 1 <= len(sols) <= BOUNDS[name]
        assert min(s.pose.distance(pose) for s in sols) < 1e-9            # nothing lost
        tri = Tripod(robot, feet)
        for s in sols:
            assert s.residual <= 1e-10
            assert tri.residual(robot.q_from(s.pose, s.angles)) <= 1e-10  # independent re-check
            assert np.all(s.angles > -np.pi) and np.all(s.angles <= np.pi)
            for (leg, j), val in sensed_from_angles(angles, unsensed).items():
                assert abs(s.angles[leg - 1, j - 2] - val) < 1e-12         # sensed joints untouched
        for i in range(len(sols)):
            for k in range(i):
                assert sols[i].pose.distance(sols[k].pose) > 1e-6          # no duplicates


def test_closed_form_333_equals_truth(robot, stances):
    for pose, feet, angles in stances:
        res = forward_displacement(robot, sensed_from_angles(angles, ()), feet, method="3-3-3")
        assert res.n_total == 1 and len(res.solutions) == 1
        s = res.solutions[0]
        assert s.pose.distance(pose) < 1e-12 and s.residual < 1e-12 and s.stable


def test_paper_222_has_six_real_solutions_like_table6(robot):
    """Numeric 2-2-2 on the paper's data: six real solutions (§4.2); each printed row is one of them
    up to the printed rounding, after the two corrections recorded in the errata (row 1 Θ32 sign, row 2
    Θ32 wrapped into (-180, 180])."""
    angles = inverse_displacement(robot, PAPER_POSE, PAPER_FEET)
    res = forward_displacement(robot, sensed_from_angles(angles, TABLE6_UNSENSED), PAPER_FEET, method="numeric")
    assert len(res.solutions) == 6
    found = np.array([[np.degrees(s.angles[leg - 1, j - 2]) for leg, j in TABLE6_UNSENSED] for s in res.solutions])
    matched = []
    for row in TABLE6_PRINTED:
        fixed = row.copy()
        fixed[1] = (fixed[1] + 180) % 360 - 180
        err = np.abs(found - fixed).max(axis=1)
        err_flip = np.abs(found - fixed * [1, -1, 1]).max(axis=1)
        matched.append(int(np.argmin(np.minimum(err, err_flip))))
        assert min(err.min(), err_flip.min()) < 1.5e-3
    assert sorted(matched) == list(range(6))
    stable = {i + 1 for i, k in enumerate(matched) if res.solutions[k].stable}
    assert stable == set(TABLE6_STABLE)


def test_deterministic(robot, stances):
    pose, feet, angles = stances[0]
    s = sensed_from_angles(angles, PATTERNS["2-2-2"])
    a = forward_displacement(robot, s, feet, method="numeric")
    b = forward_displacement(robot, dict(reversed(list(s.items()))), feet, method="numeric")
    assert len(a.solutions) == len(b.solutions)
    for x, y in zip(a.solutions, b.solutions):
        np.testing.assert_array_equal(x.angles, y.angles)


def test_stability_reasons_name_failed_criteria(robot):
    angles = inverse_displacement(robot, PAPER_POSE, PAPER_FEET)
    res = forward_displacement(robot, sensed_from_angles(angles, TABLE6_UNSENSED), PAPER_FEET, method="numeric")
    for s in res.solutions:
        assert s.stable == (not s.reasons)
        assert (s.margins["body_height"] <= 0) == any("below the ground" in r for r in s.reasons)
        assert (s.margins["com_margin"] <= 0) == any("centre of mass" in r for r in s.reasons)


@pytest.mark.parametrize("sensed, fragment", [
    ({(1, 2): 0.0, (1, 3): 0.0, (1, 4): 0.0, (2, 2): 0.0, (2, 3): 0.0}, "5"),
    ({(1, 2): 0.0, (1, 3): 0.0, (1, 4): 0.0, (2, 2): 0.0, (2, 3): 0.0, (2, 4): 0.0}, "leg 3"),
    ({(1, 2): 0.0, (1, 3): 0.0, (1, 4): 0.0, (2, 2): 0.0, (2, 3): 0.0, (3, 1): 0.0}, "(3, 1)"),
])
def test_invalid_sensing(robot, sensed, fragment):
    with pytest.raises(SensingError, match=fragment.replace("(", r"\(").replace(")", r"\)")):
        forward_displacement(robot, sensed, PAPER_FEET)


@pytest.mark.parametrize("feet", [np.zeros((3, 3)), [[0, 0, 0], [1, 0, 0], [2, 0, 0]], [[0, 0, 0], [0, 0, 0], [1, 1, 0]]])
def test_degenerate_footholds(robot, feet):
    angles = inverse_displacement(robot, PAPER_POSE, PAPER_FEET)
    with pytest.raises(StridynError) as info:
        forward_displacement(robot, sensed_from_angles(angles, ()), feet)
    assert isinstance(info.value, DegenerateGeometryError)


def test_method_checks(robot):
    angles = inverse_displacement(robot, PAPER_POSE, PAPER_FEET)
    with pytest.raises(UnknownOptionError, match="magic"):
        forward_displacement(robot, sensed_from_angles(angles, ()), PAPER_FEET, method="magic")
    with pytest.raises(SensingError, match="3-3-2"):
        forward_displacement(robot, sensed_from_angles(angles, ((3, 4),)), PAPER_FEET, method="3-3-3")


def test_near_double_root_pair_is_resolved(robot):
    """A 2-2-2 stance with two real solutions 0.04 deg apart (sigma_min 1.6e-4, next to a fold where
    they merge): both are found, besides the two ordinary ones."""
    rng = np.random.default_rng(21)
    for _ in range(6):
        pose, feet, angles = random_stance(robot, rng)
    res = forward_displacement(robot, sensed_from_angles(angles, relabel(PATTERNS["2-2-2"], 2)), feet,
                               method="numeric")
    assert len(res.solutions) == 4
    assert min(s.pose.distance(pose) for s in res.solutions) < 1e-9
    close = sorted(res.solutions, key=lambda s: s.min_singular_value)[:2]
    assert all(s.min_singular_value < 1e-3 and s.near_singular for s in close)
    assert sum(s.near_singular for s in res.solutions) == 2
    assert 1e-5 < np.abs(close[0].angles - close[1].angles).max() < 1e-2
    assert all(s.residual < 1e-10 for s in res.solutions)


@pytest.mark.parametrize("name", ["3-3-3", "3-3-2", "3-2-2", "3-3-1 torus"])
def test_noisy_redundant_sensing_gives_least_squares_pose(robot, name):
    """Redundant sensing with 1e-4 rad sensor noise has no exact solution: without the least-squares
    refinement (``least_squares=False``) and with a residual tolerance the numeric method returns the
    foot-metric least-squares pose, near the true one; at the strict tolerance none, with the reason."""
    rng = np.random.default_rng(40)
    pose, feet, angles = random_stance(robot, rng)
    sensed = sensed_from_angles(angles + rng.normal(0, 1e-4, (3, 3)), PATTERNS[name])
    strict = forward_displacement(robot, sensed, feet, method="numeric", least_squares=False)
    assert strict.solutions == [] and strict.reason.startswith("the sensed angles are inconsistent by")
    res = forward_displacement(robot, sensed, feet, method="numeric", residual_tol=2e-3, least_squares=False)
    assert 1 <= len(res.solutions) <= BOUNDS[name]
    assert min(s.pose.distance(pose) for s in res.solutions) < 2e-3
    assert all(1e-7 < s.residual <= 2e-3 for s in res.solutions)


def test_overridden_lengths_flow_through(robot):
    """A robot built with other xacro lengths: inverse and forward use the same geometry as its
    Pinocchio model (the tripod residual of every solution is computed on that model)."""
    other = Strider(L2=0.12, L3=0.6, L4=1.2, theta1=0.1)
    pose, feet, angles = random_stance(other, np.random.default_rng(50))
    assert np.abs(other.feet_world(other.q_from(pose, angles)) - feet).max() < 1e-12
    res = forward_displacement(other, sensed_from_angles(angles, PATTERNS["2-2-2"]), feet, method="numeric")
    assert min(s.pose.distance(pose) for s in res.solutions) < 1e-9
    assert all(s.residual < 1e-10 for s in res.solutions)
    # the default robot's kinematics do not fit this stance
    assert np.abs(robot.feet_world(robot.q_from(pose, angles)) - feet).max() > 1e-2


@pytest.mark.parametrize("name", ["3-3-1 sphere", "3-3-1 plane", "3-2-1 plane"])
def test_joint_space_twins_kept_and_least_folded_first(robot, stances, name):
    """With two intersecting (sphere) or parallel (plane) unsensed joints in one leg, each pose is
    reached by two angle sets: one is the solution (the smaller sum of |angles|), the other its twin;
    both put the feet on the footholds in Pinocchio."""
    pose, feet, angles = stances[1]
    res = forward_displacement(robot, sensed_from_angles(angles, PATTERNS[name]), feet, method="numeric")
    tri = Tripod(robot, feet)
    for s in res.solutions:
        assert len(s.twins) == 1
        t = s.twins[0]
        assert np.abs(t - s.angles).max() > 1e-3
        assert np.abs(s.angles).sum() <= np.abs(t).sum()
        assert tri.residual(robot.q_from(s.pose, t)) < 1e-10


def test_finalize_batch_equals_finalize_per_stance(robot):
    """The batched pipeline gives, stance by stance, what finalize gives (same solutions, same order)."""
    from stridyn.strider import classify, finalize, finalize_batch
    from stridyn.strider.forward.numeric import find_roots

    rng = np.random.default_rng(60)
    stances = [random_stance(robot, rng) for _ in range(3)]
    unsensed = PATTERNS["3-2-1 plane"]
    cands, owner, singles = [], [], []
    for i, (_, feet, angles) in enumerate(stances):
        pattern = classify(sensed_from_angles(angles, unsensed))
        roots = find_roots(robot, pattern, feet)
        cands.append(roots)
        owner += [i] * len(roots)
        singles.append(finalize(robot, pattern, feet, roots))
    batch = finalize_batch(robot, pattern, np.stack([s[1] for s in stances]), np.concatenate(cands), owner)
    assert [len(b) for b in batch] == [len(s) for s in singles]
    for b, s in zip(batch, singles):
        for x, y in zip(b, s):
            np.testing.assert_allclose(x.angles, y.angles, atol=1e-12)
            assert x.pose.distance(y.pose) < 1e-12 and len(x.twins) == len(y.twins)


@pytest.mark.parametrize("name", ["3-3-2", "3-2-2", "3-3-1 torus"])
def test_noisy_redundant_sensing_analytic_agrees_with_numeric(robot, name):
    """``residual_tol`` reaches the analytic solver too: with 1e-4 rad sensor noise on redundant
    sensing and the least-squares refinement off, neither method finds an exact pose at the strict default (1e-10 m); at 1e-3 m both return
    the same least-squares poses (same count, same angles, within 1e-9), each within 1e-3 m of the
    Pinocchio footholds, one within the noise of the true pose."""
    rng = np.random.default_rng(41)
    for _ in range(3):
        pose, feet, angles = random_stance(robot, rng)
        sensed = sensed_from_angles(angles + rng.normal(0, 1e-4, (3, 3)), PATTERNS[name])
        assert forward_displacement(robot, sensed, feet, method="analytic", least_squares=False).solutions == []
        ana = forward_displacement(robot, sensed, feet, method="analytic", residual_tol=1e-3,
                                   least_squares=False).solutions
        num = forward_displacement(robot, sensed, feet, method="numeric", residual_tol=1e-3,
                                   least_squares=False).solutions
        assert 1 <= len(ana) == len(num) <= BOUNDS[name]
        for a, n in zip(ana, num):
            assert a.pose.distance(n.pose) < 1e-9
            assert np.abs(np.angle(np.exp(1j * (a.angles - n.angles)))).max() < 1e-9
        tri = Tripod(robot, feet)
        for s in ana:
            assert 1e-7 < s.residual <= 1e-3
            assert abs(tri.residual(robot.q_from(s.pose, s.angles)) - s.residual) < 1e-12
        assert min(s.pose.distance(pose) for s in ana) < 2e-3
