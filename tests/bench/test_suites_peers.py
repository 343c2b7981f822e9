"""The peer benchmark's like-for-like models (bench/suites/peers.py): Pinocchio's reduced model and
MuJoCo's pruned URDF hold the chain's joints only, and give the leg's rows of the dynamics exactly as
the whole robot does (so the ratios compare the same work, and the agreement checks still hold)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from stridyn.bench.suites.peers import chain_model, chain_urdf, mujoco_urdf
from stridyn.symbolic import BaseState
from stridyn.symbolic.chain import load_chain
from stridyn.symbolic.reference import pinocchio_state


@pytest.mark.parametrize("source, tip, nv", [("solo12", "FL_FOOT", 9), ("wright", "foot", 10)])
def test_reduced_pinocchio_model_has_the_legs_dynamics(source, tip, nv):
    """solo12 FL: nv 18 -> 9 (free flyer + 3 joints); Wright's leg is already a chain. The leg's rows of
    RNEA (body moving) and its block of CRBA equal the whole model's to the last bit."""
    chain = load_chain(source, tip)
    full = chain.description.model
    red, q_index, v_index = chain_model(chain)
    assert red.nv == nv
    rng = np.random.default_rng(2405)
    base = BaseState(np.eye(3)[None], rng.normal(size=(1, 3)), rng.normal(size=(1, 3)), rng.normal(size=(1, 3)))
    qf, v, a = pinocchio_state(chain, rng.uniform(-1, 1, len(chain.joints)), rng.normal(size=len(chain.joints)), base)
    leg_f = [full.joints[full.getJointId(j.name)].idx_v for j in chain.joints]
    leg_r = [red.joints[red.getJointId(j.name)].idx_v for j in chain.joints]
    df, dr = full.createData(), red.createData()
    np.testing.assert_allclose(pin.rnea(red, dr, qf[q_index], v[v_index], a[v_index])[leg_r],
                               pin.rnea(full, df, qf, v, a)[leg_f], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(pin.crba(red, dr, qf[q_index])[np.ix_(leg_r, leg_r)],
                               pin.crba(full, df, qf)[np.ix_(leg_f, leg_f)], rtol=1e-12, atol=1e-12)


def test_pruned_urdf_keeps_only_the_chain_for_mujoco():
    """solo12 FL in MuJoCo: 12 dofs -> the leg's 3, and the leg's mass matrix block unchanged."""
    import mujoco
    chain = load_chain("solo12", "FL_FOOT")
    names = [j.name for j in chain.joints]
    models = [mujoco.MjModel.from_xml_string(mujoco_urdf(u))
              for u in (chain.description.urdf, chain_urdf(chain.description.urdf, set(names)))]
    assert (models[0].nv, models[1].nv) == (12, 3)
    q = np.array([0.3, -0.7, 1.1])
    blocks = []
    for m in models:
        d = mujoco.MjData(m)
        dof = [m.jnt_dofadr[m.joint(n).id] for n in names]
        d.qpos[[m.jnt_qposadr[m.joint(n).id] for n in names]] = q
        mujoco.mj_forward(m, d)
        M = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, M)
        blocks.append(M[np.ix_(dof, dof)])
    np.testing.assert_allclose(blocks[1], blocks[0], rtol=1e-12, atol=1e-15)
