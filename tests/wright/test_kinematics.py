"""Forward kinematics of the Wright leg (eq 42) against Pinocchio's ``foot`` frame and an independent
chain built from the frame definitions in the text (eqs 13-16), plus the foot angle's definition."""

import numpy as np
import pinocchio as pin
import pytest

from stridyn.descriptions import load
from stridyn.errors import InputError
from stridyn.wright import kinematics as kin
from stridyn.wright.params import LegParameters


def _rodrigues(v, axis, angle):
    """v rotated about the unit ``axis`` by ``angle`` (right-hand rule)."""
    return (v * np.cos(angle) + np.cross(axis, v) * np.sin(angle)
            + axis * np.dot(axis, v) * (1 - np.cos(angle)))


def _chain(params, q):
    """Foot point and foot axes built geometrically: e11 = e03; at q1 = 0, e12 = e02 and e13 = -e01 (eq 13);
    joint 1 turns (e12, e13) about e11 (eq 14); joint i turns (e_i1, e_i2) about e_i3 = e_{i-1,3} (eq 16)."""
    e1 = np.array([0.0, 0.0, 1.0])
    e2 = _rodrigues(np.array([0.0, 1.0, 0.0]), e1, q[0])
    e3 = _rodrigues(np.array([-1.0, 0.0, 0.0]), e1, q[0])
    x = params.L[0] * e1
    for i in (1, 2, 3):
        e1, e2 = _rodrigues(e1, e3, q[i]), _rodrigues(e2, e3, q[i])
        x = x + params.L[i] * e1
    return x, np.column_stack([e1, e2, e3])


def _pinocchio(params, q):
    model = load("wright", params.xacro_overrides(), free_flyer=False).model
    data = model.createData()
    foot, e0, shoulder = model.getFrameId("foot"), model.getFrameId("e0"), model.getJointId("q1")
    X, R = [], []
    for qi in q:
        pin.framesForwardKinematics(model, data, qi)
        R0 = data.oMf[e0].rotation
        X.append(R0.T @ (data.oMf[foot].translation - data.oMi[shoulder].translation))
        R.append(R0.T @ data.oMf[foot].rotation)
    return np.array(X), np.array(R)


@pytest.mark.parametrize("seed", range(4))
def test_foot_position_and_orientation_match_pinocchio(seed):
    rng = np.random.default_rng(seed)
    params = LegParameters.random(rng)
    q = rng.uniform(-np.pi, np.pi, (25, 4))
    X, R = _pinocchio(params, q)
    np.testing.assert_allclose(kin.foot_position(params, q), X, atol=1e-12)
    np.testing.assert_allclose(kin.foot_orientation(params, q), R, atol=1e-12)


def test_foot_position_matches_geometric_chain_from_the_text():
    rng = np.random.default_rng(10)
    for _ in range(20):
        params = LegParameters.random(rng)
        q = rng.uniform(-2 * np.pi, 2 * np.pi, 4)
        x, R = _chain(params, q)
        np.testing.assert_allclose(kin.foot_position(params, q), x, atol=1e-12)
        np.testing.assert_allclose(kin.foot_orientation(params, q), R, atol=1e-12)


def test_foot_angle_is_angle_of_e41_in_leg_plane_and_its_cosine_is_nd3():
    rng = np.random.default_rng(11)
    params = LegParameters.random(rng)
    q = rng.uniform(-np.pi, np.pi, (50, 4))
    phi = kin.foot_angle(params, q)
    for qi, ph in zip(q, phi):
        _, R = _chain(params, qi)
        e11 = np.array([0.0, 0.0, 1.0])
        e12 = _rodrigues(np.array([0.0, 1.0, 0.0]), e11, qi[0])
        e41 = R[:, 0]
        assert ph == pytest.approx(np.arctan2(e41 @ e12, e41 @ e11), abs=1e-12)
        assert np.cos(ph) == pytest.approx(e41[2], abs=1e-12)  # n_d3 = e41 . e03
    assert np.all((phi > -np.pi) & (phi <= np.pi))


def test_batched_fk_equals_scalar_loop():
    rng = np.random.default_rng(12)
    params = LegParameters.example()
    q = rng.uniform(-np.pi, np.pi, (3, 5, 4))
    X = kin.foot_position(params, q)
    assert X.shape == (3, 5, 3) and kin.foot_angle(params, q).shape == (3, 5)
    for idx in np.ndindex(3, 5):
        np.testing.assert_array_equal(X[idx], kin.foot_position(params, q[idx]))


def test_fk_at_zero_is_the_stretched_leg_along_e03():
    params = LegParameters.example()
    np.testing.assert_allclose(kin.foot_position(params, np.zeros(4)), [0, 0, params.L.sum()], atol=1e-15)


@pytest.mark.parametrize("q", [np.zeros(3), np.zeros((2, 5)), [0, 0, np.nan, 0], "abcd"])
def test_bad_q_raises(q):
    with pytest.raises(InputError, match="q"):
        kin.foot_position(LegParameters.example(), q)


def test_foot_jacobian_matches_pinocchio_and_finite_differences():
    rng = np.random.default_rng(13)
    params = LegParameters.random(rng)
    model = load("wright", params.xacro_overrides(), free_flyer=False).model
    data = model.createData()
    foot, e0 = model.getFrameId("foot"), model.getFrameId("e0")
    q = rng.uniform(-np.pi, np.pi, (10, 4))
    J = kin.foot_jacobian(params, q)
    for qi, Ji in zip(q, J):
        pin.computeJointJacobians(model, data, qi)
        pin.updateFramePlacements(model, data)
        R0 = data.oMf[e0].rotation
        Jpin = R0.T @ pin.getFrameJacobian(model, data, foot, pin.LOCAL_WORLD_ALIGNED)[:3]
        np.testing.assert_allclose(Ji[:3], Jpin, atol=1e-12)
        eps = 1e-6
        fd = np.array([(kin.foot_position(params, qi + eps * e) - kin.foot_position(params, qi - eps * e)) / (2 * eps)
                       for e in np.eye(4)]).T
        np.testing.assert_allclose(Ji[:3], fd, atol=1e-8)
        np.testing.assert_array_equal(Ji[3], [0, 1, 1, 1])


def test_foot_jacobian_is_singular_exactly_where_ik_flags_it():
    params = LegParameters.example()
    stretched = kin.foot_jacobian(params, [0.3, 0.4, 0.0, -0.2])
    on_axis = kin.foot_jacobian(params, [0.3, 0.0, 0.0, 0.0])  # leg straight down the shoulder axis
    regular = kin.foot_jacobian(params, [0.4, 0.7, 1.1, -0.5])
    assert abs(np.linalg.det(stretched)) < 1e-15 and abs(np.linalg.det(on_axis)) < 1e-15
    assert abs(np.linalg.det(regular)) > 1e-3
