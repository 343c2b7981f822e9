"""Base parameters (grouped inertia constants): Pinocchio's joint-torque regressor depends on the standard
parameters only through them, none of them is superfluous, and the regressor form written with them,
tau = Y(q, qd, qdd) pi_base with Y read off the derivation, is Pinocchio's regressor times the projection.
Chains: Wright's leg, solo12's FL leg, a 3-joint chain with generic (skew) frames, a prismatic chain."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
import sympy as sp

from stridyn.errors import InputError
from stridyn.symbolic import base_parameters, derive, load_chain
from stridyn.symbolic import readable, trigpoly
from stridyn.symbolic.grouping import chain_numbers
from stridyn.symbolic.reference import pinocchio_state

from .conftest import random_rotations
from .urdfs import GENERIC, PRISMATIC, write_chain

CHAINS = {"wright": ("wright", "foot", "e0"), "solo12-FL": ("solo12", "FL_FOOT", None)}


@pytest.fixture(scope="module")
def sources(tmp_path_factory):
    d = tmp_path_factory.mktemp("chains")
    out = dict(CHAINS)
    out["generic-3"] = (write_chain(d / "generic3.urdf", "generic3", GENERIC), "tip", None)
    out["prismatic-2"] = (write_chain(d / "prismatic2.urdf", "prismatic2", PRISMATIC), "tip", None)
    return out


def _pinocchio_regressor(chain, q, qd, qdd, base, k):
    """Pinocchio's regressor rows and columns of the chain (the description's own model, full free flyer)."""
    model = chain.description.model
    data = model.createData()
    qf, v, a = pinocchio_state(chain, q, qd, base, k)
    for j, jt in enumerate(chain.joints):
        a[jt.idx_v] = qdd[j]
    Y = np.asarray(pin.computeJointTorqueRegressor(model, data, qf, v, a))
    rows = [jt.idx_v for jt in chain.joints]
    cols = np.concatenate([np.arange(10 * (jt.pin_id - 1), 10 * jt.pin_id) for jt in chain.joints])
    return Y[np.ix_(rows, cols)]


def _states(chain, n, seed):
    from stridyn.symbolic import BaseState

    rng = np.random.default_rng(seed)
    lim = np.array([np.pi if j.kind == "revolute" else 0.2 for j in chain.joints])
    m = len(chain.joints)
    q, qd, qdd = rng.uniform(-1, 1, (n, m)) * lim, rng.normal(0, 2, (n, m)), rng.normal(0, 2, (n, m))
    base = BaseState(random_rotations(rng, n), rng.normal(0, 1, (n, 3)), rng.normal(0, 2, (n, 3)),
                     rng.normal(0, 3, (n, 3)))
    return q, qd, qdd, base


@pytest.mark.parametrize("name", ["wright", "solo12-FL", "generic-3", "prismatic-2"])
def test_the_regressor_depends_on_the_standard_parameters_only_through_the_constants(sources, name):
    """Y = Y P^+ P on Pinocchio's regressor of the description's own model (not the chain model the grouping
    checks itself on), and rank Y = number of constants: grouped, and minimal."""
    source, tip, root = sources[name]
    chain = load_chain(source, tip, root=root)
    bp = base_parameters(chain, symbolic=False)
    q, qd, qdd, base = _states(chain, 6 * len(chain.joints), seed=1)
    Y = np.vstack([_pinocchio_regressor(chain, q[i], qd[i], qdd[i], base, i) for i in range(len(q))])
    P = bp.P
    assert np.abs(Y - Y @ np.linalg.pinv(P) @ P).max() <= 1e-9 * np.abs(Y).max()
    sv = np.linalg.svd(Y, compute_uv=False)
    assert int((sv > 1e-9 * sv[0]).sum()) == P.shape[0] == bp.rank and bp.minimal
    # the table's values are P applied to Pinocchio's own dynamic parameters
    pin_params = np.concatenate([chain.description.model.inertias[jt.pin_id].toDynamicParameters()
                                 for jt in chain.joints])
    values = P @ pin_params
    for c in bp.constants:
        assert np.isclose(c.value, values[bp.names.index(c.name)], rtol=1e-12, atol=1e-15), c.name


def test_wright_constants_are_the_papers_combinations():
    """Wright's J1 = I4_33 + m4 xC4^2 is the tip's ZZ about its joint; each body's ZZ collects the masses
    beyond it at its link length (h22's L2^2 m3 + ...), and the first moments group the same way."""
    chain = load_chain("wright", "foot", root="e0")
    bp = base_parameters(chain)
    table = {c.name: c.expression for c in bp.constants}
    s = {k: sp.Symbol(k, real=True) for k in ("Izz4", "cx4", "m4", "Izz3", "cx3", "m3", "px4", "cx2", "m2", "px3",
                                              "Izz2")}
    assert sp.expand(table["ZZ4"] - (s["Izz4"] + s["m4"] * s["cx4"] ** 2)) == 0
    assert sp.expand(table["ZZR3"] - (s["Izz3"] + s["m3"] * s["cx3"] ** 2 + s["m4"] * s["px4"] ** 2)) == 0
    assert sp.expand(table["MXR2"] - (s["m2"] * s["cx2"] + (s["m3"] + s["m4"]) * s["px3"])) == 0
    assert bp.minimal and len(bp.constants) == 11  # 7 per joint, the rest zero for this description


@pytest.mark.parametrize("name", ["wright", "solo12-FL", "prismatic-2"])
def test_the_regressor_form_with_the_constants_is_pinocchios_regressor_times_the_projection(sources, name):
    """Y_base (from the derivation's grouped entries) P = Pinocchio's regressor at random states with the
    root moving, tilted, and joint accelerations: tau = Y_base pi_base for every parameter vector pi. On the
    chain with every inertial number non-zero (the printing's own generic copy of the description), so that
    no constant is structurally zero and Pinocchio's regressor has a column for every one."""
    source, tip, root = sources[name]
    first = derive(source, tip, root=root, parameters="symbolic")
    first.entry("H[1,1]", simplify=True)  # the grouped form through the derivation (it passes its deriver)
    der = readable.generic_derivation(first)[0]
    der.entry("H[1,1]", simplify=True)
    bp = readable.grouped_constants(der)
    assert len(bp.constants) == bp.P.shape[0]
    cols = _regressor_columns(der)
    numeric = base_parameters(der.chain, symbolic=False)
    P = numeric.P[[numeric.names.index(c.name) for c in bp.constants]]
    q, qd, qdd, base = _states(der.chain, 5, seed=2)
    for i in range(len(q)):
        args = (*q[i], *qd[i], *qdd[i], *base.rotation[i].ravel(), *base.omega[i], *base.alpha[i], *base.accel[i])
        Yb = np.column_stack([np.asarray(cols[c.symbol](*args), dtype=float).ravel() if c.symbol in cols
                              else np.zeros(der.n) for c in bp.constants])
        Yp = _pinocchio_regressor(der.chain, q[i], qd[i], qdd[i], base, i)
        assert np.abs(Yb @ P - Yp).max() <= 1e-10 * max(1.0, np.abs(Yp).max()), i


def _regressor_columns(der):
    """tau = H qdd + B products + G (R^T g) - d written as sum over constants of Y_b gamma_b: Y_b as numpy
    functions of (q, qd, qdd, R, omega, alpha, accel), read off the grouped coefficients of the entries (H's
    lower triangle through the symmetric upper entry)."""
    gen, ring, _ = readable.generic_derivation(der)
    numbers = {sp.Symbol(k, real=True): v for k, v in chain_numbers(der.chain).items()}
    n = der.n
    qdd = sp.symbols(f"qdd1:{n + 1}", real=True)
    R = sp.Matrix(3, 3, sp.symbols("R11 R12 R13 R21 R22 R23 R31 R32 R33", real=True))
    gb = R.T * sp.Matrix(der.chain.gravity.tolist())
    cols: dict = {}

    def add(row, name, factor):
        for sym, poly in readable.coefficients(der, name).items():
            cols.setdefault(sym, [sp.S.Zero] * n)
            cols[sym][row] += ring.expr(poly).xreplace(numbers) * factor

    for i in range(n):
        for j in range(n):
            add(i, f"H[{min(i, j) + 1},{max(i, j) + 1}]", qdd[j])
        for c, (a, b) in enumerate(der.products):
            add(i, f"B[{i + 1},{c + 1}]", der.qd[a - 1] * der.qd[b - 1])
        for a in range(3):
            add(i, f"G[{i + 1},{a + 1}]", gb[a])
        add(i, f"d[{i + 1}]", -1)
    args = (*der.q, *der.qd, *qdd, *R, *der.omega, *der.alpha, *der.accel)
    return {s: sp.lambdify(args, sp.Matrix(v), "numpy") for s, v in cols.items()}


def test_bad_samples_are_refused_with_the_value():
    chain = load_chain("wright", "foot", root="e0")
    with pytest.raises(InputError, match="-3"):
        base_parameters(chain, samples=-3)
    assert trigpoly.is_zero({})
