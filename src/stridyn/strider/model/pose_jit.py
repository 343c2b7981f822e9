"""Compiled kernels of the small-array geometry every forward-displacement candidate goes through.

A state estimator verifies a handful of candidates per control cycle, and a workspace map millions:
at 3-9 numbers per array, numpy's per-call overhead (~1-3 µs) is most of the cost of the readable
batched code. These numba kernels (``cache=True``: compiled once per environment, then loaded from
disk) do the same arithmetic in one call per batch, in the same operation order as the numpy
functions they serve, which stay the documented entry points and validate their input first:

- :func:`leg_kinematics`: feet and J2-J4 axes of the three legs in the body frame
  (:meth:`stridyn.strider.model.chains.LegChains.kinematics`; ``LegChains.kinematics_reference`` is the
  numpy composition, compared in ``tests/strider/test_geometry_jit.py``);
- :func:`triangle_frames`: the foot-triangle frame of eqs 9-10 (:func:`stridyn.strider.model.pose.triangle_frame`);
- :func:`fit_frames`: the body pose carrying one triangle onto another, ``F_ground F_body^-1``
  (:func:`stridyn.strider.model.pose.rigid_fit`), with the side-length mismatch;
- :func:`rotation_angles`: the angle of ``Ra^T Rb`` by the quaternion ``2 atan2(|v|, |w|)``
  (:func:`stridyn.strider.model.pose.rotation_angle`), accurate near 0;
- :func:`quaternions`: quaternions (x, y, z, w) of rotation matrices, as ``pin.Quaternion(R).coeffs()``
  (Eigen's algorithm; Pinocchio's coefficient order);
- :func:`candidate_poses`: eqs 9-10 for every candidate of every stance in one call;
- :func:`select_candidates`: the pose groups, representatives and solution order of
  :func:`stridyn.strider.forward.solution.select` (the rules of ``representatives``);
- :func:`foot_jacobians`: d(feet)/d(body twist, joints) from the leg kinematics
  (:meth:`stridyn.strider.model.chains.LegChains.foot_jacobian`, the one tripod Jacobian);
- :func:`support_margins`: the stability margins
  (:func:`stridyn.strider.model.stability.support_plane_height`, ``triangle_margin``);
- :func:`min_singular_values`: the smallest singular value of many small matrices, as accurate as
  LAPACK's SVD (``np.linalg.svd``);
- :func:`body_coms`: whole-robot centres of mass from the model's inertias along the leg chains
  (``pin.centerOfMass``);
- :func:`prepare_candidates`, :func:`accepted_solutions`: the verification's stages before and after
  Pinocchio's constraint evaluations, each one call (:func:`stridyn.strider.forward.verify.verify_batch`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

_JIT = dict(cache=True, nogil=True, error_model="numpy")
_ULP = np.finfo(np.float64).eps


@njit(**_JIT)
def _leg_chain(placements, axes, all_z, leg, th, Rs, ps):
    """One leg's frames in the body frame: joint J(k+2)'s frame after its rotation ``th[k]`` [rad]
    (``Rs[k]``, ``ps[k]`` [m]) for k = 0, 1, 2, and the foot frame (``Rs[3]``, ``ps[3]``)."""
    R = placements[leg, 0, :3, :3].copy()
    p = placements[leg, 0, :3, 3].copy()
    Rn = np.empty((3, 3))
    for k in range(3):
        if k:
            M = placements[leg, k]
            for i in range(3):
                p[i] += R[i, 0] * M[0, 3] + R[i, 1] * M[1, 3] + R[i, 2] * M[2, 3]
            for i in range(3):
                for j in range(3):
                    Rn[i, j] = R[i, 0] * M[0, j] + R[i, 1] * M[1, j] + R[i, 2] * M[2, j]
            R[:, :] = Rn
        c, sn = math.cos(th[k]), math.sin(th[k])
        if all_z:                               # R Rz(t): columns x, y turn in their plane, z stays
            for i in range(3):
                x, y = R[i, 0], R[i, 1]
                R[i, 0] = c * x + sn * y
                R[i, 1] = c * y - sn * x
        else:                                   # Rodrigues: I + sin t K + (1 - cos t) K^2, K = [a]x
            a0, a1, a2 = axes[leg, k, 0], axes[leg, k, 1], axes[leg, k, 2]
            K = np.array([[0.0, -a2, a1], [a2, 0.0, -a0], [-a1, a0, 0.0]])
            Rk = np.eye(3) + sn * K + (1.0 - c) * (K @ K)
            for i in range(3):
                for j in range(3):
                    Rn[i, j] = R[i, 0] * Rk[0, j] + R[i, 1] * Rk[1, j] + R[i, 2] * Rk[2, j]
            R[:, :] = Rn
        Rs[k] = R
        ps[k] = p
    F = placements[leg, 3]
    for i in range(3):
        ps[3, i] = p[i] + (R[i, 0] * F[0, 3] + R[i, 1] * F[1, 3] + R[i, 2] * F[2, 3])
        for j in range(3):
            Rs[3, i, j] = R[i, 0] * F[0, j] + R[i, 1] * F[1, j] + R[i, 2] * F[2, j]


@njit(**_JIT)
def leg_kinematics(placements, axes, all_z, angles):
    """Feet (S, 3, 3), axis points (S, 3, 3, 3) and unit axis directions (S, 3, 3, 3) in the body
    frame [m] for (S, 3, 3) joint angles [rad] (rows legs, columns Θ2, Θ3, Θ4).

    ``placements`` (3 legs, 4, 4, 4): J2 placement in the body frame, J3 in J2, J4 in J3, foot in J4
    (homogeneous); ``axes`` (3, 3, 3) the local unit axis of each joint; ``all_z``: every axis is +z
    (the URDF's revolute-about-z joints: the rotation turns two columns in their plane)."""
    S = angles.shape[0]
    feet = np.empty((S, 3, 3))
    points = np.empty((S, 3, 3, 3))
    dirs = np.empty((S, 3, 3, 3))
    Rs = np.empty((4, 3, 3))
    ps = np.empty((4, 3))
    for s in range(S):
        for leg in range(3):
            _leg_chain(placements, axes, all_z, leg, angles[s, leg], Rs, ps)
            for k in range(3):
                a0, a1, a2 = axes[leg, k, 0], axes[leg, k, 1], axes[leg, k, 2]
                for i in range(3):
                    points[s, leg, k, i] = ps[k, i]
                    dirs[s, leg, k, i] = Rs[k, i, 2] if all_z else Rs[k, i, 0] * a0 + Rs[k, i, 1] * a1 + Rs[k, i, 2] * a2
            for i in range(3):
                feet[s, leg, i] = ps[3, i]
    return feet, points, dirs


@njit(**_JIT)
def body_coms(placements, axes, all_z, angles, masses, levers, root_mass, root_com):
    """Whole-robot centres of mass (S, 3) in the body frame [m] for (S, 3, 3) joint angles [rad]:
    the body's mass ``root_mass`` [kg] at ``root_com`` (body frame) and each leg link's mass
    ``masses[leg, k]`` at ``levers[leg, k]`` in its joint's frame (Pinocchio's inertias)."""
    S = angles.shape[0]
    out = np.empty((S, 3))
    Rs = np.empty((4, 3, 3))
    ps = np.empty((4, 3))
    total = root_mass
    for leg in range(3):
        for k in range(3):
            total += masses[leg, k]
    for s in range(S):
        acc = np.empty(3)
        for i in range(3):
            acc[i] = root_mass * root_com[i]
        for leg in range(3):
            _leg_chain(placements, axes, all_z, leg, angles[s, leg], Rs, ps)
            for k in range(3):
                m = masses[leg, k]
                c0, c1, c2 = levers[leg, k, 0], levers[leg, k, 1], levers[leg, k, 2]
                for i in range(3):
                    acc[i] += m * (ps[k, i] + Rs[k, i, 0] * c0 + Rs[k, i, 1] * c1 + Rs[k, i, 2] * c2)
        for i in range(3):
            out[s, i] = acc[i] / total
    return out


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


@njit(**_JIT)
def _pose_distance(Ra, pa, Rb, pb, rel, quat):
    """|pa - pb| [m] + the rotation angle [rad] between Ra and Rb (``rel``, ``quat``: scratch)."""
    for i in range(3):
        for j in range(3):
            rel[i, j] = Ra[0, i] * Rb[0, j] + Ra[1, i] * Rb[1, j] + Ra[2, i] * Rb[2, j]
    _quaternion(rel, quat)
    v = math.sqrt(quat[0] * quat[0] + quat[1] * quat[1] + quat[2] * quat[2])
    dx, dy, dz = pa[0] - pb[0], pa[1] - pb[1], pa[2] - pb[2]
    return math.sqrt(dx * dx + dy * dy + dz * dz) + 2.0 * math.atan2(v, abs(quat[3]))


@njit(**_JIT)
def _less(a, b, n):
    """Lexicographic a[:n] < b[:n]."""
    for i in range(n):
        if a[i] != b[i]:
            return a[i] < b[i]
    return False


@njit(**_JIT)
def _round9(x):
    """numpy's ``np.round(x, 9)``, step for step."""
    return np.rint(x * 1e9) / 1e9


@njit(**_JIT)
def select_candidates(angles, R, p, owner, idx, n_stances, tol):
    """The work of :func:`stridyn.strider.forward.solution.select`, compiled.

    The candidates ``idx`` (ascending) are grouped by stance (``owner``) and, within each stance, by
    pose (:func:`pose_group_heads`' rule); each group's representative is its least folded member
    (smallest sum of |angles| rounded to 1e-9, then the rounded angles); each stance's
    representatives are sorted by their rounded angles, then rounded position.

    Returns:
        ``(reps, offsets, rep_of)``: representatives (indices into the candidates), stance by stance in
        solution order; ``offsets`` (n_stances + 1,); ``rep_of`` (len(idx),) the representative of each
        candidate of ``idx``.
    """
    n = idx.size
    counts = np.zeros(n_stances + 1, np.int64)
    for i in range(n):
        counts[owner[idx[i]] + 1] += 1
    for s in range(n_stances):
        counts[s + 1] += counts[s]
    fill = counts[:n_stances].copy()
    order = np.empty(n, np.int64)                    # idx, stable-sorted by stance
    pos_of = np.empty(n, np.int64)
    for i in range(n):
        s = owner[idx[i]]
        order[fill[s]] = idx[i]
        pos_of[i] = fill[s]
        fill[s] += 1
    fkey = np.empty((n, 10))
    skey = np.empty((n, 12))
    for k in range(n):
        c = order[k]
        fold = 0.0
        for i in range(3):
            for j in range(3):
                fold += abs(angles[c, i, j])
                a = _round9(angles[c, i, j])
                fkey[k, 1 + 3 * i + j] = a
                skey[k, 3 * i + j] = a
        fkey[k, 0] = _round9(fold)
        for i in range(3):
            skey[k, 9 + i] = _round9(p[c, i])
    head = np.empty(n, np.int64)
    heads = np.empty(n, np.int64)
    rep = np.full(n, -1, np.int64)
    rel = np.empty((3, 3))
    quat = np.empty(4)
    out = np.empty(n, np.int64)
    offsets = np.zeros(n_stances + 1, np.int64)
    m = 0
    for s in range(n_stances):
        lo, hi = counts[s], counts[s + 1]
        nh = 0
        for k in range(lo, hi):
            g = -1
            for h in range(nh):
                j = heads[h]
                if _pose_distance(R[order[k]], p[order[k]], R[order[j]], p[order[j]], rel, quat) < tol:
                    g = j
                    break
            if g < 0:
                heads[nh] = k
                nh += 1
                g = k
            head[k] = g
            if rep[g] < 0 or _less(fkey[k], fkey[rep[g]], 10):
                rep[g] = k
        start = m
        for h in range(nh):
            r = rep[heads[h]]
            j = m
            while j > start and _less(skey[r], skey[out[j - 1]], 12):
                out[j] = out[j - 1]
                j -= 1
            out[j] = r
            m += 1
        offsets[s + 1] = m
    reps = np.empty(m, np.int64)
    for i in range(m):
        reps[i] = order[out[i]]
    rep_of = np.empty(n, np.int64)
    for i in range(n):
        rep_of[i] = order[rep[head[pos_of[i]]]]
    return reps, offsets, rep_of


@njit(**_JIT)
def foot_jacobians(feet, points, dirs):
    """d(feet)/d(body twist, Θ2..Θ4 of legs 1-3) (M, 9, 15) from :func:`leg_kinematics`' outputs
    (body frame): rows the feet, columns the twist (linear, angular, body frame; Pinocchio's
    free-flyer velocity) then the nine joints: the one tripod Jacobian
    (:meth:`stridyn.strider.model.chains.LegChains.foot_jacobian`)."""
    M = feet.shape[0]
    J = np.zeros((M, 9, 15))
    for m in range(M):
        for leg in range(3):
            fx, fy, fz = feet[m, leg, 0], feet[m, leg, 1], feet[m, leg, 2]
            r = 3 * leg
            J[m, r, 0] = J[m, r + 1, 1] = J[m, r + 2, 2] = 1.0
            # -[f]x: d foot / d omega = omega x f -> -[f]x omega
            J[m, r, 4], J[m, r, 5] = fz, -fy
            J[m, r + 1, 3], J[m, r + 1, 5] = -fz, fx
            J[m, r + 2, 3], J[m, r + 2, 4] = fy, -fx
            for k in range(3):
                ax, ay, az = dirs[m, leg, k, 0], dirs[m, leg, k, 1], dirs[m, leg, k, 2]
                dx, dy, dz = fx - points[m, leg, k, 0], fy - points[m, leg, k, 1], fz - points[m, leg, k, 2]
                c = 6 + 3 * leg + k
                J[m, r, c] = ay * dz - az * dy
                J[m, r + 1, c] = az * dx - ax * dz
                J[m, r + 2, c] = ax * dy - ay * dx
    return J


@njit(**_JIT)
def _edge_margin(x, y, feet, sign):
    out = np.inf
    for e in range(3):
        n = (e + 1) % 3
        ex, ey = feet[n, 0] - feet[e, 0], feet[n, 1] - feet[e, 1]
        v = (ex * (y - feet[e, 1]) - ey * (x - feet[e, 0])) / math.hypot(ex, ey)
        out = min(out, v)
    return sign * out


@njit(**_JIT)
def _margins(body, com, feet, height, body_margin, com_margin, k):
    ax, ay, az = feet[1, 0] - feet[0, 0], feet[1, 1] - feet[0, 1], feet[1, 2] - feet[0, 2]
    bx, by, bz = feet[2, 0] - feet[0, 0], feet[2, 1] - feet[0, 1], feet[2, 2] - feet[0, 2]
    nx, ny, nz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
    norm = math.sqrt(nx * nx + ny * ny + nz * nz) * (1.0 if nz >= 0 else -1.0)
    nx, ny, nz = nx / norm, ny / norm, nz / norm
    sign = 1.0 if ax * by - ay * bx >= 0 else -1.0
    height[k] = (body[k, 0] - feet[0, 0]) * nx + (body[k, 1] - feet[0, 1]) * ny + (body[k, 2] - feet[0, 2]) * nz
    body_margin[k] = _edge_margin(body[k, 0], body[k, 1], feet, sign)
    com_margin[k] = _edge_margin(com[k, 0], com[k, 1], feet, sign)


@njit(**_JIT)
def support_margins(body, com, feet):
    """Stability margins [m] of n postures on the footholds ``feet`` (3, 3): the body centres' height
    above the support plane (normal toward +Z), and the signed distances of the body centres' and
    the centres of mass's ground projections inside the support triangle (min over its edges), as
    :func:`stridyn.strider.model.stability.support_plane_height` and ``triangle_margin``."""
    n = body.shape[0]
    height, body_margin, com_margin = np.empty(n), np.empty(n), np.empty(n)
    for k in range(n):
        _margins(body, com, feet, height, body_margin, com_margin, k)
    return height, body_margin, com_margin


@njit(**_JIT)
def _bidiagonal(A, d, e):
    """Householder bidiagonalisation of A (r, c), r >= c, in place: diagonal d (c,) and
    superdiagonal e (c - 1,) of B = U^T A V (U, V orthogonal, not formed; same singular values)."""
    r, c = A.shape
    for k in range(c):
        # left reflector: zero A[k+1:, k]
        norm = 0.0
        for i in range(k, r):
            norm += A[i, k] * A[i, k]
        norm = math.sqrt(norm)
        if norm == 0.0:
            d[k] = 0.0
        else:
            alpha = -norm if A[k, k] >= 0 else norm
            v0 = A[k, k] - alpha
            # v = (v0, A[k+1:, k]); H = I - 2 v v^T / (v^T v)
            vv = v0 * v0
            for i in range(k + 1, r):
                vv += A[i, k] * A[i, k]
            for j in range(k + 1, c):
                s = v0 * A[k, j]
                for i in range(k + 1, r):
                    s += A[i, k] * A[i, j]
                s = 2.0 * s / vv
                A[k, j] -= s * v0
                for i in range(k + 1, r):
                    A[i, j] -= s * A[i, k]
            d[k] = alpha
        if k >= c - 1:
            continue
        # right reflector: zero A[k, k+2:]
        norm = 0.0
        for j in range(k + 1, c):
            norm += A[k, j] * A[k, j]
        norm = math.sqrt(norm)
        if norm == 0.0:
            e[k] = 0.0
            continue
        alpha = -norm if A[k, k + 1] >= 0 else norm
        v0 = A[k, k + 1] - alpha
        vv = v0 * v0
        for j in range(k + 2, c):
            vv += A[k, j] * A[k, j]
        for i in range(k + 1, r):
            s = v0 * A[i, k + 1]
            for j in range(k + 2, c):
                s += A[k, j] * A[i, j]
            s = 2.0 * s / vv
            A[i, k + 1] -= s * v0
            for j in range(k + 2, c):
                A[i, j] -= s * A[k, j]
        e[k] = alpha


@njit(**_JIT)
def _log_derivatives(b2, x):
    """(p'/p, (p'/p)') at x of p(x) = det(T - x I), T the zero-diagonal symmetric tridiagonal matrix
    with squared off-diagonals b2 (from its LDL^T pivots q_i: p'/p = sum q_i'/q_i)."""
    q, dq, d2q = -x, -1.0, 0.0
    acc, dacc = dq / q, -(dq / q) ** 2
    for i in range(b2.size):
        if q == 0.0:
            q = -1e-300
        q2 = q * q
        d2q = b2[i] * (d2q * q - 2.0 * dq * dq) / (q2 * q)
        dq = -1.0 + b2[i] * dq / q2
        q = -x - b2[i] / q
        if q == 0.0:
            q = -1e-300
        acc += dq / q
        dacc += (d2q * q - dq * dq) / (q * q)
    return acc, dacc


@njit(**_JIT)
def _min_singular_value(A, d, e, b2):
    """Smallest singular value of A (r, c), r >= c (A destroyed).

    A is first scaled by a power of two to a largest entry in [0.5, 1) (exact; squares of entries of
    1e±200 would over- or underflow). Bidiagonalise (B, same singular values), then Laguerre's
    iteration on q(y) = det(B^T B - y I) = prod(σ_i² - y) from below: starting at
    y = 1 / ||B^-1||_F² <= σ_min² (the harmonic mean bound), every step stays below σ_min² (all roots
    real) and converges to it, cubically for a simple σ_min and in one step for a c-fold one (Newton
    alone crawls at (m-1)/m per step on an m-fold σ_min). The sums sum 1/(σ_i² - y) and
    sum 1/(σ_i² - y)² come from the Golub-Kahan matrix (zero diagonal, off-diagonals d0, e0, d1, ...,
    eigenvalues ±σ_i), whose pivots keep the small singular values' relative accuracy. Stops when a
    step is below 4 ulp of y; LAPACK's SVD answers if that takes more than 100 steps or the scaled
    matrix is too close to singular for the squares (||B^-1||_F² overflows).
    """
    r, c = A.shape
    big = 0.0
    for i in range(r):
        for k in range(c):
            big = max(big, abs(A[i, k]))
    if big == 0.0:
        return 0.0
    if not np.isfinite(big):
        return np.nan
    s = math.ldexp(1.0, math.frexp(big)[1])
    for i in range(r):
        for k in range(c):
            A[i, k] /= s
    ref = A.copy()
    _bidiagonal(A, d, e)
    for k in range(c):
        if d[k] == 0.0:
            return 0.0                                       # B (and A) singular
    # ||B^-1||_F^2, B upper bidiagonal: column j of B^-1 by back-substitution
    frob = 0.0
    for j in range(c):
        x = 1.0 / d[j]
        frob += x * x
        for i in range(j - 1, -1, -1):
            x = -e[i] * x / d[i]
            frob += x * x
    if not (np.isfinite(frob) and frob > 0.0):
        return np.linalg.svd(ref)[1][-1] * s
    y = 1.0 / frob
    for k in range(c):
        b2[2 * k] = d[k] * d[k]
        if k < c - 1:
            b2[2 * k + 1] = e[k] * e[k]
    for _it in range(100):
        x = math.sqrt(y)
        f, fp = _log_derivatives(b2, x)                      # f = -2x S1, S1 = sum 1 / (σ_i² - y)
        if not f < 0.0:
            return x * s                                     # at σ_min to rounding
        s1 = -f / (2.0 * x)
        s2 = (f / x - fp) / (4.0 * x * x)                    # sum 1 / (σ_i² - y)²
        disc = (c - 1) * (c * s2 - s1 * s1)
        step = c / (s1 + math.sqrt(disc)) if disc > 0.0 else c / s1
        if not (step > 0.0 and np.isfinite(step)):
            step = 1.0 / s1                                  # Newton's step, below σ_min² as well
        y += step
        if step <= 4.0 * _ULP * y:
            return math.sqrt(y) * s
    return np.linalg.svd(ref)[1][-1] * s


@njit(**_JIT)
def min_singular_values(J, cols):
    """Smallest singular value [J's units] of ``J[m][:, cols]`` for each of the (M, r, n) matrices
    (``len(cols) <= r``): Householder bidiagonalisation and Newton on the Golub-Kahan matrix (see
    ``_min_singular_value``), as accurate as LAPACK's SVD (``tests/strider/test_geometry_jit.py``)
    at a fraction of its per-matrix overhead on 9 x 9 matrices."""
    M, r = J.shape[0], J.shape[1]
    c = cols.size
    out = np.empty(M)
    A = np.empty((r, c))
    d = np.empty(c)
    e = np.empty(max(c - 1, 1))
    b2 = np.empty(2 * c - 1)
    for m in range(M):
        for i in range(r):
            for k in range(c):
                A[i, k] = J[m, i, cols[k]]
        out[m] = _min_singular_value(A, d, e, b2)
    return out


@njit(**_JIT)
def _wrap(x):
    """``stridyn.strider.inverse.wrap_angle`` of one angle [rad]: into (-pi, pi]."""
    a = (x + math.pi) % (2.0 * math.pi) - math.pi
    return a + 2.0 * math.pi if a <= -math.pi else a


@njit(**_JIT)
def prepare_candidates(cands, lock_rows, lock_cols, lock_vals, placements, axes, all_z, feet, owner, idx_q, nq):
    """The first stage of the verification, one call: lock the sensed angles (``cands[:, lock_rows[i],
    lock_cols[i]] = lock_vals[i]``; empty arrays lock nothing) and wrap all (M, 3, 3) candidate angles
    [rad] into (-pi, pi] (in place), then the body-frame feet (:func:`leg_kinematics`), the eqs 9-10
    poses (:func:`candidate_poses`) and the Pinocchio configurations (M, nq): free-flyer position,
    quaternion (x, y, z, w) and the joint angles at ``idx_q`` (3, 3).

    Returns:
        ``(body, R, p, quat, mismatch, bad_stance, q)`` as :func:`candidate_poses`, plus ``q``.
    """
    M = cands.shape[0]
    body = np.empty((M, 3, 3))
    Rs = np.empty((4, 3, 3))
    ps = np.empty((4, 3))
    for m in range(M):
        for i in range(lock_rows.size):
            cands[m, lock_rows[i], lock_cols[i]] = lock_vals[i]
        for leg in range(3):
            for j in range(3):
                cands[m, leg, j] = _wrap(cands[m, leg, j])
            _leg_chain(placements, axes, all_z, leg, cands[m, leg], Rs, ps)
            for i in range(3):
                body[m, leg, i] = ps[3, i]
    R, p, quat, mismatch, bad_stance, _ = candidate_poses(body, feet, owner)
    q = np.zeros((M, nq))
    for m in range(M):
        for i in range(3):
            q[m, i] = p[m, i]
        for i in range(4):
            q[m, 3 + i] = quat[m, i]
        for leg in range(3):
            for j in range(3):
                q[m, idx_q[leg, j]] = cands[m, leg, j]
    return body, R, p, quat, mismatch, bad_stance, q


@njit(**_JIT)
def accepted_solutions(accepted, jacs, cols, angles, R, p, owner, n_stances, tol, coms, feet):
    """The last stage of the verification, one call: for the accepted candidates (``accepted`` (M,)
    bool), the smallest singular value of ``jacs[m][:, cols]`` (:func:`min_singular_values`), the
    selection of :func:`select_candidates`, and the stability margins of the representatives
    (:func:`support_margins` on each one's own footholds: centres of mass ``coms`` (M, 3) [m], footholds
    ``feet`` (N, 3, 3)).

    Returns:
        ``(smin (M,) (NaN where not accepted), reps, offsets, rep_of, height, body_margin, com_margin)``,
        the margins [m] per representative.
    """
    M = accepted.size
    idx = np.flatnonzero(accepted)
    smin = np.full(M, np.nan)
    A = np.empty((jacs.shape[1], cols.size))
    d = np.empty(cols.size)
    e = np.empty(max(cols.size - 1, 1))
    b2 = np.empty(2 * cols.size - 1)
    for k in idx:
        for i in range(jacs.shape[1]):
            for c in range(cols.size):
                A[i, c] = jacs[k, i, cols[c]]
        smin[k] = _min_singular_value(A, d, e, b2)
    reps, offsets, rep_of = select_candidates(angles, R, p, owner, idx, n_stances, tol)
    n = reps.size
    height, body_margin, com_margin = np.empty(n), np.empty(n), np.empty(n)
    body = np.empty((n, 3))
    com = np.empty((n, 3))
    for i in range(n):
        body[i] = p[reps[i]]
        com[i] = coms[reps[i]]
    for i in range(n):
        _margins(body, com, feet[owner[reps[i]]], height, body_margin, com_margin, i)
    return smin, reps, offsets, rep_of, height, body_margin, com_margin


__all__ = ["prepare_candidates", "accepted_solutions", "leg_kinematics", "body_coms", "triangle_frames", "fit_frames", "quaternions", "rotation_angles", "candidate_poses",
           "select_candidates", "foot_jacobians", "support_margins", "min_singular_values"]
