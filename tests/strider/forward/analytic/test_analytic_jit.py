"""The compiled 2-2-2 kernels (analytic/degree16_jit.py) against the numpy reference (degree16.py):
the same real roots, counts and polynomial on random stances and fully random loop geometry."""

from __future__ import annotations

import numpy as np
import pytest

from stridyn.strider import Strider
from stridyn.strider.forward.analytic import degree16, degree16_jit, hessenberg_jit
from stridyn.strider.forward.analytic.cases import base_angles, loop_matrices, two_two_two
from stridyn.strider.forward.sensing import classify, sensed_from_angles
from strider.strider_poses import random_stance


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
    from stridyn.strider.forward.analytic import trig

    rng = np.random.default_rng(1303)
    for _ in range(20):
        G1, G2 = rng.normal(size=(3, 3)), rng.normal(size=(3, 3))
        th = rng.uniform(-np.pi, np.pi, (16, 2)) + 1j * rng.normal(0, 0.2, (16, 2))
        for start, move in ((th, np.inf), (th.real, 0.3), (th.real, rng.uniform(0, 1, 16))):
            a = trig._newton_pair(G1, G2, start, 7, max_move=move, compiled=True)
            b = trig._newton_pair(G1, G2, start, 7, max_move=move, compiled=False)
            assert np.iscomplexobj(a) == np.iscomplexobj(b)
            np.testing.assert_allclose(a, b, atol=1e-9)


def test_compiled_loop_matrices_equal_the_numpy_reference(robot):
    """loops_jit (per-pose kernel) against cases.loop_matrices (loci.circles + loops.eq15_matrix),
    batched and single, for several unsensed joints; the radii are those of the circles."""
    from stridyn.strider.forward.analytic import loops_jit

    rng = np.random.default_rng(1304)
    A = rng.uniform(-np.pi, np.pi, (20, 3, 3))
    feet = rng.normal(0, 0.8, (20, 3, 3))
    for joints in ((2, 3, 4), (4, 4, 4), (3, 2, 2)):
        ref_c, ref_G = loop_matrices(robot.geometry, A, joints, feet)
        Q, U, V, G, radius = loops_jit.loop_matrices(robot.geometry, A, joints, feet)
        for k in range(3):
            np.testing.assert_allclose(G[:, k], ref_G[k], rtol=0, atol=1e-14 * np.abs(ref_G[k]).max())
            for got, ref in zip((Q[:, k], U[:, k], V[:, k]), ref_c[k]):
                np.testing.assert_allclose(got, ref, rtol=0, atol=1e-14)
            np.testing.assert_allclose(radius[:, k], np.linalg.norm(ref_c[k][1], axis=-1), rtol=1e-13)
        one = loops_jit.loop_matrices(robot.geometry, A[3], joints, feet[3])
        for a, b in zip((Q, U, V, G, radius), one):
            np.testing.assert_array_equal(b, a[3])


def test_compiled_hessenberg_qr_finds_the_lapack_eigenvalues():
    """The compiled Francis QR against numpy's eigvals (LAPACK) on companion matrices of random real
    polynomials, with double and clustered roots, and on random Hessenberg matrices."""
    rng = np.random.default_rng(1305)
    mats = []
    for _ in range(30):
        roots = rng.normal(size=8) + 1j * rng.normal(size=8)
        roots = np.concatenate([roots, roots.conj()])          # a real polynomial of degree 16
        mats.append(roots)
    mats.append(np.repeat([0.3, -1.2, 2.0 + 0.5j, 2.0 - 0.5j], 4))      # four quadruple roots
    mats.append(np.array([1.0, 1.0 + 1e-7] * 8))                         # a tight cluster
    for roots in mats:
        c = np.real(np.poly(roots))[::-1]                                # ascending
        M = np.zeros((16, 16))
        M[1:, :-1] = np.eye(15)
        M[:, -1] = -c[:16] / c[16]
        ref = np.linalg.eigvals(M)
        B = M.copy()
        hessenberg_jit.balance(B)
        got, converged = hessenberg_jit.real_hessenberg_eigvals(B)
        assert converged
        # every eigenvalue near a true root, about as near as LAPACK's (multiple roots are only
        # eps^(1/multiplicity) accurate), and every true root found
        def off(w, r):
            return np.abs(w[:, None] - r[None, :]).min(axis=1).max()
        assert off(got, roots) <= 10 * off(ref, roots) + 1e-10
        assert off(roots, got) <= 10 * off(roots, ref) + 1e-10
    for _ in range(20):
        H = np.triu(rng.normal(size=(16, 16)), -1)
        H[rng.integers(1, 16), :] *= 0.0 if rng.uniform() < 0.3 else 1.0     # sometimes a split
        ref = np.linalg.eigvals(H)
        got, converged = hessenberg_jit.real_hessenberg_eigvals(H.copy())
        assert converged
        np.testing.assert_allclose(np.sort_complex(got), np.sort_complex(ref), atol=1e-8)


def test_real_polynomial_in_tan_has_the_roots_in_z(robot):
    """The real polynomial in t = tan((θ1 - φ)/2) that the kernel roots: its roots mapped back to
    z1 = -pole (1 + i t)/(1 - i t) are the roots of the reference's degree-16 polynomial in z1."""
    for G in _loops(robot, 20, 1306):
        c, _ = degree16.univariate(*G)
        pole = np.exp(2j * np.pi * np.argmax(np.abs(np.polyval(c[::-1], degree16._W))) / degree16.N_EVAL)
        q = degree16_jit._real_polynomial_in_tan(c, pole, degree16_jit._TAN)
        t = np.roots(q[::-1])
        z = -pole * (1 + 1j * t) / (1 - 1j * t)
        ref, _ = degree16.companion_roots(c)
        near = ref[np.abs(np.abs(ref) - 1) < 0.5]                            # the roots that matter
        assert np.all(np.abs(near[:, None] - z[None, :]).min(axis=1) <= 1e-6)


@pytest.mark.parametrize("theta1", [np.pi, 0.0, -np.pi / 2, 2.5])
def test_compiled_2_2_2_finds_the_true_solution_anywhere_on_the_circle(robot, theta1):
    """Feet placed by forward kinematics at known angles (θ1 of leg 1 at ±π, 0, ... : t = tan(θ/2) of a
    fixed half-angle substitution would be infinite at π): the compiled solve accepts the true
    unsensed angles, and the same solutions as the reference."""
    from stridyn.strider.model import kinematics as kin

    rng = np.random.default_rng(1307)
    joints = (2, 3, 4)
    for _ in range(4):
        th = rng.uniform(-2.5, 2.5, (3, 3))
        th[0, joints[0] - 2] = theta1
        feet = kin.feet_in_body(robot.geometry, th)
        a = two_two_two(robot.geometry, th, joints, feet, 1e-10, compiled=True)
        b = two_two_two(robot.geometry, th, joints, feet, 1e-10, compiled=False)
        truth = np.array([th[leg, joints[leg] - 2] for leg in range(3)])
        got = a["real_theta"][a["accept"]]
        d = np.abs((got - truth + np.pi) % (2 * np.pi) - np.pi).max(axis=1)
        assert d.min() <= 1e-8
        ref = b["real_theta"][b["accept"]]
        assert got.shape == ref.shape
        # the same angle sets (mod 2π: a solution at θ = π may come out as -π)
        diff = np.abs((got[:, None, :] - ref[None, :, :] + np.pi) % (2 * np.pi) - np.pi).max(axis=-1)
        assert np.all(diff.min(axis=1) <= 1e-9) and np.all(diff.min(axis=0) <= 1e-9)


def test_compiled_degree16_follows_a_loose_real_tol(robot):
    """With real_tol above the 0.5 rad polishing bound, starts far off the real axis become real
    candidates: the kernel skips none of them (same real starts as the reference)."""
    for G in _loops(robot, 12, 1308):
        ref = degree16.solve_loops(*G, real_tol=0.7)
        jit = degree16_jit.solve_loops(*G, real_tol=0.7)
        a = np.sort(ref["real_theta"][ref["real"]], axis=0)
        b = np.sort(jit["real_theta"][jit["real"]], axis=0)
        assert a.shape == b.shape
        np.testing.assert_allclose(b, a, atol=1e-8)
