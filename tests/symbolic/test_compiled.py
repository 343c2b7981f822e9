"""The compiled equations equal Pinocchio (leg block of CRBA, leg part of RNEA with the body's motion
imposed through the free flyer, frame Jacobian) to 1e-9 relative, body moving and tilted, for four legs;
the scalar path, the batch path, the numpy reference path and reused outputs agree."""

import numpy as np
import pytest

from stridyn.symbolic import BaseState, load_chain
from stridyn.symbolic.reference import reference, relative_errors

from .conftest import SKEW_LEG, derivation, states

QUANTITIES = ("H", "coriolis", "gravity", "A", "d", "B", "G")


@pytest.mark.parametrize("backend", ["c", "numba", "numpy"])
def test_compiled_equals_pinocchio_body_moving_and_tilted(leg, backend):
    q, qd, base = states(leg, 12, seed=1)
    got = leg.compile(backend)(q, qd, base, with_B=True)
    ref = reference(leg.chain, q, qd, base, with_B=True)
    errors = relative_errors(got, ref, QUANTITIES)
    assert max(errors.values()) <= 1e-9, errors
    # the states exercise every term: nothing compared is identically zero
    assert all(np.abs(getattr(ref, k)).max() > 1e-3 for k in QUANTITIES)


def test_wright_leg_from_the_paper_frame_e0_equals_pinocchio():
    der = derivation("wright", "foot", "e0")
    q, qd, base = states(der, 8, seed=2)
    errors = relative_errors(der.compile()(q, qd, base, with_B=True), reference(der.chain, q, qd, base, with_B=True),
                             QUANTITIES)
    assert max(errors.values()) <= 1e-9, errors


def test_scalar_batch_numpy_and_reused_outputs_agree(leg):
    q, qd, base = states(leg, 5, seed=3)
    f, g = leg.compile("numba"), leg.compile("numpy")
    batch, ref = f(q, qd, base, with_B=True), g(q, qd, base, with_B=True)
    out = f.allocate(with_B=True)
    for i in range(q.shape[0]):
        one = BaseState(base.rotation[i], base.omega[i], base.alpha[i], base.accel[i])
        single = f(q[i], qd[i], one, with_B=True)
        again = f(q[i], qd[i], one, out=out)
        assert again is out
        for k in QUANTITIES:
            assert np.allclose(getattr(single, k), getattr(batch, k)[i], rtol=1e-13, atol=1e-13)
            assert np.array_equal(getattr(again, k), getattr(single, k))
    for k in QUANTITIES:
        assert np.allclose(getattr(batch, k), getattr(ref, k), rtol=1e-12, atol=1e-12)


def test_one_base_state_applies_to_the_whole_batch(leg):
    q, qd, base = states(leg, 4, seed=4)
    one = BaseState(base.rotation[0], base.omega[0], base.alpha[0], base.accel[0])
    f = leg.compile()
    shared = f(q, qd, one, with_B=True)
    repeated = f(q, qd, BaseState(np.repeat(base.rotation[:1], 4, 0), np.repeat(base.omega[:1], 4, 0),
                                  np.repeat(base.alpha[:1], 4, 0), np.repeat(base.accel[:1], 4, 0)), with_B=True)
    for k in QUANTITIES:
        assert np.array_equal(getattr(shared, k), getattr(repeated, k))


def test_symbolic_parameters_at_the_description_values_equal_the_numeric_derivation():
    num, sym = derivation("solo12", "FL_FOOT"), derivation("solo12", "FL_FOOT", None, "symbolic")
    assert sym.parameters and not num.parameters
    q, qd, base = states(num, 6, seed=5)
    a, b = num.compile()(q, qd, base, with_B=True), sym.compile()(q, qd, base, with_B=True)
    for k in QUANTITIES:
        assert np.allclose(getattr(a, k), getattr(b, k), rtol=1e-12, atol=1e-12)


def test_symbolic_parameters_track_a_changed_description():
    """Changing a parameter at call time = deriving the changed Xacro (Wright's L2 and m3)."""
    from stridyn import descriptions

    sym = derivation("wright", "foot", "e0", "symbolic")  # the module wright.eom uses
    changed = descriptions.load("wright", {"L2": 0.55, "m3": 2.0})
    q, qd, base = states(sym, 5, seed=6)
    f = sym.compile()
    assert {"px3", "m3"} <= set(f.parameter_names)  # joint q3 sits L2 along link 2
    got = f(q, qd, base, parameters={"px3": 0.55, "m3": 2.0})
    ref = reference(load_chain(changed, "foot", root="e0"), q, qd, base)
    assert max(relative_errors(got, ref).values()) <= 1e-9


def test_gravity_follows_the_description_gravity_at_the_body_attitude(leg):
    """gravity = G @ (R^T g_world): tilting the body by R is gravity seen rotated by R^T."""
    q, qd, base = states(leg, 4, seed=7)
    f = leg.compile()
    out = f(q, qd, base)
    g_body = np.einsum("nji,j->ni", base.rotation, leg.chain.gravity)
    assert np.allclose(out.gravity, np.einsum("nij,nj->ni", out.G, g_body), rtol=1e-12, atol=1e-12)
    assert np.allclose(f(q, qd, base, gravity=2 * leg.chain.gravity).gravity, 2 * out.gravity, rtol=1e-12)


def test_the_equation_of_motion_balances_pinocchio_rnea_with_a_tip_force(leg):
    """H qdd + B products + gravity = A F + d + tau, with tau = Pinocchio's RNEA (body moving, tip force F
    at the tip frame origin in tip-frame components)."""
    import pinocchio as pin

    from stridyn.symbolic.reference import pinocchio_state

    q, qd, base = states(leg, 4, seed=8)
    rng = np.random.default_rng(9)
    qdd, F = rng.normal(size=q.shape), rng.normal(0, 20, (q.shape[0], 3))
    out = leg.compile()(q, qd, base, with_B=True)
    model = leg.chain.description.model
    data = model.createData()
    fid = model.getFrameId(leg.chain.tip)
    frame = model.frames[fid]
    leg_v = [j.idx_v for j in leg.chain.joints]
    products = np.stack([qd[:, j - 1] * qd[:, k - 1] for j, k in leg.products], axis=1)
    for i in range(q.shape[0]):
        qf, v, a = pinocchio_state(leg.chain, q[i], qd[i], base, i)
        a[leg_v] = qdd[i]
        fext = [pin.Force.Zero() for _ in range(model.njoints)]
        fext[frame.parentJoint] = frame.placement.act(pin.Force(F[i], np.zeros(3)))
        tau = pin.rnea(model, data, qf, v, a, fext)[leg_v]
        lhs = out.H[i] @ qdd[i] + out.B[i] @ products[i] + out.gravity[i]
        rhs = out.A[i] @ F[i] + out.d[i] + tau
        assert np.allclose(lhs, rhs, rtol=1e-9, atol=1e-9 * np.abs(tau).max())


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_the_single_state_kernel_refuses_any_non_finite_input_entry(bad):
    """The one-state kernel checks finiteness with scalar loops under the fast-math flags it inherits: every
    entry of q, qd, base and gp is covered, and the public call names the bad input."""
    from stridyn.errors import InputError

    der = derivation("solo12", "FL_FOOT")
    f = der.compile()
    q, qd, base = states(der, 1, seed=12)
    q, qd, packed = q[0], qd[0], base.packed[:1].copy()
    gp = np.concatenate([f.gravity, f.parameters])
    buf, views = f.module.allocate_flat()
    f.module.evaluate_one_flat(q, qd, packed, gp, buf)  # finite: accepted
    for which in range(4):
        args = [q.copy(), qd.copy(), packed.copy(), gp.copy()]
        for k in range(args[which].size):
            a = [x.copy() for x in args]
            a[which].reshape(-1)[k] = bad
            with pytest.raises(ValueError, match="non-finite"):
                f.module.evaluate_one_flat(*a, buf)
    out = f.allocate()
    for name in ("q", "qd"):
        a = {"q": q.copy(), "qd": qd.copy()}
        a[name][1] = bad
        with pytest.raises(InputError, match=name) as info:
            f(a["q"], a["qd"], BaseState(base.rotation[0], base.omega[0], base.alpha[0], base.accel[0]), out=out)
        assert str(bad) in str(info.value)


@pytest.mark.parametrize("backend", ["c", "numba", "numpy"])
def test_B_is_computed_on_request_and_changes_no_other_output(leg, backend):
    """Without ``with_B`` B is None and the kernels skip what only B needs: every other output is the same
    number as in the call with B (batch, one state, fresh and reused outputs)."""
    from stridyn.errors import InputError

    q, qd, base = states(leg, 5, seed=13)
    f = leg.compile(backend)
    full, lean = f(q, qd, base, with_B=True), f(q, qd, base)
    assert lean.B is None and full.B.shape == (5, leg.n, len(leg.products))
    one = BaseState(base.rotation[2], base.omega[2], base.alpha[2], base.accel[2])
    reused, reused_b = f.allocate(), f.allocate(with_B=True)
    assert reused.B is None and reused_b.B.shape == (leg.n, len(leg.products))
    for got in (f(q[2], qd[2], one), f(q[2], qd[2], one, out=reused), f(q[2], qd[2], one, with_B=True),
                f(q[2], qd[2], one, out=reused_b)):
        for k in ("H", "coriolis", "gravity", "A", "d", "G"):
            np.testing.assert_array_equal(getattr(got, k), getattr(full, k)[2])
            np.testing.assert_array_equal(getattr(lean, k), getattr(full, k))
        if got.B is not None:
            np.testing.assert_array_equal(got.B, full.B[2])
    assert f(q[2], qd[2], one).B is None and f(q[2], qd[2], one, with_B=True).B is not None
    with pytest.raises(InputError, match="with_B"):
        f(q[2], qd[2], one, out=reused, with_B=True)


@pytest.mark.parametrize("N", [1, 4, 7, 9])
@pytest.mark.parametrize("shared_base", [False, True])
def test_the_four_state_batch_kernel_equals_the_single_state_kernel(N, shared_base):
    """The C batch runs four states at a time (one temporary per four lanes) and the remainder one by one:
    every state equals the one-state call, bit for bit (the same operations in the same order), and
    Pinocchio; with one base state for the whole batch too."""
    der = derivation(SKEW_LEG, "foot")
    q, qd, each = states(der, N, seed=14)
    if shared_base:
        base = BaseState(each.rotation[0], each.omega[0], each.alpha[0], each.accel[0])
        each = BaseState(*(np.repeat(x[:1], N, 0) for x in (each.rotation, each.omega, each.alpha, each.accel)))
    else:
        base = each
    f = der.compile()
    batch = f(q, qd, base, with_B=True)
    assert max(relative_errors(batch, reference(der.chain, q, qd, each, with_B=True), QUANTITIES).values()) <= 1e-9
    for i in range(N):
        b = base if shared_base else BaseState(base.rotation[i], base.omega[i], base.alpha[i], base.accel[i])
        single = f(q[i], qd[i], b, with_B=True)
        for k in QUANTITIES:
            np.testing.assert_array_equal(getattr(batch, k)[i], getattr(single, k))


def test_arrays_the_extension_refuses_take_the_checked_path_to_the_same_numbers():
    """The one-state fast path leaves the array checks to the C extension (exact float64 ndarrays,
    C-contiguous): a strided view, an ndarray subclass or a list is refused there and evaluated by the
    checked path, to the same numbers, fresh or into reused outputs."""
    der = derivation("solo12", "FL_FOOT")
    f = der.compile()
    q, qd, base = states(der, 1, seed=15)
    one = BaseState(base.rotation[0], base.omega[0], base.alpha[0], base.accel[0])
    ref = f(q[0], qd[0], one)

    class Sub(np.ndarray):
        pass

    wide = np.zeros((der.n, 2))
    wide[:, 0] = q[0]
    out = f.allocate()
    for q_in in (wide[:, 0], q[0].view(Sub), q[0].tolist()):
        for got in (f(q_in, qd[0], one), f(q_in, qd[0], one, out=out)):
            assert got.B is None
            for k in ("H", "coriolis", "gravity", "A", "d", "G"):
                np.testing.assert_array_equal(getattr(got, k), getattr(ref, k))
