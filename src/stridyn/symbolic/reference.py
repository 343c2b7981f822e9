"""Pinocchio's values of the generated quantities, for checking: the same leg, state and body motion.

The root's prescribed motion becomes the free-flyer state: attitude, angular velocity and
acceleration, and a linear velocity that keeps the root frame origin still (the leg's dynamics do not
depend on it), so Pinocchio's spatial acceleration of the body is the classical one. Joints off the
leg sit at the chain's ``q_hold`` (held branches at their held values) with zero rates; for a root
part way along a limb the joints above it are rigid there too, so the root moves as prescribed. Then H is the
leg block of CRBA; gravity the leg part of RNEA at rest; coriolis the leg part of RNEA(q, [0, q̇], 0)
minus gravity; d minus the change of the leg part of RNEA when the body moves; A the transposed
linear part of the tip-frame Jacobian; G the leg x body-linear block of the mass matrix.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from stridyn.errors import InputError
from stridyn.symbolic.base import BaseState
from stridyn.symbolic.chain import Chain
from stridyn.symbolic.compiled import Dynamics


def _cross(a, b):
    return np.cross(a, b)


def pinocchio_state(chain: Chain, q: np.ndarray, qd: np.ndarray, base: BaseState, k: int = 0):
    """Full Pinocchio ``q, v, a`` for leg joints ``q`` [rad or m], rates ``qd`` and state ``k`` of ``base``.

    Raises:
        InputError: the root is not carried by the free-flyer joint (the reference moves the body through it).
    """
    model = chain.description.model
    R_br, p_br = _root_in_free_flyer(chain)
    R = base.rotation[k]
    w, al, ac = R_br @ base.omega[k], R_br @ base.alpha[k], R_br @ base.accel[k]
    v_lin = -_cross(w, p_br)  # the root origin stays still
    a_cl = ac + _cross(al, -p_br) + _cross(w, _cross(w, -p_br))
    qf, v, a = np.array(chain.q_hold), np.zeros(model.nv), np.zeros(model.nv)
    qf[:3] = 0.0
    qf[3:7] = pin.Quaternion(R @ R_br.T).coeffs()
    v[:3], v[3:6] = v_lin, w
    a[:3], a[3:6] = a_cl - _cross(w, v_lin), al  # Pinocchio: spatial = classical - omega x v
    for j, jt in enumerate(chain.joints):
        if jt.nq == 2:
            qf[jt.idx_q:jt.idx_q + 2] = np.cos(q[j]), np.sin(q[j])
        else:
            qf[jt.idx_q] = q[j]
        v[jt.idx_v] = qd[j]
    return qf, v, a


def _root_in_free_flyer(chain: Chain) -> tuple[np.ndarray, np.ndarray]:
    """Rotation and origin [m] of the root frame in the free-flyer joint's frame, at ``q_hold``."""
    model = chain.description.model
    if model.njoints < 2 or model.joints[1].shortname() != "JointModelFreeFlyer" or chain.root_joint == 0:
        raise InputError(f"the Pinocchio reference needs the root {chain.root!r} carried by the free-flyer joint",
                         chain.root)
    if chain.root_joint == 1:
        return chain.root_placement.rotation, chain.root_placement.translation
    data = model.createData()
    q = np.array(chain.q_hold)
    q[:7] = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0  # free flyer at the identity: oMf is the placement in it
    pin.framesForwardKinematics(model, data, q)
    M = data.oMi[chain.root_joint] * chain.root_placement
    return M.rotation.copy(), M.translation.copy()


def reference(chain: Chain, q, qd, base: BaseState | None = None, *, with_B: bool = False) -> Dynamics:
    """Pinocchio's H, coriolis, gravity, A, d (and G; B by polarisation when ``with_B``) at a batch.

    Args:
        chain: the leg.
        q, qd: (N, n) joint positions [rad or m] and rates.
        base: root motion, 1 or N states; ``None`` = at rest.
        with_B: also the velocity-product matrix (n(n+1)/2 extra RNEA calls per state), else zeros.

    Returns:
        :class:`~stridyn.symbolic.compiled.Dynamics` with a leading axis N.
    """
    model = chain.description.model
    data = model.createData()
    base = BaseState() if base is None else base
    q, qd = np.atleast_2d(q), np.atleast_2d(qd)
    N, n = q.shape
    leg = np.array([j.idx_v for j in chain.joints])
    pairs = [(j, k) for j in range(n) for k in range(j, n)]
    out = {k: np.zeros(s) for k, s in (("H", (N, n, n)), ("coriolis", (N, n)), ("gravity", (N, n)), ("A", (N, n, 3)),
                                       ("d", (N, n)), ("B", (N, n, len(pairs))), ("G", (N, n, 3)))}
    fid = chain.tip_frame
    R_br = _root_in_free_flyer(chain)[0]
    for i in range(N):
        kb = i if base.size > 1 else 0
        qf, v, a = pinocchio_state(chain, q[i], qd[i], base, kb)
        M = pin.crba(model, data, qf)
        M = np.triu(M) + np.triu(M, 1).T
        out["H"][i] = M[np.ix_(leg, leg)]
        out["G"][i] = -M[leg, :3] @ R_br
        z = np.zeros(model.nv)
        g = pin.rnea(model, data, qf, z, z)[leg]
        out["gravity"][i] = g
        vs = np.zeros(model.nv)
        vs[leg] = qd[i]
        still = pin.rnea(model, data, qf, vs, z)[leg]
        out["coriolis"][i] = still - g
        out["d"][i] = -(pin.rnea(model, data, qf, v, a)[leg] - still)
        pin.computeJointJacobians(model, data, qf)
        pin.updateFramePlacements(model, data)
        out["A"][i] = pin.getFrameJacobian(model, data, fid, pin.LOCAL)[:3, leg].T
        if with_B:
            def cor(w):
                vv = np.zeros(model.nv)
                vv[leg] = w
                return pin.rnea(model, data, qf, vv, z)[leg] - g
            e = np.eye(n)
            for c, (j, k) in enumerate(pairs):
                out["B"][i, :, c] = cor(e[j]) if j == k else cor(e[j] + e[k]) - cor(e[j]) - cor(e[k])
    return Dynamics(**out)


def relative_errors(value: Dynamics, ref: Dynamics, names=("H", "coriolis", "gravity", "A", "d", "G")) -> dict:
    """max |value - ref| / max(|ref|) per quantity (absolute where the reference is all zero)."""
    out = {}
    for k in names:
        a, b = np.asarray(getattr(value, k)), np.asarray(getattr(ref, k))
        scale = float(np.abs(b).max())
        out[k] = float(np.abs(a - b).max()) / (scale if scale > 0 else 1.0)
    return out
