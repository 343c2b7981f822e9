"""The compiled 2-2-2 kernels (analytic/degree16_jit.py) against the numpy reference (degree16.py):
the same real roots, counts and polynomial on random stances and fully random loop geometry."""

from __future__ import annotations

import numpy as np
import pytest

from stridyn.strider import Strider
from stridyn.strider.analytic import degree16, degree16_jit
from stridyn.strider.analytic.cases import base_angles, loop_matrices, two_two_two
from stridyn.strider.sensing import classify, sensed_from_angles
from strider_poses import random_stance


@pytest.fixture(scope="module")
def robot():
    return Strider()


def _loops(robot, n, seed):
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        _, feet, th = random_stance(robot, rng)
        if k % 2:
            th = rng.uniform(-np.pi, np.pi, (3, 3))       # any angles: loops far from feasible stances too
        out.append(loop_matrices(robot.geometry, th, (2, 3, 4), feet)[1])
    return out


def test_compiled_degree16_equals_the_reference(robot):
    """Same polynomial (to 1e-12), same number of roots, same distinct real roots (to 1e-8 rad)."""
    for G in _loops(robot, 60, 1300):
        ref = degree16.solve_loops(*G)
        jit = degree16_jit.solve_loops(*G)
        assert int(jit["n_roots"]) == int(ref["n_roots"])
        np.testing.assert_allclose(jit["coeffs"], ref["coeffs"], atol=1e-12)
        a = np.sort(ref["real_theta"][ref["real"]], axis=0)
        b = np.sort(jit["real_theta"][jit["real"]], axis=0)
        assert a.shape == b.shape
        np.testing.assert_allclose(b, a, atol=1e-8)


def test_compiled_batch_equals_per_pose_and_trims_a_root_at_infinity(robot):
    """The batched kernel gives each pose's own result; a polynomial whose leading coefficient vanishes
    (a root at z = inf) falls back to the reference's trimming (identical results)."""
    Gs = _loops(robot, 8, 1301)
    stacked = [np.stack([G[i] for G in Gs]) for i in range(3)]
    many = degree16_jit.solve_loops(*stacked)
    for k, G in enumerate(Gs):
        one = degree16_jit.solve_loops(*G)
        np.testing.assert_array_equal(many["real"][k], one["real"])
        np.testing.assert_allclose(many["real_theta"][k], one["real_theta"], atol=1e-14)
    # random loops include some whose polynomial loses its leading coefficient (a root at z = inf)
    trimmed = 0
    for G in _loops(robot, 200, 7):
        ref = degree16.solve_loops(*G)
        if int(ref["n_roots"]) == 16:
            continue
        trimmed += 1
        jit = degree16_jit.solve_loops(*G)
        assert int(jit["n_roots"]) == int(ref["n_roots"])
        np.testing.assert_array_equal(jit["real"], ref["real"])
        np.testing.assert_allclose(jit["real_theta"], ref["real_theta"], atol=1e-14)
    assert trimmed >= 1


def test_forward_2_2_2_compiled_and_reference_give_the_same_solutions(robot):
    rng = np.random.default_rng(1302)
    for _ in range(10):
        _, feet, th = random_stance(robot, rng)
        p = classify(sensed_from_angles(th, ((1, 2), (2, 3), (3, 4))))
        A = base_angles(p)
        a = two_two_two(robot.geometry, A, (2, 3, 4), feet, 1e-10, compiled=True)
        b = two_two_two(robot.geometry, A, (2, 3, 4), feet, 1e-10, compiled=False)
        x = np.sort(a["real_theta"][a["accept"]], axis=0)
        y = np.sort(b["real_theta"][b["accept"]], axis=0)
        assert x.shape == y.shape and x.shape[0] >= 1
        np.testing.assert_allclose(x, y, atol=1e-9)


def test_compiled_pair_newton_equals_the_reference():
    """trig_jit.newton_pair against trig._newton_pair (numpy): complex and real starts, with and
    without a move limit, on random bilinear pairs."""
    from stridyn.strider.analytic import trig

    rng = np.random.default_rng(1303)
    for _ in range(20):
        G1, G2 = rng.normal(size=(3, 3)), rng.normal(size=(3, 3))
        th = rng.uniform(-np.pi, np.pi, (16, 2)) + 1j * rng.normal(0, 0.2, (16, 2))
        for start, move in ((th, np.inf), (th.real, 0.3), (th.real, rng.uniform(0, 1, 16))):
            a = trig._newton_pair(G1, G2, start, 7, max_move=move, compiled=True)
            b = trig._newton_pair(G1, G2, start, 7, max_move=move, compiled=False)
            assert np.iscomplexobj(a) == np.iscomplexobj(b)
            np.testing.assert_allclose(a, b, atol=1e-9)
