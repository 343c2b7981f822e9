"""Property: inverse kinematics composed with forward kinematics is the identity on every branch."""

import warnings

import numpy as np
from hypothesis import example, given
from hypothesis import strategies as st

from stridyn.wright import kinematics as kin
from stridyn.wright.params import LegParameters

angles = st.floats(-np.pi, np.pi, allow_nan=False)


@given(seed=st.integers(0, 2**32 - 1), q=st.tuples(angles, angles, angles, angles))
@example(seed=535064, q=(0.0, 0.0, 6.103515625e-05, 0.0))  # a branch 1.09e-9 m outside the workspace
@example(seed=1, q=(1.0, 1e-09, 0.0, 0.0))  # foot 1e-9 m off the shoulder axis: q1 still from atan2
def test_ik_of_fk_reaches_the_target_on_every_reachable_branch(seed, q):
    params = LegParameters.random(np.random.default_rng(seed))
    q = np.array(q)
    X, phi = kin.foot_position(params, q), kin.foot_angle(params, q)
    sol = kin.inverse_kinematics_all(params, X, phi)
    assert sol.reached.any()
    for qb, reached in zip(sol.q, sol.reached):
        if reached:
            assert np.linalg.norm(kin.foot_position(params, qb) - X) <= 1e-9
            d = kin.foot_angle(params, qb) - phi
            assert abs(np.remainder(d + np.pi, 2 * np.pi) - np.pi) <= 1e-9
    # FK of IK of FK: the configuration returned by branch=None maps back to the same target
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", kin.SingularityWarning)
        q_ik = kin.inverse_kinematics(params, X, phi)
    assert np.linalg.norm(kin.foot_position(params, q_ik) - X) <= 1e-9


@given(seed=st.integers(0, 2**32 - 1), q=st.tuples(angles, angles, angles, angles))
def test_ik_recovers_the_sampled_configuration_on_one_branch(seed, q):
    params = LegParameters.random(np.random.default_rng(seed))
    q = np.array(q)
    sol = kin.inverse_kinematics_all(params, kin.foot_position(params, q), kin.foot_angle(params, q))
    d = np.abs(np.remainder(sol.q - q + np.pi, 2 * np.pi) - np.pi).max(axis=-1)
    if np.abs(np.sin(q[2])) > 1e-4:  # away from the stretched/folded knee q3 is well conditioned
        assert d.min() <= 1e-7
