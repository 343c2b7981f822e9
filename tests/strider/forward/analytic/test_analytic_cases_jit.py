"""The compiled per-pose solvers (analytic/cases_jit.py) against the numpy reference (cases.py, trig.py,
loci.py, kinematics.py): the same leg frames, loci, bilinear-pair roots, polish and candidate sets for
every sensing class and choice of unsensed joints, and the same errors at degenerate loci."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from stridyn.errors import SingularityError
from stridyn.strider import Strider
from stridyn.strider.model import kinematics as kin
from stridyn.strider.forward.analytic import cases, cases_jit, loci, trig
from stridyn.strider.inverse import wrap_angle as wrap
from stridyn.strider.forward.sensing import classify, sensed_from_angles
from strider.strider_poses import random_stance

GEOM = kin.StriderGeometry()
ODD = kin.StriderGeometry(L0=0.2, L1=0.05, L2=0.15, L3=0.9, L4=0.7, theta1=0.3, leg_angles=(0.1, 2.0, 4.4))
JOINTS9 = [(leg, j) for leg in (1, 2, 3) for j in (2, 3, 4)]


def _per_pose_sets():
    """Every unsensed set of the per-pose cases 3-3-2, 3-3-1, 3-2-2, 3-2-1 (99 of them)."""
    out = []
    for k in (1, 2, 3):
        for uns in itertools.combinations(JOINTS9, k):
            try:
                case = classify(sensed_from_angles(np.zeros((3, 3)), uns)).case
            except Exception:
                continue
            if case != "2-2-2":
                out.append(uns)
    return out


SETS = _per_pose_sets()


@pytest.fixture(scope="module")
def robot():
    return Strider()


def _sorted(angle_sets) -> np.ndarray:
    """Candidates as rows of 9 angles in lexicographic order (the order of two roots of one polynomial
    follows rounding at the last bit, which LAPACK builds need not share)."""
    rows = np.array([np.asarray(a).ravel() for a in angle_sets]).reshape(-1, 9)
    return rows[np.lexsort(np.round(rows, 7).T[::-1])]


def _same_candidates(geom, pattern, feet, tol=cases.CANDIDATE_TOL):
    got = _sorted(cases.solve(geom, pattern, feet, tol=tol).angles)
    ref = _sorted(cases.solve(geom, pattern, feet, tol=tol, compiled=False).angles)
    assert got.shape == ref.shape, (pattern.unsensed, got, ref)
    np.testing.assert_allclose(np.angle(np.exp(1j * (got - ref))), 0.0, atol=1e-9)
    return got.shape[0]


def test_leg_frames_and_feet_equal_the_dh_chain():
    rng = np.random.default_rng(1400)
    for geom in (GEOM, ODD):
        H, dh = kin.chain_constants(geom)
        for leg in (1, 2, 3):
            for th in rng.uniform(-4, 4, (20, 3)):
                F = np.empty((4, 3, 4))
                cases_jit.leg_frames(H[leg - 1], dh, th, F)
                np.testing.assert_allclose(F, kin.leg_frames(geom, leg, th)[:, :3, :], atol=1e-14)
                np.testing.assert_allclose(cases_jit.foot(H[leg - 1], dh, th), kin.foot_in_body(geom, leg, th),
                                           atol=1e-14)


def test_circle_and_surface_coefficients_equal_the_loci():
    rng = np.random.default_rng(1401)
    H, dh = kin.chain_constants(ODD)
    for _ in range(20):
        th, X, d = rng.uniform(-3, 3, 3), rng.normal(size=3), rng.uniform(0.5, 2)
        for leg, joint in itertools.product((1, 2, 3), (2, 3, 4)):
            c = cases_jit.circle(H[leg - 1], dh, th, joint - 2)
            np.testing.assert_allclose(c, np.stack(loci.circle(ODD, leg, th, joint)), atol=1e-14)
            np.testing.assert_allclose(cases_jit.point_circle(X, c, d),
                                       loci.point_circle(X, *loci.circle(ODD, leg, th, joint), d) / (2 * d),
                                       atol=1e-13)
        for a, b in ((2, 3), (2, 4), (3, 4)):
            s = cases_jit.surface_samples(H[0], dh, th, a - 2, b - 2)
            np.testing.assert_allclose(s, loci.surface_samples(ODD, 1, th, (a, b)), atol=1e-14)
            np.testing.assert_allclose(cases_jit.point_surface(X, s, d), loci.point_surface(X, s, d) / (2 * d),
                                       atol=1e-13)


def test_bilinear_pair_solutions_equal_the_reference():
    """Random bilinear systems (up to eight real solutions) and loci-shaped ones: the same real roots."""
    rng = np.random.default_rng(1402)
    total = 0
    for _ in range(200):
        G1, G2 = rng.normal(size=(3, 3)), rng.normal(size=(3, 3))
        ref = wrap(trig.solve_bilinear_pair(G1, G2)[0])
        got, status, _ = cases_jit.solve_bilinear_pair(G1, G2, 1e-4)
        got = wrap(got)
        assert status == cases_jit.OK
        ref, got = ref[np.lexsort(ref.T[::-1])], got[np.lexsort(got.T[::-1])]
        assert got.shape == ref.shape
        np.testing.assert_allclose(got, ref, atol=1e-9)
        total += ref.shape[0]
    assert total > 200                     # real solutions were compared, not just empty sets


def test_equations_with_a_common_factor_are_singular_in_both():
    """cos(θa + θb) - 1 and sin(θa + θb) (+ a multiple of the first) share the factor sin((θa + θb) / 2):
    a curve of common solutions, where the resultant vanishes identically."""
    G1 = np.diag([-1.0, 1.0, -1.0])
    G2 = 0.7 * G1
    G2[2, 1] += 1.0
    G2[1, 2] += 1.0
    with pytest.raises(SingularityError, match="infinitely many") as ref:
        trig.solve_bilinear_pair(G1, G2)
    _, status, value = cases_jit.solve_bilinear_pair(G1, G2, 1e-4)
    assert status == cases_jit.SINGULAR_PAIR
    assert value == pytest.approx(ref.value.value, abs=1e-14)


def test_polish_equals_the_reference(robot):
    """Candidates perturbed by 1e-5 rad on their unsensed joints: the same polished angles and misses."""
    rng = np.random.default_rng(1404)
    H, dh = kin.chain_constants(GEOM)
    for uns in (((3, 4),), ((3, 2), (3, 3)), ((2, 2), (3, 3)), ((2, 3), (3, 2), (3, 4))):
        _, feet, th = random_stance(robot, rng)
        d = np.linalg.norm(feet[:, None] - feet[None], axis=-1)
        cands = np.repeat(th[None], 3, axis=0)
        for leg, j in uns:
            cands[:, leg - 1, j - 2] += rng.normal(0, 1e-5, 3)
        ref, ref_miss = cases.polish(GEOM, cands, list(uns), d)
        unk = np.array([(leg - 1, j - 2) for leg, j in uns], dtype=np.int64)
        got, miss = cases_jit.polish(H, dh, cands, unk, d, 4)
        np.testing.assert_allclose(got, ref, atol=1e-12)
        assert np.all(miss <= 1e-13) and np.all(ref_miss <= 1e-13)


@pytest.mark.parametrize("geom", [GEOM, ODD], ids=["paper", "odd"])
def test_compiled_solve_equals_the_reference_for_every_unsensed_set(robot, geom):
    """Every per-pose unsensed set, on feasible stances (the true pose among the candidates) and on
    random angles with any foothold triangle (mostly fewer or no solutions)."""
    rng = np.random.default_rng(1405)
    found = 0
    for n, uns in enumerate(SETS):
        if geom is GEOM:
            _, feet, th = random_stance(robot, rng)
        else:
            th = rng.uniform(-math.pi, math.pi, (3, 3))
            feet = kin.feet_in_body(geom, th)
        found += _same_candidates(geom, classify(sensed_from_angles(th, uns)), feet)
        th = rng.uniform(-math.pi, math.pi, (3, 3))
        feet = kin.feet_in_body(geom, th) + rng.normal(0, 0.05, (3, 3))
        _same_candidates(geom, classify(sensed_from_angles(th, uns)), feet)
    assert found >= len(SETS)


def test_noisy_redundant_data_with_a_tolerance_gives_the_same_least_squares_candidates(robot):
    rng = np.random.default_rng(1406)
    for uns in (((3, 4),), ((2, 3), (3, 4)), ((3, 2), (3, 4))):
        _, feet, th = random_stance(robot, rng)
        p = classify(sensed_from_angles(th + rng.normal(0, 1e-4, th.shape), uns))
        _same_candidates(GEOM, p, feet, tol=1e-3)


def test_degenerate_circle_raises_the_reference_error():
    """Foot on the rotator axis (Θ3 = 90°, Θ4 = 0) with Θ2 unsensed, directly (3-3-2) and in the first
    loop (3-2-2): the compiled path raises what the reference raises, value included."""
    th = np.array([[0.3, math.pi / 2, 0.0], [0.1, 0.6, -0.8], [-0.2, 0.7, -0.9]])
    feet = kin.feet_in_body(GEOM, th)
    for uns in (((1, 2),), ((1, 2), (2, 3)), ((1, 2), (3, 3), (3, 4))):
        p = classify(sensed_from_angles(th, uns))
        with pytest.raises(SingularityError) as ref:
            cases.solve(GEOM, p, feet, compiled=False)
        with pytest.raises(SingularityError) as got:
            cases.solve(GEOM, p, feet)
        assert str(got.value).split("(")[0] == str(ref.value).split("(")[0]
        assert "leg 1" in str(got.value) and "J2" in str(got.value)
        assert got.value.value == pytest.approx(ref.value.value, abs=1e-15)


def test_gauss_newton_step_equals_the_pseudo_inverse():
    """The polish's QR least-squares step is pinv(J) @ r, for 1-3 unknowns, badly scaled columns and a
    rank-deficient J (where it hands over to the pseudo-inverse)."""
    rng = np.random.default_rng(1407)
    for _ in range(300):
        nu = int(rng.integers(1, 4))
        J = rng.normal(size=(3, nu)) * 10.0 ** rng.uniform(-3, 3, nu)
        r = rng.normal(size=3)
        ref = np.linalg.pinv(J) @ r
        np.testing.assert_allclose(cases_jit._least_squares(J, r), ref, rtol=1e-8, atol=1e-10 * np.abs(ref).max())
    J = np.array([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 1.0, 1.0]])       # rank 2
    np.testing.assert_allclose(cases_jit._least_squares(J, np.ones(3)), np.linalg.pinv(J) @ np.ones(3), atol=1e-12)


def test_any_feet_layout_and_tolerance_type_reuse_the_compiled_kernel():
    """Fortran-ordered or list footholds and integer / float32 tolerances give the same candidates
    without compiling another specialisation of the kernel (seconds, in the caller's process)."""
    th = np.array([[0.1, 0.6, -0.9], [0.2, 0.7, -1.0], [-0.1, 0.5, -0.8]])
    feet = kin.feet_in_body(GEOM, th)
    p = classify(sensed_from_angles(th, ((2, 3), (3, 2), (3, 4))))
    ref = _sorted(cases.solve(GEOM, p, feet, tol=1e-6).angles)
    n = len(cases_jit.solve_case.signatures)
    for f, tol in ((np.asfortranarray(feet), 1), (feet.tolist(), np.float32(1e-6)), (feet[::1, ::1], 1e-6)):
        got = _sorted(cases.solve(GEOM, p, f, tol=tol).angles)
        assert got.shape == ref.shape and got.shape[0] >= 1
        np.testing.assert_allclose(got, ref, atol=1e-12)
    assert len(cases_jit.solve_case.signatures) == n
