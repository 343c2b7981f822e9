"""How encoder noise moves a forward displacement solution: first-order pose covariance.

The nine tripod constraints c(q) = 0 (feet on footholds) leave a 6-dimensional set of configurations
(body twist and nine joint angles, 15 coordinates). Near a solution it is the null space N of the
constraint Jacobian J (9 × 15): every motion is ``dq = N y``. The sensed joints read ``S dq = S N y``;
with independent noise of deviation σ on each reading the least-squares (and, for exact sensing, the
only) estimate is ``y = (S N)^+ δθ``, so the pose covariance is ``σ² P N ((S N)ᵀ S N)^-1 Nᵀ Pᵀ`` with P
the body-twist rows. It is finite exactly when the sensed joints determine the pose locally.
"""

from __future__ import annotations

import numpy as np

from stridyn._validation import as_float_array
from stridyn.errors import InputError

#: Relative singular value of S N below which a direction counts as unobserved.
RANK_TOL = 1e-10


def pose_covariance(jacobian, sensed_mask, sigma: float) -> np.ndarray:
    """First-order covariance of the body pose for encoder noise σ on the sensed joints.

    Args:
        jacobian: (9, 15) tripod constraint Jacobian: rows feet x/y/z of legs 1-3, columns the body
            twist (linear [m], angular [rad], body frame) then Θ2..Θ4 of legs 1-3 [rad].
        sensed_mask: (3, 3) bool, True for a sensed joint (rows legs, columns Θ2, Θ3, Θ4).
        sigma: standard deviation of each sensed angle's noise [rad], >= 0.

    Returns:
        (6, 6) covariance of the body twist [m^2, m rad, rad^2] (linear then angular, body frame);
        ``inf`` everywhere when some pose direction is not observed by the sensed joints.

    Raises:
        InputError: bad shapes or ``sigma`` < 0 / not finite.
    """
    J = as_float_array(jacobian, "jacobian", (9, 15))
    mask = np.asarray(sensed_mask, dtype=bool)
    if mask.shape != (3, 3):
        raise InputError(f"sensed_mask must be (3, 3) bool, got shape {mask.shape}", mask.shape)
    if not (isinstance(sigma, (int, float, np.floating, np.integer)) and np.isfinite(sigma) and sigma >= 0):
        raise InputError(f"sigma must be a finite angle >= 0 [rad], got {sigma!r}", sigma)
    _, s, Vt = np.linalg.svd(J)
    rank = int(np.sum(s > RANK_TOL * max(s[0], 1e-300)))
    N = Vt[rank:].T                                          # (15, 15 - rank): motions keeping the feet
    A = N[6:][mask.reshape(-1)]                             # readings of the sensed joints
    if N.shape[1] == 0:
        return np.zeros((6, 6))
    sa = np.linalg.svd(A, compute_uv=False) if A.size else np.zeros(0)
    if sa.size < N.shape[1] or sa[-1] <= RANK_TOL * max(sa[0], 1e-300):
        return np.full((6, 6), np.inf)
    B = N[:6] @ np.linalg.pinv(A)                            # d(body twist) / d(readings)
    return float(sigma) ** 2 * (B @ B.T)


__all__ = ["pose_covariance", "RANK_TOL"]
