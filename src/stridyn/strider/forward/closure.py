"""The loop-closure equations of a sensing pattern, and Gauss-Newton on them from many starts.

With the sensed joints fixed, every foot P_i (body frame) is a function of its leg's unsensed angles u
(the Pinocchio model's own leg chains, :mod:`stridyn.strider.model.chains`, or the DH tables). A pose
exists exactly when the body-frame foot triangle is congruent to the foothold triangle:
``|P_i(u) - P_j(u)| = d_ij`` for the three sides. The numeric candidates (:mod:`.numeric`) solve these
equations from a grid of starts, the verification (:mod:`.verify`) polishes candidates on them and the
twin search (:mod:`.twins`) reuses the kinematics and the clustering: one implementation below all three,
so no stage reaches back into another.
"""

from __future__ import annotations

import numpy as np

from stridyn.strider.model.chains import leg_chains
from stridyn.strider.model.kinematics import LEGS, StriderGeometry, all_leg_frames
from stridyn.strider.forward.sensing import SensingPattern

#: A start has converged when every side-length equation is below this [m].
ROOT_TOL = 1e-11
#: Roots closer than this (max over unsensed angles) [rad] are one root.
CLUSTER_TOL = 1e-6

#: Every STALL_EVERY iterations, starts above STALL_COST [m] that have not halved their cost are dropped.
STALL_EVERY = 6
STALL_COST = 1e-6

_PAIRS = ((0, 1), (1, 2), (2, 0))


def unknowns(pattern: SensingPattern) -> list[tuple[int, int]]:
    """The unsensed ``(leg, joint)`` pairs in leg-then-joint order."""
    return [(leg, j) for leg in LEGS for j in pattern.unsensed[leg]]


def _angles(pattern: SensingPattern, u: np.ndarray, unk: list[tuple[int, int]],
            base: np.ndarray | None = None) -> np.ndarray:
    """Full (S, 3, 3) angles: the sensed ones (from ``base`` per start, else the pattern), then u."""
    if base is not None:
        th = np.array(base, dtype=float)
    else:
        th = np.zeros(u.shape[:-1] + (3, 3))
        for (leg, j), val in pattern.sensed.items():
            th[..., leg - 1, j - 2] = val
    for k, (leg, j) in enumerate(unk):
        th[..., leg - 1, j - 2] = u[..., k]
    return th


class _DHKinematics:
    """The DH-table kinematics (:mod:`stridyn.strider.model.kinematics`) behind the :class:`LegChains` interface."""

    def __init__(self, geom: StriderGeometry):
        self.geom = geom

    def kinematics(self, th: np.ndarray):
        F = all_leg_frames(self.geom, th)
        return F[:, :, 3, :3, 3], F[:, :, :3, :3, 3], F[:, :, :3, :3, 2]


def kinematics_of(robot_or_geometry):
    """Batched leg kinematics: a Strider's Pinocchio leg chains (a :class:`LegChains` passes through),
    or the DH kinematics of a bare :class:`StriderGeometry`."""
    if isinstance(robot_or_geometry, StriderGeometry):
        return _DHKinematics(robot_or_geometry)
    if hasattr(robot_or_geometry, "kinematics"):
        return robot_or_geometry
    return leg_chains(robot_or_geometry)


def _feet_and_jacobian(kin, th: np.ndarray, unk):
    """Body-frame feet (S, 3, 3) and dP_leg/du_k (S, 3, n_u, 3) for the unknown angles."""
    feet, points, dirs = kin.kinematics(th)
    dP = np.zeros(th.shape[:1] + (3, len(unk), 3))
    for k, (leg, j) in enumerate(unk):
        w, r = dirs[:, leg - 1, j - 2], feet[:, leg - 1] - points[:, leg - 1, j - 2]
        dP[:, leg - 1, k, 0] = w[:, 1] * r[:, 2] - w[:, 2] * r[:, 1]
        dP[:, leg - 1, k, 1] = w[:, 2] * r[:, 0] - w[:, 0] * r[:, 2]
        dP[:, leg - 1, k, 2] = w[:, 0] * r[:, 1] - w[:, 1] * r[:, 0]
    return feet, dP


def _equations(feet: np.ndarray, dP: np.ndarray, d: np.ndarray):
    """Side-length equations g (S, 3) [m] (``|P_i - P_j| - d_ij``, d (3,) or (S, 3)) and their Jacobian
    (S, 3, n_u)."""
    g = np.empty(feet.shape[:1] + (3,))
    J = np.empty(feet.shape[:1] + (3, dP.shape[2]))
    for r, (i, j) in enumerate(_PAIRS):
        diff = feet[:, i] - feet[:, j]
        dist = np.linalg.norm(diff, axis=-1)
        g[:, r] = dist - d[..., r]
        J[:, r] = np.einsum("sd,skd->sk", diff, dP[:, i] - dP[:, j]) / np.maximum(dist, 1e-12)[:, None]
    return g, J


def side_lengths(feet: np.ndarray) -> np.ndarray:
    """Foothold triangle sides d_12, d_23, d_31 [m] of (..., 3, 3) footholds -> (..., 3)."""
    feet = np.asarray(feet, dtype=float)
    return np.linalg.norm(feet - feet[..., [1, 2, 0], :], axis=-1)


def newton(robot, pattern: SensingPattern, d: np.ndarray, u: np.ndarray, *, max_iter: int = 60,
           stall: bool = True, sensed: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Damped Gauss-Newton on the side-length equations from many starts at once.

    Args:
        robot: the :class:`~stridyn.strider.model.robot.Strider` (its Pinocchio leg chains), or a
            :class:`StriderGeometry` (its DH kinematics).
        pattern: sensing pattern (sensed angles fixed).
        d: (3,) or (S, 3) foothold triangle sides [m] (:func:`side_lengths`), per start if 2-D.
        u: (S, n_unknown) start values of the unsensed angles [rad] (:func:`unknowns` order).
        max_iter: iterations at most.
        stall: drop starts stuck at a non-zero local minimum (see :data:`STALL_EVERY`).
        sensed: optional (S, 3, 3) angles whose sensed entries are used per start (default: the
            pattern's sensed values for every start).

    Returns:
        ``(u, cost)``: the final angles (S, n_unknown) [rad] and largest side-length error (S,) [m].
    """
    unk = unknowns(pattern)
    kin = kinematics_of(robot)
    u = np.array(u, dtype=float)
    d = np.broadcast_to(np.asarray(d, dtype=float), (len(u), 3))
    active = np.ones(len(u), dtype=bool)
    lam = np.full(len(u), 1e-12)   # tiny: near-double roots have sigma_min(J) ~ 1e-4, damping must not mask it
    eye = np.eye(len(unk))
    checkpoint = np.full(len(u), np.inf)   # cost at the last progress check
    cost_all = np.full(len(u), np.inf)
    for it in range(max_iter + 1):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        th = _angles(pattern, u[idx], unk, None if sensed is None else sensed[idx])
        g, J = _equations(*_feet_and_jacobian(kin, th, unk), d[idx])
        cost = np.abs(g).max(axis=1)
        cost_all[idx] = cost
        done = cost < ROOT_TOL
        active[idx[done]] = False
        keep = ~done
        if stall and it % STALL_EVERY == STALL_EVERY - 1:
            # a start stuck at a local minimum of the (over-determined) sum of squares, not at a root:
            # it has not halved its cost since the last check
            stalled = keep & (cost > STALL_COST) & (cost > 0.5 * checkpoint[idx])
            active[idx[stalled]] = False
            checkpoint[idx] = cost
            keep &= ~stalled
        if it == max_iter or not unk:
            break
        idx, g, J = idx[keep], g[keep], J[keep]
        if idx.size == 0:
            break
        JT = np.swapaxes(J, 1, 2)
        A = JT @ J + lam[idx, None, None] * eye
        step = -np.linalg.solve(A, (JT @ g[..., None]))[..., 0]
        n = np.linalg.norm(step, axis=1)
        scale = np.minimum(1.0, 0.4 / np.maximum(n, 1e-300))
        u[idx] += step * scale[:, None]
    return u, cost_all


def _cluster(roots: np.ndarray, tol: float = CLUSTER_TOL) -> np.ndarray:
    """Greedy clustering on the torus: each cluster represented by its lexicographically first root."""
    if len(roots) == 0:
        return roots
    roots = roots[np.lexsort(roots.T[::-1])]
    kept = []
    left = np.ones(len(roots), dtype=bool)
    while left.any():
        i = int(np.argmax(left))
        kept.append(roots[i])
        diff = np.abs(np.mod(roots - roots[i] + np.pi, 2 * np.pi) - np.pi).max(axis=1)
        left &= diff >= tol
    return np.array(kept)
