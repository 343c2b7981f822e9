"""Workspace maps: reach, assembly modes, forward singularity, singular loci of a slice, Dask."""

import numpy as np
import pytest

from stridyn.errors import InputError, SingularityError, UnreachableError
from stridyn.strider import (PAPER_FEET, PAPER_POSE, BodyPose, Strider, forward_displacement, inverse_displacement,
                             inverse_displacement_all, sensed_from_angles)
from stridyn.strider.workspace import maps as ws
from stridyn.strider.model.kinematics import feet_in_body
from stridyn.strider.workspace.singularity import min_singular_value, self_motion, signed_min_singular_value
from stridyn.strider.model.tripod import Tripod

UNSENSED = ws.PAPER_UNSENSED


@pytest.fixture(scope="module")
def robot():
    return Strider()


def _poses(rng, n, spread=(0.25, 0.25, 0.35), tilt=0.2):
    R = ws.rpy_matrices(*rng.uniform(-tilt, tilt, (3, n))) @ PAPER_POSE.rotation
    p = PAPER_POSE.translation + rng.uniform(-1, 1, (n, 3)) * spread - [0, 0, 0.2]
    return [BodyPose(Ri, pi) for Ri, pi in zip(R, p)]


@pytest.fixture(scope="module")
def slice_map(robot):
    return ws.pose_map(robot, PAPER_FEET, ws.grid(x=np.linspace(-0.4, 0.4, 25), y=np.linspace(-0.4, 0.4, 25)))


def test_n_real_is_forward_displacement_count_and_truth_is_among_them(robot):
    poses = _poses(np.random.default_rng(1), 14)
    m = ws.pose_map(robot, PAPER_FEET, poses)
    assert m.reachable.sum() >= 8
    for i in np.flatnonzero(m.reachable):
        res = forward_displacement(robot, sensed_from_angles(m.angles[i], UNSENSED), PAPER_FEET)
        assert m.n_real[i] == len(res.solutions), i
        assert m.n_stable[i] == sum(s.stable for s in res.solutions), i
        assert min(s.pose.distance(poses[i]) for s in res.solutions) < 1e-7, i
        assert m.truth_found[i]


def test_reachable_is_the_inverse_displacement_verdict(robot):
    poses = _poses(np.random.default_rng(2), 120, spread=(0.6, 0.6, 0.6), tilt=0.4)
    m = ws.pose_map(robot, PAPER_FEET, poses)
    assert 0 < m.reachable.sum() < len(poses)
    for i, pose in enumerate(poses):
        try:
            th = inverse_displacement(robot, pose, PAPER_FEET)
        except UnreachableError:
            assert not m.reachable[i] and m.n_real[i] == -1 and np.isnan(m.min_singular_value[i])
            assert np.isnan(m.angles[i]).all() and np.isnan(m.com_margin[i]) and not m.stable[i]
            continue
        assert m.reachable[i]
        np.testing.assert_array_equal(m.angles[i], th)


def test_pose_inputs_give_the_same_map(robot):
    g = ws.grid(x=[-0.1, 0.0, 0.2], z=[1.3, 1.5], yaw=[0.0, 0.1])
    a = ws.pose_map(robot, PAPER_FEET, g)
    H = np.zeros((len(a), 4, 4))
    H[:, :3, :3], H[:, :3, 3], H[:, 3, 3] = a.rotations, a.translations, 1.0
    b = ws.pose_map(robot, PAPER_FEET, H)
    c = ws.pose_map(robot, PAPER_FEET, [BodyPose(R, p) for R, p in zip(a.rotations, a.translations)])
    # the grid's rotation convention is BodyPose.from_rotations (Table 3's)
    first = BodyPose.from_rotations(ws.DEFAULTS["roll"], ws.DEFAULTS["pitch"], 0.0, [-0.1, 0.0, 1.3])
    np.testing.assert_allclose(a.rotations[0], first.rotation, atol=1e-15)
    for other in (b, c):
        for key in ("reachable", "n_real", "n_stable", "stable", "det_sign"):
            np.testing.assert_array_equal(getattr(a, key), getattr(other, key))
        for key in ("angles", "leg_margins", "min_singular_value", "com_margin"):
            np.testing.assert_array_equal(getattr(a, key), getattr(other, key))


def test_min_singular_value_is_pinocchio_tripod_value(robot):
    poses = _poses(np.random.default_rng(5), 10)
    m = ws.pose_map(robot, PAPER_FEET, poses)
    tripod = Tripod(robot, PAPER_FEET)
    cols = list(range(6)) + [int(robot.idx_v[leg - 1, j - 2]) for leg, j in UNSENSED]
    for i in np.flatnonzero(m.reachable):
        q = robot.q_from(poses[i], m.angles[i])
        assert m.min_singular_value[i] == pytest.approx(tripod.min_singular_value(q, cols), rel=1e-9, abs=1e-14)
        assert m.det_sign[i] == np.sign(np.linalg.det(tripod.jacobian(q)[:, cols]))


def test_leg_margin_is_distance_to_stretch_fold_or_rotator_axis(robot):
    poses = _poses(np.random.default_rng(6), 20)
    m = ws.pose_map(robot, PAPER_FEET, poses)
    inv = inverse_displacement_all(robot, poses, PAPER_FEET)
    g = robot.geometry
    for i in np.flatnonzero(m.reachable):
        th4 = m.angles[i, :, 2]
        # knee: the J3-foot distance from the law of cosines, independent of the inverse's own distance
        r = np.sqrt(g.L3**2 + g.L4**2 + 2 * g.L3 * g.L4 * np.cos(th4))
        want = np.minimum(np.minimum(g.L3 + g.L4 - r, r - abs(g.L3 - g.L4)), inv.axis_distance[i])
        np.testing.assert_allclose(m.leg_margins[i], want, atol=1e-9)
    assert np.all(m.leg_margin[m.reachable] >= 0)


def _foot_on_rotator_axis(robot):
    """A stance (pose, feet, angles) with foot 1 on leg 1's rotator axis: a known forward singularity of
    any pattern with Θ21 unsensed (its Jacobian column vanishes)."""
    g = robot.geometry
    th = inverse_displacement(robot, PAPER_POSE, PAPER_FEET).copy()
    th[0, 2] = -0.8
    th[0, 1] = np.pi / 2 - np.arctan2(g.L4 * np.sin(th[0, 2]), g.L3 + g.L4 * np.cos(th[0, 2]))
    feet = PAPER_POSE.to_ground(feet_in_body(g, th))
    return PAPER_POSE, feet, th


def test_sigma_goes_to_zero_linearly_at_a_known_singularity(robot):
    pose, feet, th = _foot_on_rotator_axis(robot)
    assert inverse_displacement_all(robot, pose, feet).axis_distance[0] < 1e-12
    assert min_singular_value(robot, th, UNSENSED) < 1e-12
    s = np.array([1e-3, 2e-3, 4e-3, 8e-3])
    poses = [BodyPose(pose.rotation, pose.translation + [d, 0.0, 0.0]) for d in s]
    m = ws.pose_map(robot, feet, poses)
    slope = m.min_singular_value / s
    assert np.all(m.reachable) and slope[0] > 1e-3
    np.testing.assert_allclose(slope, slope[0], rtol=0.02)       # sigma = c * distance, c constant


def test_infinitely_many_solutions_marked_for_that_pose_only(robot):
    """Foot 1 on the axis of its unsensed rotator: the forward solver reports infinitely many solutions;
    the map marks that pose and maps its neighbours as usual."""
    pose, feet, th = _foot_on_rotator_axis(robot)
    near = [BodyPose(pose.rotation, pose.translation + [d, 0.0, 0.0]) for d in (-2e-3, 2e-3)]
    m = ws.pose_map(robot, feet, [near[0], pose, near[1]])
    assert m.reachable.all()
    assert m.infinite.tolist() == [False, True, False]
    assert m.n_real[1] == ws.INFINITE and m.n_real[0] > 0 and m.n_real[2] > 0
    with pytest.raises(SingularityError):
        forward_displacement(robot, sensed_from_angles(th, UNSENSED), feet)
    assert m.summary()["infinite"] == 1


def test_foot_circle_on_its_sphere_is_a_body_continuum(robot):
    """The paper's "locus lying on another": 3-3-1, leg 3 with Θ32, Θ33 unsensed keeps foot 3 on a sphere
    about the point C where its J2 and J3 axes meet; with legs 1 and 2 sensed the body can only turn
    about the line P1 P2, carrying C on a circle about it. With C on that line the circle shrinks to C
    and the body turns freely with every sensed joint fixed: infinitely many poses."""
    from stridyn.strider.model.kinematics import joint_axes_in_body

    g = robot.geometry
    th0 = inverse_displacement(robot, PAPER_POSE, PAPER_FEET)
    body = feet_in_body(g, th0)
    C = joint_axes_in_body(g, 3, th0[2])[0][1]
    feet = np.array([body[0], C + 0.8 * (C - body[0]), body[2]])       # P2 on the line P1 C
    pose = BodyPose.identity()
    th = inverse_displacement(robot, pose, feet)
    unsensed = ((3, 2), (3, 3))
    sm = self_motion(robot, feet, pose, th, unsensed)
    assert sm.continuum and sm.kind == "body" and sm.sigma < 1e-12
    m = ws.pose_map(robot, feet, [pose, BodyPose(np.eye(3), [0.01, 0.0, 0.0])], unsensed=unsensed)
    assert m.infinite.tolist() == [True, False] and m.n_real[0] == ws.INFINITE
    assert m.n_real[1] >= 1 and m.truth_found[1]


def test_self_motion_found_on_rotator_axis_not_on_a_fold(robot, slice_map):
    pose, feet, th = _foot_on_rotator_axis(robot)
    sm = self_motion(robot, feet, pose, th, UNSENSED)
    assert sm.continuum and sm.kind == "joints"          # Θ21 turns freely, the body stays
    # a point of a computed singular curve: bisect the sign change of the signed sigma along x
    x0, x1 = _sign_change(robot, slice_map)
    sm = self_motion(robot, PAPER_FEET, *_pose_and_angles(robot, 0.5 * (x0 + x1)), UNSENSED)
    assert sm.sigma < 1e-8 and not sm.continuum and sm.residual.min() > 1e-7


def _at(x, y=0.0):
    return BodyPose(ws.rpy_matrices(ws.DEFAULTS["roll"], ws.DEFAULTS["pitch"], 0.0), [x, y, ws.DEFAULTS["z"]])


def _pose_and_angles(robot, xy):
    pose = _at(*xy)
    return pose, inverse_displacement(robot, pose, PAPER_FEET)


def _sign_change(robot, m):
    """Two nearby slice points on both sides of the pose's own singular surface, bisected to 1e-12 m."""
    curve = ws.singular_curves(m)[0]
    p = curve.points[len(curve.points) // 2]
    nrm = ws.crossings(robot, m, [curve], per_curve=1)[0].normal
    step = np.array([m.axes["x"][1] - m.axes["x"][0], m.axes["y"][1] - m.axes["y"][0]])
    a, b = p - 0.5 * step * nrm, p + 0.5 * step * nrm

    def f(xy):
        return float(signed_min_singular_value(robot, _pose_and_angles(robot, xy)[1], UNSENSED))

    fa = f(a)
    assert fa * f(b) < 0
    while np.linalg.norm(b - a) > 1e-12:
        c = 0.5 * (a + b)
        if f(c) * fa > 0:
            a = c
        else:
            b = c
    return a, b


def test_singular_curve_is_where_sigma_vanishes(robot, slice_map):
    curves = ws.singular_curves(slice_map)
    assert curves
    for c in curves:
        k = len(c.points) // 2
        x, y = c.points[k]
        s = min_singular_value(robot, _pose_and_angles(robot, (x, y))[1], UNSENSED)
        # linear interpolation on a 1/30 m grid: the true zero is within a fraction of a step
        assert s < 0.05 * np.nanmax(slice_map.min_singular_value)


def test_assembly_modes_change_by_two_across_a_computed_singular_curve(robot, slice_map):
    """Across a mode curve two real solutions merge (a singular solution: sigma -> 0) and disappear."""
    curves = ws.mode_curves(slice_map)
    assert curves
    changes = [c.change for c in ws.crossings(robot, slice_map, curves, per_curve=4, offset=0.5)
               if min(c.n_minus, c.n_plus) >= 0]
    assert changes and all(d % 2 == 0 for d in changes) and any(abs(d) == 2 for d in changes)
    # bisect one mode boundary along x: on the many-solution side two solutions merge there
    nr = slice_map.field("n_real")
    i, j = next((i, j) for i in range(nr.shape[0] - 1) for j in range(nr.shape[1])
                if min(nr[i, j], nr[i + 1, j]) >= 0 and abs(nr[i, j] - nr[i + 1, j]) == 2)
    xs, y = slice_map.axes["x"], slice_map.axes["y"][j]

    def count(x):
        th = inverse_displacement(robot, _at(x, y), PAPER_FEET)
        return forward_displacement(robot, sensed_from_angles(th, UNSENSED), PAPER_FEET)

    a, b = xs[i], xs[i + 1]
    na = len(count(a).solutions)
    while b - a > 1e-7:
        c = 0.5 * (a + b)
        if len(count(c).solutions) == na:
            a = c
        else:
            b = c
    many = count(a) if na > len(count(b).solutions) else count(b)
    assert abs(len(count(a).solutions) - len(count(b).solutions)) == 2
    sig = sorted(s.min_singular_value for s in many.solutions)
    assert sig[0] < 1e-2 * np.median(sig)            # the merging pair is nearly singular


def test_own_singular_curve_keeps_the_count(robot, slice_map):
    """Across the pose's own singular surface the pose and its partner swap sides of the fold and both stay
    real: n_real is unchanged there (it changes only across the mode curves)."""
    cr = [c for c in ws.crossings(robot, slice_map, ws.singular_curves(slice_map), per_curve=4, offset=0.5)
          if min(c.n_minus, c.n_plus) >= 0]
    assert cr and all(np.sign(c.sigma_minus) != np.sign(c.sigma_plus) for c in cr)
    assert sum(c.change == 0 for c in cr) >= 0.75 * len(cr)


def test_two_worker_cluster_equals_serial(robot):
    import distributed

    g = ws.grid(x=np.linspace(-0.3, 0.3, 6), y=np.linspace(-0.3, 0.3, 5), z=[1.4, 1.8])
    serial = ws.pose_map(robot, PAPER_FEET, g)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None,
                                  processes=True) as cluster, distributed.Client(cluster) as client:
        par = ws.pose_map(robot, PAPER_FEET, g, scheduler=client, chunk_size=7)
    assert 0 < serial.reachable.sum() < len(serial)
    for key in ("reachable", "reached", "gap", "angles", "leg_margins", "min_singular_value", "det_sign", "n_real",
                "n_stable", "stable", "com_margin", "body_margin", "body_height", "truth_found", "infinite"):
        np.testing.assert_array_equal(getattr(serial, key), getattr(par, key), err_msg=key)


def test_bad_inputs(robot):
    with pytest.raises(InputError, match="unknown pose grid axes"):
        ws.grid(w=[1.0])
    H = np.tile(np.eye(4), (2, 1, 1))
    H[1, 3, 0] = 1.0
    with pytest.raises(InputError, match="poses\\[1\\]"):
        ws.pose_map(robot, PAPER_FEET, H)
    with pytest.raises(InputError, match="3 unsensed"):
        ws.singular_curves(ws.pose_map(robot, PAPER_FEET, ws.grid(x=[0.0, 0.1], y=[0.0, 0.1]), unsensed=((3, 4),)))
