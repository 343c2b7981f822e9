"""The compiled smallest singular value (forward/min_singular_value_jit.py) against LAPACK's SVD, on
random, near-singular, badly scaled and multiple-σ_min matrices."""

import numpy as np
import pytest

from stridyn.strider.forward.min_singular_value_jit import min_singular_values


def test_min_singular_values_match_lapack():
    rng = np.random.default_rng(8)
    for shape in ((9, 6), (9, 8), (9, 9), (6, 6)):
        A = rng.normal(size=(100,) + shape)
        got = min_singular_values(A, np.arange(shape[1]))
        ref = np.linalg.svd(A, compute_uv=False).min(axis=1)
        assert np.abs(got / ref - 1).max() < 1e-10
    # near-singular and singular: absolute error at the level of LAPACK's (eps times the largest)
    U, _ = np.linalg.qr(rng.normal(size=(9, 9)))
    V, _ = np.linalg.qr(rng.normal(size=(9, 9)))
    for smallest in (1e-4, 1e-9, 0.0):
        s = np.linspace(1.0, 2.0, 9)
        s[-1] = smallest
        A = (U * s) @ V.T
        assert abs(min_singular_values(A[None], np.arange(9))[0] - smallest) < 1e-14
    # a column subset, as the verification uses it (free flyer + unsensed joints of a 9 x 15 Jacobian)
    J = rng.normal(size=(10, 9, 15))
    cols = np.array([0, 1, 2, 3, 4, 5, 7, 11, 14])
    assert np.allclose(min_singular_values(J, cols), np.linalg.svd(J[:, :, cols], compute_uv=False)[:, -1],
                       rtol=1e-10, atol=0)


@pytest.mark.parametrize("exponent", [-200, -160, 160, 200])
def test_min_singular_values_of_badly_scaled_matrices(exponent):
    """Matrices times 10^±160 and 10^±200 (squares of their entries under- or overflow): σ_min is
    LAPACK's times the factor to 1e-10 relative, never NaN and never 0 (the review found all NaN at
    1e200 and relative error 1.0 at 1e-200)."""
    rng = np.random.default_rng(24)
    A = rng.normal(size=(20, 9, 9))
    got = min_singular_values(A * 10.0 ** exponent, np.arange(9)) / 10.0 ** exponent
    ref = np.linalg.svd(A, compute_uv=False).min(axis=1)
    assert np.all(np.isfinite(got))
    assert np.abs(got / ref - 1).max() < 1e-10


@pytest.mark.parametrize("multiplicity", [2, 5, 9])
def test_min_singular_values_multiple(multiplicity):
    """An m-fold smallest singular value (Newton alone stalled at 2.6e-11 relative for m = 9, at its
    iteration cap): converged to 1e-13 relative, as LAPACK's SVD."""
    rng = np.random.default_rng(25)
    U, _ = np.linalg.qr(rng.normal(size=(9, 9)))
    V, _ = np.linalg.qr(rng.normal(size=(9, 9)))
    s = np.linspace(2.0, 3.0, 9)
    s[9 - multiplicity:] = 0.5
    A = (U * s) @ V.T
    got = min_singular_values(A[None], np.arange(9))[0]
    ref = np.linalg.svd(A, compute_uv=False)[-1]
    assert abs(got - 0.5) <= 1e-13 and abs(ref - 0.5) <= 1e-13
