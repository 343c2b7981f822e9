"""Eigenvalues of a small complex upper Hessenberg matrix (a companion matrix), compiled.

``np.linalg.eigvals`` of an 8×8 companion matrix costs ~20 µs in LAPACK's general driver (workspace
query, Hessenberg reduction of a matrix that is Hessenberg already, eigenvectors machinery); the 3-3-1
and 3-2-1 solves need two to four per pose. This is the textbook algorithm on the Hessenberg form
directly: exact power-of-two balancing (Parlett-Reinsch), then single-shift complex QR sweeps with
Givens rotations and Wilkinson shifts (exceptional shifts every tenth sweep), deflating from the bottom
as a subdiagonal entry falls below ulp × its diagonal neighbours (as LAPACK's ``zlahqr``). If a root
does not converge in 30 sweeps per eigenvalue, :func:`hessenberg_eigvals` falls back to
``np.linalg.eigvals`` (never seen on STriDER's polynomials; the tests check both paths agree).
"""

from __future__ import annotations

import numpy as np
from numba import njit

_JIT = dict(cache=True, nogil=True, error_model="numpy")
_ULP = np.finfo(np.float64).eps


@njit(**_JIT)
def _cabs1(z):
    return abs(z.real) + abs(z.imag)


@njit(**_JIT)
def balance(H):
    """Scale rows / columns of H (n, n) in place by powers of two (exact) until each row and column
    have comparable 1-norms off the diagonal; the eigenvalues do not change."""
    n = H.shape[0]
    done = False
    while not done:
        done = True
        for i in range(n):
            c, r = 0.0, 0.0
            for j in range(n):
                if j != i:
                    c += _cabs1(H[j, i])
                    r += _cabs1(H[i, j])
            if c == 0.0 or r == 0.0:
                continue
            g, f, s = r / 2.0, 1.0, c + r
            while c < g:
                f *= 2.0
                c *= 4.0
            g = r * 2.0
            while c > g:
                f /= 2.0
                c /= 4.0
            if (c + r) / f < 0.95 * s:
                done = False
                for j in range(n):
                    H[i, j] /= f
                    H[j, i] *= f


@njit(**_JIT)
def _wilkinson(a, b, c, d):
    """The eigenvalue of [[a, b], [c, d]] nearer d."""
    p = 0.5 * (a - d)
    disc = np.sqrt(p * p + b * c)
    den = p + disc if (np.conj(p) * disc).real >= 0 else p - disc
    return d - b * c / den if den != 0 else d


@njit(**_JIT)
def hessenberg_qr(H, out, max_sweeps):
    """Eigenvalues of upper Hessenberg H (n, n) (overwritten) into ``out`` (n,); False if an eigenvalue
    took more than ``max_sweeps`` QR sweeps (then ``out`` is incomplete)."""
    n = H.shape[0]
    ihi = n - 1
    its = 0
    while ihi >= 0:
        lo = ihi
        while lo > 0:
            if _cabs1(H[lo, lo - 1]) <= _ULP * (_cabs1(H[lo - 1, lo - 1]) + _cabs1(H[lo, lo])):
                H[lo, lo - 1] = 0.0
                break
            lo -= 1
        if lo == ihi:                                   # a 1×1 block: an eigenvalue
            out[ihi] = H[ihi, ihi]
            ihi -= 1
            its = 0
            continue
        its += 1
        if its > max_sweeps:
            return False
        if its % 10 == 0:                               # exceptional shift (as zlahqr)
            shift = H[ihi, ihi] + 0.75 * abs(H[ihi, ihi - 1].real)
        else:
            shift = _wilkinson(H[ihi - 1, ihi - 1], H[ihi - 1, ihi], H[ihi, ihi - 1], H[ihi, ihi])
        for k in range(lo, ihi):                        # chase the bulge down the active block
            if k == lo:
                x, y = H[lo, lo] - shift, H[lo + 1, lo]
            else:
                x, y = H[k, k - 1], H[k + 1, k - 1]
            norm = np.sqrt(abs(x) ** 2 + abs(y) ** 2)
            if norm == 0.0:
                continue
            if x == 0:
                c, s = 0.0, np.conj(y) / abs(y)
            else:
                ax = abs(x)
                c, s = ax / norm, (x / ax) * np.conj(y) / norm
            # G = [[c, s], [-conj(s), c]] zeroes y below x; H <- G H G^H on the active block
            for j in range(max(lo, k - 1), ihi + 1):
                a, b = H[k, j], H[k + 1, j]
                H[k, j] = c * a + s * b
                H[k + 1, j] = -np.conj(s) * a + c * b
            if k > lo:
                H[k + 1, k - 1] = 0.0
            for i in range(lo, min(k + 2, ihi) + 1):
                a, b = H[i, k], H[i, k + 1]
                H[i, k] = c * a + np.conj(s) * b
                H[i, k + 1] = -s * a + c * b
    return True


@njit(**_JIT)
def hessenberg_eigvals(H, max_sweeps=30):
    """Eigenvalues (n,) complex of the upper Hessenberg matrix H (n, n) (not modified); LAPACK's if one
    needs more than ``max_sweeps`` sweeps."""
    n = H.shape[0]
    work = H.copy()
    balance(work)
    out = np.empty(n, np.complex128)
    if hessenberg_qr(work, out, max_sweeps):
        return out
    return np.linalg.eigvals(H)


__all__ = ["hessenberg_eigvals", "hessenberg_qr", "balance"]
