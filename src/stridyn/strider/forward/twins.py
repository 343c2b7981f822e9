"""Joint-space twins: other unsensed angles that put every foot in the same place (same body pose).

A leg with two unsensed joints puts its foot on a sphere (Θ2, Θ3 intersecting), a spindle torus
(Θ2, Θ4) or an annulus (Θ3, Θ4 parallel: elbow up / down); one foot position is then reached by two
(on the torus's inner part more) angle pairs. Every forward-displacement path lists them beside the
solution they belong to; here they are found by Gauss-Newton on the foot position from a grid of
starts, batched over all solutions.
"""

from __future__ import annotations

import numpy as np

from stridyn.strider.forward.closure import CLUSTER_TOL, LEGS, _cluster, _feet_and_jacobian, kinematics_of
from stridyn.strider.forward.sensing import SensingPattern

#: Starts per axis when looking for the joint-space twins of a leg with two unsensed joints.
TWIN_GRID = 8


def find_twins(robot, pattern: SensingPattern, angles: np.ndarray, *, tol: float = 1e-10) -> tuple[np.ndarray, np.ndarray]:
    """Other unsensed-angle sets that put every foot where ``angles`` put it (same body pose).

    Only a leg with two unsensed joints can have them: its foot is a point on a sphere (Θ2, Θ3), a torus
    (Θ2, Θ4) or in a plane (Θ3, Θ4, elbow up / down), reached by up to two (or, on a spindle torus's
    inner part, more) angle pairs. For each such leg, Gauss-Newton on the three foot coordinates from a
    :data:`TWIN_GRID` ² grid of starts finds every pair.

    Args:
        robot: the robot (its Pinocchio leg chains) or a :class:`StriderGeometry`.
        pattern: the sensing pattern.
        angles: (n, 3, 3) solutions [rad].
        tol: foot agreement required of a twin [m].

    Returns:
        ``(extra (m, 3, 3), source (m,))``: the twins found and the index of the solution each belongs to.
    """
    kin = kinematics_of(robot)
    angles = np.asarray(angles, dtype=float).reshape(-1, 3, 3)
    legs = [leg for leg in LEGS if len(pattern.unsensed[leg]) == 2]
    if not legs or len(angles) == 0:
        return np.zeros((0, 3, 3)), np.zeros(0, dtype=int)
    target = kin.kinematics(angles)[0]
    extra, source = [], []
    axis = -np.pi + (np.arange(TWIN_GRID) + 0.5) * (2 * np.pi / TWIN_GRID)
    grid = np.stack(np.meshgrid(axis, axis, indexing="ij"), axis=-1).reshape(-1, 2) + 0.0137
    n_st = len(grid)
    for leg in legs:
        unk = [(leg, j) for j in pattern.unsensed[leg]]
        th = np.repeat(angles, n_st, axis=0)
        u = np.tile(grid, (len(angles), 1))
        goal = np.repeat(target[:, leg - 1], n_st, axis=0)
        err = np.full(len(u), np.inf)
        active = np.arange(len(u))
        for it in range(41):
            for k, (_, j) in enumerate(unk):
                th[active, leg - 1, j - 2] = u[active, k]
            feet, dP = _feet_and_jacobian(kin, th[active], unk)
            e = feet[:, leg - 1] - goal[active]                           # (S, 3)
            err[active] = np.linalg.norm(e, axis=1)
            # converged, or (every 10 iterations) not converging: leave the active set
            going = err[active] > 1e-13
            if it % 10 == 9:
                going &= err[active] < 1e-3
            if it == 40 or not going.any():
                break
            active, e, dP = active[going], e[going], dP[going]
            J = np.swapaxes(dP[:, leg - 1], 1, 2)                        # (S, 3, 2)
            JT = np.swapaxes(J, 1, 2)
            step = -np.linalg.solve(JT @ J + 1e-12 * np.eye(2), JT @ e[..., None])[..., 0]
            n = np.linalg.norm(step, axis=1)
            u[active] += step * np.minimum(1.0, 0.4 / np.maximum(n, 1e-300))[:, None]
        for s in range(len(angles)):
            blk = slice(s * n_st, (s + 1) * n_st)
            ok = err[blk] < tol
            if not ok.any():
                continue
            roots = _cluster(np.mod(u[blk][ok] + np.pi, 2 * np.pi) - np.pi)
            own = np.array([angles[s, leg - 1, j - 2] for _, j in unk])
            for r in roots:
                if np.abs(np.mod(r - own + np.pi, 2 * np.pi) - np.pi).max() > CLUSTER_TOL:
                    t = angles[s].copy()
                    for k, (_, j) in enumerate(unk):
                        t[leg - 1, j - 2] = r[k]
                    extra.append(t)
                    source.append(s)
    if not extra:
        return np.zeros((0, 3, 3)), np.zeros(0, dtype=int)
    return np.array(extra), np.array(source, dtype=int)
