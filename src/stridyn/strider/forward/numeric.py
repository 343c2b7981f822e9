"""All-solutions numeric forward displacement for any sensing pattern: multi-start Newton on loop closure.

With the sensed joints fixed, every foot P_i (body frame) is a function of its leg's unsensed angles u,
evaluated with the Pinocchio model's own leg chains (:mod:`stridyn.strider.model.chains`, vectorised).
A pose exists exactly when the body-frame foot triangle is congruent to the foothold triangle, i.e.
``|P_i(u) - P_j(u)| = d_ij`` for the three sides (the rigid motion is then unique and proper). This
module finds ALL roots u of those three equations (:mod:`.closure`): a deterministic grid of starts
over the torus of unsensed angles, damped Gauss-Newton from each (vectorised over starts), and
clustering of the converged roots. :mod:`stridyn.strider.forward.displacement` then polishes and verifies each root on the Pinocchio
tripod constraints.
"""

from __future__ import annotations

import numpy as np

from stridyn.strider.forward.closure import (CLUSTER_TOL, LEGS, ROOT_TOL, _angles, _cluster, kinematics_of,  # noqa: F401
                                             newton, side_lengths, unknowns)
from stridyn.strider.forward.sensing import SensingPattern

#: Starts per unsensed-angle count (grid points per axis ** n_unsensed).
GRID = {0: 1, 1: 48, 2: 32, 3: 16}
#: Most starts one numeric solve may take (``grid ** n_unsensed``): bounds its memory (~1 kB per start).
MAX_STARTS = 100_000


def max_grid(n_unknown: int) -> int:
    """The largest ``grid`` whose ``grid ** n_unknown`` starts stay within :data:`MAX_STARTS`."""
    m = int(round(MAX_STARTS ** (1.0 / n_unknown)))
    return m if m ** n_unknown <= MAX_STARTS else m - 1


def starts(n_unknown: int, grid: int | None = None) -> np.ndarray:
    """Deterministic start grid (S, n_unknown) on (-pi, pi]^n, offset from the cell corners."""
    if n_unknown == 0:
        return np.zeros((1, 0))
    m = grid or GRID[n_unknown]
    axis = -np.pi + (np.arange(m) + 0.5) * (2 * np.pi / m)
    mesh = np.meshgrid(*([axis] * n_unknown), indexing="ij")
    # a small irrational shear per axis so no start sits on a symmetry plane of the problem
    pts = np.stack([g.ravel() for g in mesh], axis=-1)
    return pts + 0.0137 * np.arange(1, n_unknown + 1)


def find_roots(robot, pattern: SensingPattern, feet: np.ndarray, *, grid: int | None = None,
               max_iter: int = 80, accept: float = 1e-9, with_nearest: bool = False):
    """All roots of the side-length equations, (n_roots, 3, 3) full joint angles [rad] in (-pi, pi].

    Args:
        robot: the :class:`~stridyn.strider.model.robot.Strider` (or a :class:`StriderGeometry`, see :func:`newton`).
        pattern: the sensing pattern (sensed angles fixed).
        feet: (3, 3) footholds in the ground frame [m] (only their side lengths matter).
        grid: starts per axis (default :data:`GRID`).
        max_iter: Gauss-Newton iterations per start.
        accept: largest side-length error [m] of a returned root. Above 1e-9 (noisy redundant sensing,
            where no exact root exists) least-squares minima within ``accept`` are returned too,
            clustered at 1e-3 rad.

        with_nearest: also return the smallest side-length error [m] of a start that did not converge
            within ``accept`` (``None`` if every start did), for the reason of an empty result.

    Returns:
        The distinct roots found (one row per root), sorted by their unsensed angles; with
        ``with_nearest`` the pair ``(roots, nearest)``.
    """
    unk = unknowns(pattern)
    u, cost = newton(robot, pattern, side_lengths(feet), starts(len(unk), grid), max_iter=max_iter,
                     stall=accept <= 1e-9)
    ok = cost < max(accept, 1e-9)
    roots = np.mod(u[ok] + np.pi, 2 * np.pi) - np.pi
    out = (_angles(pattern, roots, unk) if not unk else
           _angles(pattern, _cluster(roots, CLUSTER_TOL if accept <= 1e-9 else 1e-3), unk))
    if with_nearest:
        miss = cost[~ok & np.isfinite(cost)]          # (stalled starts are dropped with an infinite cost)
        return out, (float(miss.min()) if miss.size else None)
    return out


