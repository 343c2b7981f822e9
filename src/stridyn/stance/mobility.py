"""Mobility of a stance under a sensing pattern: do the sensed joints determine the body pose?

With the sensed joints locked, the unknowns are the 6 free-flyer coordinates and the unsensed
stance-leg joints; the closed chains impose 3 constraints per point contact. The pose is (locally)
determined exactly when the constraint Jacobian restricted to the unknown columns has full column rank
at a generic configuration. Otherwise its null space N (one column per missing constraint) says which
joints to sense: sensing a set of joints removes their rows from N, and the unknowns become
determined when those rows of N have full rank d = dim N. A column-pivoted QR of those rows picks one
such set; every joint whose row of N is not zero helps.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Relative singular-value threshold of the rank decision.
RANK_TOL = 1e-8


@dataclass(frozen=True)
class Mobility:
    """Rank analysis of a sensing pattern.

    Attributes:
        n_unknowns: 6 + number of unsensed stance-leg joints.
        rank: rank of the constraint Jacobian over the unknown columns (max over the probe configurations).
        missing: ``n_unknowns - rank``: how many more joints must be sensed (0 = determined).
        suggestion: one set of ``missing`` unsensed joints whose sensing determines the pose
            (empty when determined or when no set of joints can).
        helpful: every unsensed joint whose sensing lowers ``missing``.
    """

    n_unknowns: int
    rank: int
    missing: int
    suggestion: tuple[str, ...]
    helpful: tuple[str, ...]

    @property
    def determined(self) -> bool:
        """True when the sensed joints determine the pose (locally, at a generic configuration)."""
        return self.missing == 0


def analyse(jacobians: list[np.ndarray], unknown_v: np.ndarray, joint_cols: dict[str, int]) -> Mobility:
    """Rank of the constraint Jacobian over the unknown columns, and which joints would fix a deficit.

    Args:
        jacobians: constraint Jacobians (3k, nv) at a few generic configurations (the best rank counts:
            a probe that happens to sit on a singularity must not report a deficit).
        unknown_v: velocity columns of the unknowns (free flyer 0..5, then the unsensed joints).
        joint_cols: unsensed joint name -> its velocity column (a member of ``unknown_v``).

    Returns:
        The :class:`Mobility`.
    """
    import scipy.linalg

    unknown_v = np.asarray(unknown_v, dtype=int)
    n = len(unknown_v)
    best = None
    for J in jacobians:
        Ju = J[:, unknown_v]
        s = np.linalg.svd(Ju, compute_uv=False)
        r = int((s > RANK_TOL * max(1.0, s.max(initial=0.0))).sum())
        if best is None or r > best[0]:
            best = (r, Ju)
    rank, Ju = best
    missing = n - rank
    if missing == 0:
        return Mobility(n, rank, 0, (), ())
    N = scipy.linalg.null_space(Ju, rcond=RANK_TOL)                       # (n, d)
    pos = {int(c): i for i, c in enumerate(unknown_v)}
    names = list(joint_cols)
    rows = N[[pos[joint_cols[nm]] for nm in names]] if names else np.zeros((0, N.shape[1]))
    helpful = tuple(nm for nm, r in zip(names, rows) if np.abs(r).max(initial=0.0) > 1e-8)
    suggestion: tuple[str, ...] = ()
    if names and np.linalg.matrix_rank(rows, tol=1e-8) == N.shape[1]:
        _, _, piv = scipy.linalg.qr(rows.T, pivoting=True)
        suggestion = tuple(names[i] for i in piv[:N.shape[1]])
    return Mobility(n, rank, missing, suggestion, helpful)
