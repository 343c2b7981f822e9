"""Paper eqs 15-16: the loop-closure equation between two feet on circles, published and corrected.

Squaring eq 11 with eqs 13-14 gives eq 15, ``Σ q_n · (products of cos/sin of θ_i, θ_(i+1)) = 0`` with the
coefficients of eqs 15.1-15.9, and the tangent half-angle substitution gives eq 16's ``a_jk``. As printed,
15.4 repeats 15.3 (``v_i u_(i+1)``; it must be ``v_i v_(i+1)``) and the sum of eq 15 attaches q5, q6 to
θ_(i+1) and drops q7, q8 (they belong to C_i, S_i and C_(i+1), S_(i+1)); eqs 16.1-16.9 are right once eq 15
is. Both forms are kept here so :mod:`stridyn.strider.paper.errata` can show the difference numerically.
"""

from __future__ import annotations

import numpy as np


def _dot(a, b):
    return np.sum(a * b, axis=-1)


def q_coefficients(Qi, Ui, Vi, Qj, Uj, Vj, d, *, published: bool = False) -> np.ndarray:
    """Eqs 15.1-15.9 for the loop P_i P_j Q_j Q_i (j = i + 1), batched.

    Args:
        Qi, Ui, Vi: circle C_i, foot ``P_i = Q_i + U_i cos θ_i + V_i sin θ_i`` (``U = r u``, ``V = r v``),
            each (..., 3) [m] in the body frame.
        Qj, Uj, Vj: circle C_(i+1), the same [m].
        d: d_i(i+1), the foothold distance |P_(i+1) - P_i| [m], (...).
        published: use 15.4 as printed (``2 r_i r_(i+1) v_i u_(i+1)``) instead of ``v_i v_(i+1)``.

    Returns:
        (..., 9) q_1..q_9 [m²].
    """
    dQ = Qj - Qi
    Bi, Bj = np.stack([Ui, Vi], axis=-2), np.stack([Uj, Vj], axis=-2)        # rows r u, r v
    M = Bi @ np.swapaxes(Bj, -1, -2)            # [[u_i·u_j, u_i·v_j], [v_i·u_j, v_i·v_j]] r_i r_j
    wi = np.einsum("...k,...rk->...r", dQ, Bi)  # r_i (Q_j - Q_i)·(u_i, v_i)
    wj = np.einsum("...k,...rk->...r", dQ, Bj)  # r_j (Q_j - Q_i)·(u_j, v_j)
    ri2 = 0.5 * (_dot(Ui, Ui) + _dot(Vi, Vi))
    rj2 = 0.5 * (_dot(Uj, Uj) + _dot(Vj, Vj))
    q = np.stack([
        2 * M[..., 0, 0],                                   # 15.1  2 r_i r_(i+1) u_i·u_(i+1)
        2 * M[..., 0, 1],                                   # 15.2  2 r_i r_(i+1) u_i·v_(i+1)
        2 * M[..., 1, 0],                                   # 15.3  2 r_i r_(i+1) v_i·u_(i+1)
        2 * (M[..., 1, 0] if published else M[..., 1, 1]),  # 15.4  printed v_i u_(i+1); corrected v_i v_(i+1)
        2 * wi[..., 0],                                     # 15.5  2 r_i (Q_(i+1) - Q_i)·u_i
        2 * wi[..., 1],                                     # 15.6  2 r_i (Q_(i+1) - Q_i)·v_i
        -2 * wj[..., 0],                                    # 15.7  2 r_(i+1) (Q_i - Q_(i+1))·u_(i+1)
        -2 * wj[..., 1],                                    # 15.8  2 r_(i+1) (Q_i - Q_(i+1))·v_(i+1)
        np.asarray(d) ** 2 - ri2 - rj2 - _dot(dQ, dQ),      # 15.9  d² - r_i² - r_(i+1)² - |Q_(i+1) - Q_i|²
    ], axis=-1)
    return q


def eq15_matrix(q: np.ndarray, *, published: bool = False) -> np.ndarray:
    """Eq 15 as bilinear coefficients G (..., 3, 3): ``eq15 = b(θ_i)ᵀ G b(θ_(i+1))``, b = (1, cos, sin).

    Corrected: ``q1 C_i C_(i+1) + q2 C_i S_(i+1) + q3 S_i C_(i+1) + q4 S_i S_(i+1) + q5 C_i + q6 S_i
    + q7 C_(i+1) + q8 S_(i+1) + q9 = 0``, which equals ``d² - |P_(i+1) - P_i|²``.
    Published: ``... + q5 C_(i+1) + q6 S_(i+1) + q9 = 0`` (q7, q8 absent).
    """
    G = np.zeros(q.shape[:-1] + (3, 3))
    G[..., 1, 1], G[..., 1, 2], G[..., 2, 1], G[..., 2, 2] = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    G[..., 0, 0] = q[..., 8]
    if published:
        G[..., 0, 1], G[..., 0, 2] = q[..., 4], q[..., 5]
    else:
        G[..., 1, 0], G[..., 2, 0] = q[..., 4], q[..., 5]
        G[..., 0, 1], G[..., 0, 2] = q[..., 6], q[..., 7]
    return G


def eq16_published(q: np.ndarray) -> np.ndarray:
    """Eqs 16.1-16.9 as printed: ``a[j, k]`` (..., 3, 3), coefficient of ``t_i^j t_(i+1)^k``."""
    q1, q2, q3, q4, q5, q6, q7, q8, q9 = np.moveaxis(q, -1, 0)
    a = np.empty(q.shape[:-1] + (3, 3))
    a[..., 0, 0] = q1 + q5 + q7 + q9            # 16.1
    a[..., 0, 1] = 2 * (q2 + q8)                # 16.2
    a[..., 0, 2] = -q1 + q5 - q7 + q9           # 16.3
    a[..., 1, 0] = 2 * (q3 + q6)                # 16.4
    a[..., 1, 1] = 4 * q4                       # 16.5
    a[..., 1, 2] = -2 * (q3 - q6)               # 16.6
    a[..., 2, 0] = -q1 - q5 + q7 + q9           # 16.7
    a[..., 2, 1] = -2 * (q2 - q8)               # 16.8
    a[..., 2, 2] = q1 - q5 - q7 + q9            # 16.9
    return a
