"""Property tests of the compiled Hessenberg eigenvalue solvers (forward/analytic/hessenberg_jit.py)
against LAPACK (``np.linalg.eigvals``) on the matrices the issue-24 review broke them with: random,
graded (polynomial coefficients over 8 and 16 decades), clustered, defective (multiple roots, roots at
0) and badly scaled (entries around 1e±160 and 1e±200).

The measure is the one LAPACK guarantees: the backward error of the root set. For a companion matrix
that is the polynomial's componentwise backward error max_k |p(x_k)| / Σ_j |c_j| |x_k|^j (the relative
change of the coefficients the computed roots solve exactly); for a general matrix the distance to a
matrix with that eigenvalue, σ_min(A - λI) / ‖A‖. Ours may not exceed a small multiple of LAPACK's.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from stridyn.strider.forward.analytic.hessenberg_jit import (BACKWARD_TOL, backward_error, hessenberg_eigvals,
                                                             polynomial_roots, real_hessenberg_eigvals,
                                                             real_polynomial_roots, root_backward_error)

SEEDS = st.integers(0, 2**32 - 1)


def _companion(c: np.ndarray) -> np.ndarray:
    """Companion matrix of ascending coefficients c (degree n = c.size - 1), as trig.roots builds it."""
    n = c.size - 1
    C = np.zeros((n, n), dtype=c.dtype)
    C[1:, :-1] = np.eye(n - 1)
    C[:, -1] = -c[:-1] / c[-1]
    return C


def _poly_backward_error(c: np.ndarray, x: np.ndarray) -> float:
    """Componentwise backward error of the roots x of sum c_j z^j, evaluated without overflow (in 1/z
    beyond the unit circle)."""
    worst = 0.0
    n = c.size - 1
    for z in x:
        if abs(z) <= 1:
            num = abs(np.polyval(c[::-1], z))
            den = np.sum(np.abs(c) * abs(z) ** np.arange(n + 1))
        else:
            w = 1 / z
            num = abs(np.polyval(c, w))
            den = np.sum(np.abs(c[::-1]) * abs(w) ** np.arange(n + 1))
        worst = max(worst, num / den if den > 0 else (0.0 if num == 0 else np.inf))
    return float(worst)


def _matrix_backward_error(A: np.ndarray, w: np.ndarray) -> float:
    """max over λ of σ_min(A - λI) / ‖A‖_F (LAPACK's SVD)."""
    nrm = np.linalg.norm(A)
    return max(float(np.linalg.svd(A - x * np.eye(len(A)), compute_uv=False)[-1]) / nrm for x in w)


def _matched(got: np.ndarray, ref: np.ndarray) -> float:
    """Largest distance from a root of one set to the nearest of the other, both ways."""
    d = np.abs(got[:, None] - ref[None, :])
    return float(max(d.min(axis=0).max(), d.min(axis=1).max()))


def _graded(rng: np.random.Generator, n: int, decades: float, real: bool) -> np.ndarray:
    c = rng.normal(size=n + 1) * 10.0 ** rng.uniform(-decades / 2, decades / 2, n + 1)
    if not real:
        c = c + 1j * rng.normal(size=n + 1) * 10.0 ** rng.uniform(-decades / 2, decades / 2, n + 1)
    return c


def _both(C: np.ndarray):
    """(ours, LAPACK's) eigenvalues of C by the real solver when C is real, else the complex one."""
    ours = real_hessenberg_eigvals(C)[0] if np.isrealobj(C) else hessenberg_eigvals(C)
    return ours, np.linalg.eigvals(C)


@settings(max_examples=30, deadline=None)
@given(seed=SEEDS, decades=st.sampled_from([0.0, 8.0, 16.0]), real=st.booleans())
def test_graded_polynomials_have_lapacks_backward_error(seed, decades, real):
    """Degree 16 (2-2-2's) and 8 (3-3-1's) with coefficients over up to 16 decades: the roots'
    backward error within 100× LAPACK's (the review found 9.7e6× and a wrong set reported converged)."""
    rng = np.random.default_rng(seed)
    for n in (8, 16):
        c = _graded(rng, n, decades, real)
        ours, ref = _both(_companion(c))
        assert ours.shape == (n,)
        assert _poly_backward_error(c, ours) <= 100 * _poly_backward_error(c, ref) + 1e-15


@settings(max_examples=20, deadline=None)
@given(seed=SEEDS, exponent=st.sampled_from([-200, -160, 0, 160, 200]), real=st.booleans())
def test_badly_scaled_matrices_give_the_scaled_eigenvalues(seed, exponent, real):
    """A random Hessenberg matrix times 10^±160 or 10^±200: the eigenvalues are LAPACK's times the same
    factor (no overflow to inf/NaN, no underflow to 0), relative to the largest."""
    rng = np.random.default_rng(seed)
    A = np.triu(rng.normal(size=(12, 12)) + (0 if real else 1j * rng.normal(size=(12, 12))), -1)
    ref = np.linalg.eigvals(A)
    ours, _ = _both(A * 10.0 ** exponent)
    assert np.all(np.isfinite(ours))
    assert _matched(ours / 10.0 ** exponent, ref) <= 1e-9 * np.abs(ref).max()


@settings(max_examples=20, deadline=None)
@given(seed=SEEDS, real=st.booleans())
def test_random_hessenberg_matrices_have_lapacks_backward_error(seed, real):
    """Random dense Hessenberg matrices (not companions), some split by a zero subdiagonal entry."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 17))
    A = np.triu(rng.normal(size=(n, n)) + (0 if real else 1j * rng.normal(size=(n, n))), -1)
    if n > 2 and rng.uniform() < 0.5:
        k = int(rng.integers(1, n))
        A[k, k - 1] = 0.0
    ours, ref = _both(A)
    assert _matrix_backward_error(A, ours) <= 100 * _matrix_backward_error(A, ref) + 1e-14


@settings(max_examples=20, deadline=None)
@given(seed=SEEDS, mult=st.integers(2, 5), real=st.booleans())
def test_roots_at_zero_are_exact(seed, mult, real):
    """A polynomial with a root of multiplicity m at 0 (its m lowest coefficients exactly 0): the
    balancing's permutation isolates them, so m roots are exactly 0 (not ~eps^(1/m)) and the others are
    LAPACK's."""
    rng = np.random.default_rng(seed)
    c = _graded(rng, 10, 2.0, real)
    c[:mult] = 0.0
    ours, ref = _both(_companion(c))
    assert np.sum(ours == 0) == mult
    rest = ours[ours != 0]
    assert _matched(rest, np.roots(c[::-1][: c.size - mult])) <= 1e-8 * np.abs(rest).max()


@settings(max_examples=20, deadline=None)
@given(seed=SEEDS, real=st.booleans())
def test_clustered_and_multiple_roots_as_accurate_as_lapack(seed, real):
    """Tight clusters (1e-7 apart) and exact double/triple roots: every root found about as close as
    LAPACK finds it (multiple roots are only eps^(1/m) accurate for anyone), every true root matched."""
    rng = np.random.default_rng(seed)
    centres = rng.normal(size=3) + (0 if real else 1j * rng.normal(size=3))
    roots = np.concatenate([centres[0] + 1e-7 * np.arange(3), np.repeat(centres[1], 2), np.repeat(centres[2], 3)])
    if real:
        roots = np.real(roots)
    c = np.poly(roots)[::-1]
    ours, ref = _both(_companion(c.real if real else c.astype(complex)))
    assert _matched(ours, roots) <= 10 * _matched(ref, roots) + 1e-12


def test_a_defective_block_is_found():
    """A Jordan-like Hessenberg matrix (ones above an equal diagonal, a tiny subdiagonal): the
    eigenvalue's backward error is at LAPACK's level even though its forward error is eps^(1/n)."""
    n = 8
    A = np.eye(n) * 2.0 + np.eye(n, k=1)
    A[np.arange(1, n), np.arange(n - 1)] = 1e-12
    for M in (A, A.astype(complex)):
        ours, ref = _both(M)
        assert _matrix_backward_error(M, ours) <= 100 * _matrix_backward_error(M, ref) + 1e-14


def test_the_check_falls_back_to_lapack_on_a_wrong_root_set():
    """backward_error flags a root set with one root replaced (far above the bound), accepts LAPACK's."""
    rng = np.random.default_rng(2401)
    C = _companion(rng.normal(size=9) + 0j)
    w = np.linalg.eigvals(C)
    assert backward_error(C, w) <= BACKWARD_TOL
    bad = w.copy()
    bad[0] = bad[1]                    # a lost root and a doubled one
    assert backward_error(C, bad) > BACKWARD_TOL
    worse = w.copy()
    worse[3] += 1e-3
    assert backward_error(C, worse) > BACKWARD_TOL


def test_falls_back_to_lapack_when_the_budget_is_exhausted():
    """With one iteration per eigenvalue the real QR gives up; LAPACK's answer is returned and marked."""
    C = _companion(np.random.default_rng(2402).normal(size=17))
    got, ours = real_hessenberg_eigvals(C, 1)
    assert not ours
    np.testing.assert_allclose(np.sort_complex(got), np.sort_complex(np.linalg.eigvals(C.astype(complex))))


@settings(max_examples=30, deadline=None)
@given(seed=SEEDS, decades=st.sampled_from([0.0, 8.0, 16.0]), real=st.booleans())
def test_polynomial_roots_as_the_solvers_call_them(seed, decades, real):
    """polynomial_roots / real_polynomial_roots (the callers' entry points, checked per root): the roots'
    backward error is within 100x LAPACK's or within the check's bound (BACKWARD_TOL n ulp, else LAPACK
    would have answered), and zero roots are exact."""
    rng = np.random.default_rng(seed)
    for n in (8, 16):
        c = _graded(rng, n, decades, real)
        if rng.uniform() < 0.3:
            c[:2] = 0.0
        ours = real_polynomial_roots(c)[0] if real else polynomial_roots(c)
        ref = np.linalg.eigvals(_companion(c))
        assert ours.shape == (n,)
        bound = max(100 * _poly_backward_error(c, ref), BACKWARD_TOL * n * np.finfo(float).eps)
        assert _poly_backward_error(c, ours) <= bound + 1e-15
        if c[0] == 0:
            assert np.sum(ours == 0) >= 2


def test_root_check_flags_a_wrong_root_set():
    """root_backward_error: LAPACK's roots pass, a root moved by 1e-6 or a doubled root (one lost) fail;
    so polynomial_roots can never return them."""
    rng = np.random.default_rng(2403)
    c = rng.normal(size=17)
    w = np.linalg.eigvals(_companion(c))
    assert root_backward_error(c, w) <= BACKWARD_TOL
    moved = w.copy()
    moved[0] += 1e-6
    assert root_backward_error(c, moved) > BACKWARD_TOL
    doubled = w.copy()
    doubled[np.argmax(np.abs(w))] = w[np.argmin(np.abs(w))]
    assert root_backward_error(c, doubled) > BACKWARD_TOL
