"""The compiled geometry kernels of the verification pipeline against independent references:
numpy compositions, Pinocchio, LAPACK's SVD, finite differences and a plain-Python selection."""

import copy

import numpy as np
import pinocchio as pin
import pytest

from stridyn.strider import Strider, forward_displacement, forward_displacement_batch, sensed_from_angles
from stridyn.strider.model.chains import leg_chains
from stridyn.strider.forward.min_singular_value_jit import min_singular_values
from stridyn.strider.model.chains_jit import foot_jacobians, leg_kinematics
from stridyn.strider.model.pose_jit import quaternions, rotation_angles, triangle_frames
from stridyn.strider.model.stability_jit import support_margins
from stridyn.strider.model.pose import rigid_fit, triangle_frame
from stridyn.strider.forward.solution import ForwardBatch, select
from stridyn.strider.model.stability import support_plane_height, triangle_margin
from strider.strider_poses import random_stance


@pytest.fixture(scope="module")
def robot():
    return Strider()


def _rotations(rng, n):
    return np.array([pin.exp3(rng.normal(size=3) * rng.uniform(0, 3)) for _ in range(n)])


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
    R = _rotations(rng, 40)
    p = rng.normal(size=(40, 3))
    ground = body @ np.swapaxes(R, -1, -2) + p[:, None, :]
    Rf, pf = rigid_fit(body, ground)
    assert np.abs(Rf - R).max() < 1e-12 and np.abs(pf - p).max() < 1e-12
    # the ground frames passed precomputed give the same
    Rg, pg = rigid_fit(body, ground, ground_frames=triangle_frame(ground))
    assert np.array_equal(Rg, Rf) and np.array_equal(pg, pf)


def test_quaternions_are_pinocchio_coefficients():
    R = _rotations(np.random.default_rng(6), 200)
    R[0] = np.diag([1.0, -1.0, -1.0])                 # the trace <= 0 branches
    R[1] = np.diag([-1.0, 1.0, -1.0])
    R[2] = np.diag([-1.0, -1.0, 1.0])
    got = quaternions(R)
    ref = np.array([pin.Quaternion(r).coeffs() for r in R])
    assert np.abs(got - ref).max() < 1e-15


def test_rotation_angles_are_log3_norms():
    rng = np.random.default_rng(7)
    Ra, Rb = _rotations(rng, 100), _rotations(rng, 100)
    ref = np.array([np.linalg.norm(pin.log3(a.T @ b)) for a, b in zip(Ra, Rb)])
    assert np.abs(rotation_angles(Ra, Rb) - ref).max() < 1e-12
    tiny = Ra @ np.array([pin.exp3(np.array([1e-10, 0, 0]))] * 100)
    assert np.abs(rotation_angles(Ra, tiny) - 1e-10).max() < 1e-20 + 1e-15   # accurate near 0


def test_min_singular_values_match_lapack():
    rng = np.random.default_rng(8)
    for shape in ((9, 6), (9, 8), (9, 9), (6, 6)):
        A = rng.normal(size=(100,) + shape)
        got = min_singular_values(A, np.arange(shape[1]))
        ref = np.linalg.svd(A, compute_uv=False).min(axis=1)
        assert np.abs(got / ref - 1).max() < 1e-10
    # near-singular and singular: absolute error at the level of LAPACK's (eps times the largest)
    U, _ = np.linalg.qr(rng.normal(size=(9, 9)))
    V, _ = np.linalg.qr(rng.normal(size=(9, 9)))
    for smallest in (1e-4, 1e-9, 0.0):
        s = np.linspace(1.0, 2.0, 9)
        s[-1] = smallest
        A = (U * s) @ V.T
        assert abs(min_singular_values(A[None], np.arange(9))[0] - smallest) < 1e-14
    # a column subset, as the verification uses it (free flyer + unsensed joints of a 9 x 15 Jacobian)
    J = rng.normal(size=(10, 9, 15))
    cols = np.array([0, 1, 2, 3, 4, 5, 7, 11, 14])
    assert np.allclose(min_singular_values(J, cols), np.linalg.svd(J[:, :, cols], compute_uv=False)[:, -1],
                       rtol=1e-10, atol=0)


@pytest.mark.parametrize("exponent", [-200, -160, 160, 200])
def test_min_singular_values_of_badly_scaled_matrices(exponent):
    """Matrices times 10^±160 and 10^±200 (squares of their entries under- or overflow): σ_min is
    LAPACK's times the factor to 1e-10 relative, never NaN and never 0 (the review found all NaN at
    1e200 and relative error 1.0 at 1e-200)."""
    rng = np.random.default_rng(24)
    A = rng.normal(size=(20, 9, 9))
    got = min_singular_values(A * 10.0 ** exponent, np.arange(9)) / 10.0 ** exponent
    ref = np.linalg.svd(A, compute_uv=False).min(axis=1)
    assert np.all(np.isfinite(got))
    assert np.abs(got / ref - 1).max() < 1e-10


@pytest.mark.parametrize("multiplicity", [2, 5, 9])
def test_min_singular_values_multiple(multiplicity):
    """An m-fold smallest singular value (Newton alone stalled at 2.6e-11 relative for m = 9, at its
    iteration cap): converged to 1e-13 relative, as LAPACK's SVD."""
    rng = np.random.default_rng(25)
    U, _ = np.linalg.qr(rng.normal(size=(9, 9)))
    V, _ = np.linalg.qr(rng.normal(size=(9, 9)))
    s = np.linspace(2.0, 3.0, 9)
    s[9 - multiplicity:] = 0.5
    A = (U * s) @ V.T
    got = min_singular_values(A[None], np.arange(9))[0]
    ref = np.linalg.svd(A, compute_uv=False)[-1]
    assert abs(got - 0.5) <= 1e-13 and abs(ref - 0.5) <= 1e-13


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


def test_support_margins_match_numpy_reference():
    rng = np.random.default_rng(10)
    for _ in range(5):
        feet = rng.normal(size=(3, 3))
        body, com = rng.normal(size=(20, 3)), rng.normal(size=(20, 3))
        h, b, c = support_margins(body, com, feet)
        assert np.abs(h - support_plane_height(body, feet)).max() < 1e-14
        assert np.abs(b - triangle_margin(body[:, :2], feet[:, :2])).max() < 1e-14
        assert np.abs(c - triangle_margin(com[:, :2], feet[:, :2])).max() < 1e-14


def _select_reference(angles, R, p, owner, idx, n, tol):
    """The documented rules, written out in Python."""
    reps, twins = [], {}
    for st in range(n):
        mine = [k for k in idx if owner[k] == st]
        groups = []
        for k in mine:
            for g in groups:
                if np.linalg.norm(p[k] - p[g[0]]) + np.linalg.norm(pin.log3(R[k].T @ R[g[0]])) < tol:
                    g.append(k)
                    break
            else:
                groups.append([k])
        chosen = []
        for g in groups:
            key = [(np.round(np.abs(angles[k]).sum(), 9), *np.round(angles[k].ravel(), 9)) for k in g]
            r = g[min(range(len(g)), key=lambda i: key[i])]
            chosen.append(r)
            if len(g) > 1:
                twins[r] = [k for k in g if k != r]
        chosen.sort(key=lambda k: (*np.round(angles[k].ravel(), 9), *np.round(p[k], 9)))
        reps += chosen
    return reps, twins


def test_select_follows_the_rules():
    rng = np.random.default_rng(11)
    m, n = 60, 7
    angles = rng.uniform(-np.pi, np.pi, (m, 3, 3))
    R, p = _rotations(rng, m), rng.normal(size=(m, 3))
    owner = rng.integers(0, n, m)
    for a, b in ((3, 10), (3, 17), (20, 21), (40, 55)):     # twins: the same pose, other angles
        R[b], p[b] = R[a] @ pin.exp3(np.array([0, 0, 1e-9])), p[a] + 1e-9
        owner[b] = owner[a]
    angles[10] = np.round(angles[10], 12)
    idx = np.sort(rng.choice(m, 50, replace=False).tolist() + [3, 10, 17, 20, 21, 40, 55])
    idx = np.unique(idx)
    reps, offsets, twins = select(angles, R, p, owner, idx, n, 1e-7)
    ref, ref_twins = _select_reference(angles, R, p, owner, idx, n, 1e-7)
    assert reps.tolist() == ref
    assert np.array_equal(np.diff(offsets), np.bincount(owner[reps], minlength=n))
    assert set(twins) == set(ref_twins)
    for r, t in twins.items():
        assert len(t) == len(ref_twins[r])
        assert all(np.array_equal(a, angles[k]) for a, k in zip(t, ref_twins[r]))


def test_forward_batch_arrays_are_its_solutions(robot):
    rng = np.random.default_rng(12)
    stances = [random_stance(robot, rng) for _ in range(6)]
    uns = ((1, 2), (2, 3), (3, 4))
    keep = [(l, j) for l in (1, 2, 3) for j in (2, 3, 4) if (l, j) not in uns]
    sensed = {k: np.array([th[k[0] - 1, k[1] - 2] for _, _, th in stances]) for k in keep}
    feet = np.array([f for _, f, _ in stances])
    for verify in ("kinematic", "pinocchio"):
        out = forward_displacement_batch(robot, sensed, feet, verify=verify)
        assert isinstance(out, ForwardBatch) and len(out) == 6
        sols = [s for r in out for s in r.solutions]
        assert np.array_equal(out.counts, [len(r.solutions) for r in out])
        assert np.array_equal(out.stance, np.repeat(np.arange(6), out.counts))
        assert np.array_equal(out.angles, np.array([s.angles for s in sols]))
        assert np.array_equal(out.translations, np.array([s.pose.translation for s in sols]))
        assert np.array_equal(out.min_singular_value, [s.min_singular_value for s in sols])
        assert np.array_equal(out.stable, [s.stable for s in sols])
        assert np.array_equal(out.com_margin, [s.margins["com_margin"] for s in sols])
        assert out[-1] is out[5] and [r.n_total for r in out[1:3]] == out.n_total[1:3].tolist()
        with pytest.raises(IndexError):
            out[6]
    # each pose's solutions are the per-pose path's (the arrays hold the same numbers)
    pose, f, th = stances[0]
    single = forward_displacement(robot, sensed_from_angles(th, uns), f)
    assert np.abs(out.angles[:out.counts[0]] - np.array([s.angles for s in single.solutions])).max() < 1e-9


def test_centers_of_mass_are_pinocchio(robot):
    rng = np.random.default_rng(13)
    angles = rng.uniform(-np.pi, np.pi, (8, 3, 3))
    com = leg_chains(robot).centers_of_mass(angles)
    data = robot.model.createData()
    for k in range(8):
        q = pin.neutral(robot.model)
        q[robot.idx_q] = angles[k]
        assert np.abs(pin.centerOfMass(robot.model, data, q) - com[k]).max() < 1e-15
