"""Compiled body poses from foot triangles (eqs 9-10), quaternions and rotation angles, batched.

Every forward-displacement candidate becomes a body pose through its foot triangle; these numba kernels
(``cache=True``) do the small-array arithmetic of :mod:`stridyn.strider.model.pose` in one call per
batch, in the same operation order as the numpy functions they serve, which stay the documented entry
points and validate their input first:

- :func:`triangle_frames`: the foot-triangle frame of eqs 9-10 (:func:`stridyn.strider.model.pose.triangle_frame`);
- :func:`fit_frames`: the body pose carrying one triangle onto another, ``F_ground F_body^-1``
  (:func:`stridyn.strider.model.pose.rigid_fit`), with the side-length mismatch;
- :func:`rotation_angles`: the angle of ``Ra^T Rb`` by the quaternion ``2 atan2(|v|, |w|)``
  (:func:`stridyn.strider.model.pose.rotation_angle`), accurate near 0;
- :func:`quaternions`: quaternions (x, y, z, w) of rotation matrices, as ``pin.Quaternion(R).coeffs()``
  (Eigen's algorithm; Pinocchio's coefficient order);
- :func:`candidate_poses`: eqs 9-10 for every candidate of every stance in one call (the verification's,
  :mod:`stridyn.strider.forward.verify`, and the batch's).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from stridyn._jit import JIT as _JIT


@njit(**_JIT)
def _frame(P, R, c):
    """Triangle frame of one (3, 3) P into R (columns u_x, u_y, u_z) and c (centroid); False when
    degenerate (coincident or collinear points, relative 1e-9)."""
    for i in range(3):
        c[i] = (P[0, i] + P[1, i] + P[2, i]) / 3.0
    e1x, e1y, e1z = P[0, 0] - c[0], P[0, 1] - c[1], P[0, 2] - c[2]
    e2x, e2y, e2z = P[1, 0] - c[0], P[1, 1] - c[1], P[1, 2] - c[2]
    n1 = math.sqrt(e1x * e1x + e1y * e1y + e1z * e1z)
    nx, ny, nz = e1y * e2z - e1z * e2y, e1z * e2x - e1x * e2z, e1x * e2y - e1y * e2x
    nn = math.sqrt(nx * nx + ny * ny + nz * nz)
    scale = 0.0
    for r in range(3):
        for i in range(3):
            scale = max(scale, abs(P[r, i] - c[i]))
    scale = max(scale, 1e-300)
    if not (n1 > 1e-9 * scale and nn > 1e-9 * scale * scale and scale >= 1e-12):
        return False
    ux, uy_, uz_ = e1x / n1, e1y / n1, e1z / n1
    zx, zy, zz = nx / nn, ny / nn, nz / nn
    R[0, 0], R[1, 0], R[2, 0] = ux, uy_, uz_
    R[0, 2], R[1, 2], R[2, 2] = zx, zy, zz
    R[0, 1] = zy * uz_ - zz * uy_                           # u_y = u_z x u_x
    R[1, 1] = zz * ux - zx * uz_
    R[2, 1] = zx * uy_ - zy * ux
    return True


@njit(**_JIT)
def triangle_frames(P):
    """Frames of (M, 3, 3) triangles: rotations (M, 3, 3) (columns u_x, u_y, u_z), centroids (M, 3)
    [m], and the index of the first degenerate triangle (-1 if none)."""
    M = P.shape[0]
    R = np.zeros((M, 3, 3))
    c = np.zeros((M, 3))
    bad = -1
    for m in range(M):
        if not _frame(P[m], R[m], c[m]) and bad < 0:
            bad = m
    return R, c, bad


@njit(**_JIT)
def _side_lengths(P, out):
    for k in range(3):
        n = (k + 1) % 3
        dx, dy, dz = P[n, 0] - P[k, 0], P[n, 1] - P[k, 1], P[n, 2] - P[k, 2]
        out[k] = math.sqrt(dx * dx + dy * dy + dz * dz)


@njit(**_JIT)
def fit_frames(B, Rg, cg, G):
    """Body poses ``R (M, 3, 3)``, ``p (M, 3)`` [m] carrying body-frame triangles B (M, 3, 3) onto the
    ground triangles G (M, 3, 3) with frames (Rg, cg) (eqs 9-10: ``H = F_ground F_body^-1``), the
    largest side-length mismatch (M,) [m] of each pair (inf for a degenerate body triangle), and the index of the first degenerate body
    triangle (-1 if none)."""
    M = B.shape[0]
    R = np.zeros((M, 3, 3))
    p = np.zeros((M, 3))
    mismatch = np.zeros(M)
    Rb = np.empty((3, 3))
    cb = np.empty(3)
    sb = np.empty(3)
    sg = np.empty(3)
    bad = -1
    for m in range(M):
        if not _frame(B[m], Rb, cb):
            if bad < 0:
                bad = m
            mismatch[m] = np.inf                             # no frame: only a least-squares fit
            continue
        for i in range(3):
            for j in range(3):
                R[m, i, j] = Rg[m, i, 0] * Rb[j, 0] + Rg[m, i, 1] * Rb[j, 1] + Rg[m, i, 2] * Rb[j, 2]
        for i in range(3):
            p[m, i] = cg[m, i] - (R[m, i, 0] * cb[0] + R[m, i, 1] * cb[1] + R[m, i, 2] * cb[2])
        _side_lengths(B[m], sb)
        _side_lengths(G[m], sg)
        mismatch[m] = max(abs(sb[0] - sg[0]), abs(sb[1] - sg[1]), abs(sb[2] - sg[2]))
    return R, p, mismatch, bad


@njit(**_JIT)
def _quaternion(R, out):
    """Quaternion (x, y, z, w) of one rotation matrix, Eigen's algorithm step for step (so the same
    numbers as ``pin.Quaternion(R).coeffs()``)."""
    t = R[0, 0] + R[1, 1] + R[2, 2]
    if t > 0:
        t = math.sqrt(t + 1.0)
        out[3] = 0.5 * t
        t = 0.5 / t
        out[0] = (R[2, 1] - R[1, 2]) * t
        out[1] = (R[0, 2] - R[2, 0]) * t
        out[2] = (R[1, 0] - R[0, 1]) * t
    else:
        i = 0
        if R[1, 1] > R[0, 0]:
            i = 1
        if R[2, 2] > R[i, i]:
            i = 2
        j = (i + 1) % 3
        k = (j + 1) % 3
        t = math.sqrt(R[i, i] - R[j, j] - R[k, k] + 1.0)
        out[i] = 0.5 * t
        t = 0.5 / t
        out[3] = (R[k, j] - R[j, k]) * t
        out[j] = (R[j, i] + R[i, j]) * t
        out[k] = (R[k, i] + R[i, k]) * t


@njit(**_JIT)
def quaternions(R):
    """(M, 4) quaternions (x, y, z, w) of (M, 3, 3) rotation matrices, as ``pin.Quaternion(R).coeffs()``."""
    out = np.empty((R.shape[0], 4))
    for m in range(R.shape[0]):
        _quaternion(R[m], out[m])
    return out


@njit(**_JIT)
def rotation_angles(Ra, Rb):
    """Angles [rad] in [0, pi] of ``Ra[m]^T Rb[m]`` for (M, 3, 3) pairs: ``2 atan2(|v|, |w|)`` of its
    quaternion."""
    M = Ra.shape[0]
    out = np.empty(M)
    rel = np.empty((3, 3))
    quat = np.empty(4)
    for m in range(M):
        for i in range(3):
            for j in range(3):
                rel[i, j] = Ra[m, 0, i] * Rb[m, 0, j] + Ra[m, 1, i] * Rb[m, 1, j] + Ra[m, 2, i] * Rb[m, 2, j]
        _quaternion(rel, quat)
        v = math.sqrt(quat[0] * quat[0] + quat[1] * quat[1] + quat[2] * quat[2])
        out[m] = 2.0 * math.atan2(v, abs(quat[3]))
    return out


@njit(**_JIT)
def candidate_poses(body, feet, owner):
    """Eqs 9-10 for every candidate of every stance at once: the body pose carrying candidate m's
    body-frame feet ``body[m]`` (M, 3, 3) onto its stance's footholds ``feet[owner[m]]`` (N, 3, 3) [m].

    Returns:
        ``(R (M, 3, 3), p (M, 3) [m], quat (M, 4) (x, y, z, w), mismatch (M,) [m], bad_stance,
        bad_candidate)``: ``mismatch`` the largest foot-triangle side-length difference (the
        loop-closure error), ``bad_*`` the first degenerate foothold / body triangle (-1 if none).
    """
    M = body.shape[0]
    Rg, cg, bad_stance = triangle_frames(feet)
    G = np.empty((M, 3, 3))
    Rm = np.empty((M, 3, 3))
    cm = np.empty((M, 3))
    for m in range(M):
        G[m] = feet[owner[m]]
        Rm[m] = Rg[owner[m]]
        cm[m] = cg[owner[m]]
    R, p, mismatch, bad_candidate = fit_frames(body, Rm, cm, G)
    return R, p, quaternions(R), mismatch, bad_stance, bad_candidate


__all__ = ["triangle_frames", "fit_frames", "quaternions", "rotation_angles", "candidate_poses"]
