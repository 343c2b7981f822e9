"""Trigonometric polynomials in joint angles, their exponential form, and their real roots.

Every loop-closure equation of STriDER's forward displacement is a trigonometric polynomial of degree
one in each unsensed joint angle, ``b(θa)ᵀ G b(θb)`` with the basis ``b(θ) = (1, cos θ, sin θ)``.
Multiplying by ``z = e^{iθ}`` turns it into an ordinary polynomial of degree two in each ``z``. We
eliminate and root-find in ``z`` rather than in the paper's tangent half-angle ``t = tan(θ/2)``: real
angles are exactly the roots on the unit circle, θ = 180° is the harmless ``z = -1`` (``t`` would be
infinite), and a coefficient that vanishes only moves a root to ``z = 0`` or ``∞``, never a real one.
"""

from __future__ import annotations

import numpy as np

#: ``z · b(θ)`` as coefficients of ``(1, z, z²)``: rows 1, cos, sin (cos = (z + 1/z)/2,
#: sin = (z - 1/z)/(2i)).
T_EXP = np.array([[0.0, 1.0, 0.0], [0.5, 0.0, 0.5], [0.5j, 0.0, -0.5j]])

#: ``(1 + t²) · b(θ)`` as coefficients of ``(1, t, t²)``, t = tan(θ/2): rows 1, cos, sin (paper §3.2.4).
T_TAN = np.array([[1.0, 0.0, 1.0], [1.0, 0.0, -1.0], [0.0, 2.0, 0.0]])

#: Three equally spaced sample angles: a degree-one trigonometric polynomial is fixed by its values
#: there, ``f = D @ samples`` gives its (1, cos, sin) coefficients exactly (a 3-point DFT).
SAMPLE_ANGLES = np.array([0.0, 2.0 * np.pi / 3.0, 4.0 * np.pi / 3.0])
D_FIT = np.array([np.full(3, 1.0 / 3.0), 2.0 / 3.0 * np.cos(SAMPLE_ANGLES), 2.0 / 3.0 * np.sin(SAMPLE_ANGLES)])

#: The error of a resultant that vanishes identically (also raised for the compiled solvers).
SINGULAR_PAIR_MESSAGE = ("the two loop equations have infinitely many common solutions (the circle lies on the "
                         "foot's locus surface): a singular configuration")


def basis(theta) -> np.ndarray:
    """``(1, cos θ, sin θ)`` stacked on a new last axis; θ [rad] real or complex, any shape."""
    theta = np.asarray(theta)
    return np.stack([np.ones_like(theta), np.cos(theta), np.sin(theta)], axis=-1)


def dbasis(theta) -> np.ndarray:
    """Derivative of :func:`basis` with respect to θ: ``(0, -sin θ, cos θ)``."""
    theta = np.asarray(theta)
    return np.stack([np.zeros_like(theta), -np.sin(theta), np.cos(theta)], axis=-1)


def to_exp(G: np.ndarray) -> np.ndarray:
    """Bilinear trigonometric coefficients (..., 3, 3) -> coefficients ``A[m, n]`` of ``za^m zb^n`` of
    ``za zb b(θa)ᵀ G b(θb)`` (complex, (..., 3, 3))."""
    return np.einsum("pm,...pq,qn->...mn", T_EXP, G, T_EXP)


def to_tan(G: np.ndarray) -> np.ndarray:
    """Bilinear trigonometric coefficients (..., 3, 3) -> coefficients ``a[j, k]`` of ``ta^j tb^k`` of
    ``(1 + ta²)(1 + tb²) b(θa)ᵀ G b(θb)`` (the form of paper eq 16)."""
    return np.einsum("pm,...pq,qn->...mn", T_TAN, G, T_TAN)


def pmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Product of polynomials given by coefficients (ascending powers) on the last axis, batched."""
    na, nb = a.shape[-1], b.shape[-1]
    out = np.zeros(np.broadcast_shapes(a.shape[:-1], b.shape[:-1]) + (na + nb - 1,),
                   dtype=np.result_type(a, b))
    for i in range(na):
        out[..., i:i + nb] += a[..., i:i + 1] * b
    return out


def roots(coeffs: np.ndarray, rel_tol: float = 1e-13) -> np.ndarray:
    """All finite roots of one polynomial (ascending coefficients), as eigenvalues of its companion
    matrix, after trimming leading/trailing coefficients below ``rel_tol`` × the largest.

    In the exponential variable a trimmed leading (trailing) coefficient only removes roots near ∞ (0),
    which are never real angles. Returns a complex array (length = degree after trimming).
    """
    c = np.asarray(coeffs, dtype=complex)
    scale = np.abs(c).max() if c.size else 0.0
    if scale == 0.0:
        return np.zeros(0, dtype=complex)
    keep = np.nonzero(np.abs(c) > rel_tol * scale)[0]
    lo, hi = keep[0], keep[-1]
    c = c[lo:hi + 1]
    n = c.size - 1  # the lo roots at exactly z = 0 are dropped: never real angles
    if n == 0:
        return np.zeros(0, dtype=complex)
    C = np.zeros((n, n), dtype=complex)
    C[1:, :-1] = np.eye(n - 1)
    C[:, -1] = -c[:-1] / c[-1]
    return np.linalg.eigvals(C)


def unit_circle_angles(z: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Split roots ``z = e^{iθ}`` into real angles (``||z| - 1| <= tol``, θ = arg z [rad]) and a mask.

    The threshold is deliberately loose (a nearly double real root is perturbed off the circle by
    ~sqrt(eps)); every accepted angle is polished and verified afterwards.
    """
    z = np.asarray(z)
    ok = np.abs(np.abs(z) - 1.0) <= tol
    return np.angle(z), ok


def univariate_real_roots(g: np.ndarray, tol: float = 1e-6) -> np.ndarray:
    """Real roots θ [rad] of ``g · b(θ) = g0 + g1 cos θ + g2 sin θ`` (one equation, (3,) real).

    Solved as the quadratic ``z (g · b)`` in ``z``; near-tangent (double) roots that rounding pushes
    slightly off the unit circle are kept and, when both of a pair land on the same angle, merged.
    """
    A = g @ T_EXP
    z = roots(A)
    theta, ok = unit_circle_angles(z, tol)
    theta = theta[ok]
    if theta.size == 2 and abs(np.angle(np.exp(1j * (theta[0] - theta[1])))) < 1e-9:
        theta = theta[:1]
    return theta


def stationary_angles(gs: np.ndarray) -> np.ndarray:
    """Real angles θ [rad] where ``F(θ) = Σ_k (g_k · b(θ))²`` is stationary, ``gs`` (k, 3) real.

    F is a trigonometric polynomial of degree 2, ``F = Σ_{n=-2..2} f_n z^n``; ``dF/dθ = Σ i n f_n z^n``,
    so the stationary points are the unit-circle roots of a quartic. Every common zero of the g_k (the
    over-determined 3-3-2 case) is a minimum of F, hence among them, also when the g_k are tangent.
    """
    A = gs @ T_EXP                                  # (k, 3): z g_k(θ), powers 0..2
    F = pmul(A, A).sum(axis=0)                      # z² Σ g_k², powers 0..4 (θ real: g_k real)
    dF = 1j * np.arange(-2, 3) * F                  # z² dF/dθ
    z = roots(dF)
    theta, ok = unit_circle_angles(z, 1e-4)
    return theta[ok]


def bilinear_eval(G: np.ndarray, ta, tb) -> np.ndarray:
    """``b(θa)ᵀ G b(θb)`` for G (..., 3, 3) and angles broadcastable to its batch shape."""
    return np.einsum("...p,...pq,...q->...", basis(ta), G, basis(tb))


def quadratic_roots(c: np.ndarray) -> np.ndarray:
    """Both roots of ``c0 + c1 x + c2 x²`` (..., 3) complex, by the cancellation-free formula.

    A vanishing ``c2`` gives one root at infinity (returned as a huge number, never on the unit circle).
    """
    c = np.asarray(c, dtype=complex)
    c0, c1, c2 = c[..., 0], c[..., 1], c[..., 2]
    disc = np.sqrt(c1 * c1 - 4 * c2 * c0)
    sgn = np.where((np.conj(c1) * disc).real >= 0, 1.0, -1.0)
    qq = -0.5 * (c1 + sgn * disc)
    tiny = 1e-300
    with np.errstate(divide="ignore", invalid="ignore"):
        x1 = np.where(np.abs(c2) > tiny, qq / np.where(np.abs(c2) > tiny, c2, 1), 1e300)
        x2 = np.where(np.abs(qq) > tiny, c0 / np.where(np.abs(qq) > tiny, qq, 1), 0.0)
    return np.stack([x1, x2], axis=-1)


def keep_best(theta: np.ndarray, F: np.ndarray, best: np.ndarray, best_res):
    """Newton bookkeeping: the iterate (..., k, n) with the smallest max |F| so far (non-finite = ∞)."""
    res = np.abs(F).max(axis=-1)
    res = np.where(np.isfinite(res), res, np.inf)
    if best_res is None:
        return theta, res
    take = res < best_res
    return np.where(take[..., None], theta, best), np.where(take, res, best_res)


def _newton_pair(G1: np.ndarray, G2: np.ndarray, th: np.ndarray, iterations: int,
                 max_move=np.inf, *, compiled: bool = True) -> np.ndarray:
    """Newton steps on ``b(θa)ᵀ G_k b(θb) = 0``, k = 1, 2, for θ (k, 2) (real or complex); keeps the
    iterate of smallest residual, never one farther than ``max_move`` [rad] from the start; a start whose
    step falls below :data:`.trig_jit.NEWTON_STEP_TOL` has converged and stays where it is.
    ``compiled`` runs the same iteration in :func:`.trig_jit.newton_pair`; this numpy code is the
    reference."""
    from stridyn.strider.forward.analytic.trig_jit import NEWTON_STEP_TOL, newton_pair

    if compiled:
        th = np.asarray(th)
        z = np.ascontiguousarray(th, dtype=complex).reshape(-1, 2)
        mv = np.broadcast_to(np.asarray(max_move, dtype=float), (z.shape[0],)).copy()
        out = newton_pair(np.ascontiguousarray(G1, dtype=complex), np.ascontiguousarray(G2, dtype=complex),
                          z, int(iterations), mv)
        return out if np.iscomplexobj(th) else out.real
    th = np.array(th)
    start = th
    best, best_res = th, None
    done = np.zeros(th.shape[0], dtype=bool)     # converged: frozen (its residual no longer changes)
    with np.errstate(all="ignore"):
        for it in range(iterations + 1):
            ba, bb, da, db = basis(th[:, 0]), basis(th[:, 1]), dbasis(th[:, 0]), dbasis(th[:, 1])
            F = np.stack([np.einsum("kp,pq,kq->k", ba, G, bb) for G in (G1, G2)], axis=-1)
            best, best_res = keep_best(th, F, best, best_res)
            if it == iterations:
                break
            J = np.stack([np.stack([np.einsum("kp,pq,kq->k", da, G, bb), np.einsum("kp,pq,kq->k", ba, G, db)], -1)
                          for G in (G1, G2)], axis=-2)
            det = J[:, 0, 0] * J[:, 1, 1] - J[:, 0, 1] * J[:, 1, 0]
            step = np.stack([(J[:, 1, 1] * F[:, 0] - J[:, 0, 1] * F[:, 1]) / det,
                             (J[:, 0, 0] * F[:, 1] - J[:, 1, 0] * F[:, 0]) / det], axis=-1)
            new = th - step
            sane = np.all(np.isfinite(new) & (np.abs(np.imag(new)) < 40), axis=-1)
            sane &= (np.abs(new - start).max(axis=-1) <= max_move) & ~done
            done |= sane & (np.abs(step).max(axis=-1) <= NEWTON_STEP_TOL)
            th = np.where(sane[:, None], new, th)
    return best


def _unique(th: np.ndarray, tol: float = 1e-6, score: np.ndarray | None = None) -> np.ndarray:
    """Drop solutions (k, n) equal (in z = e^{iθ}, to ``tol``) to a better one: lower ``score``
    first (e.g. residual), then earlier; closer than 1e-6 rad is one (double) solution."""
    order = np.arange(th.shape[0]) if score is None else np.argsort(score, kind="stable")
    z = np.exp(1j * th)
    keep: list[int] = []
    for k in order:
        if not any(np.abs(z[k] - z[m]).max() < tol for m in keep):
            keep.append(int(k))
    return th[sorted(keep)]


def relative_residual(A: np.ndarray, th: np.ndarray) -> np.ndarray:
    """``|Σ A[m, n] za^m zb^n| / Σ |A[m, n]| |za|^m |zb|^n`` at θ (k, 2): the residual of the
    exponential-form equation relative to its evaluation error bound (small only at a true root)."""
    z = np.exp(1j * th)
    pa, pb = z[:, 0:1] ** np.arange(3), z[:, 1:2] ** np.arange(3)
    num = np.abs(np.einsum("km,mn,kn->k", pa, A, pb))
    den = np.einsum("km,mn,kn->k", np.abs(pa), np.abs(A), np.abs(pb))
    return num / np.where(den > 0, den, 1.0)


def _pair_candidates(A1: np.ndarray, A2: np.ndarray) -> np.ndarray:
    """Starting points (k, 2) [rad, complex] from eliminating za: every root zb of the degree-8
    resultant with every root za of either quadratic at that zb (a root of the resultant that is
    multiple, hence inaccurate, still gives its true za among these)."""
    p = [A1[m, :] for m in range(3)]                 # E1 = Σ_m p_m(zb) za^m
    q = [A2[m, :] for m in range(3)]
    u = pmul(p[2], q[0]) - pmul(p[0], q[2])
    v = pmul(p[2], q[1]) - pmul(p[1], q[2])
    w = pmul(p[1], q[0]) - pmul(p[0], q[1])
    res = pmul(u, u) - pmul(v, w)                    # degree 8 in zb
    size = (np.abs(np.stack([u, v, w])).max()) ** 2
    if np.abs(res).max() <= 1e-11 * max(size, 1e-300):
        from stridyn.errors import SingularityError
        raise SingularityError(SINGULAR_PAIR_MESSAGE, float(np.abs(res).max()))
    zb = roots(res, rel_tol=1e-10)
    zb = zb[np.isfinite(zb) & (np.abs(zb) > 1e-8) & (np.abs(zb) < 1e8)]
    pz = np.stack([np.polyval(pm[::-1], zb) for pm in p], axis=-1)
    qz = np.stack([np.polyval(qm[::-1], zb) for qm in q], axis=-1)
    za = np.concatenate([quadratic_roots(pz), quadratic_roots(qz)], axis=-1)      # (k, 4)
    zz = np.stack([za, np.repeat(zb[:, None], 4, axis=1)], axis=-1).reshape(-1, 2)
    with np.errstate(all="ignore"):
        th = -1j * np.log(zz)
    return th[np.all(np.isfinite(th), axis=-1)]


def solve_bilinear_pair(G1: np.ndarray, G2: np.ndarray, *, real_tol: float = 1e-4) -> tuple[np.ndarray, np.ndarray]:
    """All solutions (θa, θb) of two bilinear trigonometric equations ``b(θa)ᵀ G_k b(θb) = 0``.

    Each variable in turn is eliminated by the resultant of the two quadratics in its ``z`` (a polynomial
    of degree 8 in the other); every root is back-substituted with each candidate of the eliminated
    variable, Newton-polished, kept if it closes both equations, and the union is de-duplicated. Doing
    both eliminations means a solution is lost only if its projections on both angles are multiple
    roots, i.e. at a genuine double solution (tangency). For STriDER's 3-3-1 loci (sphere, torus,
    annulus) four of the eight roots have the other variable at ``z = 0`` or ``∞`` (the circle meets the
    surface at the circular points at infinity): they are dropped, so at most four solutions are finite,
    as the paper's counts say.

    Args:
        G1, G2: (3, 3) real coefficients.
        real_tol: ``|Im θ|`` (= ``|ln |z||``) below which a polished root counts as real.

    Returns:
        ``(real, complex_all)``: real solutions (n, 2) [rad] and all finite solutions (m, 2) complex.

    Raises:
        SingularityError: the resultant vanishes identically (infinitely many solutions: the circle
            lies on the surface, paper §3.2.3 last paragraph).
    """
    A1, A2 = to_exp(G1 / np.abs(G1).max()), to_exp(G2 / np.abs(G2).max())
    th = np.concatenate([_pair_candidates(A1, A2), _pair_candidates(A1.T, A2.T)[:, ::-1]])
    if th.size == 0:
        return np.zeros((0, 2)), np.zeros((0, 2), dtype=complex)
    th = _newton_pair(G1, G2, th, 7)
    th = th[np.all(np.abs(th.imag) < 15, axis=-1)]     # |z| in (3e-7, 3e6): za -> 0, ∞ are spurious
    r1, r2 = relative_residual(A1, th), relative_residual(A2, th)
    good = (r1 <= 1e-9) & (r2 <= 1e-9)
    th = _unique(th[good], score=np.maximum(r1, r2)[good])
    real = np.all(np.abs(th.imag) <= real_tol, axis=-1)
    move = 10 * np.abs(th[real].imag).max(axis=-1) + 1e-7           # stay with its own root
    thr = _newton_pair(G1, G2, th[real].real, 3, max_move=move) if np.any(real) else np.zeros((0, 2))
    return _unique(thr), th
