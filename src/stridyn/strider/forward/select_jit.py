"""Compiled selection of one solution per pose: pose groups, representatives and solution order.

The numba kernel (``cache=True``) of :func:`stridyn.strider.forward.solution.select` (the rules of
``representatives``): candidates of one stance closer than a tolerance in pose are one solution with
joint-space twins, its representative the least folded one, the solutions in a deterministic order.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from stridyn.strider.model.pose_jit import _quaternion

from stridyn._jit import JIT as _JIT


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
    pose (the rule of :func:`stridyn.strider.forward.solution.representatives`); each group's
    representative is its least folded member (smallest sum of |angles| rounded to 1e-9, then the
    rounded angles); each stance's representatives are sorted by their rounded angles, then rounded
    position.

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


__all__ = ["select_candidates"]
