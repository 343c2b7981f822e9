"""check(): a table of the generated entries passes, a planted wrong entry is flagged with the generated
expression as its correction, a left-out non-zero entry is missing, and a bad table names the entry."""

import numpy as np
import pytest
import sympy as sp

from stridyn.errors import InputError
from stridyn.symbolic import readable
from stridyn.symbolic import check

from .conftest import derivation

SOLO = ("solo12", "FL_FOOT")


def _table(der, heads=("H", "G", "A")):
    return {k: str(v) for k, v in der.entries().items() if k.startswith(heads)}


def test_the_generated_entries_pass_and_a_planted_error_is_flagged():
    der = derivation(*SOLO)
    table = _table(der)
    table["H[2,3]"] = table["H[2,3]"] + " + 0.002*cos(q3)"
    records = check(table, *SOLO, derivation=der, samples=8)
    by = {r.entry: r for r in records}
    assert by["H[2,3]"].status == "wrong" and by["H[2,3]"].max_abs_error > 1e-3
    # the correction offered is the generated entry as a person reads it: much shorter, the same function
    corrected, raw = by["H[2,3]"].corrected, der.H[1, 2]
    assert len(corrected) < len(str(raw)) / 3
    shown = sp.sympify(corrected, locals=der.symbols())
    for qv in np.random.default_rng(3).uniform(-3, 3, (5, 3)):
        point = dict(zip(der.q, qv))
        assert abs(float(shown.subs(point)) - float(raw.subs(point))) <= 1e-12 * max(1.0, abs(float(raw.subs(point))))
    assert all(r.status == "ok" for n, r in by.items() if n != "H[2,3]")
    assert all(r.evidence["generated_max_rel_error"] <= 1e-9 for r in records)


def test_a_left_out_entry_is_missing_and_a_zero_one_is_not():
    der = derivation(*SOLO)
    table = _table(der, ("G",))
    nonzero = next(k for k, v in der.entries().items() if k.startswith("G") and v != 0)
    zero = next(k for k, v in der.entries().items() if k.startswith("G") and v == 0)  # HAA turns about x
    del table[nonzero], table[zero]
    records = check(table, *SOLO, derivation=der, samples=6)
    by = {r.entry: r for r in records}
    assert by[nonzero].status == "missing" and zero not in by


def test_definitions_substitute_a_hand_written_shorthand():
    der = derivation(*SOLO)
    entry = str(der.A[2, 0])
    table = {"A[3,1]": "a31", "d[1]": str(der.d[0])}
    records = check(table, *SOLO, derivation=der, definitions={"a31": entry}, samples=6)
    assert [r.status for r in records if r.entry in table] == ["ok", "ok"]
    missing = {r.entry for r in records if r.status == "missing"}
    assert {"d[2]", "d[3]"} <= missing and all(n.startswith(("A", "d")) for n in missing)


@pytest.mark.parametrize("table, fragment", [
    ({"H[1,1]": "cos(q2) +"}, "H[1,1]"),
    ({"H[1,2]": "Lthigh*cos(q2)"}, "Lthigh"),
    ({"H[4,4]": "1"}, "H[4,4]"),
    ({"M[1,1]": "1"}, "M[1,1]"),
])
def test_a_bad_table_names_the_entry(table, fragment):
    with pytest.raises(InputError, match=None) as info:
        check(table, *SOLO, derivation=derivation(*SOLO), samples=2)
    assert fragment in str(info.value)


def test_a_simplified_entry_is_the_same_function_of_q():
    import numpy as np
    import sympy as sp

    der = derivation(*SOLO)
    raw, simple = der.entry("A[2,1]"), der.entry("A[2,1]", simplify=True)
    assert sp.count_ops(simple) < sp.count_ops(raw)
    f, g = sp.lambdify(der.q, raw), sp.lambdify(der.q, simple)
    for qv in np.random.default_rng(0).uniform(-3, 3, (5, 3)):
        assert np.isclose(f(*qv), g(*qv), rtol=1e-12, atol=1e-15)
    with pytest.raises(InputError, match="H\\[9,9\\]"):
        der.entry("H[9,9]")


def test_given_states_on_two_parameter_sets_flag_an_entry_right_only_for_one():
    """check(states=...) with a symbolic derivation: each Samples brings its parameter values and its own
    Pinocchio reference, so an entry written with one leg's numbers passes on that leg's states and is
    wrong once states of a changed leg (Wright's L2, m3) join; the generated expression stays right on both."""
    from stridyn import descriptions
    from stridyn.symbolic import load_chain
    from stridyn.symbolic.table_check import Samples, random_states
    from stridyn.symbolic.reference import reference
    from stridyn.symbolic.xacro_args import xacro_parameters

    numeric, sym = derivation("wright", "foot", "e0"), derivation("wright", "foot", "e0", "symbolic")
    table = {"H[2,2]": str(numeric.H[1, 1]), "G[3,1]": str(numeric.G[2, 0])}
    by_arg = {arg: name for name, (arg, _) in xacro_parameters("wright", "foot", root="e0").items()}

    def samples(overrides, seed):
        chain = load_chain(descriptions.load("wright", overrides), "foot", root="e0")
        q, qd, base = random_states(sym, 5, seed)
        values = {s.name: v for s, v in sym.parameters.items()}
        values.update({by_arg[k]: v for k, v in overrides.items()})
        return Samples(q, qd, base, reference(chain, q, qd, base, with_B=True), values)

    same, changed = samples({}, 1), samples({"L2": 0.55, "m3": 2.0}, 2)
    alone = check(table, "wright", "foot", root="e0", derivation=sym, states=[same])[:2]  # then the left-out
    assert [r.status for r in alone] == ["ok", "ok"] and alone[0].evidence["samples"] == 5
    both = check(table, "wright", "foot", root="e0", derivation=sym, states=[same, changed])
    assert [r.status for r in both[:2]] == ["wrong", "wrong"] and both[0].evidence["samples"] == 10
    assert both[0].corrected == readable.text(sym.H[1, 1], sym) and "px3" in both[0].corrected
    assert all(r.evidence["generated_max_rel_error"] <= 1e-9 for r in both)


def test_gravity_axes_must_be_three_vectors_of_three():
    der = derivation(*SOLO)
    with pytest.raises(InputError, match="gravity_axes"):
        check({"G[1,1]": "0"}, *SOLO, derivation=der, samples=2, gravity_axes=[("1", "0", "0")])


def test_an_entry_given_as_code_is_checked_like_an_expression():
    """Wright's d is vector algebra: a table entry may be a callable of the Samples; the generated code's
    own d passes, the same scaled by 1.01 is wrong, and its record shows the callable's docstring."""
    der = derivation(*SOLO)
    f = der.compile()

    def d2(st):
        """d[2] from the compiled generated code"""
        return f(st.q, st.qd, st.base).d[:, 1]

    def d2_off(st):
        """d[2], 1% too large"""
        return 1.01 * d2(st)

    right = check({"d[2]": d2}, *SOLO, derivation=der, samples=6)
    wrong = check({"d[2]": d2_off}, *SOLO, derivation=der, samples=6)
    assert right[0].entry == "d[2]" and right[0].status == "ok"
    assert right[0].published == "d[2] from the compiled generated code"
    assert wrong[0].status == "wrong" and wrong[0].published == "d[2], 1% too large"
    assert wrong[0].corrected == readable.text(der.d[1], der) and wrong[0].evidence["max_rel_error"] > 1e-4


def test_a_symbolic_derivation_is_checked_at_the_description_values_and_samples_must_give_them():
    from stridyn.symbolic.table_check import Samples, random_states
    from stridyn.symbolic.reference import reference

    numeric, sym = derivation("wright", "foot", "e0"), derivation("wright", "foot", "e0", "symbolic")
    table = {"H[3,3]": str(numeric.H[2, 2])}
    assert check(table, "wright", "foot", root="e0", derivation=sym, samples=4)[0].status == "ok"
    q, qd, base = random_states(sym, 2, 3)
    bare = Samples(q, qd, base, reference(sym.chain, q, qd, base, with_B=True))
    with pytest.raises(InputError, match="px3"):
        check(table, "wright", "foot", root="e0", derivation=sym, states=[bare])
