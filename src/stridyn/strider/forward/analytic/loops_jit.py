"""The 2-2-2 loop coefficients of :func:`.cases.loop_matrices`, compiled: circles C_i and eq 15 per pose.

For one pose the numpy path (:func:`.loci.circles` then :func:`.loops.q_coefficients` and
:func:`.loops.eq15_matrix`) is ~50 numpy calls on arrays of 3-27 numbers, ~0.1 ms of call overhead
for ~1 µs of arithmetic. This kernel does the same steps in one loop over the poses: the foot of each
leg at the three sample angles of its unsensed joint (DH chain applied to the foot from the distal
end), the 3-point DFT giving (Q, U, V), the nine q coefficients of eq 15 (corrected) placed in the
bilinear matrix G and divided by 2 d_i(i+1). The numpy path stays the readable reference
(``tests/strider/forward/analytic/test_analytic_jit.py`` compares them). Cached on disk
(``cache=True``).
"""

from __future__ import annotations

import functools

import numpy as np
from numba import njit

from stridyn.strider.model import kinematics as kin
from stridyn.strider.forward.analytic.trig import D_FIT, SAMPLE_ANGLES

from stridyn._jit import JIT as _JIT


@njit(**_JIT)
def _dot3(a, b):
    """a · b of two 3-vectors (no BLAS call to link and compile)."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(**_JIT)
def _foot(H1, dh, angles):
    """Foot of one leg in the body frame (3,) [m]: ``H1 A2(Θ2) A3(Θ3) A4(Θ4) (0, 0, 0, 1)``, with the
    DH rows dh (3, 4) = (a, alpha, d, theta_offset) of joints 2-4 and angles (3,) [rad]."""
    v = np.array([0.0, 0.0, 0.0, 1.0])
    w = np.zeros(4)
    for k in range(2, -1, -1):
        a, alpha, d, off = dh[k, 0], dh[k, 1], dh[k, 2], dh[k, 3]
        th = angles[k] + off
        ct, st = np.cos(th), np.sin(th)
        ca, sa = np.cos(alpha), np.sin(alpha)
        # [[ct, -st ca, st sa, a ct], [st, ct ca, -ct sa, a st], [0, sa, ca, d], [0, 0, 0, 1]] @ v
        w[0] = ct * v[0] - st * ca * v[1] + st * sa * v[2] + a * ct * v[3]
        w[1] = st * v[0] + ct * ca * v[1] - ct * sa * v[2] + a * st * v[3]
        w[2] = sa * v[1] + ca * v[2] + d * v[3]
        w[3] = v[3]
        v[:] = w
    out = np.zeros(3)
    for i in range(3):
        out[i] = H1[i, 0] * v[0] + H1[i, 1] * v[1] + H1[i, 2] * v[2] + H1[i, 3] * v[3]
    return out


@njit(**_JIT)
def loop_matrices_flat(H1, dh, A, joints, feet, samples, dfit):
    """Circles and loop matrices of n poses.

    Args:
        H1: (3, 4, 4) rotator frames 1i of the legs in the body frame.
        dh: (3, 4) DH rows (a [m], alpha [rad], d [m], theta_offset [rad]) of joints 2-4.
        A: (n, 3, 3) joint angles [rad], rows legs, columns Θ2-Θ4 (unsensed entries ignored).
        joints: (3,) the unsensed joint (2, 3 or 4) of legs 1-3.
        feet: (n, 3, 3) footholds [m].
        samples, dfit: :data:`.trig.SAMPLE_ANGLES` and :data:`.trig.D_FIT`.

    Returns:
        ``(Q, U, V, G, radius)``: (n, 3 legs, 3) circles in the body frame [m], (n, 3 loops, 3, 3) the
        corrected eq-15 matrices divided by 2 d_i(i+1) (loops 12, 23, 31) and (n, 3 legs) the radii
        ``sqrt((|U|² + |V|²)/2)`` [m].
    """
    n = A.shape[0]
    Q = np.zeros((n, 3, 3))
    U = np.zeros((n, 3, 3))
    V = np.zeros((n, 3, 3))
    G = np.zeros((n, 3, 3, 3))
    radius = np.zeros((n, 3))
    ang = np.zeros(3)
    f = np.zeros((3, 3))
    for p in range(n):
        for leg in range(3):
            for k in range(3):
                ang[:] = A[p, leg]
                ang[joints[leg] - 2] = samples[k]
                f[k] = _foot(H1[leg], dh, ang)
            for x in range(3):
                Q[p, leg, x] = dfit[0, 0] * f[0, x] + dfit[0, 1] * f[1, x] + dfit[0, 2] * f[2, x]
                U[p, leg, x] = dfit[1, 0] * f[0, x] + dfit[1, 1] * f[1, x] + dfit[1, 2] * f[2, x]
                V[p, leg, x] = dfit[2, 0] * f[0, x] + dfit[2, 1] * f[1, x] + dfit[2, 2] * f[2, x]
            radius[p, leg] = np.sqrt(0.5 * (_dot3(U[p, leg], U[p, leg]) + _dot3(V[p, leg], V[p, leg])))
        for i in range(3):
            j = (i + 1) % 3
            dQ = Q[p, j] - Q[p, i]
            dd = feet[p, j] - feet[p, i]
            d2 = dd[0] * dd[0] + dd[1] * dd[1] + dd[2] * dd[2]
            Ui, Vi, Uj, Vj = U[p, i], V[p, i], U[p, j], V[p, j]
            ri2 = 0.5 * (_dot3(Ui, Ui) + _dot3(Vi, Vi))
            rj2 = 0.5 * (_dot3(Uj, Uj) + _dot3(Vj, Vj))
            g = G[p, i]
            # eqs 15.1-15.9 (corrected 15.4) in the places of loops.eq15_matrix
            g[1, 1] = 2 * _dot3(Ui, Uj)
            g[1, 2] = 2 * _dot3(Ui, Vj)
            g[2, 1] = 2 * _dot3(Vi, Uj)
            g[2, 2] = 2 * _dot3(Vi, Vj)
            g[1, 0] = 2 * _dot3(dQ, Ui)
            g[2, 0] = 2 * _dot3(dQ, Vi)
            g[0, 1] = -2 * _dot3(dQ, Uj)
            g[0, 2] = -2 * _dot3(dQ, Vj)
            g[0, 0] = d2 - ri2 - rj2 - _dot3(dQ, dQ)
            scale = 2 * np.sqrt(d2)
            for a in range(3):
                for b in range(3):
                    g[a, b] /= scale
    return Q, U, V, G, radius


@functools.lru_cache(maxsize=64)
def _chain_constants(geom: kin.StriderGeometry) -> tuple[np.ndarray, np.ndarray]:
    """Rotator frames (3, 4, 4) and DH rows (3, 4) of joints 2-4 (corrected table) of a geometry."""
    dh = kin.dh_corrected(geom)
    H1 = np.ascontiguousarray(np.stack([kin.rotator_frame(geom, leg, dh) for leg in kin.LEGS]))
    rows = np.array([[r.a, r.alpha, r.d, r.theta_offset] for r in dh[1:]])
    H1.flags.writeable = rows.flags.writeable = False
    return H1, rows


@functools.lru_cache(maxsize=64)
def _joint_array(joints: tuple) -> np.ndarray:
    out = np.array(joints, dtype=np.int64)
    out.flags.writeable = False
    return out


def loop_matrices(geom: kin.StriderGeometry, A: np.ndarray, joints, feet: np.ndarray):
    """:func:`.cases.loop_matrices` compiled, batched over the leading axes of ``A`` and ``feet``.

    Args:
        geom: the geometry (corrected DH table).
        A: (..., 3, 3) angles [rad] (unsensed entries ignored).
        joints: the unsensed joint (2, 3 or 4) of legs 1, 2, 3.
        feet: (..., 3, 3) footholds [m].

    Returns:
        ``(Q, U, V, G, radius)``: (..., 3 legs, 3) circles [m] in the body frame, (..., 3 loops, 3, 3)
        the loop matrices G12, G23, G31 and (..., 3 legs) the circles' radii [m].
    """
    H1, rows = _chain_constants(geom)
    A, feet = np.asarray(A, dtype=float), np.asarray(feet, dtype=float)
    if A.shape != feet.shape:
        lead = np.broadcast_shapes(A.shape[:-2], feet.shape[:-2])
        A, feet = np.broadcast_to(A, lead + (3, 3)), np.broadcast_to(feet, lead + (3, 3))
    lead = A.shape[:-2]
    flat_A = np.ascontiguousarray(A.reshape(-1, 3, 3))
    flat_f = np.ascontiguousarray(feet.reshape(-1, 3, 3))
    Q, U, V, G, radius = loop_matrices_flat(H1, rows, flat_A, _joint_array(tuple(joints)), flat_f, SAMPLE_ANGLES,
                                            D_FIT)
    return (Q.reshape(lead + (3, 3)), U.reshape(lead + (3, 3)), V.reshape(lead + (3, 3)),
            G.reshape(lead + (3, 3, 3)), radius.reshape(lead + (3,)))


__all__ = ["loop_matrices", "loop_matrices_flat"]
