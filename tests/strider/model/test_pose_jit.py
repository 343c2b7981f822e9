"""The compiled eqs 9-10 geometry (model/pose_jit.py) against numpy statements of the equations and
Pinocchio's quaternions and log3."""

import numpy as np
import pinocchio as pin

from stridyn.strider.model.pose import rigid_fit, triangle_frame
from stridyn.strider.model.pose_jit import quaternions, rotation_angles, triangle_frames
from strider.strider_poses import random_rotations


def test_triangle_frames_are_eqs_9_10():
    rng = np.random.default_rng(4)
    P = rng.normal(size=(30, 3, 3))
    R, c, bad = triangle_frames(P)
    assert bad == -1
    Pc = P.mean(axis=1)
    ux = (P[:, 0] - Pc) / np.linalg.norm(P[:, 0] - Pc, axis=1, keepdims=True)
    n = np.cross(P[:, 0] - Pc, P[:, 1] - Pc)
    uz = n / np.linalg.norm(n, axis=1, keepdims=True)
    assert np.abs(c - Pc).max() < 1e-15
    assert np.abs(R[:, :, 0] - ux).max() < 1e-14 and np.abs(R[:, :, 2] - uz).max() < 1e-14
    assert np.abs(R[:, :, 1] - np.cross(uz, ux)).max() < 1e-14
    collinear = P.copy()
    collinear[7, 2] = 2 * collinear[7, 1] - collinear[7, 0]
    assert triangle_frames(collinear)[2] == 7


def test_rigid_fit_recovers_the_pose():
    rng = np.random.default_rng(5)
    body = rng.normal(size=(40, 3, 3))
    R = random_rotations(rng, 40)
    p = rng.normal(size=(40, 3))
    ground = body @ np.swapaxes(R, -1, -2) + p[:, None, :]
    Rf, pf = rigid_fit(body, ground)
    assert np.abs(Rf - R).max() < 1e-12 and np.abs(pf - p).max() < 1e-12
    # the ground frames passed precomputed give the same
    Rg, pg = rigid_fit(body, ground, ground_frames=triangle_frame(ground))
    assert np.array_equal(Rg, Rf) and np.array_equal(pg, pf)


def test_quaternions_are_pinocchio_coefficients():
    R = random_rotations(np.random.default_rng(6), 200)
    R[0] = np.diag([1.0, -1.0, -1.0])                 # the trace <= 0 branches
    R[1] = np.diag([-1.0, 1.0, -1.0])
    R[2] = np.diag([-1.0, -1.0, 1.0])
    got = quaternions(R)
    ref = np.array([pin.Quaternion(r).coeffs() for r in R])
    assert np.abs(got - ref).max() < 1e-15


def test_rotation_angles_are_log3_norms():
    rng = np.random.default_rng(7)
    Ra, Rb = random_rotations(rng, 100), random_rotations(rng, 100)
    ref = np.array([np.linalg.norm(pin.log3(a.T @ b)) for a, b in zip(Ra, Rb)])
    assert np.abs(rotation_angles(Ra, Rb) - ref).max() < 1e-12
    tiny = Ra @ np.array([pin.exp3(np.array([1e-10, 0, 0]))] * 100)
    assert np.abs(rotation_angles(Ra, tiny) - 1e-10).max() < 1e-20 + 1e-15   # accurate near 0
