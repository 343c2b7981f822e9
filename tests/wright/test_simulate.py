"""Simulation of eq 18: closed form against Pinocchio's ABA, energy conservation, and the ABA
acceleration against a CRBA/RNEA solve with the body's acceleration imposed."""

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

from stridyn.errors import InputError, UnknownOptionError
from stridyn.wright.simulation import METHODS, _Aba, simulate, total_energy
from stridyn.wright.model import base_state, wright_model
from stridyn.wright.params import BaseMotion, LegParameters

TIGHT = {"rtol": 1e-10, "atol": 1e-10}


def _soft_leg(rng):
    """A random leg with a soft foot spring (a stiff one only makes the integrator take more steps)."""
    return dataclasses.replace(LegParameters.random(rng), k=float(rng.uniform(2, 6)))


def test_aba_acceleration_equals_crba_rnea_split():
    """Leg accelerations with a prescribed body acceleration: M_ll qdd = tau - RNEA(q, v, [a_b, 0], f_ext)."""
    rng = np.random.default_rng(0)
    for _ in range(5):
        params = LegParameters.random(rng)
        wm = wright_model(params)
        model, data = wm.model, wm.model.createData()
        base = BaseMotion.random(rng)
        q, qd, tau, F = rng.normal(size=4), rng.normal(size=4), rng.normal(size=3), rng.normal(size=3)
        qb, vb, ab = base_state(wm, base)
        qf, vf = np.concatenate([qb, q]), np.concatenate([vb, qd])
        # F_G in foot-frame components, acting at the foot point: a force in the world frame
        pin.framesForwardKinematics(model, data, qf)
        oMfoot = data.oMf[wm.foot]
        fext = [pin.Force.Zero() for _ in range(model.njoints)]
        j4 = model.getJointId("q4")
        f_world = pin.Force(oMfoot.rotation @ F, np.cross(oMfoot.translation, oMfoot.rotation @ F))
        fext[j4] = data.oMi[j4].actInv(f_world)
        M = pin.crba(model, data, qf)
        M = np.triu(M) + np.triu(M, 1).T
        b = pin.rnea(model, data, qf, vf, np.concatenate([ab, np.zeros(4)]), fext)[6:]
        tau4 = np.array([*tau, -params.k * q[3]])
        expected = np.linalg.solve(M[6:, 6:], tau4 - b)
        got = _Aba(params).qdd(q, qd, base, tau, F)
        np.testing.assert_allclose(got, expected, rtol=1e-10, atol=1e-10)


def test_closed_form_and_aba_trajectories_agree_with_a_moving_body():
    rng = np.random.default_rng(1)
    params = _soft_leg(rng)
    q0, qd0 = rng.uniform(-1, 1, 4), rng.uniform(-1, 1, 4)
    b0 = BaseMotion.random(rng)

    def base(t):  # the body rolls and heaves
        return BaseMotion(euler=b0.euler + 0.2 * np.sin(t), omega=b0.omega * np.cos(t), alpha=-b0.omega * np.sin(t),
                          accel=b0.accel * np.cos(3 * t))

    def torque(t, q, qd):  # a PD hold of the three motors
        return -20.0 * (q[:3] - q0[:3]) - 1.0 * qd[:3]

    def ground_force(t, q, qd):  # foot-frame components [N], varying with time and state
        return np.array([1.0, -2.0 + np.sin(5 * t), 0.5 - 0.3 * qd[3]])

    t_eval = np.linspace(0, 1, 21)
    kw = dict(torque=torque, base=base, ground_force=ground_force, t_eval=t_eval, **TIGHT)
    cf = simulate(params, q0, qd0, (0, 1), method="closed-form", **kw)
    ab = simulate(params, q0, qd0, (0, 1), method="aba", **kw)
    np.testing.assert_array_equal(cf.t, t_eval)
    assert np.abs(cf.q - ab.q).max() <= 1e-6 and np.abs(cf.qd - ab.qd).max() <= 1e-6
    assert np.ptp(cf.q, axis=0).max() > 0.05  # the leg actually moved


@pytest.mark.parametrize("method", METHODS)
def test_energy_is_conserved_with_zero_torque_fixed_body_and_spring(method):
    rng = np.random.default_rng(2)
    params = _soft_leg(rng)
    base = BaseMotion(euler=[0.3, -0.2, 0.1])  # tilted, at rest
    res = simulate(params, rng.uniform(-1, 1, 4), rng.uniform(-2, 2, 4), (0, 1), base=base,
                       method=method, t_eval=np.linspace(0, 1, 51), **TIGHT)
    E = res.energy()
    assert np.ptp(E) <= 1e-8 * max(1.0, np.abs(E).max())
    # and it is not trivially constant: the kinetic part changes by much more
    wm = wright_model(params)
    data = wm.model.createData()
    qb, vb, _ = base_state(wm, base)
    T = [pin.computeKineticEnergy(wm.model, data, np.concatenate([qb, q]), np.concatenate([vb, v]))
         for q, v in zip(res.q, res.qd)]
    assert np.ptp(T) > 1e3 * np.ptp(E)


def test_energy_matches_closed_form_kinetic_energy():
    """total_energy's kinetic part equals 0.5 qd^T H qd of the corrected eq 18 (body at rest)."""
    from stridyn.wright import eom

    rng = np.random.default_rng(3)
    params = LegParameters.random(rng)
    q, qd = rng.normal(size=4), rng.normal(size=4)
    E_moving = total_energy(params, q, qd)
    E_still = total_energy(params, q, np.zeros(4))
    H = eom(params, q, qd).H
    assert E_moving - E_still == pytest.approx(0.5 * qd @ H @ qd, rel=1e-12)
    # the potential changes by the work of gravity: dV/dq = gravity torque of eq 18
    eps = 1e-6
    dV = [(total_energy(params, q + eps * e, np.zeros(4)) - total_energy(params, q - eps * e, np.zeros(4)))
          / (2 * eps) for e in np.eye(4)]
    eq = eom(params, q, qd)
    np.testing.assert_allclose(dV, eq.gravity - eq.spring, atol=1e-6)


def test_result_energy_refuses_a_moving_body():
    params = LegParameters.example()
    res = simulate(params, np.zeros(4), np.zeros(4), (0, 0.01), base=BaseMotion(omega=[0, 0, 1]), method="aba")
    with pytest.raises(InputError, match="at rest"):
        res.energy()


@pytest.mark.parametrize("kwargs, error, fragment", [
    ({"t_span": (1.0, 0.0)}, InputError, "t1 > t0"),
    ({"t_span": (0.0, np.nan)}, InputError, "t_span"),
    ({"method": "rk4"}, UnknownOptionError, "rk4"),
    ({"torque": [1.0, 2.0]}, InputError, "torque"),
    ({"ground_force": [1.0, np.inf, 0.0]}, InputError, "ground_force"),
    ({"rtol": -1.0}, InputError, "rtol"),
    ({"t_eval": [0.5, 2.0]}, InputError, "t_eval"),
    ({"torque": lambda t, q, qd: [np.nan] * 3}, InputError, "nan"),
    ({"base": "moving"}, InputError, "moving"),
])
def test_bad_simulation_input(kwargs, error, fragment):
    args = {"t_span": (0.0, 0.01), **kwargs}
    with pytest.raises(error, match=fragment):
        simulate(LegParameters.example(), np.zeros(4), np.zeros(4), args.pop("t_span"), method=args.pop(
            "method", "aba"), **args)


@pytest.mark.parametrize("method", METHODS)
def test_free_falling_body_is_weightless_for_the_leg(method):
    """Equivalence principle: a body accelerating along gravity at g (any tilt) gives the leg the
    motion it has with g = 0 and the body at rest; with the body at rest, gravity matters."""
    from stridyn.wright.equations import body_orientation

    rng = np.random.default_rng(5)
    params = _soft_leg(rng)
    euler = np.array([0.3, -0.4, 0.2])
    accel = body_orientation(euler) @ np.array([0.0, 0.0, params.g])  # gravity is +E3; [A]_0I maps E -> e0
    q0, qd0, t_eval = rng.uniform(-1, 1, 4), rng.uniform(-1, 1, 4), np.linspace(0, 0.3, 7)
    falling = simulate(params, q0, qd0, (0, 0.3), base=BaseMotion(euler=euler, accel=accel), method=method,
                       t_eval=t_eval, **TIGHT)
    weightless = simulate(dataclasses.replace(params, g=0.0), q0, qd0, (0, 0.3), method=method, t_eval=t_eval,
                          **TIGHT)
    resting = simulate(params, q0, qd0, (0, 0.3), base=BaseMotion(euler=euler), method=method, t_eval=t_eval, **TIGHT)
    assert np.abs(falling.q - weightless.q).max() <= 1e-8
    assert np.abs(resting.q - weightless.q).max() > 1e-2
