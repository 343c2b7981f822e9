"""Compiled smallest singular value of many small matrices, as accurate as LAPACK's SVD.

The verification's singularity measure is σ_min of each candidate's 9 x 9 constraint Jacobian; LAPACK's
per-matrix overhead is most of its cost at that size. This numba kernel (``cache=True``) scales each
matrix by a power of two, bidiagonalises it and runs Laguerre's iteration from below on the Golub-Kahan
matrix (see ``_min_singular_value``), falling back to LAPACK where that cannot converge.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from stridyn._jit import JIT as _JIT
_ULP = np.finfo(np.float64).eps


@njit(**_JIT)
def _bidiagonal(A, d, e):
    """Householder bidiagonalisation of A (r, c), r >= c, in place: diagonal d (c,) and
    superdiagonal e (c - 1,) of B = U^T A V (U, V orthogonal, not formed; same singular values)."""
    r, c = A.shape
    for k in range(c):
        # left reflector: zero A[k+1:, k]
        norm = 0.0
        for i in range(k, r):
            norm += A[i, k] * A[i, k]
        norm = math.sqrt(norm)
        if norm == 0.0:
            d[k] = 0.0
        else:
            alpha = -norm if A[k, k] >= 0 else norm
            v0 = A[k, k] - alpha
            # v = (v0, A[k+1:, k]); H = I - 2 v v^T / (v^T v)
            vv = v0 * v0
            for i in range(k + 1, r):
                vv += A[i, k] * A[i, k]
            for j in range(k + 1, c):
                s = v0 * A[k, j]
                for i in range(k + 1, r):
                    s += A[i, k] * A[i, j]
                s = 2.0 * s / vv
                A[k, j] -= s * v0
                for i in range(k + 1, r):
                    A[i, j] -= s * A[i, k]
            d[k] = alpha
        if k >= c - 1:
            continue
        # right reflector: zero A[k, k+2:]
        norm = 0.0
        for j in range(k + 1, c):
            norm += A[k, j] * A[k, j]
        norm = math.sqrt(norm)
        if norm == 0.0:
            e[k] = 0.0
            continue
        alpha = -norm if A[k, k + 1] >= 0 else norm
        v0 = A[k, k + 1] - alpha
        vv = v0 * v0
        for j in range(k + 2, c):
            vv += A[k, j] * A[k, j]
        for i in range(k + 1, r):
            s = v0 * A[i, k + 1]
            for j in range(k + 2, c):
                s += A[k, j] * A[i, j]
            s = 2.0 * s / vv
            A[i, k + 1] -= s * v0
            for j in range(k + 2, c):
                A[i, j] -= s * A[k, j]
        e[k] = alpha


@njit(**_JIT)
def _log_derivatives(b2, x):
    """(p'/p, (p'/p)') at x of p(x) = det(T - x I), T the zero-diagonal symmetric tridiagonal matrix
    with squared off-diagonals b2 (from its LDL^T pivots q_i: p'/p = sum q_i'/q_i)."""
    q, dq, d2q = -x, -1.0, 0.0
    acc, dacc = dq / q, -(dq / q) ** 2
    for i in range(b2.size):
        if q == 0.0:
            q = -1e-300
        q2 = q * q
        d2q = b2[i] * (d2q * q - 2.0 * dq * dq) / (q2 * q)
        dq = -1.0 + b2[i] * dq / q2
        q = -x - b2[i] / q
        if q == 0.0:
            q = -1e-300
        acc += dq / q
        dacc += (d2q * q - dq * dq) / (q * q)
    return acc, dacc


@njit(**_JIT)
def _min_singular_value(A, d, e, b2):
    """Smallest singular value of A (r, c), r >= c (A destroyed).

    A is first scaled by a power of two to a largest entry in [0.5, 1) (exact; squares of entries of
    1e±200 would over- or underflow). Bidiagonalise (B, same singular values), then Laguerre's
    iteration on q(y) = det(B^T B - y I) = prod(σ_i² - y) from below: starting at
    y = 1 / ||B^-1||_F² <= σ_min² (the harmonic mean bound), every step stays below σ_min² (all roots
    real) and converges to it, cubically for a simple σ_min and in one step for a c-fold one (Newton
    alone crawls at (m-1)/m per step on an m-fold σ_min). The sums sum 1/(σ_i² - y) and
    sum 1/(σ_i² - y)² come from the Golub-Kahan matrix (zero diagonal, off-diagonals d0, e0, d1, ...,
    eigenvalues ±σ_i), whose pivots keep the small singular values' relative accuracy. Stops when a
    step is below 4 ulp of y; LAPACK's SVD answers if that takes more than 100 steps or the scaled
    matrix is too close to singular for the squares (||B^-1||_F² overflows).
    """
    r, c = A.shape
    big = 0.0
    for i in range(r):
        for k in range(c):
            big = max(big, abs(A[i, k]))
    if big == 0.0:
        return 0.0
    if not np.isfinite(big):
        return np.nan
    s = math.ldexp(1.0, math.frexp(big)[1])
    for i in range(r):
        for k in range(c):
            A[i, k] /= s
    ref = A.copy()
    _bidiagonal(A, d, e)
    for k in range(c):
        if d[k] == 0.0:
            return 0.0                                       # B (and A) singular
    # ||B^-1||_F^2, B upper bidiagonal: column j of B^-1 by back-substitution
    frob = 0.0
    for j in range(c):
        x = 1.0 / d[j]
        frob += x * x
        for i in range(j - 1, -1, -1):
            x = -e[i] * x / d[i]
            frob += x * x
    if not (np.isfinite(frob) and frob > 0.0):
        return np.linalg.svd(ref)[1][-1] * s
    y = 1.0 / frob
    for k in range(c):
        b2[2 * k] = d[k] * d[k]
        if k < c - 1:
            b2[2 * k + 1] = e[k] * e[k]
    for _it in range(100):
        x = math.sqrt(y)
        f, fp = _log_derivatives(b2, x)                      # f = -2x S1, S1 = sum 1 / (σ_i² - y)
        if not f < 0.0:
            return x * s                                     # at σ_min to rounding
        s1 = -f / (2.0 * x)
        s2 = (f / x - fp) / (4.0 * x * x)                    # sum 1 / (σ_i² - y)²
        disc = (c - 1) * (c * s2 - s1 * s1)
        step = c / (s1 + math.sqrt(disc)) if disc > 0.0 else c / s1
        if not (step > 0.0 and np.isfinite(step)):
            step = 1.0 / s1                                  # Newton's step, below σ_min² as well
        y += step
        if step <= 4.0 * _ULP * y:
            return math.sqrt(y) * s
    return np.linalg.svd(ref)[1][-1] * s


@njit(**_JIT)
def min_singular_values(J, cols):
    """Smallest singular value [J's units] of ``J[m][:, cols]`` for each of the (M, r, n) matrices
    (``len(cols) <= r``): Householder bidiagonalisation and Newton on the Golub-Kahan matrix (see
    ``_min_singular_value``), as accurate as LAPACK's SVD (``tests/strider/forward/test_min_singular_value_jit.py``)
    at a fraction of its per-matrix overhead on 9 x 9 matrices."""
    M, r = J.shape[0], J.shape[1]
    c = cols.size
    out = np.empty(M)
    A = np.empty((r, c))
    d = np.empty(c)
    e = np.empty(max(c - 1, 1))
    b2 = np.empty(2 * c - 1)
    for m in range(M):
        for i in range(r):
            for k in range(c):
                A[i, k] = J[m, i, cols[k]]
        out[m] = _min_singular_value(A, d, e, b2)
    return out


__all__ = ["min_singular_values"]
