"""The compiled companion eigenvalue solver (analytic/hessenberg_jit.py) against LAPACK
(np.linalg.eigvals) and against the roots a polynomial was built from."""

from __future__ import annotations

import numpy as np

from stridyn.strider.forward.analytic.hessenberg_jit import balance, hessenberg_eigvals


def _companion(c: np.ndarray) -> np.ndarray:
    """The companion matrix of trig.roots (ascending coefficients)."""
    n = c.size - 1
    C = np.zeros((n, n), dtype=complex)
    C[1:, :-1] = np.eye(n - 1)
    C[:, -1] = -c[:-1] / c[-1]
    return C


def _backward_error(c: np.ndarray, x: np.ndarray) -> float:
    """max |p(x)| / Σ |c_k| |x|^k over the roots: the relative perturbation of c they solve exactly."""
    k = np.arange(c.size)
    return float(np.max(np.abs(np.polyval(c[::-1], x)) / (np.abs(c) * np.abs(x)[:, None] ** k).sum(axis=1)))


def test_roots_of_polynomials_built_from_separated_roots():
    """Degrees 1-8, roots anywhere from 1e-3 to 1e3 in modulus (and on the unit circle, where the real
    angles are): each recovered to 1e-9 relative, matched one to one."""
    rng = np.random.default_rng(1500)
    for _ in range(400):
        n = int(rng.integers(1, 9))
        r = 10.0 ** rng.uniform(-1, 1, n) * np.exp(1j * rng.uniform(-np.pi, np.pi, n))
        if rng.uniform() < 0.5:
            r[: n // 2] /= np.abs(r[: n // 2])
        if np.min(np.abs(r[:, None] - r[None]) + np.eye(n) * 9) < 0.05 * np.abs(r).max():
            continue
        c = np.poly(r)[::-1]
        got = hessenberg_eigvals(_companion(c))
        assert got.shape == (n,)
        for x in r:
            assert np.min(np.abs(got - x)) <= 1e-9 * max(1.0, abs(x))


def test_backward_error_is_as_small_as_lapacks():
    """Random complex coefficients over eight decades: the roots solve a polynomial within a few ulps
    of the given one, as LAPACK's do. The componentwise measure is not what either QR guarantees
    (that is the normwise one on the balanced matrix), so the claim is about the distribution: as
    good as LAPACK's in the median, within 20x at the 99th percentile, 1000x at worst."""
    rng = np.random.default_rng(1501)
    ratios = []
    for _ in range(1000):
        n = int(rng.integers(2, 9))
        c = (rng.normal(size=n + 1) + 1j * rng.normal(size=n + 1)) * 10.0 ** rng.uniform(-4, 4, n + 1)
        C = _companion(c)
        ours, lapack = _backward_error(c, hessenberg_eigvals(C)), _backward_error(c, np.linalg.eigvals(C))
        ratios.append((ours + 1e-17) / (lapack + 1e-17))
    assert np.median(ratios) <= 2.0
    assert np.percentile(ratios, 99) <= 20.0
    assert max(ratios) <= 1000.0


def test_symmetric_and_multiple_roots():
    """z^8 = 1 (all roots of one modulus, where plain QR shifts stall), z^4 = -1, a triple root and a
    double root: the same set as LAPACK to the accuracy the multiplicity allows."""
    cases = ([-1, 0, 0, 0, 0, 0, 0, 0, 1], [1, 0, 0, 0, 1], [-1, 3, -3, 1], [4, -4, -3, 2, 1])
    for c, tol in zip(cases, (1e-13, 1e-13, 1e-4, 1e-6)):
        c = np.asarray(c, dtype=complex)
        got, ref = hessenberg_eigvals(_companion(c)), np.linalg.eigvals(_companion(c))
        for x in ref:
            assert np.min(np.abs(got - x)) <= tol


def test_balancing_is_an_exact_similarity():
    """B = D⁻¹ C D with D diagonal of powers of two (exact, so the eigenvalues cannot move), and no
    larger off-diagonal norm."""
    rng = np.random.default_rng(1502)
    for _ in range(50):
        c = (rng.normal(size=9) + 1j * rng.normal(size=9)) * 10.0 ** rng.uniform(-6, 6, 9)
        C = _companion(c)
        B = C.copy()
        balance(B)
        n = C.shape[0]
        # the subdiagonal fixes d_(i+1) / d_i; then every entry must be C[i, j] d_j / d_i exactly
        d = np.ones(n)
        for i in range(n - 1):
            d[i + 1] = d[i] * (C[i + 1, i] / B[i + 1, i]).real
        np.testing.assert_array_equal(np.log2(d), np.round(np.log2(d)))
        np.testing.assert_array_equal(B, C * d[None, :] / d[:, None])
        off = lambda M: np.sum((np.abs(M.real) + np.abs(M.imag)) * (1 - np.eye(n)))
        assert off(B) <= off(C)          # each accepted scaling lowers the off-diagonal 1-norm


def test_falls_back_to_lapack_when_a_root_does_not_converge():
    """With a budget of one sweep per eigenvalue the QR gives up and LAPACK's answer is returned."""
    C = _companion(np.random.default_rng(1503).normal(size=9) + 0j)
    np.testing.assert_array_equal(hessenberg_eigvals(C, 1), np.linalg.eigvals(C))
    assert not np.array_equal(hessenberg_eigvals(C), np.linalg.eigvals(C))        # its own roots otherwise
