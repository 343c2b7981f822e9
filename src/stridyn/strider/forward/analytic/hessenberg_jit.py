"""Eigenvalues of a small complex upper Hessenberg matrix (a companion matrix), compiled.

``np.linalg.eigvals`` of an 8×8 companion matrix costs ~20 µs in LAPACK's general driver (workspace
query, Hessenberg reduction of a matrix that is Hessenberg already, eigenvectors machinery); the 3-3-1
and 3-2-1 solves need two to four per pose. This is the textbook algorithm on the Hessenberg form
directly: exact power-of-two balancing (Parlett-Reinsch), then single-shift complex QR sweeps with
Givens rotations and Wilkinson shifts (exceptional shifts every tenth sweep), deflating from the bottom
as a subdiagonal entry falls below ulp × its diagonal neighbours (as LAPACK's ``zlahqr``). If a root
does not converge in 30 sweeps per eigenvalue, :func:`hessenberg_eigvals` falls back to
``np.linalg.eigvals`` (never seen on STriDER's polynomials; the tests check both paths agree).

:func:`real_hessenberg_eigvals` is the real counterpart for the 2-2-2 degree-16 polynomial (real
coefficients in tan): Francis double-shift QR (EISPACK's ``hqr``), so complex pairs cost no complex
arithmetic. Both use the same exact :func:`balance`.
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
    """Scale rows / columns of H (n, n), real or complex, in place by powers of two (exact; as LAPACK's
    gebal 'S') until each row and column have comparable 1-norms off the diagonal; the eigenvalues do
    not change (companion matrices need it)."""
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


@njit(**_JIT)
def real_hessenberg_eigvals(a):
    """Eigenvalues of a real upper Hessenberg matrix (destroyed) by Francis double-shift QR with
    exceptional shifts at iterations 10 and 20 (the classic ``hqr``: EISPACK, Numerical Recipes §11.6;
    eigenvalues only, like LAPACK's dlahqr without the Schur form).

    Returns:
        ``(eigenvalues (n,) complex, converged)``; not converged after 30 iterations on one eigenvalue
        (never seen on companion matrices) lets the caller fall back to the reference.
    """
    n = a.shape[0]
    wr = np.zeros(n)
    wi = np.zeros(n)
    anorm = 0.0
    for i in range(n):
        for j in range(max(i - 1, 0), n):
            anorm += abs(a[i, j])
    nn = n - 1
    t = 0.0
    x = y = z = w = p = q = r = 0.0
    while nn >= 0:
        its = 0
        while True:
            # l: top of the active block (a negligible subdiagonal entry splits the matrix)
            l = 0
            for ll in range(nn, 0, -1):
                s = abs(a[ll - 1, ll - 1]) + abs(a[ll, ll])
                if s == 0.0:
                    s = anorm
                if abs(a[ll, ll - 1]) + s == s:
                    a[ll, ll - 1] = 0.0
                    l = ll
                    break
            x = a[nn, nn]
            if l == nn:                                    # one real root
                wr[nn] = x + t
                wi[nn] = 0.0
                nn -= 1
                break
            y = a[nn - 1, nn - 1]
            w = a[nn, nn - 1] * a[nn - 1, nn]
            if l == nn - 1:                                # a 2×2 block: two real roots or a complex pair
                p = 0.5 * (y - x)
                q = p * p + w
                z = np.sqrt(abs(q))
                x += t
                if q >= 0.0:
                    z = p + (z if p >= 0.0 else -z)
                    wr[nn - 1] = wr[nn] = x + z
                    if z != 0.0:
                        wr[nn] = x - w / z
                    wi[nn - 1] = wi[nn] = 0.0
                else:
                    wr[nn - 1] = wr[nn] = x + p
                    wi[nn - 1] = -z
                    wi[nn] = z
                nn -= 2
                break
            if its == 30:
                out = np.zeros(n, np.complex128)
                return out, False
            if its == 10 or its == 20:                     # exceptional shift
                t += x
                for i in range(nn + 1):
                    a[i, i] -= x
                s = abs(a[nn, nn - 1]) + abs(a[nn - 1, nn - 2])
                x = y = 0.75 * s
                w = -0.4375 * s * s
            its += 1
            # look for two consecutive small subdiagonal elements
            m = nn - 2
            while m >= l:
                z = a[m, m]
                r = x - z
                s = y - z
                p = (r * s - w) / a[m + 1, m] + a[m, m + 1]
                q = a[m + 1, m + 1] - z - r - s
                r = a[m + 2, m + 1]
                s = abs(p) + abs(q) + abs(r)
                p /= s
                q /= s
                r /= s
                if m == l:
                    break
                u = abs(a[m, m - 1]) * (abs(q) + abs(r))
                v = abs(p) * (abs(a[m - 1, m - 1]) + abs(z) + abs(a[m + 1, m + 1]))
                if u + v == v:
                    break
                m -= 1
            for i in range(m + 2, nn + 1):
                a[i, i - 2] = 0.0
                if i != m + 2:
                    a[i, i - 3] = 0.0
            # the double QR step on rows l..nn and columns m..nn
            for k in range(m, nn):
                if k != m:
                    p = a[k, k - 1]
                    q = a[k + 1, k - 1]
                    r = 0.0
                    if k != nn - 1:
                        r = a[k + 2, k - 1]
                    x = abs(p) + abs(q) + abs(r)
                    if x != 0.0:
                        p /= x
                        q /= x
                        r /= x
                s = np.sqrt(p * p + q * q + r * r)
                if p < 0.0:
                    s = -s
                if s != 0.0:
                    if k == m:
                        if l != m:
                            a[k, k - 1] = -a[k, k - 1]
                    else:
                        a[k, k - 1] = -s * x
                    p += s
                    x = p / s
                    y = q / s
                    z = r / s
                    q /= p
                    r /= p
                    for j in range(k, nn + 1):
                        p = a[k, j] + q * a[k + 1, j]
                        if k != nn - 1:
                            p += r * a[k + 2, j]
                            a[k + 2, j] -= p * z
                        a[k + 1, j] -= p * y
                        a[k, j] -= p * x
                    mmin = nn if nn < k + 3 else k + 3
                    for i in range(l, mmin + 1):
                        p = x * a[i, k] + y * a[i, k + 1]
                        if k != nn - 1:
                            p += z * a[i, k + 2]
                            a[i, k + 2] -= p * r
                        a[i, k + 1] -= p * q
                        a[i, k] -= p
            if l >= nn - 1:
                break
    out = np.zeros(n, np.complex128)
    for i in range(n):
        out[i] = complex(wr[i], wi[i])
    return out, True


__all__ = ["hessenberg_eigvals", "hessenberg_qr", "real_hessenberg_eigvals", "balance"]
