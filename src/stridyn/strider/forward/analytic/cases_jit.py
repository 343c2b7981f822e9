"""The per-pose analytic solvers of :mod:`.cases` (3-3-2, 3-3-1, 3-2-2, 3-2-1), compiled.

In numpy one 3-2-1 solve is ~4000 calls on arrays of 3-64 elements (forward kinematics at the locus
sample angles, polynomial products, companion eigenvalues, back-substitution, Newton, the final
Gauss-Newton polish). These numba kernels (``cache=True``) run the same algorithm step for step on
scalars: the DH chain of one leg from the cached rotator frame, the circle / surface coefficients from
the 3-point DFT of the foot, circle-circle as stationary angles of a quartic, the two-equation bilinear
system by both resultant eliminations and Newton, and the polish over all candidates together. Two
numerical kernels differ from the reference's LAPACK calls, not in what they compute: companion
eigenvalues by :func:`.hessenberg_jit.polynomial_roots` and the Gauss-Newton step by a small QR
(:func:`_least_squares`); so two roots of one polynomial may come in the other order. The numpy
functions of :mod:`.cases`, :mod:`.trig` and :mod:`.loci` stay the readable reference
(``solve(..., compiled=False)``; ``tests/strider/forward/analytic/test_analytic_cases_jit.py`` compares
the candidate sets).

Degenerate loci are reported, not raised, by the kernels (numba exceptions cannot carry the value):
:func:`solve_case` returns a status code and the offending value, and :mod:`.cases` raises the
:class:`~stridyn.errors.SingularityError` with the reference's message.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from stridyn.strider.forward.analytic.trig import D_FIT, SAMPLE_ANGLES, T_EXP
from stridyn.strider.forward.analytic.degree16_jit import _quadratic_roots, _to_exp
from stridyn.strider.forward.analytic.hessenberg_jit import polynomial_roots
from stridyn.strider.forward.analytic.trig_jit import newton_pair

from stridyn._jit import JIT as _JIT
_T = np.ascontiguousarray(T_EXP.astype(np.complex128))
_D = np.ascontiguousarray(D_FIT)
_S = np.ascontiguousarray(SAMPLE_ANGLES)
#: Newton starts of one bilinear pair: 2 eliminations × 8 resultant roots × 4 back-substitutions (so
#: also a bound on its distinct solutions); a pose has at most 2 first-loop roots times that.
MAX_CANDIDATES = 64

#: Status codes of :func:`solve_case`.
OK, DEGENERATE_CIRCLE, SINGULAR_PAIR, CONTINUUM = 0, 1, 2, 3
#: The two distance equations of a two-unsensed leg's foot are one (a curve of solutions, the 3-3-1 /
#: 3-2-1 continuum) when their normalised coefficient vectors differ by less than this.
CONTINUUM_TOL = 1e-9
#: Case codes of :func:`solve_case`.
CASE_332, CASE_331, CASE_322, CASE_321 = 0, 1, 2, 3


# ---------------------------------------------------------------- kinematics (kinematics._chain per leg)

@njit(**_JIT)
def _dot(u, v):
    """u · v of two 3-vectors (no BLAS call for three products)."""
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


@njit(**_JIT)
def leg_frames(H, dh, th, F):
    """Frames 1..4 of one leg (top 3 rows, F (4, 3, 4)) from its rotator frame H (4, 4) and the DH
    rows 2-4 ``dh`` (3, 5) = (a, cos α, sin α, d, θ offset), angles th (3,) [rad]."""
    for r in range(3):
        for c in range(4):
            F[0, r, c] = H[r, c]
    for k in range(3):
        a, ca, sa, d, off = dh[k, 0], dh[k, 1], dh[k, 2], dh[k, 3], dh[k, 4]
        t = th[k] + off
        ct, st = np.cos(t), np.sin(t)
        # H_(k+1) = H_k @ [[ct, -ca st, sa st, a ct], [st, ca ct, -sa ct, a st], [0, sa, ca, d], [0, 0, 0, 1]]
        m01, m11, m21 = -ca * st, ca * ct, sa
        m02, m12, m22 = sa * st, -sa * ct, ca
        m03, m13, m23 = a * ct, a * st, d
        for r in range(3):
            p0, p1, p2, p3 = F[k, r, 0], F[k, r, 1], F[k, r, 2], F[k, r, 3]
            F[k + 1, r, 0] = p0 * ct + p1 * st
            F[k + 1, r, 1] = p0 * m01 + p1 * m11 + p2 * m21
            F[k + 1, r, 2] = p0 * m02 + p1 * m12 + p2 * m22
            F[k + 1, r, 3] = p0 * m03 + p1 * m13 + p2 * m23 + p3


@njit(**_JIT)
def foot(H, dh, th):
    """Foot P_i (3,) in the body frame [m] (:func:`.kinematics.foot_in_body` of one leg)."""
    F = np.empty((4, 3, 4))
    leg_frames(H, dh, th, F)
    return F[3, :, 3].copy()


# ---------------------------------------------------------------- loci (loci.circle, point_circle, point_surface)

@njit(**_JIT)
def circle(H, dh, th, col):
    """(Q, U, V) (3, 3) rows of the foot's circle about joint column ``col`` (0-2) (:func:`.loci.circle`)."""
    f = np.empty((3, 3))
    a = th.copy()
    for s in range(3):
        a[col] = _S[s]
        f[s] = foot(H, dh, a)
    c = np.zeros((3, 3))
    for b in range(3):
        for x in range(3):
            acc = 0.0
            for s in range(3):
                acc += _D[b, s] * f[s, x]
            c[b, x] = acc
    return c


@njit(**_JIT)
def circle_radius(c):
    return np.sqrt(0.5 * (_dot(c[1], c[1]) + _dot(c[2], c[2])))


@njit(**_JIT)
def point_circle(X, c, d):
    """``(|P(θ) - X|² - d²) / (2 d)`` as (1, cos, sin) coefficients (3,) (:func:`.loci.point_circle`)."""
    w = c[0] - X
    r2 = 0.5 * (_dot(c[1], c[1]) + _dot(c[2], c[2]))
    g = np.empty(3)
    g[0] = (_dot(w, w) + r2 - d * d) / (2 * d)
    g[1] = 2 * _dot(w, c[1]) / (2 * d)
    g[2] = 2 * _dot(w, c[2]) / (2 * d)
    return g


@njit(**_JIT)
def surface_samples(H, dh, th, ca, cb):
    """Foot on the 3×3 grid of sample angles of joint columns ca < cb -> (3, 3, 3) [m]."""
    out = np.empty((3, 3, 3))
    a = th.copy()
    for i in range(3):
        for j in range(3):
            a[ca], a[cb] = _S[i], _S[j]
            out[i, j] = foot(H, dh, a)
    return out


@njit(**_JIT)
def point_surface(X, samples, d):
    """``(|P(θa, θb) - X|² - d²) / (2 d)`` as bilinear coefficients G (3, 3) (:func:`.loci.point_surface`)."""
    e = np.empty((3, 3))
    for k in range(3):
        for m in range(3):
            w = samples[k, m] - X
            e[k, m] = _dot(w, w) - d * d
    G = np.empty((3, 3))
    for p in range(3):
        for q in range(3):
            acc = 0.0
            for k in range(3):
                for m in range(3):
                    acc += _D[p, k] * _D[q, m] * e[k, m]
            G[p, q] = acc / (2 * d)
    return G


# ---------------------------------------------------------------- polynomials (trig.roots, pmul, ...)

@njit(**_JIT)
def pmul(a, b):
    out = np.zeros(a.size + b.size - 1, np.complex128)
    for i in range(a.size):
        for j in range(b.size):
            out[i + j] += a[i] * b[j]
    return out


@njit(**_JIT)
def roots(c, rel_tol):
    """:func:`.trig.roots`: finite roots of ascending coefficients, trimmed at ``rel_tol`` × the largest
    (companion eigenvalues by :func:`.hessenberg_jit.polynomial_roots`, not LAPACK's general driver)."""
    scale = 0.0
    for x in c:
        scale = max(scale, abs(x))
    if scale == 0.0:
        return np.zeros(0, np.complex128)
    lo, hi = -1, -1
    for n in range(c.size):
        if abs(c[n]) > rel_tol * scale:
            if lo < 0:
                lo = n
            hi = n
    n = hi - lo
    if n == 0:
        return np.zeros(0, np.complex128)
    return polynomial_roots(c[lo:hi + 1])


@njit(**_JIT)
def _to_exp1(g):
    """``z · g · b(θ)`` as coefficients of (1, z, z²)."""
    A = np.zeros(3, np.complex128)
    for n in range(3):
        for p in range(3):
            A[n] += g[p] * _T[p, n]
    return A


@njit(**_JIT)
def univariate_real_roots(g, tol):
    """:func:`.trig.univariate_real_roots`: real θ [rad] of g0 + g1 cos θ + g2 sin θ = 0."""
    z = roots(_to_exp1(g), 1e-13)
    out = np.empty(z.size)
    k = 0
    for x in z:
        if abs(abs(x) - 1.0) <= tol:
            out[k] = np.angle(x)
            k += 1
    if k == 2 and abs(np.angle(np.exp(1j * (out[0] - out[1])))) < 1e-9:
        k = 1
    return out[:k].copy()


@njit(**_JIT)
def stationary_angles(g1, g2):
    """:func:`.trig.stationary_angles` of the two equations g1, g2 (3,)."""
    A1, A2 = _to_exp1(g1), _to_exp1(g2)
    F = pmul(A1, A1) + pmul(A2, A2)
    dF = np.empty(5, np.complex128)
    for n in range(5):
        dF[n] = 1j * (n - 2) * F[n]
    z = roots(dF, 1e-13)
    out = np.empty(z.size)
    k = 0
    for x in z:
        if abs(abs(x) - 1.0) <= 1e-4:
            out[k] = np.angle(x)
            k += 1
    return out[:k].copy()


@njit(**_JIT)
def _bilinear(G, ta, tb):
    ca, sa, cb, sb = np.cos(ta), np.sin(ta), np.cos(tb), np.sin(tb)
    return (G[0, 0] + G[0, 1] * cb + G[0, 2] * sb + ca * (G[1, 0] + G[1, 1] * cb + G[1, 2] * sb)
            + sa * (G[2, 0] + G[2, 1] * cb + G[2, 2] * sb))


# ---------------------------------------------------------------- two bilinear equations (trig.solve_bilinear_pair)

@njit(**_JIT)
def _horner(p, x):
    return (p[2] * x + p[1]) * x + p[0]


@njit(**_JIT)
def _pair_candidates(A1, A2, out):
    """:func:`.trig._pair_candidates` written to the first rows of ``out``.

    Returns ``(k, status, value)``: the number of rows, SINGULAR_PAIR and max |resultant| when the
    resultant vanishes identically."""
    k = 0
    p0, p1, p2 = A1[0], A1[1], A1[2]
    q0, q1, q2 = A2[0], A2[1], A2[2]
    u = pmul(p2, q0) - pmul(p0, q2)
    v = pmul(p2, q1) - pmul(p1, q2)
    w = pmul(p1, q0) - pmul(p0, q1)
    res = pmul(u, u) - pmul(v, w)
    size = max(np.abs(u).max(), np.abs(v).max(), np.abs(w).max()) ** 2
    big = np.abs(res).max()
    if big <= 1e-11 * max(size, 1e-300):
        return k, SINGULAR_PAIR, big
    for zb in roots(res, 1e-10):
        if not (np.isfinite(zb.real) and np.isfinite(zb.imag) and abs(zb) > 1e-8 and abs(zb) < 1e8):
            continue
        a1, a2 = _quadratic_roots(_horner(p0, zb), _horner(p1, zb), _horner(p2, zb))
        a3, a4 = _quadratic_roots(_horner(q0, zb), _horner(q1, zb), _horner(q2, zb))
        for za in (a1, a2, a3, a4):
            # θ = -i log z = arg z - i ln|z|; z = 0 or ∞ is no angle
            if za == 0 or not (np.isfinite(za.real) and np.isfinite(za.imag)):
                continue
            out[k, 0] = np.angle(za) - 1j * np.log(abs(za))
            out[k, 1] = np.angle(zb) - 1j * np.log(abs(zb))
            k += 1
    return k, 0, 0.0


@njit(**_JIT)
def _relative_residual(A, ta, tb):
    za, zb = np.exp(1j * ta), np.exp(1j * tb)
    pa = (1.0 + 0j, za, za * za)
    pb = (1.0 + 0j, zb, zb * zb)
    num = 0j
    den = 0.0
    for m in range(3):
        for n in range(3):
            num += pa[m] * A[m, n] * pb[n]
            den += abs(pa[m]) * abs(A[m, n]) * abs(pb[n])
    return abs(num) / (den if den > 0 else 1.0)


@njit(**_JIT)
def _unique(th, score, tol):
    """:func:`.trig._unique`: rows of th (k, 2) not within ``tol`` (in e^{iθ}) of a better-scored one."""
    k = th.shape[0]
    order = np.argsort(score, kind="mergesort")
    z = np.exp(1j * th)
    keep = np.zeros(k, np.bool_)
    for o in range(k):
        i = order[o]
        dup = False
        for m in range(k):
            if keep[m] and max(abs(z[i, 0] - z[m, 0]), abs(z[i, 1] - z[m, 1])) < tol:
                dup = True
                break
        if not dup:
            keep[i] = True
    return th[keep]


@njit(**_JIT)
def solve_bilinear_pair(G1, G2, real_tol):
    """:func:`.trig.solve_bilinear_pair` -> ``(real (n, 2) [rad], status, value)``."""
    A1, A2 = _to_exp(G1 / np.abs(G1).max(), _T), _to_exp(G2 / np.abs(G2).max(), _T)
    th = np.empty((MAX_CANDIDATES, 2), np.complex128)
    k, status, value = _pair_candidates(A1, A2, th[0:])
    if status != OK:
        return np.zeros((0, 2)), status, value
    m, status, value = _pair_candidates(A1.T.copy(), A2.T.copy(), th[k:])      # za, zb swapped
    if status != OK:
        return np.zeros((0, 2)), status, value
    for r in range(k, k + m):
        th[r, 0], th[r, 1] = th[r, 1], th[r, 0]
    k += m
    if k == 0:
        return np.zeros((0, 2)), OK, 0.0
    Gc1, Gc2 = G1.astype(np.complex128), G2.astype(np.complex128)
    th = newton_pair(Gc1, Gc2, th[:k], 7, np.full(k, np.inf))
    good = np.zeros(k, np.bool_)
    score = np.empty(k)
    for i in range(k):
        if abs(th[i, 0].imag) < 15 and abs(th[i, 1].imag) < 15:
            r1 = _relative_residual(A1, th[i, 0], th[i, 1])
            r2 = _relative_residual(A2, th[i, 0], th[i, 1])
            good[i] = r1 <= 1e-9 and r2 <= 1e-9
            score[i] = max(r1, r2)
    th = _unique(th[good], score[good], 1e-6)
    real = np.zeros(th.shape[0], np.bool_)
    for i in range(th.shape[0]):
        real[i] = abs(th[i, 0].imag) <= real_tol and abs(th[i, 1].imag) <= real_tol
    thr = th[real]
    n = thr.shape[0]
    if n == 0:
        return np.zeros((0, 2)), OK, 0.0
    move = np.empty(n)
    for i in range(n):
        move[i] = 10 * max(abs(thr[i, 0].imag), abs(thr[i, 1].imag)) + 1e-7   # stay with its own root
    start = np.empty((n, 2), np.complex128)
    for i in range(n):
        start[i, 0], start[i, 1] = thr[i, 0].real, thr[i, 1].real
    out = newton_pair(Gc1, Gc2, start, 3, move).real.copy()
    return _unique(out, np.zeros(n), 1e-6), OK, 0.0


# ---------------------------------------------------------------- the cases (cases._three_three_two, ...)

@njit(**_JIT)
def _three_three_two(H, dh, scale, A, i, j, leg, col, d, tol, out, rej, nrej):
    """Candidates of :func:`.cases._three_three_two` (0-based legs) written to the first rows of ``out``
    -> (their number, status, value); the roots above ``tol`` go to ``rej[nrej[0]:]`` (counted)."""
    n = 0
    Pi, Pj = foot(H[i], dh, A[i]), foot(H[j], dh, A[j])
    c = circle(H[leg], dh, A[leg], col)
    r = circle_radius(c)
    if r <= 1e-9 * scale:
        return 0, DEGENERATE_CIRCLE, r
    g1, g2 = point_circle(Pi, c, d[i, leg]), point_circle(Pj, c, d[j, leg])
    for th in stationary_angles(g1, g2):
        ct, st = np.cos(th), np.sin(th)
        miss = max(abs(g1[0] + g1[1] * ct + g1[2] * st), abs(g2[0] + g2[1] * ct + g2[2] * st))
        if miss <= tol:
            out[n] = A
            out[n, leg, col] = th
            n += 1
        elif nrej[0] < rej.shape[0]:
            rej[nrej[0]] = A
            rej[nrej[0], leg, col] = th
            nrej[0] += 1
    return n, OK, 0.0


@njit(**_JIT)
def _three_three_one(H, dh, A, i, j, leg, ca, cb, d, tol, out, rej, nrej):
    """Candidates of :func:`.cases._three_three_one` written to the first rows of ``out`` -> (their
    number, status, value); the roots above ``tol`` go to ``rej[nrej[0]:]`` (counted)."""
    n = 0
    Pi, Pj = foot(H[i], dh, A[i]), foot(H[j], dh, A[j])
    samples = surface_samples(H[leg], dh, A[leg], ca, cb)
    G1, G2 = point_surface(Pi, samples, d[i, leg]), point_surface(Pj, samples, d[j, leg])
    gap = coincidence_gap(G1, G2)
    if gap <= CONTINUUM_TOL:                     # one equation: a curve of solutions, not points
        return 0, CONTINUUM, gap
    real, status, value = solve_bilinear_pair(G1, G2, 1e-4)
    if status != OK:
        return 0, status, value
    for s in range(real.shape[0]):
        ta, tb = real[s, 0], real[s, 1]
        miss = max(abs(_bilinear(G1, ta, tb)), abs(_bilinear(G2, ta, tb)))
        if miss <= tol:
            out[n] = A
            out[n, leg, ca], out[n, leg, cb] = ta, tb
            n += 1
        elif nrej[0] < rej.shape[0]:
            rej[nrej[0]] = A
            rej[nrej[0], leg, ca], rej[nrej[0], leg, cb] = ta, tb
            nrej[0] += 1
    return n, OK, 0.0


@njit(**_JIT)
def coincidence_gap(G1, G2):
    """The smaller distance between the normalised coefficient vectors of two bilinear equations
    (3, 3), ± (0: one equation)."""
    n1, n2 = np.sqrt(np.sum(G1 * G1)), np.sqrt(np.sum(G2 * G2))
    minus, plus = 0.0, 0.0
    for a in range(3):
        for b in range(3):
            minus += (G1[a, b] / n1 - G2[a, b] / n2) ** 2
            plus += (G1[a, b] / n1 + G2[a, b] / n2) ** 2
    return np.sqrt(min(minus, plus))


@njit(**_JIT)
def _first_loop(H, dh, scale, A, full, leg, col, d):
    """:func:`.cases._first_loop` -> (angles, status, value)."""
    P = foot(H[full], dh, A[full])
    c = circle(H[leg], dh, A[leg], col)
    r = circle_radius(c)
    if r <= 1e-9 * scale:
        return np.zeros(0), DEGENERATE_CIRCLE, r
    return univariate_real_roots(point_circle(P, c, d[full, leg]), 1e-6), OK, 0.0


@njit(**_JIT)
def _least_squares(J, r):
    """``pinv(J) @ r`` for J (3, u), u <= 3: Givens QR and back substitution (a 3×3 SVD costs ~3 µs);
    the pseudo-inverse itself where R has a relative pivot below 1e-12 (near rank deficiency, where
    pinv's minimum-norm step is the right one)."""
    m, nu = J.shape
    R = J.copy()
    y = r.copy()
    for c in range(nu):
        for i in range(m - 1, c, -1):
            a, b = R[c, c], R[i, c]
            if b == 0.0:
                continue
            h = np.hypot(a, b)
            co, si = a / h, b / h
            for k in range(c, nu):
                x1, x2 = R[c, k], R[i, k]
                R[c, k], R[i, k] = co * x1 + si * x2, -si * x1 + co * x2
            y[c], y[i] = co * y[c] + si * y[i], -si * y[c] + co * y[i]
    big = 0.0
    for c in range(nu):
        big = max(big, abs(R[c, c]))
    for c in range(nu):
        if not abs(R[c, c]) > 1e-12 * big:
            return np.linalg.pinv(J, rcond=1e-15) @ r
    x = np.empty(nu)
    for c in range(nu - 1, -1, -1):
        acc = y[c]
        for k in range(c + 1, nu):
            acc -= R[c, k] * x[k]
        x[c] = acc / R[c, c]
    return x


@njit(**_JIT)
def polish(H, dh, cands, unk, d, iterations):
    """:func:`.cases.polish`: Gauss-Newton on the three foot distances over the unknown (leg, column)
    pairs ``unk`` (u, 2) (0-based), all candidates (M, 3, 3) together -> (angles, miss (M,))."""
    M, nu = cands.shape[0], unk.shape[0]
    scale = d.max()
    A = cands.copy()
    best = A.copy()
    best_miss = np.full(M, np.inf)
    F = np.empty((M, 3, 4, 3, 4))
    diff = np.empty((M, 3, 3))
    dist = np.empty((M, 3))
    r = np.empty((M, 3))
    J = np.zeros((3, nu))
    pi, pj = (0, 1, 2), (1, 2, 0)
    for it in range(iterations + 1):
        worst = 0.0
        for m in range(M):
            for leg in range(3):
                leg_frames(H[leg], dh, A[m, leg], F[m, leg])
            miss = 0.0
            for k in range(3):
                i, j = pi[k], pj[k]
                for x in range(3):
                    diff[m, k, x] = F[m, j, 3, x, 3] - F[m, i, 3, x, 3]
                dist[m, k] = np.sqrt(_dot(diff[m, k], diff[m, k]))
                r[m, k] = dist[m, k] - d[i, j]
                miss = max(miss, abs(r[m, k]))
            if miss < best_miss[m]:
                best[m] = A[m]
                best_miss[m] = miss
            worst = max(worst, best_miss[m])
        if it == iterations or nu == 0 or worst <= 1e-14 * scale:
            break
        for m in range(M):
            for c in range(nu):
                leg, col = unk[c, 0], unk[c, 1]
                ax = F[m, leg, col, :, 2]
                w = F[m, leg, 3, :, 3] - F[m, leg, col, :, 3]
                dP = np.array([ax[1] * w[2] - ax[2] * w[1], ax[2] * w[0] - ax[0] * w[2],
                               ax[0] * w[1] - ax[1] * w[0]])                   # dP_leg/dΘ
                for k in range(3):
                    sign = int(leg == pj[k]) - int(leg == pi[k])
                    J[k, c] = sign * _dot(diff[m, k] / dist[m, k], dP) if sign != 0 else 0.0
            step = _least_squares(J, r[m])
            for c in range(nu):
                A[m, unk[c, 0], unk[c, 1]] -= step[c]
    return best, best_miss


@njit(**_JIT)
def _wrap(x):
    """:func:`stridyn.strider.inverse.wrap_angle` of one angle [rad] into (-π, π]."""
    a = (x + np.pi) % (2 * np.pi) - np.pi
    return a + 2 * np.pi if a <= -np.pi else a


@njit(**_JIT)
def solve_case(spec, H, dh, A, feet, scale, root_tol, tol):
    """One pose of a per-pose case: candidates, polish, ``tol`` filter and wrap, as :func:`.cases.solve`.

    Args:
        spec: int64 (7 + 2u,): the case (CASE_332 ...), 0-based legs (i, j, k) in the roles of
            :func:`.cases.solve` (332 / 331: i, j fully sensed, k the unknown leg; 322: i full, j and k
            two-sensed; 321: i full, j two, k one), three unsensed joint columns (0-2; 332: k's; 331: k's
            two; 322: j's, k's; 321: j's, k's two; unused ones 0), then the u unknown (leg, column) pairs.
        H: (3, 4, 4) rotator frames; dh: (3, 5) DH rows 2-4 (see :func:`leg_frames`).
        A: (3, 3) sensed angles [rad] (0 where unsensed); feet: (3, 3) footholds [m].
        scale: L3 + L4 [m]; root_tol, tol: the acceptance tolerances [m] before and after the polish.

    Returns:
        ``(angles (n, 3, 3) in (-π, π], status, leg, column, value, nearest)``: status OK,
        DEGENERATE_CIRCLE (of that 0-based leg and column, value its radius [m]), SINGULAR_PAIR (value
        the resultant's size) or CONTINUUM (3-2-1: at the root ``value`` [rad] of the first loop in that
        leg and column, the distance equations of the one-sensed leg's foot coincide); nearest: the smallest foot-distance miss [m] of a real root that was not
        accepted, after the polish, when none was (inf if none or some was accepted): the reason of an
        empty result, without solving again.
    """
    case, i, j, k = spec[0], spec[1], spec[2], spec[3]
    cols = spec[4:7]
    unk = spec[7:].reshape(-1, 2)
    d = np.empty((3, 3))
    for a in range(3):
        for b in range(3):
            w = feet[a] - feet[b]
            d[a, b] = np.sqrt(_dot(w, w))
    out = np.empty((2 * MAX_CANDIDATES, 3, 3))
    n = 0
    status, value, bad_leg, bad_col = OK, 0.0, -1, -1
    rej = np.empty((2 * MAX_CANDIDATES, 3, 3))            # the roots above root_tol (the nearest miss)
    nrej = np.zeros(1, np.int64)
    if case == CASE_332:
        n, status, value = _three_three_two(H, dh, scale, A, i, j, k, cols[0], d, root_tol, out[0:], rej, nrej)
        bad_leg, bad_col = k, cols[0]
    elif case == CASE_331:
        n, status, value = _three_three_one(H, dh, A, i, j, k, cols[0], cols[1], d, root_tol, out[0:], rej, nrej)
    else:
        roots1, status, value = _first_loop(H, dh, scale, A, i, j, cols[0], d)
        bad_leg, bad_col = j, cols[0]
        B = A.copy()
        for th in roots1:
            if status != OK:
                break
            B[j, cols[0]] = th
            if case == CASE_322:
                m, status, value = _three_three_two(H, dh, scale, B, i, j, k, cols[1], d, root_tol, out[n:], rej, nrej)
                n += m
                bad_leg, bad_col = k, cols[1]
            else:
                m, status, value = _three_three_one(H, dh, B, i, j, k, cols[1], cols[2], d, root_tol, out[n:], rej, nrej)
                n += m
                if status == CONTINUUM:
                    bad_leg, bad_col, value = j, cols[0], th
    if status != OK:
        return out[:0].copy(), status, bad_leg, bad_col, value, np.inf
    if n:
        best, miss = polish(H, dh, out[:n], unk, d, 4)
        best = best[miss <= tol]
    else:
        best, miss = out[:0].copy(), np.zeros(0)
    near = np.inf
    if best.shape[0] == 0:
        # none accepted: the nearest miss of every real root, polished as the candidates are
        for m in range(n):
            near = min(near, miss[m])
        if nrej[0]:
            _, rmiss = polish(H, dh, rej[:nrej[0]], unk, d, 4)
            for m in range(nrej[0]):
                near = min(near, rmiss[m])
    for m in range(best.shape[0]):
        for a in range(3):
            for b in range(3):
                best[m, a, b] = _wrap(best[m, a, b])
    return best, OK, bad_leg, bad_col, 0.0, near


__all__ = ["solve_case", "polish", "solve_bilinear_pair", "leg_frames", "foot", "CASE_332", "CASE_331",
           "CASE_322", "CASE_321", "OK", "DEGENERATE_CIRCLE", "SINGULAR_PAIR", "CONTINUUM", "CONTINUUM_TOL",
           "coincidence_gap"]
