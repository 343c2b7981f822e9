"""The 2-2-2 solve of :mod:`.degree16`, compiled: one pose's degree-16 polynomial, roots and polish in
a numba kernel instead of ~100 numpy calls on arrays of 16-64 elements.

Same algorithm, step for step: exponential coefficients, the resultant in z3, the 6×6 Sylvester
determinant at the 32 points of the unit circle and its DFT, the companion eigenvalues, four
back-substitution starts per root, complex Newton on the plausible starts, real Newton (moves limited
to ten times the distance from the real axis) and de-duplication at 1e-6 rad. One step is computed
differently, with the same roots: the complex 16×16 companion eigenproblem (LAPACK zgeev, ~0.1 ms,
most of the solve) becomes a real one. The loops are real for real angles, so the polynomial in z1
rewritten in t = tan((θ1 - φ)/2) has real coefficients (the pole t = ∞ is put at the circle point
where |p| is largest, never near a root), and the real companion matrix goes through
:func:`.hessenberg_jit.real_polynomial_roots` (balancing and LAPACK's dlahqr compiled, its result
checked by its backward error; LAPACK answers where the check fails). The roots come out in another order than zgeev's, so the
64 starts do too; the accepted solutions are the same. Residuals of the starts are evaluated from
z = e^{iθ} (no complex trigonometry) and only where they decide something (see the comments).
:mod:`.degree16` stays the readable reference; ``tests/strider/forward/analytic/test_analytic_jit.py``
compares the two. The kernels are cached on disk (``cache=True``); the first call in a fresh environment compiles
them (~20-25 s on the shared 2-core machine, ~0.5 s to load; reported by ``stridyn bench``), later
processes load them.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from stridyn.strider.forward.analytic.degree16 import fold_multiplicity
from stridyn.strider.forward.analytic.hessenberg_jit import real_polynomial_roots
from stridyn.strider.forward.analytic.trig import T_EXP
from stridyn.strider.forward.analytic.trig_jit import bilinear as _loop_terms   # loop e's value and its two derivatives

N_EVAL = 32
_W = np.exp(2j * np.pi * np.arange(N_EVAL) / N_EVAL)
_DFT = np.exp(-2j * np.pi * np.outer(np.arange(N_EVAL), np.arange(N_EVAL)) / N_EVAL) / N_EVAL
_T = np.ascontiguousarray(T_EXP.astype(np.complex128))
from stridyn._jit import JIT as _JIT
#: the reference's plain-Python fold multiplicity, compiled (one statement of the rule)
_fold_multiplicity = njit(**_JIT)(fold_multiplicity)


@njit(**_JIT)
def _to_exp(G, T):
    out = np.zeros((3, 3), np.complex128)
    for m in range(3):
        for n in range(3):
            acc = 0j
            for p in range(3):
                for q in range(3):
                    acc += T[p, m] * G[p, q] * T[q, n]
            out[m, n] = acc
    return out


@njit(**_JIT)
def _normalised(A):
    return A / np.abs(A).max()


@njit(**_JIT)
def _pmul2(a, b):
    m1, n1 = a.shape
    m2, n2 = b.shape
    out = np.zeros((m1 + m2 - 1, n1 + n2 - 1), np.complex128)
    for i in range(m1):
        for j in range(n1):
            for k in range(m2):
                for l in range(n2):
                    out[i + k, j + l] += a[i, j] * b[k, l]
    return out


@njit(**_JIT)
def _resultant_z3(B, C):
    # p_n(z2) = B[:, n], q_m(z1) = C[m, :]; pq(a, b) = outer(q_b, p_a) indexed [z1, z2]
    u = np.zeros((3, 3), np.complex128)
    v = np.zeros((3, 3), np.complex128)
    w = np.zeros((3, 3), np.complex128)
    for i in range(3):
        for j in range(3):
            u[i, j] = C[0, i] * B[j, 2] - C[2, i] * B[j, 0]
            v[i, j] = C[1, i] * B[j, 2] - C[2, i] * B[j, 1]
            w[i, j] = C[0, i] * B[j, 1] - C[1, i] * B[j, 0]
    return _pmul2(u, u) - _pmul2(v, w)


@njit(**_JIT)
def _cabs1(x):
    return abs(x.real) + abs(x.imag)


@njit(**_JIT)
def _det_in_place(a):
    """Determinant of a small complex matrix by LU with partial pivoting, overwriting ``a``; the pivot
    is the largest |Re| + |Im|, as in LAPACK's getrf (numpy's det), and costs no square root."""
    n = a.shape[0]
    det = 1.0 + 0j
    for k in range(n):
        p = k
        big = _cabs1(a[k, k])
        for i in range(k + 1, n):
            if _cabs1(a[i, k]) > big:
                p, big = i, _cabs1(a[i, k])
        if big == 0.0:
            return 0j
        if p != k:
            for j in range(k, n):
                a[k, j], a[p, j] = a[p, j], a[k, j]
            det = -det
        det *= a[k, k]
        inv = 1.0 / a[k, k]
        for i in range(k + 1, n):
            f = a[i, k] * inv
            if f != 0:
                for j in range(k + 1, n):
                    a[i, j] -= f * a[k, j]
    return det


@njit(**_JIT)
def _univariate(G12, G23, G31, T, W, DFT):
    A = _normalised(_to_exp(G12, T))
    R = _resultant_z3(_normalised(_to_exp(G23, T)), _normalised(_to_exp(G31, T)))
    R = _normalised(R)
    det = np.zeros(W.size, np.complex128)
    S = np.zeros((6, 6), np.complex128)
    e = np.zeros(3, np.complex128)
    r = np.zeros(5, np.complex128)
    for k in range(W.size):
        z = W[k]
        e[:] = 0
        r[:] = 0
        zp = 1.0 + 0j
        for m in range(5):
            if m < 3:
                for n in range(3):
                    e[n] += A[m, n] * zp
            for n in range(5):
                r[n] += R[m, n] * zp
            zp *= z
        S[:, :] = 0
        for i in range(4):
            S[i, i:i + 3] = e
        for i in range(2):
            S[4 + i, i:i + 5] = r
        det[k] = _det_in_place(S)
    coeffs = np.zeros(W.size, np.complex128)            # the DFT as a plain loop (no BLAS to compile)
    for j in range(W.size):
        acc = 0j
        for k in range(W.size):
            acc += DFT[j, k] * det[k]
        coeffs[j] = acc
    scale = np.abs(coeffs[:17]).max()
    if scale <= 0:
        scale = 1.0
    alias = np.abs(coeffs[17:]).max() / scale
    return coeffs[:17] / scale, alias, W[np.argmax(np.abs(det))]


def _tan_transform() -> np.ndarray:
    """(17, 17): row k holds the coefficients of ``(1 + i t)^k (1 - i t)^(16 - k)`` in t (ascending)."""
    P = np.zeros((17, 17), complex)
    for k in range(17):
        row = np.array([1.0 + 0j])
        for _ in range(k):
            row = np.convolve(row, [1.0, 1j])
        for _ in range(16 - k):
            row = np.convolve(row, [1.0, -1j])
        P[k] = row
    return P


_TAN = _tan_transform()


@njit(**_JIT)
def _real_polynomial_in_tan(coeffs, pole, P):
    """The degree-16 polynomial in z1 rewritten in ``t = tan((θ1 - φ)/2)``, ``z1 = -pole (1 + i t)/(1 - i t)``
    with ``pole = -e^{iφ}`` (where t = ∞): ``q(t) = (1 - i t)^16 p(z1)``, made real.

    The loops are real for real angles, so ``z1^-8 p(z1)`` is real (times a constant phase) on the unit
    circle and q has real coefficients up to that phase: dividing by the phase of its largest coefficient
    and dropping the imaginary rounding (~1e-15 relative) gives a real polynomial with the same roots,
    whose companion eigenproblem is real (about four times cheaper than the complex one). Its leading
    coefficient is ``p(pole)``: the caller puts the pole where |p| is largest on the circle.
    """
    q = np.zeros(17, np.complex128)
    wk = 1.0 + 0j
    w = -pole
    for k in range(17):
        a = coeffs[k] * wk
        for j in range(17):
            q[j] += a * P[k, j]
        wk *= w
    big = 0
    for j in range(17):
        if abs(q[j]) > abs(q[big]):
            big = j
    phase = q[big] / abs(q[big])
    out = np.zeros(17)
    for j in range(17):
        out[j] = (q[j] / phase).real
    return out


@njit(**_JIT)
def _quadratic_roots(c0, c1, c2):
    disc = np.sqrt(c1 * c1 - 4 * c2 * c0)
    sgn = 1.0 if (np.conj(c1) * disc).real >= 0 else -1.0
    qq = -0.5 * (c1 + sgn * disc)
    x1 = qq / c2 if abs(c2) > 1e-300 else 1e300 + 0j
    x2 = c0 / qq if abs(qq) > 1e-300 else 0j
    return x1, x2


@njit(**_JIT)
def _max_abs_imag(th):
    """max |Im θ_i| of one start (3,) (np.abs(th.imag).max() without a temporary array)."""
    return max(abs(th[0].imag), abs(th[1].imag), abs(th[2].imag))


@njit(**_JIT)
def _mag(x):
    """|x| of a real or complex number without hypot's overflow guard (values here are ~1; hypot costs
    most of a residual evaluation); exact for real x (sqrt(x²) = |x| in binary floating point)."""
    return np.sqrt(x.real * x.real + x.imag * x.imag)


@njit(**_JIT)
def _rel_loop(g, ag, c, s, cn, sn):
    """|loop| / its evaluation bound Σ |g| |b| |b| for one loop, from the cos and sin of its angles."""
    gb0 = g[0, 0] + g[0, 1] * cn + g[0, 2] * sn
    gb1 = g[1, 0] + g[1, 1] * cn + g[1, 2] * sn
    gb2 = g[2, 0] + g[2, 1] * cn + g[2, 2] * sn
    num = _mag(gb0 + c * gb1 + s * gb2)
    acn, asn = _mag(cn), _mag(sn)
    a0 = ag[0, 0] + ag[0, 1] * acn + ag[0, 2] * asn
    a1 = ag[1, 0] + ag[1, 1] * acn + ag[1, 2] * asn
    a2 = ag[2, 0] + ag[2, 1] * acn + ag[2, 2] * asn
    den = a0 + _mag(c) * a1 + _mag(s) * a2
    return num / (den if den > 0 else 1.0)


@njit(**_JIT)
def _rel_residual_cs(G, aG, c0, s0, c1, s1, c2, s2):
    """relative_loop_residuals of one start from the cos, sin of its angles, against G (3 loops, 3, 3)
    and aG = |G| (scalars only: this runs for every start)."""
    out = 0.0
    for r in (_rel_loop(G[0], aG[0], c0, s0, c1, s1), _rel_loop(G[1], aG[1], c1, s1, c2, s2),
              _rel_loop(G[2], aG[2], c2, s2, c0, s0)):
        if r > out or r != r:
            out = r
    return out


@njit(**_JIT)
def _rel_residual(G, aG, th):
    """relative_loop_residuals of one start th (3,) (real or complex) against G (3 loops, 3, 3), aG = |G|."""
    return _rel_residual_cs(G, aG, np.cos(th[0]), np.sin(th[0]), np.cos(th[1]), np.sin(th[1]), np.cos(th[2]),
                            np.sin(th[2]))


@njit(**_JIT)
def _cos_sin_of_log(z):
    """cos θ, sin θ at θ = -i log z, from z itself: (z + 1/z)/2 and (z - 1/z)/(2i), a division instead
    of complex trigonometry."""
    inv = 1.0 / z
    return 0.5 * (z + inv), -0.5j * (z - inv)


@njit(**_JIT)
def _newton(G, th0, iterations, max_move, tol):
    """degree16.newton for one start th0 (3,), complex or real (compiled once for each: real
    trigonometry is several times cheaper); returns the best iterate. Scalars only, no scratch arrays."""
    x0, x1, x2 = th0[0], th0[1], th0[2]
    b0, b1, b2 = x0, x1, x2
    best_res = np.inf
    for it in range(iterations + 1):
        c0, s0 = np.cos(x0), np.sin(x0)
        c1, s1 = np.cos(x1), np.sin(x1)
        c2, s2 = np.cos(x2), np.sin(x2)
        F0, da0, dn0 = _loop_terms(G[0], c0, s0, c1, s1)
        F1, da1, dn1 = _loop_terms(G[1], c1, s1, c2, s2)
        F2, da2, dn2 = _loop_terms(G[2], c2, s2, c0, s0)
        res = 0.0
        for a in (abs(F0), abs(F1), abs(F2)):
            if a > res or a != a:
                res = a
        if not np.isfinite(res):
            res = np.inf
        if it == 0 or res < best_res:
            b0, b1, b2 = x0, x1, x2
            best_res = res
        if it == iterations or (tol > 0 and best_res <= tol):
            break
        det = da0 * da1 * da2 + dn0 * dn1 * dn2
        if det == 0:                # a singular Jacobian: no step (numba raises on complex x / 0)
            continue
        # the cyclic bidiagonal Jacobian solved in closed form (degree16._solve_cyclic)
        n0 = x0 - (F0 * da1 * da2 - dn0 * (F1 * da2 - dn1 * F2)) / det
        n1 = x1 - (F1 * da2 * da0 - dn1 * (F2 * da0 - dn2 * F0)) / det
        n2 = x2 - (F2 * da0 * da1 - dn2 * (F0 * da1 - dn0 * F1)) / det
        sane = True
        for nw, st in ((n0, th0[0]), (n1, th0[1]), (n2, th0[2])):
            if not (abs(nw - st) <= max_move) or not (abs(nw.imag) < 40):
                sane = False
        if sane:
            x0, x1, x2 = n0, n1, n2
    best = np.empty(3, th0.dtype)
    best[0], best[1], best[2] = b0, b1, b2
    return best


@njit(**_JIT)
def _miss(G, th):
    """The largest |loop equation| [m] at one real start th (3,)."""
    out = 0.0
    for e in range(3):
        c, s = np.cos(th[e]), np.sin(th[e])
        cn, sn = np.cos(th[(e + 1) % 3]), np.sin(th[(e + 1) % 3])
        g = G[e]
        v = (g[0, 0] + g[0, 1] * cn + g[0, 2] * sn) + c * (g[1, 0] + g[1, 1] * cn + g[1, 2] * sn) \
            + s * (g[2, 0] + g[2, 1] * cn + g[2, 2] * sn)
        out = max(out, abs(v))
    return out


@njit(**_JIT)
def loop_miss(G, real_theta):
    """degree16.loop_residuals' largest |loop equation| per start: (64, 3) real angles -> (64,) [m]."""
    out = np.zeros(real_theta.shape[0])
    for r in range(real_theta.shape[0]):
        out[r] = _miss(G, real_theta[r])
    return out


@njit(**_JIT)
def solve_loops_one(G, T, W, DFT, P, real_tol):
    """degree16.solve_loops for one pose: G (3 loops, 3, 3) -> (theta (64, 3) complex, real (64,),
    real_theta (64, 3), coeffs (17,), n_roots, alias, ok, miss (64,) [m], multiplicity (64,)) with ok
    False when the polynomial's leading coefficient vanishes (the caller then uses the reference path)."""
    coeffs, alias, pole = _univariate(G[0], G[1], G[2], T, W, DFT)
    theta = np.zeros((64, 3), np.complex128)
    real = np.zeros(64, np.bool_)
    real_theta = np.zeros((64, 3))
    if abs(coeffs[16]) <= 1e-12:
        return theta, real, real_theta, coeffs, 0, alias, False, np.zeros(64), np.zeros(64, np.int64)
    q = _real_polynomial_in_tan(coeffs, pole, P)
    if q[16] == 0.0:
        return theta, real, real_theta, coeffs, 0, alias, False, np.zeros(64), np.zeros(64, np.int64)
    t, _ = real_polynomial_roots(q)          # balanced, checked, LAPACK's roots if ours fail the check
    z1 = np.zeros(16, np.complex128)
    for i in range(16):
        z1[i] = -pole * (1.0 + 1j * t[i]) / (1.0 - 1j * t[i])
    A = _to_exp(G[0], T)
    C = _to_exp(G[2], T)
    ok = np.zeros(64, np.bool_)
    rel0 = np.full(64, np.inf)
    aG = np.abs(G)
    e = np.zeros(3, np.complex128)                           # E_12 in z2
    f = np.zeros(3, np.complex128)                           # E_31 in z3
    for i in range(16):
        z = z1[i]
        e[:] = 0
        f[:] = 0
        zp = 1.0 + 0j
        for m in range(3):
            for n in range(3):
                e[n] += A[m, n] * zp
                f[n] += C[n, m] * zp
            zp *= z
        a0, a1 = _quadratic_roots(e[0], e[1], e[2])
        b0, b1 = _quadratic_roots(f[0], f[1], f[2])
        t1 = -1j * np.log(z)
        ta = (-1j * np.log(a0), -1j * np.log(a1))
        tb = (-1j * np.log(b0), -1j * np.log(b1))
        za, zb = (a0, a1), (b0, b1)
        # a θ1 this far off the real axis is neither polished nor a real candidate below, whatever the
        # residuals of its four starts: they need not be computed
        far = abs(t1.imag) >= 0.5 and abs(t1.imag) > real_tol
        for k in range(4):
            row = 4 * i + k
            t2, t3 = ta[k // 2], tb[k % 2]
            if np.isfinite(t1) and np.isfinite(t2) and np.isfinite(t3):
                theta[row, 0], theta[row, 1], theta[row, 2] = t1, t2, t3
                ok[row] = True
                if not far:
                    c0, s0 = _cos_sin_of_log(z)
                    c1, s1 = _cos_sin_of_log(za[k // 2])
                    c2, s2 = _cos_sin_of_log(zb[k % 2])
                    rel0[row] = _rel_residual_cs(G, aG, c0, s0, c1, s1, c2, s2)
    first = np.zeros(64, np.bool_)                          # each root's own start (fold_multiplicity)
    for i in range(16):
        lo = rel0[4 * i:4 * i + 4].min()
        for k in range(4):
            r = 4 * i + k
            first[r] = ok[r] and rel0[r] == lo
            active = ok[r] and (rel0[r] == lo or rel0[r] <= 1e-3)
            if not active:
                rel0[r] = -1.0                               # marks inactive below
                continue
            if _max_abs_imag(theta[r]) < 0.5:
                theta[r] = _newton(G, theta[r], 3, np.inf, 0.0)
    scale = np.abs(G).max()
    rel = np.full(64, np.inf)
    cand = np.zeros(64, np.bool_)
    for r in range(64):
        if rel0[r] == -1.0:
            continue
        # (the reference also evaluates the residual of the complex starts, which only its reporting
        # mode uses)
        im = _max_abs_imag(theta[r])
        if im < 30 and im <= real_tol:
            rel[r] = _rel_residual(G, aG, theta[r])
            cand[r] = rel[r] <= 1e-4
    res_real = np.zeros(64)
    for r in range(64):
        if cand[r]:
            move = 10 * max(_max_abs_imag(theta[r]), np.sqrt(min(rel[r], 1.0))) + 1e-7
            real_theta[r] = _newton(G, theta[r].real.copy(), 10, move, 1e-15 * scale)
            res_real[r] = _rel_residual(G, aG, real_theta[r])
    # de-duplication: a candidate within 1e-6 rad of a better one (lower residual, then earlier) goes
    idx = np.flatnonzero(cand)
    for i in idx:
        keep = True
        for j in idx:
            if j == i:
                continue
            close = True
            for e in range(3):
                d = real_theta[i, e] - real_theta[j, e]
                if abs((d + np.pi) % (2 * np.pi) - np.pi) > 1e-6:
                    close = False
                    break
            if close and (res_real[j] < res_real[i] or (res_real[j] == res_real[i] and j < i)):
                keep = False
                break
        real[i] = keep
    # the other starts keep real_theta = 0: one evaluation serves them all
    miss = np.full(64, _miss(G, np.zeros(3)))
    for r in idx:
        miss[r] = _miss(G, real_theta[r])
    mult = _fold_multiplicity(cand, real, first, real_theta, res_real, 1e-6)
    return theta, real, real_theta, coeffs, 16, alias, True, miss, mult


@njit(**_JIT)
def _solve_loops_many(flat, T, W, DFT, P, real_tol, theta, real, real_theta, coeffs, n_roots, alias, ok, miss, mult):
    """:func:`solve_loops_one` for each pose of flat (n, 3 loops, 3, 3), into the output arrays."""
    for i in range(flat.shape[0]):
        (theta[i], real[i], real_theta[i], coeffs[i], n_roots[i], alias[i], ok[i],
         miss[i], mult[i]) = solve_loops_one(flat[i], T, W, DFT, P, real_tol)


def solve_stacked(G: np.ndarray, *, real_tol: float = 1e-3) -> dict:
    """:func:`solve_loops` with the loops stacked: G (..., 3 loops, 3, 3) (G12, G23, G31)."""
    lead = G.shape[:-3]
    flat = np.ascontiguousarray(G.reshape(-1, 3, 3, 3), dtype=np.float64)
    n = flat.shape[0]
    theta = np.zeros((n, 64, 3), complex)
    real = np.zeros((n, 64), bool)
    real_theta = np.zeros((n, 64, 3))
    coeffs = np.zeros((n, 17), complex)
    n_roots = np.zeros(n, np.int64)
    alias = np.zeros(n)
    ok = np.zeros(n, bool)
    miss = np.zeros((n, 64))
    mult = np.zeros((n, 64), np.int64)
    # one compiled loop over the poses (one entry point: numba optimises every callee into each)
    _solve_loops_many(flat, _T, _W, _DFT, _TAN, float(real_tol), theta, real, real_theta, coeffs, n_roots,
                      alias, ok, miss, mult)
    finite = np.repeat(ok, 64).reshape(-1, 64)
    for i in np.flatnonzero(~ok):
        from stridyn.strider.forward.analytic import degree16

        ref = degree16.solve_loops(flat[i, 0], flat[i, 1], flat[i, 2], real_tol=real_tol)
        theta[i], real[i], real_theta[i], coeffs[i] = ref["theta"], ref["real"], ref["real_theta"], ref["coeffs"]
        n_roots[i], alias[i], finite[i], mult[i] = ref["n_roots"], ref["alias"], ref["finite"], ref["multiplicity"]
        miss[i] = np.abs(degree16.loop_residuals(flat[i, 0], flat[i, 1], flat[i, 2], ref["real_theta"])).max(-1)
    out = {"theta": theta, "finite": finite, "real": real, "real_theta": real_theta, "coeffs": coeffs,
           "n_roots": n_roots, "alias": alias, "miss": miss, "multiplicity": mult}
    return {k: v.reshape(lead + v.shape[1:]) for k, v in out.items()}


def solve_loops(G12: np.ndarray, G23: np.ndarray, G31: np.ndarray, *, real_tol: float = 1e-3) -> dict:
    """:func:`.degree16.solve_loops` (without ``polish_complex``), compiled, batched over leading axes.

    Args:
        G12, G23, G31: (..., 3, 3) loop coefficients (eq 15, corrected).
        real_tol: as the reference.

    Returns:
        the reference's dict (``theta``, ``real``, ``real_theta``, ``coeffs``, ``n_roots``, ``alias``;
        ``finite`` marks the starts of finite roots; ``multiplicity``) plus ``miss`` (..., 64): the largest |loop
        equation| [m] of each real start. Poses whose polynomial's leading coefficient vanishes (a root
        at z = ∞), or whose QR iteration does not converge, are solved by the reference, which trims
        the root at infinity.
    """
    lead = np.broadcast_shapes(G12.shape[:-2], G23.shape[:-2], G31.shape[:-2])
    return solve_stacked(np.stack([np.broadcast_to(g, lead + (3, 3)) for g in (G12, G23, G31)], axis=-3),
                         real_tol=real_tol)


__all__ = ["solve_loops", "solve_stacked", "solve_loops_one", "loop_miss"]
