"""Wright's corrected eq 18 is the equation generator's output: with symbolic parameters mapped to the
paper's symbols (through the Xacro's arguments), every generated entry of H, B, G and A is symbolically
equal to the corrected entry of ``wright/equations.py`` (the difference reduces to 0 modulo
sin^2 + cos^2 = 1), and every entry the errata call wrong is provably different from the generated one."""

import numpy as np
import pytest
import sympy as sp

from stridyn.symbolic import derive
from stridyn.symbolic.xacro_args import xacro_parameters
from stridyn.wright import BaseMotion, LegParameters, eom
from stridyn.wright import equations as eqs
from stridyn.wright.generated import ROOT, TIP

#: xacro argument -> the paper's symbol (xacro_overrides() spells x_Ci "xc<i>", the entries "xC<i>")
PAPER = {"xc1": "xC1", "xc2": "xC2", "xc3": "xC3", "xc4": "xC4"}


@pytest.fixture(scope="module")
def generated_entries():
    der = derive("wright", TIP, root=ROOT, parameters="symbolic")
    ns = eqs.sympy_symbols()
    mapping = xacro_parameters("wright", TIP, root=ROOT)
    to_paper = {}
    for name, (arg, sign) in mapping.items():
        sym = ns.get(PAPER.get(arg, arg), sp.Symbol(arg, real=True))
        to_paper[sp.Symbol(name, real=True)] = sign * sym
    assert set(der.parameters) <= set(to_paper), "every symbolic parameter maps to a Xacro argument"
    q = sp.symbols("q1:5", real=True)
    assert der.q == q
    c1, s1 = sp.cos(q[0]), sp.sin(q[0])
    # eq 13: columns e13, e11, e12 (eq 18's gravity-direction order) in e0 components
    M = sp.Matrix([[-c1, 0, -s1], [-s1, 0, c1], [0, 1, 0]])
    G = der.G * M
    perm = [der.products.index(p) for p in eqs.PRODUCTS_CORRECTED]
    out = {}
    for i in range(4):
        for j in range(i, 4):
            out[f"H[{i + 1},{j + 1}]"] = der.H[i, j]
        for c in range(10):
            out[f"B[{i + 1},{c + 1}]"] = der.B[i, perm[c]]
        for a in range(3):
            out[f"G[{i + 1},{a + 1}]"] = G[i, a]
            out[f"A[{i + 1},{a + 1}]"] = der.A[i, a]
    return {k: v.xreplace(to_paper) for k, v in out.items()}, ns, q


def _is_zero(expr, q) -> bool:
    """expr == 0 as an identity in the joint angles: expand the trigonometric sums, then reduce the
    polynomial in c_i = cos q_i, s_i = sin q_i modulo s_i^2 + c_i^2 - 1 (a Groebner basis)."""
    cs, ss = sp.symbols("c1:5", real=True), sp.symbols("s1:5", real=True)
    trig = {**{sp.cos(qi): c for qi, c in zip(q, cs)}, **{sp.sin(qi): s for qi, s in zip(q, ss)}}
    poly = sp.expand(sp.expand_trig(expr)).xreplace(trig)
    if poly == 0:
        return True
    _, rest = sp.reduced(poly, [s**2 + c**2 - 1 for s, c in zip(ss, cs)], *ss, *cs)
    return sp.expand(rest) == 0


def test_every_generated_entry_equals_the_corrected_entry_symbolically(generated_entries):
    gen, ns, q = generated_entries
    checked = 0
    for name, expr in gen.items():
        corrected = sp.sympify(eqs.ENTRY[name].correct, locals=ns)
        assert _is_zero(expr - corrected, q), f"{name}: generated {expr} != corrected {corrected}"
        checked += 1
    assert checked == 4 * 4 - 6 + 40 + 12 + 12


def test_every_entry_the_errata_call_wrong_differs_from_the_generated_one(generated_entries):
    gen, ns, q = generated_entries
    wrong = [e.name for e in eqs.ENTRIES if e.name in gen and e.published is not None and e.corrected is not None]
    assert len(wrong) == 11
    for name in wrong:
        assert not _is_zero(gen[name] - sp.sympify(eqs.ENTRY[name].published, locals=ns), q), name


def test_corrected_eom_is_the_compiled_generated_code_and_matches_the_readable_d():
    rng = np.random.default_rng(21)
    params, base = LegParameters.random(rng), BaseMotion.random(rng)
    q, qd = rng.uniform(-3, 3, (6, 4)), rng.normal(0, 2, (6, 4))
    e = eom(params, q, qd, base)
    assert np.allclose(e.d, eqs.disturbance_corrected(params, q, qd, base), rtol=1e-12, atol=1e-12)
    one = eom(params, q[2], qd[2], base)
    assert one.H.shape == (4, 4) and np.allclose(one.H, e.H[2], rtol=1e-14) and np.allclose(one.d, e.d[2])


def test_read_only_states_give_the_same_equations():
    """A batch of states that is a read-only view (np.broadcast_to, a frozen array) evaluates like a copy:
    the compiled kernels' explicit signatures take writable arrays only, so the path must copy."""
    p = LegParameters.example()
    q = np.broadcast_to(np.array([0.1, 0.4, -0.8, 0.3]), (3, 4))
    qd = np.broadcast_to(np.array([0.5, -0.2, 0.3, 0.1]), (3, 4))
    assert not q.flags.writeable
    frozen, fresh = eom(p, q, qd), eom(p, q.copy(), qd.copy())
    for name in ("H", "B", "G", "A", "coriolis", "d"):
        assert np.array_equal(getattr(frozen, name), getattr(fresh, name)), name
    assert np.allclose(frozen.H[0], eom(p, q[0].copy(), qd[0].copy()).H, rtol=1e-14)
