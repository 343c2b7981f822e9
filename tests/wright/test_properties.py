"""Property tests: for any valid leg, state and body motion the corrected eq 18 equals Pinocchio."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from stridyn.wright import BaseMotion, LegParameters, eom, reference_eom

finite = dict(allow_nan=False, allow_infinity=False)
angle = st.floats(-np.pi, np.pi, **finite)  # within the ±2π radian bound after the tests' own steps
rate = st.floats(-6.0, 6.0, **finite)
vec = st.lists(st.floats(-5.0, 5.0, **finite), min_size=3, max_size=3)


@st.composite
def legs(draw):
    L = np.array(draw(st.lists(st.floats(0.02, 1.0, **finite), min_size=4, max_size=4)))
    frac = np.array(draw(st.lists(st.floats(0.0, 1.2, **finite), min_size=4, max_size=4)))
    m = np.array(draw(st.lists(st.floats(0.05, 5.0, **finite), min_size=4, max_size=4)))
    # principal moments from a random box (always physically valid)
    dims = np.array(draw(st.lists(st.floats(0.005, 0.1, **finite), min_size=8, max_size=8))).reshape(4, 2)
    inertia = np.array([[mi * (w * w + h * h), mi * (li * li + h * h), mi * (li * li + w * w)]
                        for mi, li, (w, h) in zip(m, L, dims)]) / 12
    return LegParameters(L=L, xc=L * frac, m=m, inertia=inertia, k=draw(st.floats(0.0, 100.0, **finite)),
                         X0=np.array(draw(vec)) / 10, g=draw(st.floats(0.0, 20.0, **finite)))


@st.composite
def bases(draw):
    if draw(st.booleans()):
        return None
    return BaseMotion(euler=draw(st.lists(angle, min_size=3, max_size=3)), omega=draw(vec), alpha=draw(vec),
                      accel=draw(vec))


@given(legs(), st.lists(angle, min_size=4, max_size=4), st.lists(rate, min_size=4, max_size=4), bases())
def test_corrected_equals_pinocchio(params, q, qd, base):
    ours, ref = eom(params, q, qd, base), reference_eom(params, q, qd, base)
    for f in ("H", "B", "coriolis", "G", "gravity_direction", "gravity", "A", "d", "spring"):
        a, b = getattr(ours, f), getattr(ref, f)
        assert np.abs(a - b).max() <= 1e-9 * max(1.0, np.abs(b).max()), f


@given(legs(), st.lists(angle, min_size=4, max_size=4), st.lists(rate, min_size=4, max_size=4))
def test_mass_matrix_positive_definite_and_power_balance(params, q, qd):
    """H is SPD; the Coriolis torque does no work against qd beyond dH/dt: qd.(coriolis) = qd.Hdot.qd / 2."""
    e = eom(params, q, qd)
    assert np.linalg.eigvalsh(e.H).min() > 0
    h = 1e-6
    Hdot = (eom(params, np.add(q, h * np.asarray(qd)), qd).H - eom(params, np.subtract(q, h * np.asarray(qd)), qd).H) / (2 * h)
    qd = np.asarray(qd)
    lhs, rhs = qd @ e.coriolis, 0.5 * qd @ Hdot @ qd
    assert abs(lhs - rhs) <= 1e-5 * max(1.0, abs(rhs), float(np.abs(e.H).max() * qd @ qd))
