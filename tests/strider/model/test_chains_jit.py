"""The compiled leg chains (model/chains_jit.py) against the numpy composition of the same chains,
Pinocchio's forward kinematics and centre of mass, and finite differences."""

import copy

import numpy as np
import pinocchio as pin
import pytest

from stridyn.strider import Strider
from stridyn.strider.model.chains import leg_chains
from stridyn.strider.model.chains_jit import foot_jacobians


@pytest.fixture(scope="module")
def robot():
    return Strider()


def test_leg_kinematics_is_the_numpy_composition(robot):
    chains = leg_chains(robot)
    angles = np.random.default_rng(1).uniform(-np.pi, np.pi, (50, 3, 3))
    for got, ref in zip(chains.kinematics(angles), chains.kinematics_reference(angles)):
        assert np.abs(got - ref).max() < 1e-14


def test_leg_kinematics_general_axes_path():
    """Rodrigues path (axes not all +z), against the numpy composition with the same axes."""
    rng = np.random.default_rng(2)
    chains = copy.copy(leg_chains(Strider()))
    axes = rng.normal(size=(3, 3, 3))
    chains.axes = axes / np.linalg.norm(axes, axis=-1, keepdims=True)
    K = np.zeros((3, 3, 3, 3))
    a = chains.axes
    K[..., 0, 1], K[..., 0, 2], K[..., 1, 2] = -a[..., 2], a[..., 1], -a[..., 0]
    K[..., 1, 0], K[..., 2, 0], K[..., 2, 1] = a[..., 2], -a[..., 1], a[..., 0]
    chains._K, chains._K2, chains.all_z = K, K @ K, False
    angles = rng.uniform(-np.pi, np.pi, (20, 3, 3))
    for got, ref in zip(chains.kinematics(angles), chains.kinematics_reference(angles)):
        assert np.abs(got - ref).max() < 1e-14


def test_leg_kinematics_matches_pinocchio_feet(robot):
    rng = np.random.default_rng(3)
    angles = rng.uniform(-np.pi, np.pi, (5, 3, 3))
    feet, _, _ = leg_chains(robot).kinematics(angles)
    data = robot.model.createData()
    for k in range(5):
        q = pin.neutral(robot.model)
        q[robot.idx_q] = angles[k]
        pin.framesForwardKinematics(robot.model, data, q)
        body = data.oMf[robot.body_frame_id]
        for leg in range(3):
            foot = body.actInv(data.oMf[robot.foot_frame_ids[leg]]).translation
            assert np.abs(feet[k, leg] - foot).max() < 1e-14


def test_foot_jacobians_are_derivatives(robot):
    chains = leg_chains(robot)
    rng = np.random.default_rng(9)
    angles = rng.uniform(-np.pi, np.pi, (3, 3, 3))
    feet, points, dirs = chains.kinematics(angles)
    J = foot_jacobians(feet, points, dirs)
    h = 1e-6
    for k in range(3):
        for c in range(9):                                   # joint columns: central differences
            d = np.zeros(9)
            d[c] = h
            fp = chains.kinematics(angles[k:k + 1] + d.reshape(3, 3))[0][0]
            fm = chains.kinematics(angles[k:k + 1] - d.reshape(3, 3))[0][0]
            assert np.abs((fp - fm).reshape(9) / (2 * h) - J[k, :, 6 + c]).max() < 1e-8
        # the twist columns: feet written in the body frame move by -(v + w x f) (frame moving)
        w = rng.normal(size=3)
        v = rng.normal(size=3)
        ref = -(v + np.cross(w, feet[k]))
        assert np.abs(-(J[k, :, :3] @ v + J[k, :, 3:6] @ w).reshape(3, 3) - ref).max() < 1e-12


def test_centers_of_mass_are_pinocchio(robot):
    rng = np.random.default_rng(13)
    angles = rng.uniform(-np.pi, np.pi, (8, 3, 3))
    com = leg_chains(robot).centers_of_mass(angles)
    data = robot.model.createData()
    for k in range(8):
        q = pin.neutral(robot.model)
        q[robot.idx_q] = angles[k]
        assert np.abs(pin.centerOfMass(robot.model, data, q) - com[k]).max() < 1e-15
