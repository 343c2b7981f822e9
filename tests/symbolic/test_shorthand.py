"""The printed form (trigonometric shorthand, factoring, common parts) is the same function as the entry it
prints: exactly (sympy's expansion and Groebner reduction, and the normal form) for exact chains, to the
printed digits for float ones (Pinocchio at random states); and it is shorter than the readable form."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from stridyn.errors import InputError
from stridyn.symbolic import derive, readable, shorthand, trigpoly

from stridyn.symbolic.reference import reference

from .conftest import derivation, states
from .test_readable import _sympy_zero
from .urdfs import PRISMATIC, write_chain


@pytest.fixture(scope="module")
def prismatic(tmp_path_factory):
    return derive(write_chain(tmp_path_factory.mktemp("shorthand") / "p2.urdf", "prismatic2", PRISMATIC), "tip",
                  parameters="symbolic")


@pytest.fixture(scope="module")
def solo():
    der = derive("solo12", "FL_FOOT", parameters="symbolic")
    return der, der.printed()


def test_printed_entries_expand_to_the_entries_exactly_solo12_symbolic(solo):
    der, p = solo
    sub = readable.grouped_constants(der).substitution()
    ring = trigpoly.Ring(readable.revolute_angles(der))
    entries = der.entries()
    for name, e in p.entries.items():
        back = p.expand(e).xreplace(sub)
        assert not trigpoly.sub(ring.poly(back), ring.poly(entries[name])), name
        if name[0] in "HGA":  # and by sympy alone
            assert _sympy_zero(back - entries[name], der.q), name
    assert all(str(s)[0] in "sc" and s.name[1:].isdigit() for s in p.trig)


def test_printed_form_of_a_prismatic_chain_and_without_common_parts(prismatic):
    der = prismatic
    for common in ("matrix", "all", None):
        p = der.printed(common=common)
        assert common is not None or not p.common
        sub = readable.grouped_constants(der).substitution()
        q = readable.revolute_angles(der)
        for name, e in p.entries.items():
            if name[0] in "HGA":
                assert _sympy_zero(p.expand(e).xreplace(sub) - der.entries()[name], q), name


def test_printed_float_entries_are_pinocchios_at_random_states():
    """solo12's leg (numeric, floats): the printed form, substituted back, is Pinocchio's H, B, G, A, d at
    random states (body moving and tilted; to the 15 printed digits), and it has fewer operations than the
    readable form."""
    der = derivation("solo12", "FL_FOOT")
    p = der.printed()
    args = (*der.q, *der.qd, *der.omega, *der.alpha, *der.accel)
    q, qd, base = states(der, 3, seed=2)
    ref = reference(der.chain, q, qd, base, with_B=True)
    x = (*q.T, *qd.T, *base.omega.T, *base.alpha.T, *base.accel.T)
    for name, e in p.entries.items():
        head, idx = name.split("[")
        index = (slice(None), *(int(k) - 1 for k in idx.rstrip("]").split(",")))
        got = np.broadcast_to(sp.lambdify(args, p.expand(e), "numpy")(*x), (len(q),))
        scale = np.abs(getattr(ref, head)).max()
        assert np.abs(got - getattr(ref, head)[index]).max() <= 1e-10 * scale, name
    readable_ops = sum(int(sp.count_ops(der.entry(n, simplify=True))) for n in p.entries)
    printed_ops = sum(p.operation_counts().values()) + sum(p.definition_counts().values())
    assert printed_ops < readable_ops


def test_latex_and_text_list_every_definition_once(solo):
    der, p = solo
    tex, text = der.to_latex(shorthand=True), p.to_text()
    for sym in [*p.trig, *(s for s, _ in p.common)]:
        assert text.count(f"\n{sym} = ") + text.startswith(f"{sym} = ") == 1, sym
    assert tex.count("\n") == len(p.constants.constants) + len(p.trig) + len(p.common) + sum(
        1 for e in p.entries.values() if e != 0)
    assert "s_{2}" in tex or "s_{23}" in tex


def test_shorthand_of_sums_and_double_angles():
    """The pair and double-angle rewrites, on hand-made entries of solo12's leg (q2, q3 parallel):
    X cos q3 - X cos(2 q2 + q3) -> 2 X s2 s23 and (X + X cos 2 q2)/2 -> X c2^2."""
    der = derivation("solo12", "FL_FOOT")  # FL_HFE and FL_KFE are parallel: q2 + q3 is a sum
    q1, q2, q3 = der.q
    X = sp.Symbol("X")
    p = shorthand.printed(der, exprs={"a": X * sp.cos(q3) - X * sp.cos(2 * q2 + q3),
                                      "b": (X + X * sp.cos(2 * q2)) / 2, "c": sp.sin(2 * q2 + q3)},
                          common=None)
    s2, s23, c2 = (next(s for s in p.trig if s.name == n) for n in ("s2", "s23", "c2"))
    assert p.entries["a"] == 2 * X * s2 * s23
    assert p.entries["b"] == X * c2**2
    assert _sympy_zero(p.expand(p.entries["c"]) - sp.sin(2 * q2 + q3), der.q)


def test_an_unknown_common_mode_or_entry_is_an_input_error_naming_it(solo):
    der, _ = solo
    with pytest.raises(InputError, match="sideways"):
        der.printed(common="sideways")
    with pytest.raises(InputError, match=r"H\[9,9\]"):
        der.printed(["H[9,9]"])
