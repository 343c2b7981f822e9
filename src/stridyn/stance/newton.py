"""Batched Levenberg-Marquardt on foot-position equations, many starts at once.

Both stance solvers reduce to "move some unknowns until every foot sits on its target": the forward
displacement (body pose + unsensed joints, all feet on their footholds) and a leg's inverse
displacement (its joints, its foot on a body-frame target). :func:`solve` runs damped Gauss-Newton
with the Levenberg-Marquardt adaptive damping on all starts together (numpy, a leading start axis): a
step that lowers a start's sum of squared errors is taken and its damping divided by 3, else refused
and the damping multiplied by 4. Starts stop when their largest foot error is below ``tol``; with
``stall`` (exact problems) a start that has not halved its error in :data:`STALL_EVERY` iterations
while above :data:`STALL_ERROR` is at a local minimum of the over-determined sum of squares and is
dropped; without it (noisy, redundant sensing) starts run until their error stops decreasing, so each
ends at a least-squares minimum.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

STALL_EVERY = 8
STALL_ERROR = 1e-6   # [m]


def solve(fun: Callable, retract: Callable, state: tuple[np.ndarray, ...], *, tol: float = 1e-12,
          max_iter: int = 60, stall: bool = True) -> tuple[tuple[np.ndarray, ...], np.ndarray]:
    """Levenberg-Marquardt from every start.

    Args:
        fun: ``fun(state) -> (e (m, k, 3), J (m, 3k, n))``: foot errors [m] and their Jacobian with respect
            to the n unknowns, for a state whose arrays have m rows.
        retract: ``retract(state, dx (m, n)) -> state`` applying a step.
        state: the start states (arrays with a leading start axis S).
        tol: a start is done when its largest foot error is below this [m].
        max_iter: iterations at most.
        stall: drop starts stuck at a non-zero local minimum (exact problems only).

    Returns:
        ``(state, error (S,))``: the final states and each start's largest foot error [m].
    """
    state = tuple(np.array(a, dtype=float) for a in state)
    S = len(state[0])
    e, J = fun(state)
    err = np.full(S, np.inf)
    err[:] = np.linalg.norm(e, axis=-1).max(axis=-1)
    cost = 0.5 * (e ** 2).sum(axis=(1, 2))
    lam = np.full(S, 1e-3)
    checkpoint = err.copy()
    active = np.flatnonzero(err > tol)
    e, J = e[active], J[active]
    n = J.shape[-1]
    eye = np.eye(n)
    for it in range(1, max_iter + 1):
        if active.size == 0 or n == 0:
            break
        JT = np.swapaxes(J, 1, 2)
        A = JT @ J
        g = (JT @ e.reshape(len(active), -1, 1))[..., 0]
        diag = np.einsum("sii->si", A)
        M = A + lam[active, None, None] * (diag[:, :, None] * eye + 1e-9 * eye)
        dx = -np.linalg.solve(M, g[..., None])[..., 0]
        sub = tuple(a[active] for a in state)
        cand = retract(sub, dx)
        e_c, J_c = fun(cand)
        cost_c = 0.5 * (e_c ** 2).sum(axis=(1, 2))
        better = cost_c < cost[active]
        # least-squares minima: a refused step from a start whose gradient vanishes ends it
        flat = ~better & (np.abs(g).max(axis=1) < 1e-15)
        take = active[better]
        for a, c in zip(state, cand):
            a[take] = c[better]
        cost[take] = cost_c[better]
        err[take] = np.linalg.norm(e_c[better], axis=-1).max(axis=-1)
        lam[take] = np.maximum(lam[take] / 3.0, 1e-12)
        lam[active[~better]] *= 4.0
        e = np.where(better[:, None, None], e_c, e)
        J = np.where(better[:, None, None], J_c, J)
        keep = (err[active] > tol) & ~flat & (lam[active] < 1e12)
        if stall and it % STALL_EVERY == 0:
            stuck = (err[active] > STALL_ERROR) & (err[active] > 0.5 * checkpoint[active])
            checkpoint[active] = err[active]
            keep &= ~stuck
        active, e, J = active[keep], e[keep], J[keep]
    return state, err
