"""Eigenvalues of a small upper Hessenberg matrix (a companion matrix), compiled, as robust as LAPACK.

``np.linalg.eigvals`` of an 8×8 companion matrix costs ~20 µs in LAPACK's general driver (workspace
query, Hessenberg reduction of a matrix that is Hessenberg already, eigenvectors machinery); the 3-3-1
and 3-2-1 solves need two to four per pose, the 2-2-2 one of 16×16. This module runs LAPACK's own
eigenvalue-only algorithm on the Hessenberg form directly, in the same steps as ``xGEEV``:

1. an exact power-of-two scaling of the whole matrix, so entries of 1e±200 neither overflow nor
   underflow in what follows (``dgeev``'s scaling, always on);
2. balancing (``dgebal`` 'B'): rows or columns with no off-diagonal entry give their diagonal as an
   exact eigenvalue and leave the matrix (the permutation; a polynomial's roots at 0 come out exactly
   0), then power-of-two row/column scaling of what remains (an exact similarity);
3. QR iterations with LAPACK's deflation test (a subdiagonal entry is negligible against its
   neighbours, Ahues & Tisseur, LAWN 122), exceptional shifts every ten iterations without a
   deflation, and norms taken without under/overflow (``hypot``): ``zlahqr``'s single-shift complex QR
   (:func:`hessenberg_eigvals`) and ``dlahqr``'s Francis double-shift real QR with ``dlanv2``'s 2×2
   blocks (:func:`real_hessenberg_eigvals`, so complex pairs of a real matrix cost no complex
   arithmetic);
4. a backward-error check of the result. For a polynomial's roots (:func:`polynomial_roots`,
   :func:`real_polynomial_roots`, what the solvers call) the componentwise one of each root,
   |p(x)| / sum |c_j| |x|^j, and the roots' sum against the coefficients (:func:`root_backward_error`,
   O(n²)); for a general Hessenberg matrix (:func:`hessenberg_eigvals`, :func:`real_hessenberg_eigvals`)
   on the balanced matrix B, each λ must make B - λI singular to working accuracy (inverse iteration)
   and the eigenvalues must sum to tr B, their squares to tr B² (:func:`backward_error`, O(n³)). When
   QR does not converge or the check exceeds :data:`BACKWARD_TOL`, LAPACK (``np.linalg.eigvals``)
   answers instead, so no input gives a silently wrong root set.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from stridyn._jit import JIT as _JIT
_ULP = np.finfo(np.float64).eps                  # dlamch('P')
_SAFMIN = np.finfo(np.float64).tiny              # dlamch('S')
_RFG_MIN = _SAFMIN / (_ULP / 2)                  # xlarfg's rescaling threshold, dlamch('S') / dlamch('E')
_SFMIN1 = _SAFMIN / _ULP                         # dgebal's limits on the scaling factors
_SFMAX1 = 1.0 / _SFMIN1
_SFMIN2 = _SFMIN1 * 2.0
_SFMAX2 = 1.0 / _SFMIN2
_DAT1, _DAT2 = 0.75, -0.4375                     # xlahqr's exceptional-shift constants
_KEXSH = 10                                      # iterations without a deflation before an exceptional shift
BACKWARD_TOL = 1e3
"""Largest accepted backward error of a computed root set, in units of n · ulp (relative to the
coefficients for a polynomial, to ‖B‖_F of the balanced matrix otherwise); LAPACK's results sit at
0.01-10 on random, graded and clustered input."""


@njit(**_JIT)
def _cabs1(z):
    return abs(z.real) + abs(z.imag)


@njit(**_JIT)
def _dlapy3(x, y, z):
    w = max(abs(x), abs(y), abs(z))
    if w == 0.0:
        return abs(x) + abs(y) + abs(z)
    return w * math.sqrt((x / w) ** 2 + (y / w) ** 2 + (z / w) ** 2)


@njit(**_JIT)
def _scaled_norm(H, i, row):
    """2-norm of row (or column) i of H, scaled so that no square under- or overflows; and its largest
    modulus."""
    n = H.shape[0]
    big = 0.0
    for j in range(n):
        big = max(big, abs(H[i, j]) if row else abs(H[j, i]))
    if big == 0.0:
        return 0.0, 0.0
    s = 0.0
    for j in range(n):
        s += (abs(H[i, j] if row else H[j, i]) / big) ** 2
    return big * math.sqrt(s), big


@njit(**_JIT)
def balance(H):
    """Scale rows / columns of H (n, n), real or complex, in place by powers of two until each row and
    column have comparable 2-norms (LAPACK's gebal 'S', with its guards against scaling factors that
    would under- or overflow); exact, so the eigenvalues do not move (companion matrices need it)."""
    n = H.shape[0]
    scale = np.ones(n)
    noconv = True
    while noconv:
        noconv = False
        for i in range(n):
            c, ca = _scaled_norm(H, i, False)
            r, ra = _scaled_norm(H, i, True)
            if c == 0.0 or r == 0.0:
                continue
            g, f, s = r / 2.0, 1.0, c + r
            while c < g and max(f, c, ca) < _SFMAX2 and min(r, g, ra) > _SFMIN2:
                f *= 2.0
                c *= 2.0
                ca *= 2.0
                r /= 2.0
                g /= 2.0
                ra /= 2.0
            g = c / 2.0
            while g >= r and max(r, ra) < _SFMAX2 and min(f, c, g, ca) > _SFMIN2:
                f /= 2.0
                c /= 2.0
                g /= 2.0
                ca /= 2.0
                r *= 2.0
                ra *= 2.0
            if c + r >= 0.95 * s:
                continue
            if f < 1.0 and scale[i] < 1.0 and f * scale[i] <= _SFMIN1:
                continue
            if f > 1.0 and scale[i] > 1.0 and scale[i] >= _SFMAX1 / f:
                continue
            scale[i] *= f
            noconv = True
            for j in range(n):
                H[i, j] /= f
                H[j, i] *= f


@njit(**_JIT)
def _isolate(H, out):
    """The permutation step of balancing on a Hessenberg H (n, n): a row or a column whose off-diagonal
    entries (among the rows and columns still active) are all zero holds the eigenvalue on its diagonal
    exactly; write those into ``out`` and return (their count, the indices left). Deleting row and column
    i of a Hessenberg matrix leaves a Hessenberg matrix, so no reduction is needed afterwards."""
    n = H.shape[0]
    active = np.ones(n, np.bool_)
    k = 0
    changed = True
    while changed:
        changed = False
        for i in range(n):
            if not active[i]:
                continue
            row_zero, col_zero = True, True
            for j in range(n):
                if j != i and active[j]:
                    if H[i, j] != 0:
                        row_zero = False
                    if H[j, i] != 0:
                        col_zero = False
            if row_zero or col_zero:
                out[k] = H[i, i]
                k += 1
                active[i] = False
                changed = True
    return k, np.nonzero(active)[0]


@njit(**_JIT)
def _prepare(H, out):
    """Steps 1-2 on a copy of H: (isolated eigenvalue count k in out[:k], already scaled back; the balanced
    active block B; the power-of-two factor s with eigenvalues of B times s being those of H)."""
    n = H.shape[0]
    big = 0.0
    for i in range(n):
        for j in range(n):
            big = max(big, abs(H[i, j]))
    s = 1.0
    if big > 0.0 and np.isfinite(big):
        s = math.ldexp(1.0, math.frexp(big)[1])         # exact: max |entry| of H / s in [0.5, 1)
    W = H / s
    k, idx = _isolate(W, out)
    for j in range(k):
        out[j] *= s
    m = idx.size
    B = np.empty((m, m), H.dtype)
    for a in range(m):
        for b in range(m):
            B[a, b] = W[idx[a], idx[b]]
    balance(B)
    return k, B, s


@njit(**_JIT)
def _clear_below_subdiagonal(H):
    """Zero what lies below the subdiagonal of a Hessenberg H (xlahqr's "clear out the trash")."""
    n = H.shape[0]
    for j in range(n - 3):
        H[j + 2, j] = 0.0
        H[j + 3, j] = 0.0
    if n >= 3:
        H[n - 1, n - 3] = 0.0


@njit(**_JIT)
def _split_point(H, l, i, smlnum):
    """The top of the active block l..i of H (real, or complex with a real subdiagonal): the largest
    k > l whose subdiagonal entry H[k, k-1] is negligible, by xlahqr's test (below smlnum, or below ulp
    times its diagonal neighbours and then Ahues & Tisseur's criterion on the 2×2 block around it);
    l if none."""
    n = H.shape[0]
    k = i
    while k > l:
        if _cabs1(H[k, k - 1]) <= smlnum:
            return k
        tst = _cabs1(H[k - 1, k - 1]) + _cabs1(H[k, k])
        if tst == 0.0:
            if k - 2 >= 0:
                tst += abs(H[k - 1, k - 2].real)
            if k + 1 <= n - 1:
                tst += abs(H[k + 1, k].real)
        if abs(H[k, k - 1].real) <= _ULP * tst:
            ab = max(_cabs1(H[k, k - 1]), _cabs1(H[k - 1, k]))
            ba = min(_cabs1(H[k, k - 1]), _cabs1(H[k - 1, k]))
            aa = max(_cabs1(H[k, k]), _cabs1(H[k - 1, k - 1] - H[k, k]))
            bb = min(_cabs1(H[k, k]), _cabs1(H[k - 1, k - 1] - H[k, k]))
            s = aa + ab
            if ba * (ab / s) <= max(smlnum, _ULP * (bb * (aa / s))):
                return k
        k -= 1
    return l


@njit(**_JIT)
def _zlarfg2(alpha, x):
    """LAPACK's zlarfg for a 2-vector (alpha, x): (beta, v, tau) with (I - tau [1 v]^H... ) mapping it to
    (beta, 0), beta real; rescaled when beta is tiny so nothing underflows."""
    xnorm = abs(x)
    alphr, alphi = alpha.real, alpha.imag
    if xnorm == 0.0 and alphi == 0.0:
        return alpha, x, 0j
    beta = -math.copysign(_dlapy3(alphr, alphi, xnorm), alphr)
    knt = 0
    if abs(beta) < _RFG_MIN:
        rs = 1.0 / _RFG_MIN
        while True:
            knt += 1
            x *= rs
            beta *= rs
            alphi *= rs
            alphr *= rs
            if abs(beta) >= _RFG_MIN or knt >= 20:
                break
        xnorm = abs(x)
        alpha = complex(alphr, alphi)
        beta = -math.copysign(_dlapy3(alphr, alphi, xnorm), alphr)
    tau = complex((beta - alphr) / beta, -alphi / beta)
    x = x * (1.0 / (alpha - beta))
    for _ in range(knt):
        beta *= _RFG_MIN
    return complex(beta, 0.0), x, tau


@njit(**_JIT)
def hessenberg_qr(H, out, max_sweeps):
    """Eigenvalues of the complex upper Hessenberg H (n, n) (overwritten) into ``out`` (n,) by zlahqr's
    single-shift QR (eigenvalues only); False if one took more than ``max_sweeps`` iterations (then
    ``out`` is incomplete)."""
    n = H.shape[0]
    if n == 0:
        return True
    _clear_below_subdiagonal(H)
    for i in range(1, n):                           # real subdiagonal (a diagonal unitary similarity)
        if H[i, i - 1].imag != 0.0:
            sc = H[i, i - 1] / _cabs1(H[i, i - 1])
            sc = np.conj(sc) / abs(sc)
            H[i, i - 1] = abs(H[i, i - 1])
            for j in range(i, n):
                H[i, j] *= sc
            for j in range(0, min(n - 1, i + 1) + 1):
                H[j, i] *= np.conj(sc)
    smlnum = _SAFMIN * (n / _ULP)
    i = n - 1
    while i >= 0:
        l = 0
        done = False
        kdefl = 0
        for _its in range(max_sweeps + 1):
            l = _split_point(H, l, i, smlnum)
            if l > 0:
                H[l, l - 1] = 0.0
            if l >= i:
                done = True
                break
            kdefl += 1
            i1, i2 = l, i
            if kdefl % (2 * _KEXSH) == 0:           # exceptional shifts
                t = _DAT1 * abs(H[l + 1, l].real) + H[l, l]
            elif kdefl % _KEXSH == 0:
                t = _DAT1 * abs(H[i, i - 1].real) + H[i, i]
            else:                                   # Wilkinson's shift, scaled
                t = H[i, i]
                u = np.sqrt(H[i - 1, i]) * np.sqrt(H[i, i - 1])
                s = _cabs1(u)
                if s != 0.0:
                    x = 0.5 * (H[i - 1, i - 1] - t)
                    sx = _cabs1(x)
                    s = max(s, sx)
                    y = s * np.sqrt((x / s) ** 2 + (u / s) ** 2)
                    if sx > 0.0 and (x / sx).real * y.real + (x / sx).imag * y.imag < 0.0:
                        y = -y
                    t = t - u * (u / (x + y))
            m = i - 1                               # look for two consecutive small subdiagonals
            while True:
                h11, h22 = H[m, m], H[m + 1, m + 1]
                h11s = h11 - t
                h21 = H[m + 1, m].real
                s = _cabs1(h11s) + abs(h21)
                h11s /= s
                h21 /= s
                v0, v1 = h11s, complex(h21, 0.0)
                if m == l:
                    break
                if abs(H[m, m - 1].real) * abs(h21) <= _ULP * (_cabs1(h11s) * (_cabs1(h11) + _cabs1(h22))):
                    break
                m -= 1
            for k in range(m, i):                   # the single-shift QR step, bulge chased down
                if k > m:
                    v0, v1 = H[k, k - 1], H[k + 1, k - 1]
                beta, v2, t1 = _zlarfg2(v0, v1)
                if k > m:
                    H[k, k - 1] = beta
                    H[k + 1, k - 1] = 0.0
                t2 = t1 * v2
                for j in range(k, i2 + 1):
                    sm = np.conj(t1) * H[k, j] + np.conj(t2) * H[k + 1, j]
                    H[k, j] -= sm
                    H[k + 1, j] -= sm * v2
                for j in range(i1, min(k + 2, i) + 1):
                    sm = t1 * H[j, k] + t2 * H[j, k + 1]
                    H[j, k] -= sm
                    H[j, k + 1] -= sm * np.conj(v2)
                if k == m and m > l:                # keep H[m, m-1] real
                    temp = 1.0 - t1
                    temp /= abs(temp)
                    H[m + 1, m] *= np.conj(temp)
                    if m + 2 <= i:
                        H[m + 2, m + 1] *= temp
                    for j in range(m, i + 1):
                        if j != m + 1:
                            for jj in range(j + 1, i2 + 1):
                                H[j, jj] *= temp
                            for jj in range(i1, j):
                                H[jj, j] *= np.conj(temp)
            temp = H[i, i - 1]
            if temp.imag != 0.0:
                rtemp = abs(temp)
                H[i, i - 1] = rtemp
                temp /= rtemp
                for jj in range(i + 1, i2 + 1):
                    H[i, jj] *= np.conj(temp)
                for jj in range(i1, i):
                    H[jj, i] *= temp
        if not done:
            return False
        out[i] = H[i, i]
        i = l - 1
    return True


@njit(**_JIT)
def _dlarfg(nr, alpha, x1, x2):
    """LAPACK's dlarfg for (alpha, x1[, x2]) (nr = 2 or 3): (beta, v1, v2, tau), rescaled when beta is
    tiny."""
    xnorm = abs(x1) if nr == 2 else math.hypot(x1, x2)
    if xnorm == 0.0:
        return alpha, x1, x2, 0.0
    beta = -math.copysign(math.hypot(alpha, xnorm), alpha)
    knt = 0
    if abs(beta) < _RFG_MIN:
        rs = 1.0 / _RFG_MIN
        while True:
            knt += 1
            x1 *= rs
            x2 *= rs
            beta *= rs
            alpha *= rs
            if abs(beta) >= _RFG_MIN or knt >= 20:
                break
        xnorm = abs(x1) if nr == 2 else math.hypot(x1, x2)
        beta = -math.copysign(math.hypot(alpha, xnorm), alpha)
    tau = (beta - alpha) / beta
    scal = 1.0 / (alpha - beta)
    x1 *= scal
    x2 *= scal
    for _ in range(knt):
        beta *= _RFG_MIN
    return beta, x1, x2, tau


@njit(**_JIT)
def _dlanv2(a, b, c, d):
    """Eigenvalues (rt1r, rt1i, rt2r, rt2i) of the real 2×2 block [[a, b], [c, d]] through its standard
    Schur form (LAPACK's dlanv2): accurate for nearly equal and for complex pairs."""
    if c == 0.0:
        pass
    elif b == 0.0:
        a, d = d, a
        b, c = -c, 0.0
    elif a - d == 0.0 and math.copysign(1.0, b) != math.copysign(1.0, c):
        pass
    else:
        temp = a - d
        p = 0.5 * temp
        bcmax = max(abs(b), abs(c))
        bcmis = min(abs(b), abs(c)) * math.copysign(1.0, b) * math.copysign(1.0, c)
        scale = max(abs(p), bcmax)
        z = (p / scale) * p + (bcmax / scale) * bcmis
        if z >= 4.0 * _ULP:                         # real eigenvalues
            z = p + math.copysign(math.sqrt(scale) * math.sqrt(z), p)
            a = d + z
            d = d - (bcmax / z) * bcmis
            b, c = b - c, 0.0
        else:                                       # complex or nearly equal: equalise the diagonal
            sigma = b + c
            tau = math.hypot(sigma, temp)
            cs = math.sqrt(0.5 * (1.0 + abs(sigma) / tau))
            sn = -(p / (tau * cs)) * math.copysign(1.0, sigma)
            aa, bb = a * cs + b * sn, -a * sn + b * cs
            cc, dd = c * cs + d * sn, -c * sn + d * cs
            a, b = aa * cs + cc * sn, bb * cs + dd * sn
            c, d = -aa * sn + cc * cs, -bb * sn + dd * cs
            temp = 0.5 * (a + d)
            a = d = temp
            if c != 0.0:
                if b != 0.0:
                    if math.copysign(1.0, b) == math.copysign(1.0, c):      # real after all
                        p = math.copysign(math.sqrt(abs(b)) * math.sqrt(abs(c)), c)
                        a, d = temp + p, temp - p
                        b, c = b - c, 0.0
                else:
                    b, c = -c, 0.0
    if c == 0.0:
        return a, 0.0, d, 0.0
    im = math.sqrt(abs(b)) * math.sqrt(abs(c))
    return a, im, d, -im


@njit(**_JIT)
def real_hessenberg_qr(H, wr, wi, max_sweeps):
    """Eigenvalues of the real upper Hessenberg H (n, n) (overwritten) into ``wr + i wi`` by dlahqr's
    Francis double-shift QR (eigenvalues only); False if one took more than ``max_sweeps`` iterations."""
    n = H.shape[0]
    if n == 0:
        return True
    _clear_below_subdiagonal(H)
    smlnum = _SAFMIN * (n / _ULP)
    i = n - 1
    while i >= 0:
        l = 0
        done = False
        kdefl = 0
        for _its in range(max_sweeps + 1):
            l = _split_point(H, l, i, smlnum)
            if l > 0:
                H[l, l - 1] = 0.0
            if l >= i - 1:
                done = True
                break
            kdefl += 1
            i1, i2 = l, i
            if kdefl % (2 * _KEXSH) == 0:           # exceptional shifts
                s = abs(H[l + 1, l]) + abs(H[l + 2, l + 1])
                h11 = _DAT1 * s + H[l, l]
                h12, h21, h22 = _DAT2 * s, s, h11
            elif kdefl % _KEXSH == 0:
                s = abs(H[i, i - 1]) + abs(H[i - 1, i - 2])
                h11 = _DAT1 * s + H[i, i]
                h12, h21, h22 = _DAT2 * s, s, h11
            else:                                   # Francis' double shift
                h11, h21, h12, h22 = H[i - 1, i - 1], H[i, i - 1], H[i - 1, i], H[i, i]
            s = abs(h11) + abs(h12) + abs(h21) + abs(h22)
            if s == 0.0:
                rt1r = rt1i = rt2r = rt2i = 0.0
            else:
                h11 /= s
                h21 /= s
                h12 /= s
                h22 /= s
                tr = (h11 + h22) / 2.0
                det = (h11 - tr) * (h22 - tr) - h12 * h21
                rtdisc = math.sqrt(abs(det))
                if det >= 0.0:                      # complex conjugate shifts
                    rt1r = rt2r = tr * s
                    rt1i = rtdisc * s
                    rt2i = -rt1i
                else:                               # real shifts: use the one nearer h22, twice
                    rt1r, rt2r = tr + rtdisc, tr - rtdisc
                    if abs(rt1r - h22) <= abs(rt2r - h22):
                        rt1r *= s
                        rt2r = rt1r
                    else:
                        rt2r *= s
                        rt1r = rt2r
                    rt1i = rt2i = 0.0
            m = i - 2                               # look for two consecutive small subdiagonals
            while True:
                h21s = H[m + 1, m]
                s = abs(H[m, m] - rt2r) + abs(rt2i) + abs(h21s)
                h21s = H[m + 1, m] / s
                v0 = h21s * H[m, m + 1] + (H[m, m] - rt1r) * ((H[m, m] - rt2r) / s) - rt1i * (rt2i / s)
                v1 = h21s * (H[m, m] + H[m + 1, m + 1] - rt1r - rt2r)
                v2 = h21s * H[m + 2, m + 1]
                s = abs(v0) + abs(v1) + abs(v2)
                v0 /= s
                v1 /= s
                v2 /= s
                if m == l:
                    break
                if abs(H[m, m - 1]) * (abs(v1) + abs(v2)) <= \
                        _ULP * abs(v0) * (abs(H[m - 1, m - 1]) + abs(H[m, m]) + abs(H[m + 1, m + 1])):
                    break
                m -= 1
            for k in range(m, i):                   # the double-shift QR step
                nr = min(3, i - k + 1)
                if k > m:
                    v0, v1 = H[k, k - 1], H[k + 1, k - 1]
                    v2 = H[k + 2, k - 1] if nr == 3 else 0.0
                beta, v1, v2, t1 = _dlarfg(nr, v0, v1, v2)
                if k > m:
                    H[k, k - 1] = beta
                    H[k + 1, k - 1] = 0.0
                    if k < i - 1:
                        H[k + 2, k - 1] = 0.0
                elif m > l:
                    H[k, k - 1] *= 1.0 - t1         # not -H: v1, v2 may have underflowed
                t2 = t1 * v1
                if nr == 3:
                    t3 = t1 * v2
                    for j in range(k, i2 + 1):
                        sm = H[k, j] + v1 * H[k + 1, j] + v2 * H[k + 2, j]
                        H[k, j] -= sm * t1
                        H[k + 1, j] -= sm * t2
                        H[k + 2, j] -= sm * t3
                    for j in range(i1, min(k + 3, i) + 1):
                        sm = H[j, k] + v1 * H[j, k + 1] + v2 * H[j, k + 2]
                        H[j, k] -= sm * t1
                        H[j, k + 1] -= sm * t2
                        H[j, k + 2] -= sm * t3
                else:
                    for j in range(k, i2 + 1):
                        sm = H[k, j] + v1 * H[k + 1, j]
                        H[k, j] -= sm * t1
                        H[k + 1, j] -= sm * t2
                    for j in range(i1, i + 1):
                        sm = H[j, k] + v1 * H[j, k + 1]
                        H[j, k] -= sm * t1
                        H[j, k + 1] -= sm * t2
        if not done:
            return False
        if l == i:
            wr[i], wi[i] = H[i, i], 0.0
        else:
            wr[i - 1], wi[i - 1], wr[i], wi[i] = _dlanv2(H[i - 1, i - 1], H[i - 1, i], H[i, i - 1], H[i, i])
        i = l - 1
    return True


@njit(**_JIT)
def backward_error(B, w):
    """Backward error of the eigenvalue set ``w`` (m,) complex of the Hessenberg B (m, m), in units of
    m · ulp · ‖B‖_F: the largest of, for each λ, ‖b‖ / ‖x‖ with (B - λI) x = b (one step of inverse
    iteration by Hessenberg LU with partial pivoting, a second from x if the first is not conclusive:
    an upper bound on σ_min(B - λI), the distance to a matrix with eigenvalue λ), |Σλ - tr B| and
    |Σλ² - tr B²| / ‖B‖_F (a lost or doubled eigenvalue). ``inf`` for a non-finite λ."""
    m = B.shape[0]
    if m == 0:
        return 0.0
    nrm = 0.0
    for i in range(m):
        for j in range(m):
            nrm = max(nrm, abs(B[i, j]))
    if nrm == 0.0:
        worst = 0.0
        for x in w:
            worst = max(worst, abs(x))
        return 0.0 if worst == 0.0 else np.inf
    fro = 0.0
    for i in range(m):
        for j in range(m):
            fro += (abs(B[i, j]) / nrm) ** 2
    fro = nrm * math.sqrt(fro)
    unit = m * _ULP * fro
    tr1, tr2 = 0j, 0j                               # traces of B and B² (B Hessenberg: O(m))
    for i in range(m):
        tr1 += B[i, i]
        tr2 += B[i, i] * B[i, i]
        if i + 1 < m:
            tr2 += 2.0 * B[i + 1, i] * B[i, i + 1]
    s1, s2 = 0j, 0j
    for x in w:
        if not (np.isfinite(x.real) and np.isfinite(x.imag)):
            return np.inf
        s1 += x
        s2 += x * x
    worst = max(abs(s1 - tr1) / unit, abs(s2 - tr2) / (unit * fro))
    A = np.empty((m, m), np.complex128)
    piv = np.zeros(m, np.bool_)
    rhs = np.empty(m, np.complex128)
    for x in w:
        for i in range(m):
            for j in range(m):
                A[i, j] = B[i, j]
            A[i, i] -= x
        for k in range(m - 1):                      # LU: one row below each pivot (Hessenberg)
            piv[k] = abs(A[k + 1, k]) > abs(A[k, k])
            if piv[k]:
                for j in range(k, m):
                    A[k, j], A[k + 1, j] = A[k + 1, j], A[k, j]
            if A[k, k] != 0:
                f = A[k + 1, k] / A[k, k]
                A[k + 1, k] = f
                for j in range(k + 1, m):
                    A[k + 1, j] -= f * A[k, j]
        tiny = _ULP * fro
        for i in range(m):
            rhs[i] = 1.0 + 0.5 * math.sin(1.0 + 2.0 * i)    # a fixed vector not aligned with any axis
        best = np.inf
        for _step in range(2):
            bn = 0.0
            for i in range(m):
                bn = max(bn, abs(rhs[i]))
            for k in range(m - 1):
                if piv[k]:
                    rhs[k], rhs[k + 1] = rhs[k + 1], rhs[k]
                rhs[k + 1] -= A[k + 1, k] * rhs[k]
            for i in range(m - 1, -1, -1):
                acc = rhs[i]
                for j in range(i + 1, m):
                    acc -= A[i, j] * rhs[j]
                d = A[i, i]
                if abs(d) < tiny:                   # an exactly singular pivot: λ is an eigenvalue
                    d = tiny
                rhs[i] = acc / d
            xn = 0.0
            for i in range(m):
                xn = max(xn, abs(rhs[i]))
            if not np.isfinite(xn):
                best = 0.0
                break
            best = min(best, bn / xn / (unit + m * _ULP * abs(x)))
            if best <= 1.0:
                break
            for i in range(m):
                rhs[i] /= xn
        worst = max(worst, best)
    return worst


@njit(**_JIT)
def hessenberg_eigvals(H, max_sweeps=0):
    """Eigenvalues (n,) complex of the upper Hessenberg matrix H (n, n), real or complex (not modified):
    scaling and balancing, zlahqr's QR, the backward-error check; LAPACK's (``np.linalg.eigvals``) when
    the QR needs more than ``max_sweeps`` iterations for one eigenvalue (0: LAPACK's own budget,
    30 · max(10, n)) or the check exceeds :data:`BACKWARD_TOL`."""
    n = H.shape[0]
    Hc = H.astype(np.complex128)
    out = np.empty(n, np.complex128)
    k, B, s = _prepare(Hc, out)
    m = B.shape[0]
    if m > 0:
        W = B.copy()
        w = np.empty(m, np.complex128)
        its = max_sweeps if max_sweeps > 0 else 30 * max(10, m)
        if not hessenberg_qr(W, w, its) or backward_error(B, w) > BACKWARD_TOL:
            return np.linalg.eigvals(Hc)
        for j in range(m):
            out[k + j] = w[j] * s
    return out


@njit(**_JIT)
def real_hessenberg_eigvals(a, max_sweeps=0):
    """Eigenvalues of a real upper Hessenberg matrix ``a`` (n, n) (not modified): scaling and balancing,
    dlahqr's Francis double-shift QR, the backward-error check, LAPACK as in :func:`hessenberg_eigvals`.

    Returns:
        ``(eigenvalues (n,) complex, converged)``; ``converged`` is False only when LAPACK answered
        (the QR's budget or the backward-error check), so a caller may count fallbacks.
    """
    n = a.shape[0]
    out = np.empty(n, np.complex128)
    k, B, s = _prepare(a.astype(np.float64), out)
    m = B.shape[0]
    if m > 0:
        W = B.copy()
        wr, wi = np.zeros(m), np.zeros(m)
        its = max_sweeps if max_sweeps > 0 else 30 * max(10, m)
        ok = real_hessenberg_qr(W, wr, wi, its)
        w = np.empty(m, np.complex128)
        for j in range(m):
            w[j] = complex(wr[j], wi[j])
        if not ok or backward_error(B.astype(np.complex128), w) > BACKWARD_TOL:
            return np.linalg.eigvals(a.astype(np.complex128)), False
        for j in range(m):
            out[k + j] = w[j] * s
    return out, True


@njit(**_JIT)
def _fill_companion(C, c):
    """C (n, n) zeros <- the companion matrix of ascending coefficients c (n + 1,), c[n] != 0, as
    trig.roots builds it: ones on the subdiagonal, -c[:n] / c[n] in the last column."""
    n = C.shape[0]
    for r in range(1, n):
        C[r, r - 1] = 1.0
    for r in range(n):
        C[r, n - 1] = -c[r] / c[n]
    return C


@njit(**_JIT)
def root_backward_error(c, w):
    """Backward error of the roots ``w`` (n,) of sum c_j z^j (ascending c (n + 1,)), in units of
    n · ulp: the largest componentwise error |p(x)| / sum |c_j| |x|^j (evaluated in 1/x beyond the
    unit circle, so nothing overflows), and |sum x + c[n-1] / c[n]| / sum |x| (a lost or doubled
    root). ``inf`` for a non-finite root."""
    n = c.size - 1
    if n == 0:
        return 0.0
    big = 0.0
    for v in c:
        big = max(big, abs(v))
    s = math.ldexp(1.0, math.frexp(big)[1]) if big > 0.0 and np.isfinite(big) else 1.0
    cs = c / s                                      # exact: nothing over- or underflows below
    ac = np.abs(cs)
    unit = n * _ULP
    worst = 0.0
    total, size = 0j, 0.0
    for x in w:
        if not (np.isfinite(x.real) and np.isfinite(x.imag)):
            return np.inf
        ax = abs(x)
        p, d = 0j, 0.0
        if ax <= 1.0:
            for j in range(n, -1, -1):
                p = p * x + cs[j]
                d = d * ax + ac[j]
        else:
            z, az = 1.0 / x, 1.0 / ax
            for j in range(n + 1):
                p = p * z + cs[j]
                d = d * az + ac[j]
        if d > 0.0:
            worst = max(worst, abs(p) / d / unit)
        elif p != 0:
            return np.inf
        total += x
        size += ax
    if size > 0.0:
        worst = max(worst, abs(total + c[n - 1] / c[n]) / size / unit)
    return worst


@njit(**_JIT)
def polynomial_roots(c):
    """Roots (n,) complex of sum c_j z^j, ascending complex c (n + 1,) with c[n] != 0: the companion
    matrix through scaling, balancing and zlahqr's QR, checked by :func:`root_backward_error` (the
    check that fits a polynomial, O(n²)); LAPACK's eigenvalues of the companion when QR does not
    converge or the check exceeds :data:`BACKWARD_TOL`."""
    C = _fill_companion(np.zeros((c.size - 1, c.size - 1), np.complex128), c)
    n = C.shape[0]
    out = np.empty(n, np.complex128)
    k, B, s = _prepare(C, out)
    m = B.shape[0]
    if m > 0:
        w = np.empty(m, np.complex128)
        if not hessenberg_qr(B, w, 30 * max(10, m)):
            return np.linalg.eigvals(C)
        for j in range(m):
            out[k + j] = w[j] * s
    if root_backward_error(c, out) > BACKWARD_TOL:
        return np.linalg.eigvals(C)
    return out


@njit(**_JIT)
def real_polynomial_roots(q):
    """Roots (n,) complex of sum q_j t^j, ascending real q (n + 1,) with q[n] != 0, by dlahqr's real
    QR on the companion matrix, checked as :func:`polynomial_roots`.

    Returns:
        ``(roots, ours)``: ``ours`` False when LAPACK answered (so a caller may count fallbacks).
    """
    M = _fill_companion(np.zeros((q.size - 1, q.size - 1)), q)
    n = M.shape[0]
    out = np.empty(n, np.complex128)
    k, B, s = _prepare(M, out)
    m = B.shape[0]
    if m > 0:
        wr, wi = np.zeros(m), np.zeros(m)
        if not real_hessenberg_qr(B, wr, wi, 30 * max(10, m)):
            return np.linalg.eigvals(M.astype(np.complex128)), False
        for j in range(m):
            out[k + j] = complex(wr[j], wi[j]) * s
    if root_backward_error(q, out) > BACKWARD_TOL:
        return np.linalg.eigvals(M.astype(np.complex128)), False
    return out, True


__all__ = ["BACKWARD_TOL", "backward_error", "balance", "hessenberg_eigvals", "hessenberg_qr", "polynomial_roots",
           "real_hessenberg_eigvals", "real_hessenberg_qr", "real_polynomial_roots", "root_backward_error"]
