"""The recursion's tape folds numbers, drops zeros and float noise, and shares a subexpression and its
negative; the code generated from it equals Pinocchio on chains with generic (not axis-aligned) frames,
prismatic joints among them, and on a continuous joint, and its closed forms equal the compiled code."""

import numpy as np
import pytest
import sympy as sp

from stridyn import descriptions
from stridyn.bench.suites.chains import generic_chain_urdf
from stridyn.symbolic import derive
from stridyn.symbolic.recursion import Tape
from stridyn.symbolic.reference import reference, relative_errors

from .conftest import derivation, states

QUANTITIES = ("H", "coriolis", "gravity", "A", "d", "B", "G")


def test_the_tape_folds_numbers_shares_negatives_and_drops_noise():
    a, b = sp.symbols("a b", real=True)
    t = Tape()
    assert t.put(sp.Integer(2) * 3 + 0 * a) == 6 and t.put(a) is a and t.put(3 * a) == 3 * a and not t.defs
    x = t.put(a * b + 1)
    assert t.put(a * b + 1) is x and t.put(-(a * b + 1)) == -x and len(t.defs) == 1
    y = t.put(2.0 * a * b + sp.Float(1e-14) * b * b)
    assert t.defs[-1][1] == 2.0 * a * b and y != x
    assert t.expand([x * y]) == [(a * b + 1) * (2.0 * a * b)]


@pytest.mark.parametrize("n", [2, 7])
def test_generic_frame_chains_equal_pinocchio(tmp_path, n):
    path = tmp_path / f"generic{n}.urdf"
    path.write_text(generic_chain_urdf(n, seed=n))
    der = derive(descriptions.load(str(path)), "tip")
    assert der.n == n and {j.kind for j in der.chain.joints} >= ({"revolute", "prismatic"} if n >= 4 else {"revolute"})
    q, qd, base = states(der, 6, seed=n)
    errors = relative_errors(der.compile()(q, qd, base, with_B=True), reference(der.chain, q, qd, base, with_B=True),
                             QUANTITIES)
    assert max(errors.values()) <= 1e-9, errors


@pytest.mark.parametrize("source, tip, root", [("wright", "foot", "e0"), ("solo12", "FL_FOOT", None)])
def test_closed_forms_equal_the_compiled_code(source, tip, root):
    """The lazily expanded entries (what check and the symbolic proofs read) are the same functions (on
    axis-aligned legs: a generic chain's closed forms are printed as trees, far larger than the program)."""
    leg = derivation(source, tip, root)
    q, qd, base = states(leg, 3, seed=4)
    got = leg.compile("numpy")(q, qd, base)
    args = [*leg.q, *leg.qd, *leg.omega, *leg.alpha, *leg.accel, *leg.rotation, *leg.gravity_world]
    for name in ("H", "G", "A", "d", "gravity"):
        f = sp.lambdify(args, getattr(leg, name), "numpy")
        for i in range(3):
            vals = [*q[i], *qd[i], *base.omega[i], *base.alpha[i], *base.accel[i], *base.rotation[i].ravel(),
                    *leg.chain.gravity]
            ref = getattr(got, name)[i]
            assert np.allclose(np.asarray(f(*vals), dtype=float).reshape(ref.shape), ref, rtol=1e-10, atol=1e-12)
