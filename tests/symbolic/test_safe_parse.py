"""Entry tables are data: the whitelist parser refuses every construct that is not arithmetic (nothing
runs: a marker file the crafted entry would create stays absent), bounds exact arithmetic (9**9**9 is
an error at once), and parses every table the project ships to exactly the expression sympy's own
parser made of it (sympy.parse_expr is used here only as the reference, on the project's own text)."""

import json

import pytest
import sympy as sp
from sympy.parsing.sympy_parser import parse_expr

from stridyn.cli import main
from stridyn.errors import InputError
from stridyn.symbolic import safe_parse
from stridyn.symbolic.table_check import parse_expression, parse_table, read_table

from .conftest import derivation

SOLO = ("solo12", "FL_FOOT")
#: what the former parser put in scope besides the leg's symbols
OLD_FUNCTIONS = {"sin": sp.sin, "cos": sp.cos, "tan": sp.tan, "sqrt": sp.sqrt, "pi": sp.pi, "atan2": sp.atan2,
                 "exp": sp.exp, "Abs": sp.Abs}


def crafted(marker) -> dict[str, str]:
    """Entries that would create ``marker`` (or hang, or read memory) if they were evaluated."""
    m = str(marker)
    return {
        "import-call": f"__import__('os').system('touch {m}') + q1",
        "builtin-open": f"open('{m}', 'w') + q1",
        "attribute": f"q1.__class__.__init__.__globals__['os'].system('touch {m}')",
        "lambda": f"(lambda: __import__('os').system('touch {m}'))()",
        "subscript": "q1[0]",
        "comprehension": f"[__import__('os').system('touch {m}') for _ in (1,)]",
        "generator": f"sum(__import__('os').system('touch {m}') for _ in (1,))",
        "walrus": "(x := q1) + x",
        "string": f"'{m}'",
        "keyword-call": "sin(x=q1)",
        "fstring": f"f'{{__import__(\"os\").system(\"touch {m}\")}}'",
        "huge-power": "9**9**9",
        "huge-power-symbolic": "q1**(9**9)",
        "huge-literal-power": "(10**1000)**1000",
        "xor": "q1^2",
        "compare": "q1 < 2",
    }


def test_every_crafted_entry_is_refused_naming_the_entry_and_nothing_runs(tmp_path):
    der = derivation(*SOLO)
    marker = tmp_path / "MARKER"
    for key, text in crafted(marker).items():
        with pytest.raises(InputError) as info:
            parse_table({"H[1,1]": text}, der)
        assert "H[1,1]" in str(info.value), key
        assert not marker.exists(), key


def test_a_crafted_definition_is_refused_naming_the_definition(tmp_path):
    der = derivation(*SOLO)
    marker = tmp_path / "MARKER"
    for key, text in crafted(marker).items():
        with pytest.raises(InputError, match="definition evil") as info:
            parse_table({"H[1,1]": "evil"}, der, {"evil": text})
        assert not marker.exists(), (key, info.value)


def test_squaring_definitions_stop_at_the_size_bound_not_in_a_hang():
    """d_{k+1} = d_k * d_k doubles the digits per line: the bound stops the chain within a few
    definitions, before any number larger than MAX_BITS is computed."""
    der = derivation(*SOLO)
    definitions = {"d0": "10**1000"} | {f"d{k + 1}": f"d{k} * d{k}" for k in range(40)}
    with pytest.raises(InputError, match="bits") as info:
        parse_table({"H[1,1]": "d40"}, der, definitions)
    assert "definition d" in str(info.value)


@pytest.mark.parametrize("fmt", ["txt", "json-entries", "json-definitions"])
def test_check_eom_refuses_a_crafted_table_file_and_creates_no_marker(tmp_path, capsys, fmt):
    marker = tmp_path / "MARKER"
    evil = crafted(marker)["import-call"]
    if fmt == "txt":
        table = tmp_path / "evil.txt"
        table.write_text(f"# planted\nH[1,1] = {evil}\n")
    elif fmt == "json-entries":
        table = tmp_path / "evil.json"
        table.write_text(json.dumps({"entries": {"H[1,1]": evil}}))
    else:
        table = tmp_path / "evil.json"
        table.write_text(json.dumps({"entries": {"H[1,1]": "c"}, "definitions": {"c": evil}}))
    assert main(["check-eom", str(table), "--source", SOLO[0], "--tip", SOLO[1], "--samples", "2"]) == 2
    err = capsys.readouterr().err
    assert "__import__" in err and "not allowed" in err
    assert not marker.exists()


def test_a_json_table_of_the_wrong_shape_is_an_input_error(tmp_path):
    table = tmp_path / "t.json"
    table.write_text(json.dumps({"entries": ["H[1,1]", "q1"]}))
    with pytest.raises(InputError, match="entries must be a JSON object"):
        read_table(table)


@pytest.mark.parametrize("text, fragment", [
    ("sin(q1, q2)", "takes 1 argument"), ("atan2(q1)", "takes 2 arguments"), ("sin", "is a function"),
    ("1e999 * q1", "not finite"), ("2j * q1", "complex"), ("True + q1", "bool"), ("q1 % 2", "%"),
    ("q1 // 2", "//"), ("q1 @ q1", "@"), ("-~q1", "~"), ("q1 +", "SyntaxError"),
    ("q1/0", "undefined"), ("0**-1 + q1", "undefined"), ("log(0)*q1", "undefined"),
])
def test_a_construct_outside_arithmetic_says_what_it_is(text, fragment):
    with pytest.raises(InputError, match="entry x") as info:
        safe_parse.parse(text, "entry x", {"q1": sp.Symbol("q1"), "q2": sp.Symbol("q2")})
    assert fragment in str(info.value)


def test_a_long_generated_sum_parses_without_recursion_limits():
    """Ast nests a sum of n terms n deep; the walk keeps its own stack (a recursive one would stop
    near Python's limit of 1000 frames, less pytest's own)."""
    q = sp.Symbol("q1", real=True)
    text = " + ".join(f"{k}*cos({k}*q1)" for k in range(1, 901))
    expr = safe_parse.parse(text, "entry H[1,1]", {"q1": q})
    assert expr == sum(k * sp.cos(k * q) for k in range(1, 901))


def test_text_too_deep_for_pythons_parser_is_an_input_error_quoting_it_briefly():
    text = " + ".join(f"{k}*cos({k}*q1)" for k in range(1, 20001))
    with pytest.raises(InputError, match="entry H.1,1.: cannot parse") as info:
        safe_parse.parse(text, "entry H[1,1]", {"q1": sp.Symbol("q1")})
    assert f"({len(text)} characters)" in str(info.value) and len(str(info.value)) < 1000
    with pytest.raises(InputError, match="SyntaxError"):
        safe_parse.parse("(" * 300 + "q1" + ")" * 300, "entry H[1,1]", {"q1": sp.Symbol("q1")})


# --- round trip: every table the project ships parses to what the former parser made of it ----------

def old_parse_table(entries, der, definitions):
    """The former check.parse_table (sympy's parser, definitions as symbols substituted at the end)."""
    known = {**der.symbols(), **OLD_FUNCTIONS}
    defs = {}
    for name, text in (definitions or {}).items():
        expr = sp.sympify(parse_expr(str(text), local_dict=dict(known), evaluate=True))
        s = sp.Symbol(name, real=True)
        known[name] = s
        defs[s] = expr.xreplace(defs)
    return {name: sp.sympify(parse_expr(text, local_dict=dict(known), evaluate=True)).xreplace(defs)
            for name, text in entries.items()}


@pytest.mark.parametrize("form", ["published", "corrected"])
def test_wright_generator_tables_parse_as_before(form):
    from stridyn.wright.errata import generator_table

    der = derivation("wright", "foot", "e0")
    entries, definitions = generator_table(form, with_G=True)
    new, old = parse_table(entries, der, definitions), old_parse_table(entries, der, definitions)
    assert new.keys() == old.keys() and len(new) > 40
    assert all(new[k] == old[k] for k in new), [k for k in new if new[k] != old[k]]


def test_wright_symbolic_table_parses_as_before():
    from stridyn.wright.errata import _definitions, generator_table

    der = derivation("wright", "foot", "e0", "symbolic")
    entries, _ = generator_table("published", with_G=True)
    definitions = _definitions("symbolic")
    new, old = parse_table(entries, der, definitions), old_parse_table(entries, der, definitions)
    assert all(new[k] == old[k] for k in new), [k for k in new if new[k] != old[k]]


def test_wright_equation_strings_and_gravity_axes_parse_as_before():
    from stridyn.wright import equations as eqs
    from stridyn.wright.errata import GRAVITY_AXES

    names = {**eqs.sympy_symbols(), **{k: sp.Symbol(k, real=True) for k in
                                       ("sin_theta", "cos_theta", "sin_phi", "cos_phi")}}
    texts = [t for e in eqs.ENTRIES for t in (e.published, e.corrected) if t is not None]
    texts += [*eqs.SHORTHAND.values(), *(x for v in GRAVITY_AXES for x in v)]
    assert len(texts) > 50
    for text in texts:
        old = sp.sympify(parse_expr(text, local_dict={**names, **OLD_FUNCTIONS}, evaluate=True))
        assert parse_expression(text, "entry", names) == old, text


def test_generated_entries_printed_by_sympy_parse_as_before():
    der = derivation(*SOLO)
    entries = {k: sp.sstr(v) for k, v in der.entries().items()}
    new, old = parse_table(entries, der), old_parse_table(entries, der, {})
    assert all(new[k] == old[k] for k in new), [k for k in new if new[k] != old[k]]


# --- property: on any arithmetic text the two parsers agree ---------------------------------------

def _arithmetic():
    from hypothesis import strategies as st

    atom = st.one_of(st.integers(0, 12).map(str), st.sampled_from(["0.5", "2.25", "1e-3", "q1", "q2", "pi"]))
    # powers of atoms only: a chain like 2**3**3 is refused by the exponent bound, on purpose
    leaf = st.one_of(atom, st.tuples(atom, st.integers(-3, 3)).map(lambda t: f"{t[0]}**{t[1]}"))

    def grow(inner):
        return st.one_of(
            st.tuples(inner, st.sampled_from(["+", "-", "*", "/"]), inner).map(lambda t: f"({t[0]} {t[1]} {t[2]})"),
            st.tuples(inner, st.sampled_from([2, -1])).map(lambda t: f"({t[0]})**{t[1]}"),
            st.tuples(st.sampled_from(["sin", "cos", "sqrt", "exp", "-"]), inner).map(lambda t: f"{t[0]}({t[1]})"))

    return st.recursive(leaf, grow, max_leaves=12)


def test_any_arithmetic_text_parses_as_sympys_parser_parses_it():
    from hypothesis import given

    names = {"q1": sp.Symbol("q1", real=True), "q2": sp.Symbol("q2", real=True)}

    def sympy_parse(text):
        return sp.sympify(parse_expr(text, local_dict={**names, **OLD_FUNCTIONS}, evaluate=True))

    @given(_arithmetic())
    def agree(text):
        import ast

        nodes = [n for n in ast.walk(ast.parse(text, mode="eval").body)
                 if isinstance(n, ast.expr) and not (isinstance(n, ast.Name) and n.id in safe_parse.FUNCTIONS)]
        parts = [ast.get_source_segment(text, n) for n in nodes]
        undefined = any(sympy_parse(part).has(sp.zoo, sp.nan, sp.oo) for part in parts if part)
        if undefined:  # 1/0 somewhere: refused, where sympy's parser gave zoo or nan (or hid it: nan**0 = 1)
            with pytest.raises(InputError, match="undefined or infinite"):
                safe_parse.parse(text, "entry", names)
        else:
            assert safe_parse.parse(text, "entry", names) == sympy_parse(text), text

    agree()
