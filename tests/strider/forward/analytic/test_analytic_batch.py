"""Batched analytic forward displacement against the per-pose path (Pinocchio-verified)."""

import numpy as np
import pytest

from stridyn.strider import Strider, forward_displacement, forward_displacement_batch
from stridyn.strider.workspace.singularity import min_singular_value
from stridyn.strider.model.tripod import Tripod
from strider.strider_poses import PATTERNS as ALL_PATTERNS, random_stance

PATTERNS = {"2-2-2": ((1, 2), (2, 3), (3, 4)), "3-2-1 torus": ((2, 4), (3, 2), (3, 4)), "3-3-2": ((1, 3),)}


@pytest.fixture(scope="module")
def robot():
    return Strider()


def _stances(robot, n, seed):
    rng = np.random.default_rng(seed)
    return [random_stance(robot, rng) for _ in range(n)]


def _batch_input(stances, uns):
    keep = [(l, j) for l in (1, 2, 3) for j in (2, 3, 4) if (l, j) not in uns]
    return {k: np.array([th[k[0] - 1, k[1] - 2] for _, _, th in stances]) for k in keep}


def _same(sols_a, sols_b):
    assert len(sols_a) == len(sols_b)
    for a in sols_a:
        assert min(a.pose.distance(b.pose) for b in sols_b) < 1e-8


@pytest.mark.parametrize("name", list(PATTERNS))
def test_batch_equals_per_pose(robot, name):
    uns = PATTERNS[name]
    stances = _stances(robot, 12, 5)
    feet = np.array([f for _, f, _ in stances])
    sensed = _batch_input(stances, uns)
    fast = forward_displacement_batch(robot, sensed, feet)
    slow = forward_displacement_batch(robot, sensed, feet, verify="pinocchio")
    assert len(fast) == len(slow) == 12
    for i, (pose, f, th) in enumerate(stances):
        ref = forward_displacement(robot, {k: v[i] for k, v in sensed.items()}, f, method="analytic")
        for res in (fast[i], slow[i]):
            assert res.case == ref.case and res.n_total == ref.n_total and res.method == "analytic"
            _same(res.solutions, ref.solutions)
            assert any(s.pose.distance(pose) < 1e-8 for s in res.solutions)
            assert all(s.residual <= 1e-10 for s in res.solutions)
        for s in fast[i].solutions:
            r = min(ref.solutions, key=lambda t: t.pose.distance(s.pose))
            assert s.stable == r.stable
            assert s.min_singular_value == pytest.approx(r.min_singular_value, rel=1e-6, abs=1e-9)


def test_shared_feet_and_the_constraint_jacobian_singular_value(robot):
    """(3, 3) footholds broadcast to every pose; the batched singular value equals the one from the
    Pinocchio tripod Jacobian restricted to the unknowns."""
    pose, feet, th = random_stance(robot, np.random.default_rng(8))
    sensed = {k: np.repeat(v, 3) for k, v in _batch_input([(pose, feet, th)], PATTERNS["2-2-2"]).items()}
    out = forward_displacement_batch(robot, sensed, feet)
    assert len(out) == 3 and all(len(o.solutions) == len(out[0].solutions) for o in out)
    tripod = Tripod(robot, feet)
    uns = [(1, 2), (2, 3), (3, 4)]
    unknown_v = list(range(6)) + [int(robot.idx_v[l - 1, j - 2]) for l, j in uns]
    for s in out[0].solutions:
        _, J = tripod.errors_and_jacobian(s.q)
        ref = np.linalg.svd(J[:, unknown_v], compute_uv=False).min()
        assert min_singular_value(robot, s.angles[None], uns)[0] == pytest.approx(ref, rel=1e-9)


def test_joints_and_angle_matrix_form(robot):
    """``(joints, angles (N, k))`` is the same call as the mapping form."""
    stances = _stances(robot, 4, 9)
    sensed = _batch_input(stances, PATTERNS["2-2-2"])
    joints = list(sensed)
    angles = np.stack([sensed[j] for j in joints], axis=1)
    a = forward_displacement_batch(robot, sensed, np.array([f for _, f, _ in stances]))
    b = forward_displacement_batch(robot, (joints, angles), np.array([f for _, f, _ in stances]))
    for ra, rb in zip(a, b):
        _same(ra.solutions, rb.solutions)


def _angle_gap(a, b):
    return float(np.abs(np.angle(np.exp(1j * (np.asarray(a) - np.asarray(b))))).max())


@pytest.mark.parametrize("verify", ["kinematic", "pinocchio"])
@pytest.mark.parametrize("name", list(ALL_PATTERNS))
def test_batch_gives_the_per_pose_solutions_in_every_class(robot, name, verify):
    """For every sensing class (3-3-1 / 3-2-1 included, whose legs with two unsensed joints have
    joint-space twins) the batch returns, pose by pose, exactly the solutions of
    ``forward_displacement(method="analytic")``: same count, same order, same angles, the same
    least-folded representative and the same twins, same stability."""
    uns = ALL_PATTERNS[name]
    stances = _stances(robot, 5, 70 + len(name))
    feet = np.array([f for _, f, _ in stances])
    sensed = _batch_input(stances, uns)
    out = forward_displacement_batch(robot, sensed, feet, verify=verify)
    n_twins = 0
    for i, (pose, f, th) in enumerate(stances):
        ref = forward_displacement(robot, {k: v[i] for k, v in sensed.items()}, f, method="analytic")
        got = out[i]
        assert (got.case, got.subcase, got.n_total) == (ref.case, ref.subcase, ref.n_total)
        assert len(got.solutions) == len(ref.solutions) >= 1
        assert any(s.pose.distance(pose) < 1e-8 for s in got.solutions)
        for s, r in zip(got.solutions, ref.solutions):
            assert s.pose.distance(r.pose) < 1e-8
            assert _angle_gap(s.angles, r.angles) < 1e-8
            assert s.stable == r.stable and s.residual <= 1e-10
            assert len(s.twins) == len(r.twins)
            for a, b in zip(s.twins, r.twins):
                assert _angle_gap(a, b) < 1e-8
            n_twins += len(s.twins)
    if name.endswith(("sphere", "plane")):
        assert n_twins > 0          # intersecting / parallel unsensed pairs have twins: the test sees them


def test_batch_noisy_redundant_sensing_with_a_residual_tolerance(robot):
    """Noisy 3-3-2 (1e-4 rad): ``residual_tol`` reaches the batch's analytic solve too. With Pinocchio
    verification the batch returns the per-pose least-squares poses exactly; the kinematic path (no
    Gauss-Newton on the tripod constraints) a Kabsch fit within the noise of them; nothing at the
    strict default."""
    rng = np.random.default_rng(3)
    stances = _stances(robot, 4, 3)
    uns = ALL_PATTERNS["3-3-2"]
    noisy = [(p, f, th + rng.normal(0, 1e-4, (3, 3))) for p, f, th in stances]
    sensed = _batch_input(noisy, uns)
    feet = np.array([f for _, f, _ in stances])
    assert all(r.solutions == [] for r in forward_displacement_batch(robot, sensed, feet))
    pin_out = forward_displacement_batch(robot, sensed, feet, verify="pinocchio", residual_tol=1e-3)
    kin_out = forward_displacement_batch(robot, sensed, feet, residual_tol=1e-3)
    for i, (pose, f, _) in enumerate(stances):
        ref = forward_displacement(robot, {k: v[i] for k, v in sensed.items()}, f, method="analytic",
                                   residual_tol=1e-3).solutions
        assert len(ref) == len(pin_out[i].solutions) == len(kin_out[i].solutions) >= 1
        for a, b, r in zip(pin_out[i].solutions, kin_out[i].solutions, ref):
            assert a.pose.distance(r.pose) < 1e-9 and abs(a.residual - r.residual) < 1e-12
            assert b.pose.distance(r.pose) < 1e-3 and b.residual <= 1e-3
        assert min(s.pose.distance(pose) for s in ref) < 2e-3


@pytest.mark.parametrize("verify", ["kinematic", "pinocchio"])
def test_a_long_batch_solved_in_chunks_equals_one_piece(robot, monkeypatch, verify):
    """Chunking bounds the memory (issue 21) and changes nothing: every array, every pose's solutions
    (q, twins, n_total, reason) equal the unchunked batch's, with chunks that do not divide N."""
    import importlib

    batch_mod = importlib.import_module(forward_displacement_batch.__module__)   # wherever the layout puts it

    stances = _stances(robot, 7, 21)
    feet = np.array([f for _, f, _ in stances])
    feet[3] *= 3.0                                      # one pose out of reach: an empty result with a reason
    sensed = _batch_input(stances, PATTERNS["2-2-2"])
    whole = forward_displacement_batch(robot, sensed, feet, verify=verify)
    monkeypatch.setattr(batch_mod, "CHUNK", 3)
    parts = forward_displacement_batch(robot, sensed, feet, verify=verify)
    assert len(parts) == len(whole) == 7 and np.array_equal(parts.offsets, whole.offsets)
    assert np.array_equal(parts.n_total, whole.n_total)
    for name in ("angles", "rotations", "translations", "residual", "min_singular_value", "stable", "com_margin"):
        assert np.array_equal(getattr(parts, name), getattr(whole, name)), name
    for a, b in zip(parts, whole):
        assert a.n_total == b.n_total and a.reason == b.reason and len(a.solutions) == len(b.solutions)
        for s, t in zip(a.solutions, b.solutions):
            assert np.array_equal(s.q, t.q) and np.array_equal(s.angles, t.angles) and s.margins == t.margins
            assert len(s.twins) == len(t.twins)
    assert whole[3].solutions == [] and "reach" in whole[3].reason
    # q is the Pinocchio configuration of the pose: its quaternion rebuilds the solution's rotation
    import pinocchio as pin
    s = whole[0].solutions[0]
    assert np.allclose(pin.Quaternion(s.q[3:7]).toRotationMatrix(), s.pose.rotation, atol=1e-12)


def test_an_empty_batch_is_an_empty_result_of_the_right_shape(robot):
    sensed = {k: np.zeros(0) for k in _batch_input(_stances(robot, 1, 3), PATTERNS["2-2-2"])}
    res = forward_displacement_batch(robot, sensed, np.eye(3))
    assert len(res) == 0 and res.angles.shape == (0, 3, 3) and res.offsets.tolist() == [0]
