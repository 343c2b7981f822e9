"""Compiled Newton polish for two bilinear trigonometric equations (:func:`.trig._newton_pair`).

The 3-3-1 and 3-2-1 cases polish up to ~64 starts of ``b(θa)ᵀ G_k b(θb) = 0``, k = 1, 2, per pose; in
numpy each of the eight iterations is a dozen small einsum calls. This is the same iteration per start
in numba (``cache=True``): keep the iterate of smallest residual, take a step only if it stays finite,
within ``|Im θ| < 40`` and within ``max_move`` of the start, stop a start after a step below
:data:`NEWTON_STEP_TOL` (converged: further steps only move it by rounding; most starts from the
eliminations are roots already). :func:`.trig._newton_pair` stays the reference
(``tests/strider/forward/analytic/test_analytic_jit.py`` compares them).
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: Newton step [rad] below which a root has converged (the next one only moves it by rounding).
NEWTON_STEP_TOL = 1e-13


@njit(cache=True, nogil=True, error_model="numpy")
def bilinear(G, ca, sa, cb, sb):
    """b(θa)ᵀ G b(θb) and its two partial derivatives, from cos / sin of both angles."""
    r0 = G[0, 0] + G[0, 1] * cb + G[0, 2] * sb
    r1 = G[1, 0] + G[1, 1] * cb + G[1, 2] * sb
    r2 = G[2, 0] + G[2, 1] * cb + G[2, 2] * sb
    d0 = G[0, 2] * cb - G[0, 1] * sb
    d1 = G[1, 2] * cb - G[1, 1] * sb
    d2 = G[2, 2] * cb - G[2, 1] * sb
    return r0 + ca * r1 + sa * r2, ca * r2 - sa * r1, d0 + ca * d1 + sa * d2


@njit(cache=True, nogil=True, error_model="numpy")
def _cos_sin(t):
    """cos t, sin t of a complex angle from one real sin / cos pair and cosh / sinh of Im t (cheaper
    than the two complex functions, which each evaluate all four)."""
    x, y = t.real, t.imag
    cx, sx = np.cos(x), np.sin(x)
    if abs(y) < 0.5:
        ch, sh = np.cosh(y), np.sinh(y)
    else:                                  # no cancellation in (e^y - e^-y) / 2 here
        e = np.exp(y)
        ch, sh = 0.5 * (e + 1.0 / e), 0.5 * (e - 1.0 / e)
    return complex(cx * ch, -sx * sh), complex(sx * ch, cx * sh)


@njit(cache=True, nogil=True, error_model="numpy")
def newton_pair(G1, G2, th0, iterations, max_move):
    """Newton on both equations for each start th0 (k, 2) complex; max_move (k,) [rad]."""
    k = th0.shape[0]
    out = th0.copy()
    for i in range(k):
        a, b = th0[i, 0], th0[i, 1]
        best_a, best_b, best_res = a, b, np.inf
        for it in range(iterations + 1):
            (ca, sa), (cb, sb) = _cos_sin(a), _cos_sin(b)
            f1, f1a, f1b = bilinear(G1, ca, sa, cb, sb)
            f2, f2a, f2b = bilinear(G2, ca, sa, cb, sb)
            res = max(abs(f1), abs(f2))
            if not np.isfinite(res):
                res = np.inf
            if it == 0 or res < best_res:
                best_a, best_b, best_res = a, b, res
            if it == iterations:
                break
            det = f1a * f2b - f1b * f2a
            if det == 0:            # a singular Jacobian: no step (numba raises on complex x / 0)
                continue
            step_a = (f2b * f1 - f1b * f2) / det
            step_b = (f1a * f2 - f2a * f1) / det
            na, nb = a - step_a, b - step_b
            sane = (np.isfinite(na.real) and np.isfinite(na.imag) and np.isfinite(nb.real)
                    and np.isfinite(nb.imag) and abs(na.imag) < 40 and abs(nb.imag) < 40
                    and max(abs(na - th0[i, 0]), abs(nb - th0[i, 1])) <= max_move[i])
            if sane:
                a, b = na, nb
                if max(abs(step_a), abs(step_b)) <= NEWTON_STEP_TOL:
                    # converged: the reference freezes it, so its residual is the last one to compare
                    (ca, sa), (cb, sb) = _cos_sin(a), _cos_sin(b)
                    res = max(abs(bilinear(G1, ca, sa, cb, sb)[0]), abs(bilinear(G2, ca, sa, cb, sb)[0]))
                    if np.isfinite(res) and res < best_res:
                        best_a, best_b = a, b
                    break
        out[i, 0], out[i, 1] = best_a, best_b
    return out


__all__ = ["newton_pair", "bilinear", "NEWTON_STEP_TOL"]
