"""Corrected closed-form eq 18 (eqs 19-39) against the Pinocchio reference, field by field."""

import numpy as np
import pinocchio as pin
import pytest

from stridyn.wright import BaseMotion, LegParameters, eom, reference_eom
from stridyn.wright.equations import PRODUCTS_CORRECTED, PRODUCTS_PUBLISHED
from stridyn.wright.model import base_state, wright_model

FIELDS = ("H", "B", "products", "coriolis", "G", "gravity_direction", "gravity", "A", "d", "spring")


def _assert_close(a, b, what):
    for f in FIELDS:
        x, y = getattr(a, f), getattr(b, f)
        assert x.shape == y.shape, (what, f)
        scale = max(1.0, float(np.abs(y).max()))
        assert np.abs(x - y).max() <= 1e-9 * scale, (what, f, float(np.abs(x - y).max()))


@pytest.mark.parametrize("moving", [False, True], ids=["body-at-rest", "body-moving"])
def test_corrected_equals_pinocchio(moving):
    """500 (parameter set, configuration) pairs per case: 125 random legs x 4 random states."""
    rng = np.random.default_rng(3 + moving)
    for _ in range(125):
        params = LegParameters.random(rng)
        q, qd = rng.uniform(-np.pi, np.pi, (4, 4)), rng.uniform(-4, 4, (4, 4))
        base = BaseMotion.random(rng) if moving else None
        _assert_close(eom(params, q, qd, base), reference_eom(params, q, qd, base), "corrected vs pinocchio")


def test_tilted_body_at_rest_changes_only_gravity():
    rng = np.random.default_rng(5)
    params = LegParameters.random(rng)
    q, qd = rng.uniform(-3, 3, (6, 4)), rng.uniform(-2, 2, (6, 4))
    base = BaseMotion(euler=(0.3, -0.4, 0.7))
    tilted, level = eom(params, q, qd, base), eom(params, q, qd)
    _assert_close(tilted, reference_eom(params, q, qd, base), "tilted")
    assert np.allclose(tilted.H, level.H) and np.allclose(tilted.coriolis, level.coriolis)
    assert np.abs(tilted.d).max() == 0.0
    assert not np.allclose(tilted.gravity, level.gravity)


def test_batch_axes_match_single_calls():
    rng = np.random.default_rng(7)
    params, base = LegParameters.random(rng), BaseMotion.random(rng)
    q, qd = rng.uniform(-3, 3, (2, 3, 4)), rng.uniform(-3, 3, (2, 3, 4))
    batch = eom(params, q, qd, base)
    assert batch.H.shape == (2, 3, 4, 4) and batch.B.shape == (2, 3, 4, 10) and batch.A.shape == (2, 3, 4, 3)
    for i in range(2):
        for j in range(3):
            one = eom(params, q[i, j], qd[i, j], base)
            assert one.H.shape == (4, 4) and one.d.shape == (4,)
            for f in FIELDS:
                assert np.allclose(getattr(batch, f)[i, j], getattr(one, f), rtol=0, atol=1e-13), f


def test_published_form_layout_is_the_papers():
    """Eq 18 printed: B is 4 x 7 over the paper's 7 products; H has the printed zero pattern (eq 21)."""
    rng = np.random.default_rng(8)
    params = LegParameters.random(rng)
    q, qd = rng.uniform(-3, 3, 4), rng.uniform(-3, 3, 4)
    pub = eom(params, q, qd, form="published")
    assert pub.B.shape == (4, 7) and pub.product_pairs == PRODUCTS_PUBLISHED
    assert pub.products.tolist() == [qd[j - 1] * qd[k - 1] for j, k in PRODUCTS_PUBLISHED]
    assert np.all(pub.H[0, 1:] == 0) and np.allclose(pub.H, pub.H.T)
    cor = eom(params, q, qd)
    assert cor.product_pairs == PRODUCTS_CORRECTED and cor.B.shape == (4, 10)
    # entries the errata call right agree between both forms (the corrected form is the generator's
    # compiled code, proven symbolically equal to these entries in tests/wright/test_generated.py)
    assert np.allclose([pub.H[2, 3], pub.A[1, 0], pub.G[1, 2]], [cor.H[2, 3], cor.A[1, 0], cor.G[1, 2]],
                       rtol=1e-13, atol=0)


def test_residual_vanishes_on_pinocchio_dynamics():
    """qdd, body acceleration and a foot force through RNEA (with an external force): the motor
    torques it returns satisfy eq 18 with the corrected matrices."""
    rng = np.random.default_rng(11)
    for _ in range(20):
        params = LegParameters.random(rng)
        wm = wright_model(params)
        model, data = wm.model, wm.model.createData()
        base = BaseMotion.random(rng)
        q, qd, qdd = rng.uniform(-3, 3, 4), rng.uniform(-3, 3, 4), rng.uniform(-5, 5, 4)
        F_G = rng.normal(0, 20, 3)  # foot-frame components
        q_base, v_base, a_base = base_state(wm, base)
        foot = model.frames[wm.foot]
        fext = [pin.Force.Zero() for _ in range(model.njoints)]
        fext[foot.parentJoint] = foot.placement.act(pin.Force(F_G, np.zeros(3)))
        tau = pin.rnea(model, data, np.r_[q_base, q], np.r_[v_base, qd], np.r_[a_base, qdd], fext)[6:]
        tau[3] += params.k * q[3]  # what joint 4 needs beyond the foot spring
        res = eom(params, q, qd, base).residual(qdd, tau, F_G)
        assert np.abs(res).max() <= 1e-9 * max(1.0, np.abs(tau).max())
        # and the published equations do not (they are wrong)
        assert np.abs(eom(params, q, qd, base, form="published").residual(qdd, tau, F_G)).max() > 1e-6


def test_residual_broadcasts_over_a_batch():
    rng = np.random.default_rng(12)
    params = LegParameters.random(rng)
    q, qd = rng.uniform(-3, 3, (5, 4)), rng.uniform(-3, 3, (5, 4))
    eq = eom(params, q, qd)
    qdd, tau, F = rng.normal(size=(5, 4)), rng.normal(size=3), rng.normal(size=3)
    res = eq.residual(qdd, tau, F)
    assert res.shape == (5, 4)
    assert np.allclose(res[2], eom(params, q[2], qd[2]).residual(qdd[2], tau, F))


def test_entries_override_evaluates_a_variant():
    """eom(entries=...) swaps single expressions: the printed h22 inside the corrected form."""
    rng = np.random.default_rng(13)
    params = LegParameters.random(rng)
    q, qd = rng.uniform(-3, 3, (3, 4)), rng.uniform(-3, 3, (3, 4))
    from stridyn.wright.equations import ENTRY

    variant = eom(params, q, qd, entries={"H[2,2]": ENTRY["H[2,2]"].published})
    pub, cor = eom(params, q, qd, form="published"), eom(params, q, qd)
    assert np.array_equal(variant.H[:, 1, 1], pub.H[:, 1, 1]) and not np.allclose(variant.H[:, 1, 1], cor.H[:, 1, 1])
    assert np.array_equal(variant.H[:, 2:, 2:], cor.H[:, 2:, 2:])


@pytest.mark.parametrize("text", ["().__class__.__base__.__subclasses__()", "__import__('os').getcwd()",
                                  "C2.real", "L2 + nosuchname"])
def test_entries_override_is_read_as_arithmetic_never_run(text):
    """A caller's entry is parsed by the whitelist parser: Python beyond arithmetic over the paper's
    names is an InputError naming the entry, before anything is evaluated."""
    from stridyn.errors import InputError

    rng = np.random.default_rng(14)
    q, qd = rng.uniform(-3, 3, (2, 4)), rng.uniform(-3, 3, (2, 4))
    for form in ("corrected", "published"):
        with pytest.raises(InputError, match=r"H\[2,2\]"):
            eom(LegParameters.example(), q, qd, form=form, entries={"H[2,2]": text})
