"""Independent checks of the Pinocchio reference itself (so that the closed form is checked against
something right): energy, Christoffel symbols, virtual work, rest and a Galilean-equivalence check."""

import numpy as np
import pinocchio as pin
import pytest

from stridyn.wright import BaseMotion, LegParameters, eom, reference_eom
from stridyn.wright.equations import link_rotations
from stridyn.wright.model import base_state, wright_model
from stridyn.wright.reference import reference_coriolis

H_FD = 1e-6


@pytest.fixture(scope="module")
def cases():
    rng = np.random.default_rng(21)
    out = []
    for _ in range(12):
        params = LegParameters.random(rng)
        base = BaseMotion(euler=rng.uniform(-1.5, 1.5, 3))
        out.append((params, rng.uniform(-3, 3, 4), rng.uniform(-3, 3, 4), base))
    return out


def test_mass_matrix_symmetric_positive_definite(cases):
    for params, q, qd, base in cases:
        H = reference_eom(params, q, qd, base).H
        assert np.allclose(H, H.T, rtol=0, atol=1e-14)
        assert np.linalg.eigvalsh(H).min() > 0


def test_coriolis_from_christoffel_symbols_of_H(cases):
    """c_i = sum_jk Gamma_ijk qd_j qd_k, Gamma_ijk = (dH_ij/dq_k + dH_ik/dq_j - dH_jk/dq_i) / 2, with
    dH/dq by central differences of the reference H."""
    for params, q, qd, _ in cases:
        dH = np.empty((4, 4, 4))  # dH[:, :, k] = dH/dq_k
        for k in range(4):
            e = np.eye(4)[k] * H_FD
            dH[:, :, k] = (reference_eom(params, q + e, qd).H - reference_eom(params, q - e, qd).H) / (2 * H_FD)
        gamma = 0.5 * (dH + dH.transpose(0, 2, 1) - dH.transpose(2, 0, 1))
        c_fd = np.einsum("ijk,j,k->i", gamma, qd, qd)
        ref = reference_eom(params, q, qd)
        assert np.allclose(ref.coriolis, c_fd, rtol=1e-6, atol=1e-7 * np.abs(c_fd).max())
        # B @ products (polarisation) is the same quadratic form RNEA evaluates directly
        assert np.allclose(ref.coriolis, reference_coriolis(params, q, qd), rtol=0, atol=1e-12)


def _potential(params, q, base):
    """V = -sum m_i g . r_Ci from Pinocchio's centre of mass (world z up, gravity -z)."""
    wm = wright_model(params)
    data = wm.model.createData()
    q_base, _, _ = base_state(wm, base)
    qf = np.r_[q_base, q]
    pin.centerOfMass(wm.model, data, qf)
    leg_mass = sum(wm.model.inertias[j].mass for j in range(2, 6))
    com_leg = np.zeros(3)
    for j in range(2, 6):
        com_leg += wm.model.inertias[j].mass * data.oMi[j].act(wm.model.inertias[j].lever)
    assert leg_mass == pytest.approx(params.m.sum())
    return params.g * com_leg[2]


def test_gravity_is_gradient_of_potential(cases):
    """The left-hand-side gravity term of eq 18 is +dV/dq (a generalized force -dV/dq on the right)."""
    for params, q, qd, base in cases:
        grad = np.array([(_potential(params, q + H_FD * e, base) - _potential(params, q - H_FD * e, base)) / (2 * H_FD)
                         for e in np.eye(4)])
        ref = reference_eom(params, q, qd, base)
        assert np.allclose(ref.gravity, grad, rtol=1e-6, atol=1e-7 * max(1, np.abs(grad).max()))
        assert np.allclose(params.g * ref.G @ ref.gravity_direction, ref.gravity, rtol=0, atol=1e-12)
        assert np.linalg.norm(ref.gravity_direction) == pytest.approx(1.0)


def test_A_is_virtual_work_of_a_foot_force(cases):
    """(A F)_j = F . d r_foot / d q_j with F in foot-frame components (finite differences of FK)."""
    rng = np.random.default_rng(2)
    for params, q, qd, _ in cases:
        wm = wright_model(params)
        data = wm.model.createData()
        q_base, _, _ = base_state(wm, BaseMotion())

        def foot(qq):
            pin.framesForwardKinematics(wm.model, data, np.r_[q_base, qq])
            return data.oMf[wm.foot].translation.copy(), data.oMf[wm.foot].rotation.copy()

        F = rng.normal(size=3)
        _, R_foot = foot(q)
        work = np.array([(foot(q + H_FD * e)[0] - foot(q - H_FD * e)[0]) @ (R_foot @ F) / (2 * H_FD)
                         for e in np.eye(4)])
        assert np.allclose(reference_eom(params, q, qd).A @ F, work, rtol=1e-7, atol=1e-9)


def test_d_vanishes_for_a_body_at_rest(cases):
    for params, q, qd, base in cases:
        assert np.abs(reference_eom(params, q, qd, base).d).max() < 1e-12


def test_body_acceleration_acts_like_reversed_gravity(cases):
    """A body accelerating with d^2R0/dt^2 = a feels gravity -a (Einstein): d = g G . (direction of a)
    scaled, with a's components taken in (e13, e11, e12) of link 1 as eq 18 orders gravity's."""
    rng = np.random.default_rng(4)
    for params, q, qd, _ in cases:
        a = rng.normal(0, 4, 3)
        R01 = link_rotations(q[None])[0, 0]  # columns e11, e12, e13 in e0 components
        a1 = R01.T @ a
        ordered = np.array([a1[2], a1[0], a1[1]])
        ref = reference_eom(params, q, qd, BaseMotion(accel=a))
        assert np.allclose(ref.d, ref.G @ ordered, rtol=1e-10, atol=1e-12)
        assert np.allclose(eom(params, q, qd, BaseMotion(accel=a)).d, ref.d, rtol=1e-10, atol=1e-12)


def test_d_is_the_base_part_of_rnea_and_linear_in_alpha(cases):
    """d depends linearly on (alpha0, d^2R0/dt^2) and quadratically on omega0 (spot check of scaling)."""
    rng = np.random.default_rng(6)
    for params, q, qd, _ in cases[:4]:
        w, al = rng.normal(size=3), rng.normal(size=3)
        d_al = reference_eom(params, q, np.zeros(4), BaseMotion(alpha=al)).d
        assert np.allclose(reference_eom(params, q, np.zeros(4), BaseMotion(alpha=2 * al)).d, 2 * d_al)
        d_w = reference_eom(params, q, np.zeros(4), BaseMotion(omega=w)).d
        assert np.allclose(reference_eom(params, q, np.zeros(4), BaseMotion(omega=-3 * w)).d, 9 * d_w)


def test_free_flyer_acceleration_convention():
    """Pinocchio's free-flyer acceleration is the derivative of the body-frame twist: for a body with
    linear velocity v, the classical acceleration d^2R0/dt^2 = a enters as a - omega x v. With that
    conversion the leg torques do not depend on v (Galilean invariance) — the convention base_state relies
    on when it sets v = 0."""
    rng = np.random.default_rng(9)
    params = LegParameters.random(rng)
    wm = wright_model(params)
    model, data = wm.model, wm.model.createData()
    base = BaseMotion.random(rng)
    q_base, v_base, a_base = base_state(wm, base)
    q, qd = rng.uniform(-3, 3, 4), rng.uniform(-3, 3, 4)
    qf = np.r_[q_base, q]
    tau0 = pin.rnea(model, data, qf, np.r_[v_base, qd], np.r_[a_base, np.zeros(4)])[6:]
    v_lin = rng.normal(size=3)
    w = v_base[3:]
    v = np.r_[v_lin, w, qd]
    a_spatial = np.r_[a_base[:3] - np.cross(w, v_lin), a_base[3:], np.zeros(4)]
    assert np.allclose(pin.rnea(model, data, qf, v, a_spatial)[6:], tau0, rtol=0, atol=1e-10)
    # forgetting the omega x v term changes the answer
    assert not np.allclose(pin.rnea(model, data, qf, v, np.r_[a_base, np.zeros(4)])[6:], tau0, atol=1e-6)
