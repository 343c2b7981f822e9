"""Analytic forward displacement, every sensing class over every choice of unsensed joints: the true
pose is always found, every solution closes the tripod, counts stay within the paper's bounds, the
2-2-2 roots all satisfy the loop equations, and the numerical hazards (θ = 180°, nearly double roots,
badly scaled lengths, unusual geometry, a foot on an unsensed axis) are handled."""

import itertools
import math
from collections import defaultdict

import numpy as np
import pinocchio as pin
from scipy.spatial.transform import Rotation
import pytest

from stridyn.errors import SingularityError
from stridyn.strider import BodyPose, Strider, forward_displacement
from stridyn.strider.model import kinematics as kin
from stridyn.strider.forward.analytic import cases, degree16, loci, solve
from stridyn.strider.model.pose import pose_from_feet
from stridyn.strider.forward.sensing import MAX_SOLUTIONS, classify, sensed_from_angles
from strider.strider_poses import random_stance

GEOM = kin.StriderGeometry()
JOINTS9 = [(leg, j) for leg in (1, 2, 3) for j in (2, 3, 4)]


def _classes() -> dict:
    """(case, subcase) -> every unsensed set of that class (all legs, all joints)."""
    out = defaultdict(list)
    for k in (1, 2, 3):
        for uns in itertools.combinations(JOINTS9, k):
            try:
                p = classify(sensed_from_angles(np.zeros((3, 3)), uns))
            except Exception:
                continue
            out[(p.case, p.subcase)].append(uns)
    return dict(out)


CLASSES = _classes()
IDS = [f"{c}-{s}" if s else c for c, s in CLASSES]


def _bound(key):
    return MAX_SOLUTIONS.get(key[0], MAX_SOLUTIONS.get(key))


@pytest.fixture(scope="module")
def robot():
    return Strider()


def _distinct_poses(geom, angle_sets, feet):
    poses = []
    for a in angle_sets:
        pose = pose_from_feet(kin.feet_in_body(geom, a), feet)
        if all(pose.distance(p) > 1e-7 for p in poses):
            poses.append(pose)
    return poses


def test_every_class_is_covered():
    assert {c for c, _ in CLASSES} == {"3-3-2", "3-3-1", "3-2-2", "3-2-1", "2-2-2"}
    assert sum(len(v) for v in CLASSES.values()) == 9 + 9 + 27 + 54 + 27


@pytest.mark.parametrize("key", list(CLASSES), ids=IDS)
def test_true_pose_always_found_within_bounds(robot, key):
    """100 random feasible stances per class, the unsensed joints cycling over every choice: the true
    pose is among the solutions, each candidate puts every foot on its foothold (forward kinematics +
    eqs 9-10, independent of the loop equations) to 1e-10 m, and the count is within the paper's bound."""
    rng = np.random.default_rng(hash(key) % 2**32)
    choices = CLASSES[key]
    for n in range(100):
        true_pose, feet, th = random_stance(robot, rng)
        uns = choices[n % len(choices)]
        cand = solve(GEOM, classify(sensed_from_angles(th, uns)), feet)
        for a in cand.angles:
            fb = kin.feet_in_body(GEOM, a)
            pose = pose_from_feet(fb, feet)
            assert np.abs(pose.to_ground(fb) - feet).max() <= 1e-10
            assert np.all(np.abs(a) <= math.pi)
        poses = _distinct_poses(GEOM, cand.angles, feet)
        assert any(p.distance(true_pose) < 1e-8 for p in poses), (key, uns, th)
        assert len(poses) <= _bound(key)


@pytest.mark.parametrize("key", list(CLASSES), ids=IDS)
def test_forward_displacement_analytic_is_verified_on_pinocchio(robot, key):
    rng = np.random.default_rng(17 + hash(key) % 1000)
    for n in range(8):
        true_pose, feet, th = random_stance(robot, rng)
        uns = CLASSES[key][(5 * n) % len(CLASSES[key])]
        res = forward_displacement(robot, sensed_from_angles(th, uns), feet, method="analytic")
        assert res.method == "analytic" and res.case == key[0] and res.subcase == key[1]
        assert 1 <= len(res.solutions) <= _bound(key)
        assert all(s.residual <= 1e-10 for s in res.solutions)
        assert any(s.pose.distance(true_pose) < 1e-8 for s in res.solutions)
        if key[0] == "2-2-2":
            assert res.n_total == 16


def _complex_loops(geom, th, joints, feet, roots):
    """|P_(i+1)(θ) - P_i(θ)|² - d² with the circle feet at complex θ (algebraic square, no conjugate),
    relative to the size of the terms: the original loop-closure equations (eqs 11-12)."""
    circles = [loci.circle(geom, leg, th[leg - 1], joints[leg - 1]) for leg in (1, 2, 3)]
    P = [loci.circle_point(*circles[i], roots[:, i]) for i in range(3)]
    out = []
    for i in range(3):
        j = (i + 1) % 3
        dP = P[j] - P[i]
        d2 = np.sum((feet[j] - feet[i]) ** 2)
        out.append(np.abs(np.sum(dP * dP, axis=-1) - d2) / (np.sum(np.abs(dP) ** 2, axis=-1) + d2))
    return np.max(out, axis=0)


def test_all_sixteen_roots_satisfy_the_original_loop_equations(robot):
    """2-2-2: 16 distinct complex solutions, real ones included, each closing the three loops of
    eqs 11-12 (evaluated directly from the circles, not from eq 15) after back-substitution. Sixteen
    is the 3-homogeneous Bezout bound, so finding 16 distinct roots proves none is missing."""
    rng = np.random.default_rng(3)
    choices = CLASSES[("2-2-2", None)]
    for n in range(40):
        _, feet, th = random_stance(robot, rng)
        uns = choices[n % len(choices)]
        joints = tuple(j for _, j in uns)
        _, G = cases.loop_matrices(GEOM, th, joints, feet)
        out = degree16.solve_loops(*G, polish_complex=True)
        roots = out["theta"][out["finite"]]
        assert roots.shape == (16, 3)
        assert _complex_loops(GEOM, th, joints, feet, roots).max() < 1e-9
        # conjugate symmetry: the non-real roots pair up as θ, conj(θ)
        nonreal = roots[np.abs(roots.imag).max(axis=1) > 1e-6]
        for r in nonreal:
            assert np.abs(np.exp(1j * (nonreal - np.conj(r)))).size and \
                np.min(np.abs(np.exp(1j * nonreal) - np.exp(1j * np.conj(r))).max(axis=1)) < 1e-6


def _random_config_feet(rng, th, geom=GEOM):
    """Footholds for a configuration: the body-frame feet moved by a random rigid motion [m]."""
    R = Rotation.random(random_state=rng).as_matrix()
    return kin.feet_in_body(geom, th) @ R.T + rng.normal(size=3), R


def _found(geom, cand, th):
    fb = kin.feet_in_body(geom, th)
    return any(np.abs(kin.feet_in_body(geom, a) - fb).max() < 1e-8 for a in cand.angles)


@pytest.mark.parametrize("value", [math.pi, math.pi - 1e-9, -math.pi + 1e-7, math.pi - 1e-4])
@pytest.mark.parametrize("uns", [((1, 2), (2, 3), (3, 4)), ((1, 4), (2, 4), (3, 4)), ((2, 2), (3, 2), (3, 4)),
                                 ((2, 3), (3, 4)), ((3, 3), (3, 4))],
                         ids=["2-2-2", "2-2-2-knees", "3-2-1-torus", "3-2-2", "3-3-1-plane"])
def test_unsensed_angle_at_180_degrees(uns, value):
    """θ = 180° is where tan(θ/2) is infinite; in z = e^{iθ} it is z = -1 and nothing special."""
    rng = np.random.default_rng(11)
    for _ in range(5):
        th = rng.uniform(-2.5, 2.5, (3, 3))
        for leg, j in uns:
            th[leg - 1, j - 2] = value
        feet, _ = _random_config_feet(rng, th)
        cand = solve(GEOM, classify(sensed_from_angles(th, uns)), feet)
        assert _found(GEOM, cand, th)


@pytest.mark.parametrize("scale", [1e-3, 1e3])
def test_badly_scaled_lengths_give_the_same_angles(scale):
    """Lengths in km or mm: the coefficients scale by up to scale², the solutions must not change."""
    big = kin.StriderGeometry(*(scale * x for x in (GEOM.L0, GEOM.L1, GEOM.L2, GEOM.L3, GEOM.L4)))
    rng = np.random.default_rng(12)
    for uns in (((1, 2), (2, 3), (3, 4)), ((2, 4), (3, 2), (3, 4)), ((3, 4),), ((3, 2), (3, 3))):
        th = rng.uniform(-np.pi, np.pi, (3, 3))
        feet, _ = _random_config_feet(rng, th)
        p = classify(sensed_from_angles(th, uns))
        ref = solve(GEOM, p, feet).angles
        got = solve(big, p, scale * feet).angles
        assert len(ref) == len(got) >= 1
        for a in ref:
            assert min(np.abs(np.angle(np.exp(1j * (a - b)))).max() for b in got) < 1e-8
        assert _found(big, solve(big, p, scale * feet), th)


def test_unusual_geometry_any_leg_angles_and_abductor():
    """Non-zero hip link L1 and abductor Θ1, irregular leg placement, thigh longer than shank."""
    geom = kin.StriderGeometry(L0=0.2, L1=0.05, L2=0.15, L3=0.9, L4=0.7, theta1=0.3, leg_angles=(0.1, 2.0, 4.4))
    rng = np.random.default_rng(13)
    for key, choices in CLASSES.items():
        for n in range(6):
            th = rng.uniform(-np.pi, np.pi, (3, 3))
            feet, _ = _random_config_feet(rng, th, geom)
            uns = choices[n % len(choices)]
            assert _found(geom, solve(geom, classify(sensed_from_angles(th, uns)), feet), th), (key, uns)


def _double_root_system(rng):
    """A 2-2-2 loop system with an exact double root θ*: E_12 is bent by μ u vᵀ with u ⊥ b(θ1*) so that
    θ* stays a root while the Jacobian there becomes singular."""
    th = rng.uniform(-1, 1, (3, 3))
    feet = kin.feet_in_body(GEOM, th)
    _, (G12, G23, G31) = cases.loop_matrices(GEOM, th, (2, 3, 4), feet)
    t_star = np.array([th[0, 0], th[1, 1], th[2, 2]])
    b1, b2 = loci_basis(t_star[0]), loci_basis(t_star[1])
    u = np.cross(b1, rng.normal(size=3))
    v = rng.normal(size=3)
    J = np.zeros((3, 3))
    for i, G in enumerate((G12, G23, G31)):
        j = (i + 1) % 3
        J[i, i] = dbasis1(t_star[i]) @ G @ loci_basis(t_star[j])
        J[i, j] = loci_basis(t_star[i]) @ G @ dbasis1(t_star[j])
    h1 = (u @ dbasis1(t_star[0])) * (v @ b2)
    mu = -1.0 / (h1 * np.linalg.inv(J)[0, 0])
    K = np.outer(u, v)
    return G12, G23, G31, K, mu, t_star


def loci_basis(t):
    return np.array([1.0, math.cos(t), math.sin(t)])


def dbasis1(t):
    return np.array([0.0, -math.sin(t), math.cos(t)])


def test_nearly_double_roots_are_neither_lost_nor_duplicated():
    """At the double root: found (once); just on one side: two real roots ~sqrt(ε) apart, both found and
    distinct; on the other side: the pair is complex and no spurious real root appears there."""
    rng = np.random.default_rng(14)
    for _ in range(5):
        G12, G23, G31, K, mu, t_star = _double_root_system(rng)

        C = np.zeros((3, 3))
        C[0, 0] = 1.0          # a constant added to E_12: unfolds the double root

        def real_near(delta):
            G = G12 + mu * K + delta * C
            out = degree16.solve_loops(G, G23, G31)
            r = out["real_theta"][out["real"]]
            res = np.abs(degree16.loop_residuals(G, G23, G31, r)).max(axis=-1)
            r = r[res < 1e-10]
            return r[np.abs(np.angle(np.exp(1j * (r - t_star)))).max(axis=1) < 1e-2], out

        at, out = real_near(0.0)
        assert len(at) == 1 and np.abs(at[0] - t_star).max() < 1e-5
        assert out["n_roots"] == 16
        counts = {}
        for delta in (1e-7, -1e-7):
            near, out = real_near(delta)
            counts[delta] = len(near)
            assert out["n_roots"] == 16
        assert sorted(counts.values()) == [0, 2]
        side = 1.0 if counts[1e-7] == 2 else -1.0
        for delta in (1e-5, 1e-7, 1e-9):          # the pair closes in like sqrt(delta): still two, distinct
            near, _ = real_near(side * delta)
            assert len(near) == 2
            assert np.abs(near[0] - near[1]).max() > 1e-6


def test_foot_on_an_unsensed_axis_is_reported_as_singular():
    """If the foot lies on the rotator axis J2 (Θ3 = 90°, Θ4 = 0: the straight leg along the pelvis),
    Θ2 is undetermined."""
    t3 = math.pi / 2
    assert np.linalg.norm(loci.circle(GEOM, 1, np.array([0.0, t3, 0.0]), 2)[1]) < 1e-12
    th = np.array([[0.3, t3, 0.0], [0.1, 0.6, -0.8], [-0.2, 0.7, -0.9]])
    feet, _ = _random_config_feet(np.random.default_rng(15), th)
    with pytest.raises(SingularityError, match="leg 1"):
        solve(GEOM, classify(sensed_from_angles(th, ((1, 2), (2, 3), (3, 4)))), feet)
    with pytest.raises(SingularityError, match="leg 1"):
        solve(GEOM, classify(sensed_from_angles(th, ((1, 2), (2, 3)))), feet)


def test_noisy_redundant_sensing_needs_a_tolerance_and_gets_the_least_squares_pose(robot):
    """3-3-2 / 3-2-2 with 1e-4 rad sensor noise has no exact solution: none by default (1e-10 m), the
    least-squares one (minimum of the summed squared distance errors) with ``tol``; it lies within the
    noise of the true pose and passes ``finalize`` with a matching ``residual_tol``."""
    from stridyn.strider import finalize

    rng = np.random.default_rng(21)
    for uns in (((3, 4),), ((2, 3), (3, 4))):
        for _ in range(5):
            pose, feet, th = random_stance(robot, rng)
            p = classify(sensed_from_angles(th + rng.normal(0, 1e-4, th.shape), uns))
            assert solve(GEOM, p, feet).angles == []
            cand = solve(GEOM, p, feet, tol=1e-3)
            sols = finalize(robot, p, feet, cand.angles, residual_tol=1e-3)
            assert any(s.pose.distance(pose) < 2e-3 for s in sols)


def _collinear_331():
    """Angles (3, 3) [rad] putting feet 1 and 2 on the vertical line through leg 3's sphere centre
    (the J2-J3 intersection), by least squares on each leg's foot (independent of the solver)."""
    from scipy.optimize import least_squares
    geom = Strider().geometry
    ang = np.zeros((3, 3))
    ang[2] = [0.1, 0.8, -1.0]
    pts, dirs = kin.joint_axes_in_body(geom, 3, ang[2][None])
    centre = pts[0, 0] + (dirs[0, 0] @ (pts[0, 1] - pts[0, 0])) * dirs[0, 0]
    for leg, depth in ((1, 0.9), (2, 1.6)):
        target = centre - np.array([0.0, 0.0, depth])
        fits = [least_squares(lambda x: kin.foot_in_body(geom, leg, x) - target, s, xtol=1e-15, ftol=1e-15, gtol=1e-15)
                for s in np.random.default_rng(leg).uniform(-2, 2, (40, 3))]
        ang[leg - 1] = min(fits, key=lambda r: r.cost).x
    return ang, centre


@pytest.mark.parametrize("compiled", [True, False])
def test_331_continuum_is_a_singularity_error(compiled):
    """Feet 1, 2 collinear with leg 3's sphere centre: the body turns about their line (a continuum of
    poses), both paths said so by scattering or losing roots; now SingularityError names the locus.
    Moved off the line, the same readings give finite solutions, the true pose among them."""
    robot = Strider()
    ang, centre = _collinear_331()
    f1, f2 = (kin.foot_in_body(robot.geometry, leg, ang[leg - 1]) for leg in (1, 2))
    assert np.linalg.norm(np.cross(f1 - centre, f2 - centre)) < 1e-12      # the construction is collinear
    pose = BodyPose(pin.rpy.rpyToMatrix(0.05, -0.03, 0.2), np.array([0.1, 0.2, 1.5]))
    unsensed = [(3, 2), (3, 3)]
    feet = robot.feet_world(robot.q_from(pose, ang))
    with pytest.raises(SingularityError, match="3-3-1 continuum.*sphere"):
        solve(robot.geometry, classify(sensed_from_angles(ang, unsensed=unsensed)), feet, compiled=compiled)
    with pytest.raises(SingularityError, match="continuum"):
        forward_displacement(robot, sensed_from_angles(ang, unsensed=unsensed), feet)
    off = ang.copy()
    off[1, 0] += 0.05
    feet = robot.feet_world(robot.q_from(pose, off))
    res = forward_displacement(robot, sensed_from_angles(off, unsensed=unsensed), feet)
    assert any(np.allclose(s.pose.rotation, pose.rotation, atol=1e-8) and
               np.allclose(s.pose.translation, pose.translation, atol=1e-8) for s in res.solutions)
