"""The building blocks of the analytic solver against the forward kinematics: foot loci (eqs 13-14),
the loop equation (eq 15, corrected vs printed), its tangent form (eq 16), the exponential form and
the degree-16 elimination."""

import numpy as np
import pytest

from stridyn.strider.model import kinematics as kin
from stridyn.strider.forward.analytic import degree16, loci, loops
from stridyn.strider.forward.analytic.trig import (
    T_EXP, basis, solve_bilinear_pair, stationary_angles, to_exp, to_tan, univariate_real_roots)

GEOM = kin.StriderGeometry()


def _random_pair(rng):
    th = rng.uniform(-np.pi, np.pi, (3, 3))
    i = int(rng.integers(3))
    j = (i + 1) % 3
    ji, jj = int(rng.integers(2, 5)), int(rng.integers(2, 5))
    return th, (i, ji), (j, jj)


def _foot(th, leg0, joint, value):
    A = th.copy()
    A[leg0, joint - 2] = value
    return kin.foot_in_body(GEOM, leg0 + 1, A[leg0])


def test_circle_is_the_foot_locus_with_the_joint_angle_as_parameter():
    """Eqs 13-14: foot = Q + U cos Θ + V sin Θ, |U| = |V|, U ⊥ V ⊥ axis, Q on the joint axis."""
    rng = np.random.default_rng(0)
    for _ in range(50):
        th, (i, ji), _ = _random_pair(rng)
        Q, U, V = loci.circle(GEOM, i + 1, th[i], ji)
        pts, dirs = kin.joint_axes_in_body(GEOM, i + 1, th[i])
        n, o = dirs[ji - 2], pts[ji - 2]
        assert np.linalg.norm(np.cross(Q - o, n)) < 1e-14
        assert abs(U @ U - V @ V) < 1e-14 and abs(U @ V) < 1e-14 and abs(U @ n) < 1e-14 and abs(V @ n) < 1e-14
        for t in rng.uniform(-np.pi, np.pi, 5):
            np.testing.assert_allclose(loci.circle_point(Q, U, V, t), _foot(th, i, ji, t), atol=1e-14)


def test_surface_coefficients_reproduce_the_foot_with_two_unsensed_joints():
    rng = np.random.default_rng(1)
    for joints in ((2, 3), (2, 4), (3, 4)):
        th = rng.uniform(-np.pi, np.pi, 3)
        F = loci.surface_coefficients(loci.surface_samples(GEOM, 2, th, joints))
        for ta, tb in rng.uniform(-np.pi, np.pi, (5, 2)):
            A = th.copy()
            A[joints[0] - 2], A[joints[1] - 2] = ta, tb
            P = np.einsum("p,q,pqx->x", basis(ta), basis(tb), F)
            np.testing.assert_allclose(P, kin.foot_in_body(GEOM, 2, A), atol=1e-14)
        X = rng.normal(size=3)
        G = loci.point_surface(X, loci.surface_samples(GEOM, 2, th, joints), 0.7)
        ta, tb = rng.uniform(-np.pi, np.pi, 2)
        A = th.copy()
        A[joints[0] - 2], A[joints[1] - 2] = ta, tb
        assert basis(ta) @ G @ basis(tb) == pytest.approx(np.sum((kin.foot_in_body(GEOM, 2, A) - X) ** 2) - 0.49,
                                                          abs=1e-13)


def test_eq15_corrected_is_the_squared_loop_and_the_printed_one_is_not():
    """Corrected eq 15 equals d² - |P_(i+1) - P_i|² from the forward kinematics; printed 15.4 and the
    printed sum (q5, q6 on θ_(i+1), no q7, q8) do not."""
    rng = np.random.default_rng(2)
    worst_pub = 0.0
    for _ in range(100):
        th, a, b = _random_pair(rng)
        ci, cj = loci.circle(GEOM, a[0] + 1, th[a[0]], a[1]), loci.circle(GEOM, b[0] + 1, th[b[0]], b[1])
        d = rng.uniform(0.5, 2.0)
        ta, tb = rng.uniform(-np.pi, np.pi, 2)
        exact = d * d - np.sum((_foot(th, b[0], b[1], tb) - _foot(th, a[0], a[1], ta)) ** 2)
        G = loops.eq15_matrix(loops.q_coefficients(*ci, *cj, d))
        assert basis(ta) @ G @ basis(tb) == pytest.approx(exact, abs=1e-13)
        Gp = loops.eq15_matrix(loops.q_coefficients(*ci, *cj, d, published=True), published=True)
        worst_pub = max(worst_pub, abs(basis(ta) @ Gp @ basis(tb) - exact))
    assert worst_pub > 0.1


def test_eq16_is_the_tangent_half_angle_form_of_eq15():
    """16.1-16.9 (printed) from the corrected q's equal (1+t_i²)(1+t_(i+1)²) × eq 15 at random t."""
    rng = np.random.default_rng(3)
    for _ in range(30):
        q = rng.normal(size=9)
        a = loops.eq16_published(q)
        np.testing.assert_allclose(a, to_tan(loops.eq15_matrix(q)), atol=1e-14)
        ti, tj = rng.normal(size=2)
        thi, thj = 2 * np.arctan(ti), 2 * np.arctan(tj)
        lhs = np.polynomial.polynomial.polyval2d(ti, tj, a)
        assert lhs == pytest.approx((1 + ti * ti) * (1 + tj * tj) * (basis(thi) @ loops.eq15_matrix(q) @ basis(thj)))


def test_exponential_form_matches_at_complex_angles():
    rng = np.random.default_rng(4)
    G = rng.normal(size=(3, 3))
    A = to_exp(G)
    for ta, tb in rng.normal(size=(5, 2)) + 1j * rng.normal(size=(5, 2)):
        za, zb = np.exp(1j * ta), np.exp(1j * tb)
        assert np.polynomial.polynomial.polyval2d(za, zb, A) == pytest.approx(za * zb * (basis(ta) @ G @ basis(tb)))
    g = rng.normal(size=3)
    z = np.exp(0.3j)
    assert np.polyval((g @ T_EXP)[::-1], z) == pytest.approx(z * (g @ basis(0.3)))


def test_univariate_roots_keep_a_near_tangent_pair_and_reject_a_miss():
    """g0 + g1 cos θ + g2 sin θ = 0 near tangency: two roots 2·sqrt(2ε) apart just inside, one at the
    tangent point exactly, none clearly outside."""
    g1, g2 = 0.7, -1.3
    rho, phi = np.hypot(g1, g2), np.arctan2(g2, g1)
    for eps in (1e-4, 1e-8, 1e-12):
        r = univariate_real_roots(np.array([-(1 - eps) * rho, g1, g2]))
        assert r.size == 2
        assert np.sort(np.abs(np.angle(np.exp(1j * (r - phi))))) == pytest.approx([np.sqrt(2 * eps)] * 2, rel=1e-3)
    r = univariate_real_roots(np.array([-rho, g1, g2]))
    assert r.size >= 1 and np.abs(np.angle(np.exp(1j * (r - phi)))).max() < 1e-7
    assert univariate_real_roots(np.array([-(1 + 1e-3) * rho, g1, g2])).size == 0
    # θ = 180° is z = -1: found like any other angle
    r = univariate_real_roots(np.array([1.0, 1.0, 0.0]))       # 1 + cos θ = 0, a double root at π
    assert r.size >= 1 and np.abs(np.abs(r) - np.pi).max() < 1e-7


def test_stationary_angles_find_a_common_zero_of_two_equations():
    rng = np.random.default_rng(5)
    for _ in range(20):
        t0 = rng.uniform(-np.pi, np.pi)
        gs = rng.normal(size=(2, 3))
        gs[:, 0] = -(gs[:, 1] * np.cos(t0) + gs[:, 2] * np.sin(t0))
        th = stationary_angles(gs)
        assert np.abs(np.angle(np.exp(1j * (th - t0)))).min() < 1e-9


def test_bilinear_pair_finds_all_four_solutions_of_each_3_3_1_locus():
    """Two distance equations in the two unsensed angles of one leg: exactly four finite complex
    solutions (sphere, torus, annulus), each closing both equations, the true one among the real."""
    rng = np.random.default_rng(6)
    for joints in ((2, 3), (2, 4), (3, 4)):
        for _ in range(30):
            th = rng.uniform(-np.pi, np.pi, (3, 3))
            P = kin.feet_in_body(GEOM, th)
            s = loci.surface_samples(GEOM, 3, th[2], joints)
            G1 = loci.point_surface(P[0], s, np.linalg.norm(P[2] - P[0]))
            G2 = loci.point_surface(P[1], s, np.linalg.norm(P[2] - P[1]))
            real, allc = solve_bilinear_pair(G1, G2)
            assert len(allc) == 4
            for G in (G1, G2):
                vals = np.einsum("kp,pq,kq->k", basis(allc[:, 0]), G, basis(allc[:, 1]))
                assert np.abs(vals).max() < 1e-8 * np.cosh(allc.imag).prod(-1).max() * np.abs(G).max()
            true = th[2][[j - 2 for j in joints]]
            assert np.abs(np.angle(np.exp(1j * (real - true)))).max(axis=1).min() < 1e-9


def test_degree16_polynomial_has_sixteen_roots_in_z_and_in_tan():
    """The determinant is a polynomial of degree exactly 16 (its FFT has nothing above z^16), and
    re-expressed in t = tan(θ1/2) its roots are the tangents of the solutions' half-angles."""
    rng = np.random.default_rng(7)
    th = rng.uniform(-1, 1, (3, 3))
    circles = [loci.circle(GEOM, leg, th[leg - 1], j) for leg, j in zip((1, 2, 3), (2, 3, 4))]
    feet = kin.feet_in_body(GEOM, th)
    Gs = []
    for i in range(3):
        j = (i + 1) % 3
        Gs.append(loops.eq15_matrix(loops.q_coefficients(*circles[i], *circles[j], np.linalg.norm(feet[j] - feet[i]))))
    c, alias = degree16.univariate(*Gs)
    assert alias < 1e-12 and abs(c[16]) > 1e-6
    out = degree16.solve_loops(*Gs, polish_complex=True)
    theta1 = out["theta"][out["finite"]][:, 0]
    assert theta1.size == 16
    t = np.tan(theta1 / 2)
    ct = degree16.coeffs_in_tan(c)
    vals = np.polynomial.polynomial.polyval(t, ct) / np.polynomial.polynomial.polyval(np.abs(t), np.abs(ct))
    assert np.abs(vals).max() < 1e-9
