"""How encoder noise moves a forward displacement solution: first-order sensitivity and pose covariance.

At a solution the foot errors e(x, θ) vanish (or, for noisy redundant sensing, are least squares in the
unknowns x: body twist and unsensed joints). To first order e ≈ J_u dx + J_s dθ, with J_u and J_s the
Pinocchio constraint Jacobian's columns of the unknowns and of the sensed joints, so the solver's
answer moves by dx = -J_u⁺ J_s dθ (the least-squares step; the exact one when J_u is square). For
independent noise of deviation σ on every reading the covariance of x is σ² (J_u⁺ J_s)(J_u⁺ J_s)ᵀ;
its body-twist block is the pose covariance. It is infinite where J_u loses rank (the readings do not
determine the pose there).
"""

from __future__ import annotations

import numpy as np

from stridyn._validation import as_positive

#: Relative singular value of J_u below which the unknowns count as not determined.
RANK_TOL = 1e-10


def sensitivity(jacobian: np.ndarray, unknown_v, sensed_v) -> np.ndarray:
    """d(unknowns) / d(sensed readings) at a solution.

    Args:
        jacobian: (3k, nv) constraint Jacobian (d foot error [m] / dv, Pinocchio velocity: free flyer
            linear [m] and angular [rad] in the body frame, then the joints).
        unknown_v: velocity columns of the unknowns (free flyer 0..5, then the unsensed joints).
        sensed_v: velocity columns of the sensed joints.

    Returns:
        (len(unknown_v), len(sensed_v)) matrix [m/rad, rad/rad]: row i is unknown i's first-order change
        per unit change of each reading; ``inf`` everywhere when J_u is rank deficient.
    """
    J = np.asarray(jacobian, dtype=float)
    Ju, Js = J[:, np.asarray(unknown_v, dtype=int)], J[:, np.asarray(sensed_v, dtype=int)]
    s = np.linalg.svd(Ju, compute_uv=False)
    if len(s) < Ju.shape[1] or s[-1] <= RANK_TOL * max(s[0], 1e-300):
        return np.full((Ju.shape[1], Js.shape[1]), np.inf)
    return -np.linalg.pinv(Ju) @ Js


def pose_covariance(sens: np.ndarray, sigma) -> np.ndarray:
    """First-order covariance (6, 6) of the body pose for independent reading noise ``sigma``.

    Args:
        sens: a :func:`sensitivity` matrix (its first 6 rows are the body twist).
        sigma: standard deviation of every sensed reading, >= 0 ([rad]; [m] for a prismatic joint).

    Returns:
        ``sigma^2 S Sᵀ`` over the body twist (linear [m] then angular [rad], body frame):
        [m^2], [m rad], [rad^2]; ``inf`` everywhere when the readings do not determine the pose.

    Raises:
        InputError: ``sigma`` not a finite number >= 0.
    """
    sigma = as_positive(sigma, "sigma", allow_zero=True)
    S = np.asarray(sens, dtype=float)[:6]
    if not np.isfinite(S).all():
        return np.full((6, 6), np.inf)
    return sigma ** 2 * (S @ S.T)
