"""Pinocchio reference for eq 18: the same H, B, G, A, d as the closed form, from the Xacro model.

The leg is loaded with a free-flyer body (:mod:`stridyn.wright.model`); every quantity of eq 18 is
read off Pinocchio's algorithms on that model at the base state given by :class:`BaseMotion`:
H from CRBA, the velocity products from RNEA by polarisation, gravity from RNEA at rest, G from the
body-leg block of the mass matrix, A from the foot-point Jacobian and d from RNEA with the body
moving. Nothing here uses the paper's expressions, so the closed form is checked against it.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from stridyn.wright.equations import PRODUCTS_CORRECTED, LegEquations, _shaped, check_state, products_of
from stridyn.wright.model import DOWN, base_state, wright_model
from stridyn.wright.params import BaseMotion, LegParameters

#: gravity_direction = P @ (components of the gravity unit vector in e11, e12, e13): eq 18 orders them
#: (e13, e11, e12).
P = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


def reference_eom(params: LegParameters, q, qd, base: BaseMotion | None = None) -> LegEquations:
    """Eq 18's quantities from Pinocchio on the Xacro model with a free-flyer base.

    Args:
        params: leg parameters (the Xacro model is built from them, cached).
        q: joint angles (..., 4) [rad].
        qd: joint rates, same shape [rad/s].
        base: body motion (Euler angles of eq 11 [rad]; omega_0 [rad/s], alpha_0 [rad/s^2] and
            d^2R0/dt^2 [m/s^2] in body components e0); ``None`` = at rest and level.

    Returns:
        :class:`LegEquations` with ``form="pinocchio"`` and B in the 10-product basis
        :data:`~stridyn.wright.equations.PRODUCTS_CORRECTED`:

        - ``H`` = leg block of CRBA;
        - ``coriolis`` = leg part of RNEA(q, [0, qd], 0) minus gravity; ``B`` its coefficients of
          each product qd_j qd_k (polarisation of the quadratic form);
        - ``gravity`` = leg part of RNEA at rest (body orientation from the Euler angles);
          ``G`` = -(leg x body-linear block of M) mapped to the gravity-direction components;
          ``gravity_direction`` = world gravity unit vector in (e13, e11, e12) components;
        - ``A`` = transpose of the foot-point Jacobian (linear part, foot-frame axes);
        - ``d`` = -(RNEA with the body moving - RNEA with the body still), the right-hand-side sign;
        - ``spring`` = -k q4 on joint 4 with k read from the URDF.

    Raises:
        ParameterError, InputError: as :func:`stridyn.wright.eom`.
    """
    params, q2, qd2, batch = check_state(params, q, qd)
    base = BaseMotion.resolve(base)
    wm = wright_model(params)
    model, data = wm.model, wm.model.createData()
    q_base, v_base, a_base = base_state(wm, base)
    n, npairs = q2.shape[0], len(PRODUCTS_CORRECTED)
    H, B = np.empty((n, 4, 4)), np.empty((n, 4, npairs))
    G, A = np.empty((n, 4, 3)), np.empty((n, 4, 3))
    grav_dir, gravity, d = np.empty((n, 3)), np.empty((n, 4)), np.empty((n, 4))
    v0, a0 = np.zeros(model.nv), np.zeros(model.nv)
    eye = np.eye(4)
    for i in range(n):
        qf = np.concatenate([q_base, q2[i]])
        M = pin.crba(model, data, qf)
        M = np.triu(M) + np.triu(M, 1).T
        H[i] = M[6:, 6:]
        g_leg = pin.computeGeneralizedGravity(model, data, qf)[6:]
        gravity[i] = g_leg

        def coriolis_of(w):
            v0[6:] = w
            return pin.nonLinearEffects(model, data, qf, v0)[6:] - g_leg

        for c, (j, k) in enumerate(PRODUCTS_CORRECTED):
            if j == k:
                B[i, :, c] = coriolis_of(eye[j - 1])
            else:
                B[i, :, c] = coriolis_of(eye[j - 1] + eye[k - 1]) - coriolis_of(eye[j - 1]) - coriolis_of(eye[k - 1])
        # frames (for G, gravity direction, A) at this configuration
        pin.computeJointJacobians(model, data, qf)
        pin.updateFramePlacements(model, data)
        R_w1 = data.oMf[wm.link1].rotation
        R_b1 = data.oMi[1].rotation.T @ R_w1
        # a gravity g*u (world) acts like a body acceleration -g*u: leg torque = M_lb (-R_wb^T g u)
        G[i] = -M[6:, :3] @ R_b1 @ P.T
        grav_dir[i] = P @ (R_w1.T @ DOWN)
        A[i] = pin.getFrameJacobian(model, data, wm.foot, pin.LOCAL)[:3, 6:].T
        # disturbance: moving body minus still body (same q, qd), on the right-hand side
        v0[:6], v0[6:] = v_base, qd2[i]
        a0[:6] = a_base
        moving = pin.rnea(model, data, qf, v0, a0)[6:]
        v0[:6] = 0.0
        a0[:6] = 0.0
        still = pin.nonLinearEffects(model, data, qf, v0)[6:]
        d[i] = -(moving - still)
        v0[6:] = 0.0
    products = products_of(qd2, PRODUCTS_CORRECTED)
    coriolis = np.einsum("nij,nj->ni", B, products)
    spring = np.zeros((n, 4))
    spring[:, 3] = -wm.k * q2[:, 3]
    return _shaped(batch, "pinocchio", PRODUCTS_CORRECTED, H=H, B=B, products=products, coriolis=coriolis, G=G,
                   gravity_direction=grav_dir, gravity=gravity, A=A, d=d, spring=spring)


def reference_coriolis(params: LegParameters, q, qd) -> np.ndarray:
    """Leg part of RNEA(q, [0, qd], 0) without gravity (body at rest), (..., 4) [N m] — the direct
    Pinocchio value that ``B @ products`` must reproduce."""
    params, q2, qd2, batch = check_state(params, q, qd)
    wm = wright_model(params)
    model, data = wm.model, wm.model.createData()
    q_base, _, _ = base_state(wm, BaseMotion())
    out = np.empty((q2.shape[0], 4))
    v = np.zeros(model.nv)
    for i in range(q2.shape[0]):
        qf = np.concatenate([q_base, q2[i]])
        v[6:] = qd2[i]
        out[i] = pin.nonLinearEffects(model, data, qf, v)[6:] - pin.computeGeneralizedGravity(model, data, qf)[6:]
    return out.reshape(batch + (4,))
