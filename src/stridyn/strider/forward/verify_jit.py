"""Compiled stages of the verification before and after Pinocchio's constraint evaluations.

:func:`stridyn.strider.forward.verify.verify_batch` checks every candidate on the Pinocchio tripod; what
comes before (locking the sensed angles, the feet, the eqs 9-10 poses, the configurations) and after
(σ_min, the selection, the stability margins) is one numba call each (``cache=True``), composed of the
kernels beside the stages they belong to:

- :func:`prepare_candidates`: the leg chains (:mod:`stridyn.strider.model.chains_jit`) and the poses
  (:func:`stridyn.strider.model.pose_jit.candidate_poses`) of all candidates;
- :func:`accepted_solutions`: σ_min (:mod:`.min_singular_value_jit`), the selection
  (:mod:`.select_jit`) and the margins (:mod:`stridyn.strider.model.stability_jit`) of the accepted ones.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from stridyn.strider.forward.min_singular_value_jit import _min_singular_value
from stridyn.strider.forward.select_jit import select_candidates
from stridyn.strider.model.chains_jit import _leg_chain
from stridyn.strider.model.pose_jit import candidate_poses
from stridyn.strider.model.stability_jit import _margins

from stridyn._jit import JIT as _JIT


@njit(**_JIT)
def _wrap(x):
    """``stridyn.strider.inverse.wrap_angle`` of one angle [rad]: into (-pi, pi]."""
    a = (x + math.pi) % (2.0 * math.pi) - math.pi
    return a + 2.0 * math.pi if a <= -math.pi else a


@njit(**_JIT)
def prepare_candidates(cands, lock_rows, lock_cols, lock_vals, placements, axes, all_z, feet, owner, idx_q, nq):
    """The first stage of the verification, one call: lock the sensed angles (``cands[:, lock_rows[i],
    lock_cols[i]] = lock_vals[i]``; empty arrays lock nothing) and wrap all (M, 3, 3) candidate angles
    [rad] into (-pi, pi] (in place), then the body-frame feet
    (:func:`~stridyn.strider.model.chains_jit.leg_kinematics`), the eqs 9-10 poses
    (:func:`~stridyn.strider.model.pose_jit.candidate_poses`) and the Pinocchio configurations (M, nq):
    free-flyer position, quaternion (x, y, z, w) and the joint angles at ``idx_q`` (3, 3).

    Returns:
        ``(body, R, p, quat, mismatch, bad_stance, q)`` as ``candidate_poses``, plus ``q``.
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
    bool), the smallest singular value of ``jacs[m][:, cols]``
    (:func:`~.min_singular_value_jit.min_singular_values`), the selection of
    :func:`~.select_jit.select_candidates`, and the stability margins of the representatives
    (:func:`~stridyn.strider.model.stability_jit.support_margins` on each one's own footholds: centres of
    mass ``coms`` (M, 3) [m], footholds ``feet`` (N, 3, 3)).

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


__all__ = ["prepare_candidates", "accepted_solutions"]
