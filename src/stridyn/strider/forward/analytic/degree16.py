"""The 2-2-2 case (paper §3.2.4): three loop equations, Sylvester elimination to one polynomial of degree 16.

Each loop ``E_i(θ_i, θ_(i+1)) = 0`` (eq 15, corrected) is bilinear in (cos, sin) of its two angles, i.e.
biquadratic in ``z_i = e^{iθ_i}`` (the exponential form of eq 16). θ3 is eliminated from E_23 and E_31 by
the resultant of two quadratics, R(z1, z2) of degree 4 in each; θ2 from E_12 and R by a 6×6 Sylvester
determinant, whose value is a polynomial of degree 16 in z1 (the paper's "16th-degree polynomial"). Its
coefficients come exactly from evaluating the determinant at 32 points of the unit circle and an FFT
(the upper 15 coefficients must vanish: a built-in accuracy check). All 16 roots come from one 16×16
companion eigenproblem; each is back-substituted to (z2, z3), polished by complex Newton steps on the
three original equations, and the real ones (|z| = 1) are polished again as real angles.
"""

from __future__ import annotations

import functools

import numpy as np

from stridyn.strider.forward.analytic.trig import basis, keep_best, quadratic_roots, to_exp

N_EVAL = 32
_W = np.exp(2j * np.pi * np.arange(N_EVAL) / N_EVAL)


@functools.lru_cache(maxsize=16)
def _pmul2_scatter(m1: int, n1: int, m2: int, n2: int) -> np.ndarray:
    """0/1 matrix (m1 n1 m2 n2, (m1+m2-1)(n1+n2-1)) sending each product a_ij b_kl to power (i+k, j+l)."""
    T = np.zeros((m1, n1, m2, n2, m1 + m2 - 1, n1 + n2 - 1))
    for i, j, k, l in np.ndindex(m1, n1, m2, n2):
        T[i, j, k, l, i + k, j + l] = 1.0
    T = T.reshape(m1 * n1 * m2 * n2, -1)
    T.flags.writeable = False
    return T


def _pmul2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Product of bivariate polynomials (..., m1, n1) × (..., m2, n2) (ascending powers): all products
    of coefficients, summed into their powers by one matrix product."""
    m1, n1 = a.shape[-2:]
    m2, n2 = b.shape[-2:]
    prod = a[..., :, :, None, None] * b[..., None, None, :, :]
    # einsum, not @: a BLAS product here would wake OpenBLAS's threads, which then spin in every batch
    out = np.einsum("...k,kp->...p", prod.reshape(prod.shape[:-4] + (-1,)), _pmul2_scatter(m1, n1, m2, n2))
    return out.reshape(out.shape[:-1] + (m1 + m2 - 1, n1 + n2 - 1))


def _outer(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return x[..., :, None] * y[..., None, :]


def resultant_z3(B: np.ndarray, C: np.ndarray) -> np.ndarray:
    """``R(z1, z2) = Res_z3(E_23, E_31)`` as coefficients (..., 5, 5) indexed [power of z1, power of z2].

    Args:
        B: (..., 3, 3) exponential coefficients of E_23, [power of z2, power of z3].
        C: (..., 3, 3) exponential coefficients of E_31, [power of z3, power of z1].
    """
    # As quadratics in z3: E_23 = Σ_n p_n(z2) z3^n, E_31 = Σ_m q_m(z1) z3^m.
    p = [B[..., :, n] for n in range(3)]          # coefficients in z2
    q = [C[..., m, :] for m in range(3)]          # coefficients in z1

    def pq(a, b):   # p_a(z2) q_b(z1) as [z1, z2]
        return _outer(q[b], p[a])

    # Res = (p2 q0 - p0 q2)^2 - (p2 q1 - p1 q2)(p1 q0 - p0 q1)
    u = pq(2, 0) - pq(0, 2)
    v = pq(2, 1) - pq(1, 2)
    w = pq(1, 0) - pq(0, 1)
    return _pmul2(u, u) - _pmul2(v, w)


def sylvester(A: np.ndarray, R: np.ndarray, z1: np.ndarray) -> np.ndarray:
    """The 6×6 Sylvester matrix in z2 of E_12 (quadratic) and R (quartic) at the values ``z1``.

    Args:
        A: (..., 3, 3) exponential coefficients of E_12, [power of z1, power of z2].
        R: (..., 5, 5) from :func:`resultant_z3`.
        z1: (..., k) values.

    Returns:
        (..., k, 6, 6); column c multiplies z2^c.
    """
    e = np.einsum("...mn,...km->...kn", A, z1[..., None] ** np.arange(3))      # (..., k, 3)
    r = np.einsum("...mn,...km->...kn", R, z1[..., None] ** np.arange(5))      # (..., k, 5)
    S = np.zeros(z1.shape + (6, 6), dtype=complex)
    for k in range(4):
        S[..., k, k:k + 3] = e
    for k in range(2):
        S[..., 4 + k, k:k + 5] = r
    return S


def univariate(G12: np.ndarray, G23: np.ndarray, G31: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The degree-16 polynomial in z1 = e^{iθ_1} of the 2-2-2 case.

    Args:
        G12, G23, G31: (..., 3, 3) bilinear trigonometric coefficients of the loops (θ1, θ2), (θ2, θ3),
            (θ3, θ1) (eq 15, corrected), in the basis (1, cos, sin) of each angle.

    Returns:
        ``(c, alias)``: c (..., 17) complex coefficients of z1^0..z1^16, normalised to max |c| = 1; alias
        (...,) the largest |coefficient| of z1^17..z1^31 relative to max |c| (0 up to rounding).
    """
    A, B, C = to_exp(G12), to_exp(G23), to_exp(G31)
    # constant scalings of each equation keep the determinant well scaled and do not move roots
    A = A / np.abs(A).max(axis=(-2, -1), keepdims=True)
    R = resultant_z3(B / np.abs(B).max(axis=(-2, -1), keepdims=True), C / np.abs(C).max(axis=(-2, -1), keepdims=True))
    R = R / np.abs(R).max(axis=(-2, -1), keepdims=True)
    S = sylvester(A, R, np.broadcast_to(_W, A.shape[:-2] + (N_EVAL,)))
    det = np.linalg.det(S)
    coeffs = np.fft.fft(det, axis=-1) / N_EVAL
    scale = np.abs(coeffs[..., :17]).max(axis=-1, keepdims=True)
    scale = np.where(scale > 0, scale, 1.0)
    alias = np.abs(coeffs[..., 17:]).max(axis=-1) / scale[..., 0]
    return coeffs[..., :17] / scale, alias


def companion_roots(c: np.ndarray, rel_tol: float = 1e-12) -> tuple[np.ndarray, np.ndarray]:
    """Roots of degree-16 polynomials (..., 17), batched; a vanishing leading coefficient (a root at
    z = ∞: not a real angle) is handled by trimming, per polynomial.

    Returns:
        ``(roots (..., 16) complex, finite (..., 16) bool)``; non-finite slots are padded with ∞.
    """
    flat = c.reshape(-1, c.shape[-1])
    out = np.full((flat.shape[0], 16), np.inf + 0j)
    fin = np.zeros((flat.shape[0], 16), dtype=bool)
    good = np.abs(flat[:, 16]) > rel_tol
    if np.any(good):
        cg = flat[good]
        M = np.zeros((cg.shape[0], 16, 16), dtype=complex)
        M[:, 1:, :-1] = np.eye(15)
        M[:, :, -1] = -cg[:, :16] / cg[:, 16:17]
        out[good] = np.linalg.eigvals(M)
        fin[good] = True
    for idx in np.nonzero(~good)[0]:
        from stridyn.strider.forward.analytic.trig import roots
        r = roots(flat[idx], rel_tol)
        out[idx, :r.size] = r
        fin[idx, :r.size] = True
    return out.reshape(c.shape[:-1] + (16,)), fin.reshape(c.shape[:-1] + (16,))


def _poly_eval(Acoef: np.ndarray, za: np.ndarray, zb: np.ndarray) -> np.ndarray:
    """``Σ A[m, n] za^m zb^n`` with A (..., 3, 3) and za, zb (..., k)."""
    pa = za[..., None] ** np.arange(3)
    pb = zb[..., None] ** np.arange(3)
    return np.einsum("...km,...mn,...kn->...k", pa, Acoef, pb)


def back_substitute(G12, G23, G31, z1: np.ndarray) -> np.ndarray:
    """Newton starts (z1, z2, z3) for each root z1: both roots z2 of E_12(z1, ·) with both roots z3 of
    E_31(·, z1) (four per root). Near two solutions that (almost) share θ1 these quadratics have
    (almost) double roots and the right combination cannot be told apart by residuals, so all four
    are polished and the converged ones de-duplicated.

    Returns:
        (..., 4k, 3) complex; rows ``4 i .. 4 i + 3`` belong to ``z1[..., i]``.
    """
    A, C = to_exp(G12), to_exp(G31)
    e = np.einsum("...mn,...km->...kn", A, z1[..., None] ** np.arange(3))      # E_12 in z2
    f = np.einsum("...mn,...kn->...km", C, z1[..., None] ** np.arange(3))      # E_31 in z3
    z2c = quadratic_roots(e)                                                  # (..., k, 2)
    z3c = quadratic_roots(f)
    z2g = np.repeat(z2c, 2, axis=-1)                                          # combos 00 01 10 11
    z3g = np.tile(z3c, 2)
    z1g = np.repeat(z1[..., None], 4, axis=-1)
    return np.stack([z1g, z2g, z3g], axis=-1).reshape(z1.shape[:-1] + (4 * z1.shape[-1], 3))


def relative_loop_residuals(G12, G23, G31, theta: np.ndarray) -> np.ndarray:
    """Largest |loop equation| over the three loops at θ (..., k, 3) divided by its evaluation bound
    ``Σ |G| |b| |b|``: ~1e-16 at a root whatever |Im θ| is."""
    theta = np.asarray(theta)
    G = np.stack([G12, G23, G31], axis=-3)[..., None, :, :, :]             # (..., 1, 3 eqs, 3, 3)
    aG = np.abs(G)
    c, s = np.cos(theta), np.sin(theta)
    cn, sn = c.take(_NEXT_I, -1)[..., None], s.take(_NEXT_I, -1)[..., None]
    Gb = G[..., 0] + G[..., 1] * cn + G[..., 2] * sn                      # G_e b(θ_(e+1))
    num = np.abs(Gb[..., 0] + c * Gb[..., 1] + s * Gb[..., 2])
    ac, as_, acn, asn = np.abs(c), np.abs(s), np.abs(cn), np.abs(sn)
    aGb = aG[..., 0] + aG[..., 1] * acn + aG[..., 2] * asn                # |G_e| |b(θ_(e+1))|
    den = aGb[..., 0] + ac * aGb[..., 1] + as_ * aGb[..., 2]
    return (num / np.where(den > 0, den, 1.0)).max(axis=-1)


def _distinct(theta: np.ndarray, valid: np.ndarray, tol: float = 1e-8, score: np.ndarray | None = None) -> np.ndarray:
    """``valid`` minus every entry equal (to ``tol``: in z = e^{iθ} for complex θ, in wrapped angle for
    real θ) to a better valid entry of the same row: lower ``score`` (e.g. residual) wins, then the
    earlier index."""
    # compare only the valid entries: move them to the front, keep the widest row's count
    order = np.argsort(~valid, axis=-1, kind="stable")
    K = int(valid.sum(axis=-1).max()) if valid.size else 0
    if K == 0:
        return valid.copy()
    order = order[..., :K]
    theta_c = np.take_along_axis(theta, order[..., None], axis=-2)
    valid_c = np.take_along_axis(valid, order, axis=-1)
    score_c = None if score is None else np.take_along_axis(score, order, axis=-1)
    keep_c = _distinct_dense(theta_c, valid_c, tol, score_c)
    out = np.zeros_like(valid)
    np.put_along_axis(out, order, keep_c, axis=-1)
    return out


def _distinct_dense(theta, valid, tol, score):
    if np.iscomplexobj(theta):
        z = np.exp(1j * np.where(valid[..., None], theta, 0))
        diff = np.abs(z[..., :, None, :] - z[..., None, :, :]) / (1 + np.abs(z[..., :, None, :]))
    else:
        d = theta[..., :, None, :] - theta[..., None, :, :]
        diff = np.abs((d + np.pi) % (2 * np.pi) - np.pi)
    close = np.all(diff <= tol, axis=-1)
    close &= valid[..., None, :] & valid[..., :, None]
    k = theta.shape[-2]
    earlier = np.tril(np.ones((k, k), dtype=bool), k=-1)
    if score is None:
        better = earlier
    else:
        si, sj = score[..., :, None], score[..., None, :]
        better = (sj < si) | ((sj == si) & earlier)
    return valid & ~(close & better).any(axis=-1)


def fold_multiplicity(cand: np.ndarray, kept: np.ndarray, best: np.ndarray, real_theta: np.ndarray,
                      score: np.ndarray, tol: float = 1e-6) -> np.ndarray:
    """How many roots of the polynomial each kept real candidate of one pose stands for (0 if not kept).

    Near a fold two roots merge: a real pair closer than ``tol`` [rad], or a conjugate pair a hair off
    the real axis whose real parts coincide, is de-duplicated to one candidate that counts twice, so
    that the real count stays even as for any real polynomial. Each root is counted where its best
    back-substitution start (``best``: the combination that closes the loops best before Newton; the
    other three may converge to a neighbour's solution) ends: at the best (lowest ``score``, then
    earliest) ``kept`` row within ``tol`` in every angle. A kept row that no best start reaches (two
    solutions sharing θ1: both roots' best starts pick the same one) takes one from a row that got
    several. Plain Python on arrays: also compiled by :mod:`.degree16_jit`.

    Args:
        cand: (64,) bool, the real candidates before de-duplication. kept: (64,) bool, those kept.
        best: (64,) bool, each root's best start (rows 4 i .. 4 i + 3 are root i's).
        real_theta: (64, 3) the candidates' real angles [rad]. score: (64,) their residuals.
        tol: the de-duplication distance [rad].

    Returns:
        (64,) int64: the multiplicity of each kept row (>= 1), 0 elsewhere.
    """
    n = cand.shape[0]
    out = np.zeros(n, np.int64)
    for r in range(n):
        if not (cand[r] and best[r]):
            continue
        owner = -1
        for j in range(n):
            if not kept[j]:
                continue
            close = True
            for e in range(3):
                d = real_theta[r, e] - real_theta[j, e]
                if abs((d + np.pi) % (2 * np.pi) - np.pi) > tol:
                    close = False
                    break
            if close and (owner < 0 or score[j] < score[owner]):
                owner = j
        if owner >= 0:
            out[owner] += 1
    for j in range(n):
        if kept[j] and out[j] == 0:
            out[j] = 1
            donor = np.argmax(out)
            if out[donor] >= 2:
                out[donor] -= 1
    return out


def _stack_G(G12, G23, G31) -> np.ndarray:
    return np.stack([G12, G23, G31], axis=-3)[..., None, :, :, :]          # (..., 1, 3 eqs, 3, 3)


def loop_residuals(G12, G23, G31, theta: np.ndarray) -> np.ndarray:
    """The three loop equations (eq 15) at angles θ (..., k, 3) (real or complex) -> (..., k, 3), each
    divided by 2 d_i(i+1) (≈ the distance error [m] for real angles)."""
    b = basis(theta)                                                       # (..., k, 3 vars, 3)
    return np.einsum("...ep,...epq,...eq->...e", b, _stack_G(G12, G23, G31), b[..., _NEXT, :])


_NEXT = [1, 2, 0]
_NEXT2 = [2, 0, 1]
_NEXT_I, _NEXT2_I = np.array(_NEXT), np.array(_NEXT2)      # for ndarray.take (far cheaper than list indexing)


def _solve_cyclic(a: np.ndarray, b: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Solve the loop Jacobian system ``a_e x_e + b_e x_(e+1) = F_e`` (e = 0, 1, 2 cyclic), batched.

    The Jacobian of the three loops is cyclic bidiagonal (loop e involves θ_e and θ_(e+1)), so
    ``det = a0 a1 a2 + b0 b1 b2`` and ``x_e = (F_e a_(e+1) a_(e+2) - b_e (F_(e+1) a_(e+2) - b_(e+1) F_(e+2)))
    / det``; a singular Jacobian gives a non-finite x (the caller does not take that step).
    """
    a1, a2, b1 = a.take(_NEXT_I, -1), a.take(_NEXT2_I, -1), b.take(_NEXT_I, -1)
    F1, F2 = F.take(_NEXT_I, -1), F.take(_NEXT2_I, -1)
    det = a[..., 0] * a[..., 1] * a[..., 2] + b[..., 0] * b[..., 1] * b[..., 2]
    return (F * a1 * a2 - b * (F1 * a2 - b1 * F2)) / det[..., None]     # non-finite if singular


def newton(G12, G23, G31, theta: np.ndarray, iterations: int = 3, max_move=np.inf, tol: float = 0.0,
           active: np.ndarray | None = None) -> np.ndarray:
    """Newton steps on the three loop equations in θ (..., k, 3) (complex allowed), batched.

    Returns the iterate with the smallest residual seen (a diverging step is never kept), never one
    farther than ``max_move`` [rad] (scalar or per start, (..., k)) from the start, so a start near one
    of two close roots stays with it instead of jumping to its neighbour. Stops early once every
    ``active`` start (default all) has a residual <= ``tol``.
    """
    # G[..., e, p, q]: loop e, basis index p of θ_e, q of θ_(e+1); (..., 1, 3, 3, 3) against θ (..., k, 3)
    G = np.stack([G12, G23, G31], axis=-3)[..., None, :, :, :]
    G0, G1, G2 = G[..., 0], G[..., 1], G[..., 2]                         # columns q = 1, cos, sin of θ_(e+1)
    theta = np.array(theta)
    start = theta
    best, best_res = theta, None
    act = None if active is None else np.asarray(active)
    with np.errstate(all="ignore"):
        for it in range(iterations + 1):
            c, s = np.cos(theta), np.sin(theta)
            cn, sn = c.take(_NEXT_I, -1)[..., None], s.take(_NEXT_I, -1)[..., None]
            Gb = G0 + G1 * cn + G2 * sn                                      # G_e b(θ_(e+1)), (..., k, 3, 3)
            F = Gb[..., 0] + c * Gb[..., 1] + s * Gb[..., 2]
            best, best_res = keep_best(theta, F, best, best_res)
            if it == iterations or (tol > 0 and np.all(np.where(act, best_res, 0.0) <= tol if act is not None
                                                        else best_res <= tol)):
                break
            da = c * Gb[..., 2] - s * Gb[..., 1]                              # ∂E_e/∂θ_e
            Gd = G2 * cn - G1 * sn                                           # G_e b'(θ_(e+1))
            dnext = Gd[..., 0] + c * Gd[..., 1] + s * Gd[..., 2]             # ∂E_e/∂θ_(e+1)
            new = theta - _solve_cyclic(da, dnext, F)
            # a step to |Im θ| > 40 (|z| beyond e^±40), too far, or to non-finite values (NaN compares
            # false) is not taken
            sane = (np.abs(new - start).max(axis=-1) <= max_move) & (np.abs(np.imag(new)).max(axis=-1) < 40)
            theta = np.where(sane[..., None], new, theta)
    return best


def _masked_newton(Gs, theta: np.ndarray, mask: np.ndarray, *, max_move=np.inf, **kw) -> np.ndarray:
    """:func:`newton` on the starts where ``mask`` (..., k) holds only: gathered into one flat batch,
    polished, scattered back (the others are returned unchanged)."""
    idx = np.nonzero(mask)
    out = theta.copy()
    if idx[0].size == 0:
        return out
    Gc = [np.broadcast_to(G, mask.shape[:-1] + G.shape[-2:])[idx[:-1]] for G in Gs]      # (M, 3, 3)
    mv = np.broadcast_to(max_move, mask.shape)[idx][:, None] if np.ndim(max_move) else max_move
    out[idx] = newton(*Gc, theta[idx][:, None, :], max_move=mv, **kw)[:, 0]
    return out


def solve_loops(G12, G23, G31, *, real_tol: float = 1e-3, polish_complex: bool = False) -> dict:
    """All solutions of the three loop equations, batched over the leading axes.

    Args:
        G12, G23, G31: (..., 3, 3) bilinear loop coefficients (eq 15, corrected).
        real_tol: a root counts as real when every ``|Im θ_i| = |ln |z_i||`` is below this (the angles
            are then polished as real numbers by Newton steps and verified by the caller). Rounding
            leaves real roots ~1e-11 off the circle, nearly double ones up to ~1e-4 (Newton converges
            only linearly there): the loose threshold keeps them, verification removes anything that
            does not close the loops.
        polish_complex: more Newton steps on all roots and de-duplication of ``finite`` (for reporting
            the complex solutions; the real ones do not need it).

    Returns:
        dict with ``theta`` (..., 64, 3) complex angles [rad] (θ1, θ2, θ3) of the polished Newton starts
        (four per root of the polynomial), ``finite`` (..., 64) bool marking the converged starts (only
        meaningful with ``polish_complex``: the distinct converged solutions, 16 in general; otherwise
        roots far from the real axis are not polished), ``real``
        (..., 64) the real ones, ``real_theta`` (..., 64, 3) their real polished angles, ``coeffs``
        (..., 17) the degree-16 polynomial in z1, ``n_roots`` (...,) its number of finite roots
        (with multiplicity: 16 unless its leading coefficient vanishes), ``alias`` (...,),
        ``multiplicity`` (..., 64) int: how many roots each ``real`` start stands for
        (:func:`fold_multiplicity`: 2 for a pair merged at a fold), 0 elsewhere.
    """
    c, alias = univariate(G12, G23, G31)
    z1, finite = companion_roots(c)
    n_roots = finite.sum(axis=-1)
    z1 = np.where(finite, z1, 1.0)
    z = back_substitute(G12, G23, G31, z1)
    with np.errstate(all="ignore"):
        theta = -1j * np.log(z)
    ok = np.isfinite(theta).all(axis=-1) & np.repeat(finite, 4, axis=-1)
    theta = np.where(ok[..., None], theta, 0)
    # complex Newton on the plausible starts (each root's best combination, and any other that nearly
    # closes the loops): near a cluster of roots the back-substituted z2, z3 are only ~sqrt(eps)
    # accurate, which could push a real solution off the unit circle
    with np.errstate(all="ignore"):
        rel0 = np.where(ok, relative_loop_residuals(G12, G23, G31, theta), np.inf)
    r4 = rel0.reshape(rel0.shape[:-1] + (-1, 4))
    best = (r4 == r4.min(axis=-1, keepdims=True)).reshape(rel0.shape)
    first = ok & best                                  # each root's own start (fold_multiplicity)
    active = ok & (best | (rel0 <= 1e-3))
    # without reporting, only starts near the real axis matter (|Im θ| < 0.5 rad in every angle)
    polish = active if polish_complex else active & (np.abs(theta.imag).max(axis=-1) < 0.5)
    theta = _masked_newton((G12, G23, G31), theta, polish, iterations=6 if polish_complex else 3)
    with np.errstate(all="ignore"):
        rel = np.where(active & (np.abs(theta.imag) < 30).all(axis=-1),
                       relative_loop_residuals(G12, G23, G31, theta), np.inf)
    # distinct converged solutions (de-duplication costs a pairwise comparison: only when reporting)
    finite = _distinct(theta, rel <= 1e-10, score=rel) if polish_complex else rel <= 1e-10
    # real candidates: looser, because at a (nearly) double root Newton converges only linearly; the
    # real Newton steps below and the caller's verification decide
    cand = (rel <= 1e-4) & np.all(np.abs(theta.imag) <= real_tol, axis=-1)
    # a start may move ~10x its distance from a real root (imaginary part, or sqrt of its residual for
    # a slowly converging one): it converges to its own real root, not to a close neighbour
    move = 10 * np.maximum(np.abs(theta.imag).max(axis=-1), np.sqrt(np.minimum(rel, 1.0))) + 1e-7
    scale = float(np.max(np.abs(_stack_G(G12, G23, G31))))
    real_theta = _masked_newton((G12, G23, G31), np.where(cand[..., None], theta.real, 0.0), cand, iterations=10,
                                max_move=move, tol=1e-15 * scale)
    res_real = relative_loop_residuals(G12, G23, G31, real_theta)
    real = _distinct(real_theta, cand, tol=1e-6, score=res_real)   # closer than 1e-6 rad: one (double) solution
    mult = np.zeros(real.shape, np.int64)
    for i in np.ndindex(real.shape[:-1]):
        mult[i] = fold_multiplicity(cand[i], real[i], first[i], real_theta[i], res_real[i])
    return {"theta": theta, "finite": finite, "real": real, "real_theta": real_theta, "coeffs": c, "n_roots": n_roots,
            "alias": alias, "multiplicity": mult}


def coeffs_in_tan(c: np.ndarray) -> np.ndarray:
    """Re-express a polynomial in z = e^{iθ} (..., n+1) as one in t = tan(θ/2) (same degree, the
    paper's variable): ``(1 - i t)^n p((1 + i t)/(1 - i t))``, normalised to max |coef| = 1."""
    n = c.shape[-1] - 1
    plus = np.array([1.0, 1j])
    minus = np.array([1.0, -1j])
    out = np.zeros(c.shape, dtype=complex)
    for j in range(n + 1):
        term = np.array([1.0 + 0j])
        for _ in range(j):
            term = np.convolve(term, plus)
        for _ in range(n - j):
            term = np.convolve(term, minus)
        out += c[..., j:j + 1] * term
    return out / np.abs(out).max(axis=-1, keepdims=True)


__all__ = ["univariate", "solve_loops", "coeffs_in_tan", "loop_residuals", "relative_loop_residuals", "newton",
           "resultant_z3", "sylvester", "companion_roots", "back_substitute", "fold_multiplicity"]
