"""Compiled leg chains: the three legs' frames from the Pinocchio model's joint placements, batched.

A state estimator runs the chains on a handful of candidates per control cycle and a workspace map on
millions; at 3-9 numbers per array numpy's per-call overhead (~1-3 µs) is most of the cost, so these
numba kernels (``cache=True``: compiled once per environment, then loaded from disk) do the arithmetic
of :class:`stridyn.strider.model.chains.LegChains` in one call per batch, in the same operation order.
``LegChains`` stays the documented entry point and validates its input first:

- :func:`leg_kinematics`: feet and J2-J4 axes of the three legs in the body frame
  (:meth:`~stridyn.strider.model.chains.LegChains.kinematics`; ``LegChains.kinematics_reference`` is the
  numpy composition, compared in ``tests/strider/model/test_chains_jit.py``);
- :func:`body_coms`: whole-robot centres of mass from the model's inertias along the leg chains
  (``pin.centerOfMass``);
- :func:`foot_jacobians`: d(feet)/d(body twist, joints) from the leg kinematics
  (:meth:`~stridyn.strider.model.chains.LegChains.foot_jacobian`, the one tripod Jacobian).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from stridyn._jit import JIT as _JIT


@njit(**_JIT)
def _leg_chain(placements, axes, all_z, leg, th, Rs, ps):
    """One leg's frames in the body frame: joint J(k+2)'s frame after its rotation ``th[k]`` [rad]
    (``Rs[k]``, ``ps[k]`` [m]) for k = 0, 1, 2, and the foot frame (``Rs[3]``, ``ps[3]``)."""
    R = placements[leg, 0, :3, :3].copy()
    p = placements[leg, 0, :3, 3].copy()
    Rn = np.empty((3, 3))
    for k in range(3):
        if k:
            M = placements[leg, k]
            for i in range(3):
                p[i] += R[i, 0] * M[0, 3] + R[i, 1] * M[1, 3] + R[i, 2] * M[2, 3]
            for i in range(3):
                for j in range(3):
                    Rn[i, j] = R[i, 0] * M[0, j] + R[i, 1] * M[1, j] + R[i, 2] * M[2, j]
            R[:, :] = Rn
        c, sn = math.cos(th[k]), math.sin(th[k])
        if all_z:                               # R Rz(t): columns x, y turn in their plane, z stays
            for i in range(3):
                x, y = R[i, 0], R[i, 1]
                R[i, 0] = c * x + sn * y
                R[i, 1] = c * y - sn * x
        else:                                   # Rodrigues: I + sin t K + (1 - cos t) K^2, K = [a]x
            a0, a1, a2 = axes[leg, k, 0], axes[leg, k, 1], axes[leg, k, 2]
            K = np.array([[0.0, -a2, a1], [a2, 0.0, -a0], [-a1, a0, 0.0]])
            Rk = np.eye(3) + sn * K + (1.0 - c) * (K @ K)
            for i in range(3):
                for j in range(3):
                    Rn[i, j] = R[i, 0] * Rk[0, j] + R[i, 1] * Rk[1, j] + R[i, 2] * Rk[2, j]
            R[:, :] = Rn
        Rs[k] = R
        ps[k] = p
    F = placements[leg, 3]
    for i in range(3):
        ps[3, i] = p[i] + (R[i, 0] * F[0, 3] + R[i, 1] * F[1, 3] + R[i, 2] * F[2, 3])
        for j in range(3):
            Rs[3, i, j] = R[i, 0] * F[0, j] + R[i, 1] * F[1, j] + R[i, 2] * F[2, j]


@njit(**_JIT)
def leg_kinematics(placements, axes, all_z, angles):
    """Feet (S, 3, 3), axis points (S, 3, 3, 3) and unit axis directions (S, 3, 3, 3) in the body
    frame [m] for (S, 3, 3) joint angles [rad] (rows legs, columns Θ2, Θ3, Θ4).

    ``placements`` (3 legs, 4, 4, 4): J2 placement in the body frame, J3 in J2, J4 in J3, foot in J4
    (homogeneous); ``axes`` (3, 3, 3) the local unit axis of each joint; ``all_z``: every axis is +z
    (the URDF's revolute-about-z joints: the rotation turns two columns in their plane)."""
    S = angles.shape[0]
    feet = np.empty((S, 3, 3))
    points = np.empty((S, 3, 3, 3))
    dirs = np.empty((S, 3, 3, 3))
    Rs = np.empty((4, 3, 3))
    ps = np.empty((4, 3))
    for s in range(S):
        for leg in range(3):
            _leg_chain(placements, axes, all_z, leg, angles[s, leg], Rs, ps)
            for k in range(3):
                a0, a1, a2 = axes[leg, k, 0], axes[leg, k, 1], axes[leg, k, 2]
                for i in range(3):
                    points[s, leg, k, i] = ps[k, i]
                    dirs[s, leg, k, i] = Rs[k, i, 2] if all_z else Rs[k, i, 0] * a0 + Rs[k, i, 1] * a1 + Rs[k, i, 2] * a2
            for i in range(3):
                feet[s, leg, i] = ps[3, i]
    return feet, points, dirs


@njit(**_JIT)
def body_coms(placements, axes, all_z, angles, masses, levers, root_mass, root_com):
    """Whole-robot centres of mass (S, 3) in the body frame [m] for (S, 3, 3) joint angles [rad]:
    the body's mass ``root_mass`` [kg] at ``root_com`` (body frame) and each leg link's mass
    ``masses[leg, k]`` at ``levers[leg, k]`` in its joint's frame (Pinocchio's inertias)."""
    S = angles.shape[0]
    out = np.empty((S, 3))
    Rs = np.empty((4, 3, 3))
    ps = np.empty((4, 3))
    total = root_mass
    for leg in range(3):
        for k in range(3):
            total += masses[leg, k]
    for s in range(S):
        acc = np.empty(3)
        for i in range(3):
            acc[i] = root_mass * root_com[i]
        for leg in range(3):
            _leg_chain(placements, axes, all_z, leg, angles[s, leg], Rs, ps)
            for k in range(3):
                m = masses[leg, k]
                c0, c1, c2 = levers[leg, k, 0], levers[leg, k, 1], levers[leg, k, 2]
                for i in range(3):
                    acc[i] += m * (ps[k, i] + Rs[k, i, 0] * c0 + Rs[k, i, 1] * c1 + Rs[k, i, 2] * c2)
        for i in range(3):
            out[s, i] = acc[i] / total
    return out


@njit(**_JIT)
def foot_jacobians(feet, points, dirs):
    """d(feet)/d(body twist, Θ2..Θ4 of legs 1-3) (M, 9, 15) from :func:`leg_kinematics`' outputs
    (body frame): rows the feet, columns the twist (linear, angular, body frame; Pinocchio's
    free-flyer velocity) then the nine joints: the one tripod Jacobian
    (:meth:`stridyn.strider.model.chains.LegChains.foot_jacobian`)."""
    M = feet.shape[0]
    J = np.zeros((M, 9, 15))
    for m in range(M):
        for leg in range(3):
            fx, fy, fz = feet[m, leg, 0], feet[m, leg, 1], feet[m, leg, 2]
            r = 3 * leg
            J[m, r, 0] = J[m, r + 1, 1] = J[m, r + 2, 2] = 1.0
            # -[f]x: d foot / d omega = omega x f -> -[f]x omega
            J[m, r, 4], J[m, r, 5] = fz, -fy
            J[m, r + 1, 3], J[m, r + 1, 5] = -fz, fx
            J[m, r + 2, 3], J[m, r + 2, 4] = fy, -fx
            for k in range(3):
                ax, ay, az = dirs[m, leg, k, 0], dirs[m, leg, k, 1], dirs[m, leg, k, 2]
                dx, dy, dz = fx - points[m, leg, k, 0], fy - points[m, leg, k, 1], fz - points[m, leg, k, 2]
                c = 6 + 3 * leg + k
                J[m, r, c] = ay * dz - az * dy
                J[m, r + 1, c] = az * dx - ax * dz
                J[m, r + 2, c] = ax * dy - ay * dx
    return J


__all__ = ["leg_kinematics", "body_coms", "foot_jacobians"]
