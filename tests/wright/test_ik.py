"""Inverse kinematics (eq 43): round trips on every branch, branch order, unreachable and singular
targets, the published form as printed, and the IK errata records."""

import warnings

import numpy as np
import pytest

from stridyn.errors import InputError, SolverError, UnknownOptionError, UnreachableError
from stridyn.wright import kinematics as kin
from stridyn.wright.ik_errata import ik_errata_records
from stridyn.wright.params import LegParameters


def _wrapdiff(a, b):
    return np.abs(np.remainder(a - b + np.pi, 2 * np.pi) - np.pi)


@pytest.mark.parametrize("seed", range(5))
def test_round_trip_on_every_reached_branch(seed):
    rng = np.random.default_rng(seed)
    params = LegParameters.random(rng)
    q = rng.uniform(-np.pi, np.pi, (400, 4))
    X, phi = kin.foot_position(params, q), kin.foot_angle(params, q)
    sol = kin.inverse_kinematics_all(params, X, phi)
    assert sol.q.shape == (400, 4, 4)
    assert sol.reached.any(axis=1).all()
    # every reached branch hits position and angle, recomputed here by FK
    Xb = kin.foot_position(params, sol.q)
    err = np.linalg.norm(Xb - X[:, None], axis=-1)
    assert err[sol.reached].max() <= 1e-9
    assert _wrapdiff(kin.foot_angle(params, sol.q), phi[:, None])[sol.reached].max() <= 1e-9
    # a branch is reached exactly when its knee can span the distance (gap 0)
    np.testing.assert_array_equal(sol.reached, sol.gap == 0)
    # the sampled configuration is one of the branches
    assert _wrapdiff(sol.q, q[:, None]).max(axis=-1).min(axis=-1).max() < 1e-7


def test_branches_are_distinct_solutions():
    params = LegParameters.example()
    q = np.array([0.4, 0.6, -1.4, 0.8])  # foot angle 0 and the foot near the shoulder axis: all 4 reach
    sol = kin.inverse_kinematics_all(params, kin.foot_position(params, q), kin.foot_angle(params, q))
    assert sol.reached.all()
    qs = sol.q
    # reach+ / reach- differ by pi in q1; knee+ / knee- have opposite q3
    assert _wrapdiff(qs[2, 0], qs[0, 0] + np.pi) < 1e-12
    assert qs[0, 2] > 0 > qs[1, 2] and qs[0, 2] == pytest.approx(-qs[1, 2])
    # reach+ puts the foot on the +e12 side: b = L2 s2 + L3 s23 + L4 s234 >= 0
    L = params.L
    b = L[1] * np.sin(qs[:, 1]) + L[2] * np.sin(qs[:, 1] + qs[:, 2]) + L[3] * np.sin(qs[:, 1:].sum(1))
    assert b[0] >= 0 and b[1] >= 0 and b[2] <= 0 and b[3] <= 0


def test_branch_none_returns_first_reaching_branch_and_explicit_branch_is_honoured():
    rng = np.random.default_rng(7)
    params = LegParameters.random(rng)
    q = rng.uniform(-np.pi, np.pi, (300, 4))
    X, phi = kin.foot_position(params, q), kin.foot_angle(params, q)
    sol = kin.inverse_kinematics_all(params, X, phi)
    first = np.argmax(sol.reached, axis=1)
    np.testing.assert_array_equal(kin.inverse_kinematics(params, X, phi), sol.q[np.arange(300), first])
    # scalar path = batched path
    for i in range(0, 300, 37):
        np.testing.assert_array_equal(kin.inverse_kinematics(params, X[i], phi[i]), sol.q[i, first[i]])
    ok = sol.reached[:, 3]
    np.testing.assert_array_equal(kin.inverse_kinematics(params, X[ok], phi[ok], branch=3), sol.q[ok, 3])


def test_unreachable_target_raises_with_the_gap():
    params = LegParameters.example()
    L1, L2, L3, L4 = params.L
    R = L2 + L3 + L4 + 0.05  # along e12 (q1 = 0 side), foot pointing the same way
    # with phi = pi/2: rho1 = 0, rho2 = R - L4 on reach+ (gap 0.05), -R - L4 on reach- (bigger)
    with pytest.raises(UnreachableError, match="0.05 m") as info:
        kin.inverse_kinematics(params, [0.0, R, L1], np.pi / 2)
    assert np.min(info.value.value) == pytest.approx(0.05, abs=1e-12)


def test_too_close_target_raises_with_the_gap():
    params = LegParameters(L=[0.08, 0.4, 0.25, 0.12], xc=[0.04, 0.2, 0.1, 0.06], m=[1, 1, 1, 1],
                           inertia=np.full((4, 3), 0.01))
    L1, L2, L3, L4 = params.L
    # foot axis back along -e11, foot point at L1 + L4 beyond the shoulder: links 2-3 would have to
    # reach a point 0.04 m from joint 2 on every branch, inside the inner radius L2 - L3 = 0.15 m
    with pytest.raises(UnreachableError) as info:
        kin.inverse_kinematics(params, [0.0, 0.04, L1 - L4], np.pi)
    assert np.min(info.value.value) == pytest.approx((L2 - L3) - 0.04, abs=1e-12)
    assert f"{(L2 - L3) - 0.04:.6g} m" in str(info.value)


def test_explicit_branch_that_cannot_reach_raises():
    params = LegParameters.example()
    L1, L2, L3, L4 = params.L
    target = [0.0, L2 + L3 + L4 - 0.01, L1]  # reach+ reachable, reach- (q1 + pi) is not
    q = kin.inverse_kinematics(params, target, np.pi / 2, branch=0)
    np.testing.assert_allclose(kin.foot_position(params, q), target, atol=1e-12)
    with pytest.raises(UnreachableError, match="branch 2"):
        kin.inverse_kinematics(params, target, np.pi / 2, branch=2)


def test_stretched_leg_is_flagged_not_garbage():
    params = LegParameters.example()
    q = np.array([0.3, 0.4, 0.0, -0.2])  # knee fully stretched
    X, phi = kin.foot_position(params, q), kin.foot_angle(params, q)
    with pytest.warns(kin.SingularityWarning):
        qs = kin.inverse_kinematics(params, X, phi)
    assert np.all(np.isfinite(qs))
    np.testing.assert_allclose(kin.foot_position(params, qs), X, atol=1e-9)
    sol = kin.inverse_kinematics_all(params, X, phi)
    assert sol.singular.any() and sol.reached.any()
    # 1e-7 m beyond the stretched knee (along e21 = e31, same foot angle): unreachable by that much
    e21 = kin.foot_orientation(params, [q[0], q[1], 0.0, 0.0])[:, 0]
    with pytest.raises(UnreachableError) as info:
        kin.inverse_kinematics(params, X + 1e-7 * e21, phi)
    assert np.min(info.value.value) == pytest.approx(1e-7, rel=1e-6)


def test_target_on_shoulder_axis_is_flagged():
    params = LegParameters.example()
    L1, L2, L3, L4 = params.L
    X = [0.0, 0.0, L1 + 0.5]
    with pytest.warns(kin.SingularityWarning):
        q = kin.inverse_kinematics(params, X, 0.3)
    np.testing.assert_allclose(kin.foot_position(params, q), X, atol=1e-12)
    assert q[0] == 0.0


def test_no_warning_for_regular_targets():
    params = LegParameters.example()
    q = np.array([0.4, 0.7, 1.1, -0.5])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        kin.inverse_kinematics(params, kin.foot_position(params, q), kin.foot_angle(params, q))


def _published_lines(params, X, phi):
    """Eq 43 as printed, evaluated line by line here (principal arctan values)."""
    L1, L2, L3, L4 = params.L
    q1 = np.arctan(-(X[0] / X[1]))
    rho1 = X[2] - L1 - L4 * np.cos(phi)
    rho2 = np.cos(q1) * X[0] - np.sin(q1) * X[1] - L4 * np.sin(phi)
    q3 = np.arccos((rho1**2 + rho2**2 - L2**2 - L3**2) / (2 * L2 * L3))
    q2 = np.arctan(((L3 * np.cos(q3) + L2) * rho2 - L3 * np.sin(q3) * rho1)
                   / ((L3 * np.cos(q3) + L2) * rho1 + L3 * np.sin(q3) * rho2))
    return np.array([q1, q2, q3, phi - q2 - q3])


def test_published_form_is_eq43_verbatim():
    params = LegParameters.example()
    q = np.array([-0.2, 0.5, 0.9, -0.3])
    X, phi = kin.foot_position(params, q), kin.foot_angle(params, q)
    expected = _published_lines(params, X, phi)
    sol = kin.inverse_kinematics_all(params, X, phi, form="published")
    assert len(sol.branches) == 8
    np.testing.assert_allclose(sol.q[0], np.remainder(expected + np.pi, 2 * np.pi) - np.pi, atol=1e-12)


def test_published_form_misses_generic_targets_but_not_at_q1_minus_pi_over_4():
    params = LegParameters.example()
    q = np.array([0.4, 0.7, 1.1, -0.5])
    X, phi = kin.foot_position(params, q), kin.foot_angle(params, q)
    with pytest.raises(SolverError, match="published eq 43 does not reach"):
        kin.inverse_kinematics(params, X, phi, form="published")
    miss = kin.inverse_kinematics_all(params, X, phi, form="published").position_error.min()
    assert miss > 1e-3
    # printed rho2 = -sin(2 q1) b - L4 s234 equals the true b - L4 s234 when sin(2 q1) = -1
    q = np.array([-np.pi / 4, 0.7, 1.1, -0.5])
    X, phi = kin.foot_position(params, q), kin.foot_angle(params, q)
    qp = kin.inverse_kinematics(params, X, phi, form="published")
    np.testing.assert_allclose(kin.foot_position(params, qp), X, atol=1e-9)


def test_ik_errata_records_are_computed_verdicts():
    recs = {r.entry: r for r in ik_errata_records(n_samples=60, seed=3)}
    assert set(recs) == {"ik:eq42", "ik:tan(q1)", "ik:cos(q1+q2+q3)", "ik:rho1", "ik:rho2", "ik:cos(q3)",
                         "ik:tan(q2)", "ik:round-trip"}
    for ok in ("ik:eq42", "ik:tan(q1)", "ik:rho1", "ik:cos(q3)", "ik:tan(q2)"):
        assert recs[ok].status == "ok" and recs[ok].max_abs_error < 1e-9, ok
    for bad in ("ik:cos(q1+q2+q3)", "ik:rho2", "ik:round-trip"):
        assert recs[bad].status == "wrong" and recs[bad].max_abs_error > 1e-2, bad
        assert recs[bad].corrected != recs[bad].published
    assert recs["ik:rho2"].evidence["corrected_max_abs_error"] < 1e-12
    assert recs["ik:cos(q1+q2+q3)"].evidence["corrected_max_abs_error"] < 1e-12
    assert recs["ik:round-trip"].evidence["corrected_max_abs_error"] < 1e-9
    assert recs["ik:round-trip"].evidence["recovered_fraction"] < 0.1


@pytest.mark.parametrize("kwargs, error, fragment", [
    ({"form": "paper"}, UnknownOptionError, "paper"),
    ({"branch": 4}, UnknownOptionError, "4"),
    ({"branch": 1.5}, UnknownOptionError, "1.5"),
    ({"branch": True}, UnknownOptionError, "True"),
])
def test_bad_options(kwargs, error, fragment):
    with pytest.raises(error, match=fragment):
        kin.inverse_kinematics(LegParameters.example(), [0.1, 0.2, 0.5], 0.0, **kwargs)


@pytest.mark.parametrize("X, phi", [([0.1, np.nan, 0.5], 0.0), ([0.1, 0.5], 0.0), ([0.1, 0.2, 0.5], np.inf),
                                    (np.zeros((3, 3)), np.zeros(2))])
def test_bad_targets(X, phi):
    with pytest.raises(InputError):
        kin.inverse_kinematics(LegParameters.example(), X, phi)


def test_published_form_reports_a_truly_unreachable_target_as_unreachable():
    params = LegParameters.example()
    gap = np.hypot(2.0, params.L[0] + params.L[3]) - params.L[1] - params.L[2]  # foot angle 0, |X_d2| = 2 m
    with pytest.raises(UnreachableError, match=f"{gap:.6g} m"):
        kin.inverse_kinematics(params, [0.0, 2.0, 0.0], 0.0, form="published")


def test_eq43_lines_symbolically():
    """With X_d from eq 42 (sympy), lines 1 and 3 of eq 43 are identities, the corrected line 4 is an
    identity, and the printed line 4 is off by exactly -(1 + sin 2 q1) b."""
    import sympy as sp

    q1, q2, q3, q4, L1, L2, L3, L4 = sp.symbols("q1 q2 q3 q4 L1 L2 L3 L4", real=True)
    c, s = sp.cos, sp.sin
    A10 = sp.Matrix([[0, 0, 1], [-s(q1), c(q1), 0], [-c(q1), -s(q1), 0]])  # eq 13

    def A(qi):  # eq 15
        return sp.Matrix([[c(qi), s(qi), 0], [-s(qi), c(qi), 0], [0, 0, 1]])

    e = sp.Matrix([1, 0, 0])
    X1, X2, X3 = A10.T * (L1 * e + A(q2).T * L2 * e + A(q2).T * A(q3).T * L3 * e
                          + A(q2).T * A(q3).T * A(q4).T * L4 * e)  # eq 42

    def zero(expr):
        expr = sp.expand(sp.expand_trig(expr)).subs(c(q1) ** 2, 1 - s(q1) ** 2)
        return sp.expand(expr) == 0

    s234, c234 = s(q2 + q3 + q4), c(q2 + q3 + q4)
    rho1_true, rho2_true = L2 * c(q2) + L3 * c(q2 + q3), L2 * s(q2) + L3 * s(q2 + q3)
    b = rho2_true + L4 * s234
    assert zero(s(q1) * X2 + c(q1) * X1)  # line 1, tan(q1) = -X_d1 / X_d2, times cos(q1) X_d2
    assert zero(X3 - L1 - L4 * c234 - rho1_true)  # line 3
    assert zero(c(q1) * X2 - s(q1) * X1 - L4 * s234 - rho2_true)  # line 4 corrected
    printed = c(q1) * X1 - s(q1) * X2 - L4 * s234  # line 4 as printed
    assert zero(printed - rho2_true + (1 + s(2 * q1)) * b)
    assert not zero(printed - rho2_true)


def test_q_ref_picks_the_branch_closest_to_the_reference():
    rng = np.random.default_rng(21)
    params = LegParameters.random(rng)
    q = rng.uniform(-np.pi, np.pi, (300, 4))
    X, phi = kin.foot_position(params, q), kin.foot_angle(params, q)
    q_ik = kin.inverse_kinematics(params, X, phi, q_ref=q + rng.normal(0, 1e-3, q.shape))
    well = np.abs(np.sin(q[:, 2])) > 1e-2  # away from the knee singularity the branches are far apart
    assert _wrapdiff(q_ik, q)[well].max() < 1e-7
    # and it differs from the default order where the sampled q is not the first reaching branch
    default = kin.inverse_kinematics(params, X, phi)
    assert (_wrapdiff(default, q).max(axis=1) > 1e-3).any()
    with pytest.raises(InputError, match="q_ref"):
        kin.inverse_kinematics(params, X, phi, q_ref=np.zeros((2, 4)))


def test_planted_typo_in_an_ok_line_is_flagged(monkeypatch):
    """The errata evaluate the same line functions the solvers use: a typo (sign of L1 in line 3)
    turns ik:rho1 wrong, and the corrected round trip with it."""
    def rho1_typo(L, X3, phi):
        return X3 + L[0] - L[3] * np.cos(phi)

    monkeypatch.setattr(kin, "rho1_line", rho1_typo)
    recs = {r.entry: r for r in ik_errata_records(n_samples=30, seed=4)}
    assert recs["ik:rho1"].status == "wrong" and recs["ik:rho1"].max_abs_error > 1e-2
    assert recs["ik:round-trip"].evidence["corrected_max_abs_error"] > 1e-3
    assert recs["ik:cos(q3)"].status == "ok"  # evaluated on true rho, unaffected


def test_per_target_results_keep_the_reachable_targets_of_a_batch():
    """strict=False: one unreachable target no longer costs the batch; the reached ones equal the
    strict call on them and land on their targets in Pinocchio's forward kinematics."""
    from stridyn.wright import IKResult, inverse_kinematics
    from stridyn.wright.ik_errata import pinocchio_foot

    p = LegParameters.example()
    rng = np.random.default_rng(21)
    q_true = rng.uniform(-1.0, 1.0, (12, 4))
    X, phi = kin.foot_position(p, q_true), kin.foot_angle(p, q_true)
    far = np.array([2, 7, 11])
    X[far] *= 3 * p.L.sum() / np.linalg.norm(X[far], axis=1, keepdims=True)  # 3 leg lengths away
    with pytest.raises(UnreachableError, match=r"target \(2,\)"):
        inverse_kinematics(p, X, phi)
    res = inverse_kinematics(p, X, phi, strict=False)
    assert isinstance(res, IKResult)
    expected = np.ones(12, dtype=bool)
    expected[far] = False
    np.testing.assert_array_equal(res.reached, expected)
    assert np.all(np.isnan(res.q[far])) and np.all(res.branch[far] == -1)
    np.testing.assert_allclose(res.gap[far], np.linalg.norm(X[far] - [0, 0, p.L[0]], axis=1) - p.L[1:].sum(),
                               rtol=0.1)  # beyond reach by about the distance minus the leg
    assert np.all(res.gap[expected] == 0)
    np.testing.assert_array_equal(res.q[expected], inverse_kinematics(p, X[expected], phi[expected]))
    X_pin, _ = pinocchio_foot(p, res.q[expected])
    np.testing.assert_allclose(X_pin, X[expected], atol=1e-9)
