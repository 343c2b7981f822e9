"""Loci of a STriDER foot in the body frame when some of its leg's joints are unsensed (paper §3.2).

With one unsensed joint the foot runs on a circle about that joint's axis (``C_i``); with two, on a
sphere, spindle torus or "circular plane" (an annulus) depending on the axes. We never hand-derive
these from the DH table: the foot is a trigonometric polynomial of degree one in each unsensed angle,
so evaluating :func:`stridyn.strider.model.kinematics.foot_in_body` at three angles per unsensed joint and
taking a 3-point DFT gives its exact coefficients, and distances to it are again degree one.
"""

from __future__ import annotations

import numpy as np

from stridyn.strider.model import kinematics as kin
from stridyn.strider.forward.analytic.trig import D_FIT, SAMPLE_ANGLES


def _with(angles: np.ndarray, col: int, values: np.ndarray) -> np.ndarray:
    """Copies of ``angles`` (..., 3) with column ``col`` replaced by each of ``values`` -> (..., k, 3)."""
    out = np.repeat(angles[..., None, :], values.size, axis=-2)
    out[..., col] = values
    return out


def circle(geom: kin.StriderGeometry, leg: int, angles, joint: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Circle C_i of the foot of ``leg`` about the axis of its unsensed ``joint`` (paper eqs 13-14).

    Args:
        geom: the geometry.
        leg: 1, 2 or 3.
        angles: (..., 3) Θ2, Θ3, Θ4 [rad]; the entry of ``joint`` is ignored.
        joint: the unsensed joint, 2, 3 or 4.

    Returns:
        ``(Q, U, V)``, each (..., 3) in the body frame [m]: foot = Q + U cos Θ + V sin Θ with Θ the
        unsensed joint angle itself. ``|U| = |V| = r_i`` and ``U ⊥ V`` (paper: ``U = r_i u_i``).
    """
    angles = np.asarray(angles, dtype=float)
    f = kin.foot_in_body(geom, leg, _with(angles, joint - 2, SAMPLE_ANGLES))       # (..., 3 samples, 3)
    c = np.einsum("bk,...kx->...bx", D_FIT, f)
    return c[..., 0, :], c[..., 1, :], c[..., 2, :]



def circles(geom: kin.StriderGeometry, angles, joints: tuple[int, int, int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`circle` of all three legs in one batched forward-kinematics call (the 2-2-2 case).

    Args:
        geom: the geometry.
        angles: (..., 3, 3) rows legs 1-3, columns Θ2, Θ3, Θ4 [rad]; the unsensed entries are ignored.
        joints: the unsensed joint (2, 3 or 4) of legs 1, 2, 3.

    Returns:
        ``(Q, U, V)``, each (..., 3 legs, 3) in the body frame [m]: foot of leg i = Q_i + U_i cos Θ + V_i sin Θ.
    """
    angles = np.asarray(angles, dtype=float)
    grid = np.repeat(angles[..., None, :, :], SAMPLE_ANGLES.size, axis=-3)       # (..., samples, legs, 3)
    for leg, joint in enumerate(joints):
        grid[..., leg, joint - 2] = SAMPLE_ANGLES
    f = kin.all_leg_frames(geom, grid)[..., 3, :3, 3]                             # (..., samples, legs, 3)
    c = np.einsum("bk,...klx->...blx", D_FIT, f)
    return c[..., 0, :, :], c[..., 1, :, :], c[..., 2, :, :]

def surface_samples(geom: kin.StriderGeometry, leg: int, angles, joints: tuple[int, int]) -> np.ndarray:
    """Foot of ``leg`` on the 3×3 grid of sample angles of its two unsensed ``joints`` (a < b).

    Returns:
        (..., 3, 3, 3) foot positions in the body frame [m], indexed [sample of a, sample of b, xyz].
    """
    angles = np.asarray(angles, dtype=float)
    a, b = joints
    grid = np.repeat(angles[..., None, None, :], 3, axis=-3).repeat(3, axis=-2)
    grid[..., a - 2] = SAMPLE_ANGLES[:, None]
    grid[..., b - 2] = SAMPLE_ANGLES[None, :]
    return kin.foot_in_body(geom, leg, grid)


def surface_coefficients(samples: np.ndarray) -> np.ndarray:
    """Coefficients F (..., 3, 3, 3) of the foot, ``P(θa, θb) = Σ_pq F[p, q] b_p(θa) b_q(θb)`` [m]."""
    return np.einsum("pk,ql,...klx->...pqx", D_FIT, D_FIT, samples)


def point_circle(X: np.ndarray, Q: np.ndarray, U: np.ndarray, V: np.ndarray, d) -> np.ndarray:
    """``|P(θ) - X|² - d²`` for the foot on circle (Q, U, V) and a known point X, as (..., 3)
    coefficients of ``(1, cos θ, sin θ)`` [m²]. Uses ``|U cos θ + V sin θ|² = r²``."""
    w = Q - X
    r2 = 0.5 * (np.sum(U * U, -1) + np.sum(V * V, -1))
    return np.stack([np.sum(w * w, -1) + r2 - np.asarray(d) ** 2, 2 * np.sum(w * U, -1), 2 * np.sum(w * V, -1)],
                    axis=-1)


def point_surface(X: np.ndarray, samples: np.ndarray, d) -> np.ndarray:
    """``|P(θa, θb) - X|² - d²`` for the two-unsensed-joint foot and a known point X, as bilinear
    coefficients G (..., 3, 3) [m²]: exact, because the squared distance between a point and a foot
    moved by two revolute joints is of degree one in each angle."""
    diff = samples - np.asarray(X)[..., None, None, :]
    e = np.sum(diff * diff, -1) - np.asarray(d)[..., None, None] ** 2
    return np.einsum("pk,ql,...kl->...pq", D_FIT, D_FIT, e)


def circle_point(Q, U, V, theta) -> np.ndarray:
    """Foot on the circle at angle ``theta`` [rad] (real or complex; broadcast) -> (..., 3) [m]."""
    theta = np.asarray(theta)
    return Q + U * np.cos(theta)[..., None] + V * np.sin(theta)[..., None]
