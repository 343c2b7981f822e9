"""An independent derivation of eq 18 with sympy (Lagrange from the kinematics of eqs 13-17, no
Pinocchio): it must agree with the corrected form, and it decides independently which published
entries are wrong — the errata must say the same."""

import numpy as np
import pytest
import sympy as sp

from stridyn.wright import LegParameters, eom
from stridyn.wright import equations as eqs
from stridyn.wright.errata import errata

q = sp.symbols("q1:5")
qd = sp.symbols("qd1:5")
L = sp.symbols("L1:5")
xc = sp.symbols("xc1:5")
m = sp.symbols("m1:5")
Imom = [sp.symbols(f"I{i}_11 I{i}_22 I{i}_33") for i in range(1, 5)]
u = sp.symbols("u1:4")  # gravity unit vector, link-1 components (e11, e12, e13)
u0 = sp.symbols("w1:4")  # the same in body components e0


@pytest.fixture(scope="module")
def derived():
    c1, s1 = sp.cos(q[0]), sp.sin(q[0])
    A10 = sp.Matrix([[0, 0, 1], [-s1, c1, 0], [-c1, -s1, 0]])  # eq 13

    def Ai(a):  # eq 15
        return sp.Matrix([[sp.cos(a), sp.sin(a), 0], [-sp.sin(a), sp.cos(a), 0], [0, 0, 1]])

    R = [A10.T]
    for i in (1, 2, 3):
        R.append(R[-1] * Ai(q[i]).T)
    # everything in body components e0 (a frame the joints do not move)
    axes = [R[0][:, 0]] + [R[i][:, 2] for i in (1, 2, 3)]  # eqs 14, 16
    joints = [sp.zeros(3, 1)]
    for i in range(3):
        joints.append(joints[-1] + L[i] * R[i][:, 0])
    cms = [joints[i] + xc[i] * R[i][:, 0] for i in range(4)]
    foot = joints[3] + L[3] * R[3][:, 0]
    H = sp.zeros(4, 4)
    V = 0
    for i in range(4):
        Jv = cms[i].jacobian(q)
        Jw = sp.zeros(3, 4)
        for j in range(i + 1):
            Jw[:, j] = axes[j]
        I_link = R[i] * sp.diag(*Imom[i]) * R[i].T
        H += m[i] * Jv.T * Jv + Jw.T * I_link * Jw
        V += -m[i] * (sp.Matrix(u0).T * cms[i])[0]  # per unit g; gravity fixed in e0
    # Christoffel symbols -> coefficient of each product qd_j qd_k (j <= k)
    B = sp.zeros(4, len(eqs.PRODUCTS_CORRECTED))
    for i in range(4):
        for c, (j, k) in enumerate(eqs.PRODUCTS_CORRECTED):
            j, k = j - 1, k - 1
            gam = (sp.diff(H[i, j], q[k]) + sp.diff(H[i, k], q[j]) - sp.diff(H[j, k], q[i])) / 2
            B[i, c] = gam if j == k else 2 * gam
    # differentiate with gravity fixed in the body, then express it in link-1 components u
    grad = sp.Matrix([sp.diff(V, qi) for qi in q]).subs(dict(zip(u0, A10.T * sp.Matrix(u))))
    G = sp.Matrix(4, 3, lambda i, j: sp.diff(grad[i], (u[2], u[0], u[1])[j]))  # eq 18 order e13, e11, e12
    A = (R[3].T * foot.jacobian(q)).T  # F in foot-frame components
    args = (q, L, xc, m, *Imom)
    return {name: sp.lambdify(args, M, "numpy", cse=True) for name, M in (("H", H), ("B", B), ("G", G), ("A", A))}


def _points(n=15, seed=0):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        yield LegParameters.random(rng), rng.uniform(-np.pi, np.pi, 4)


def _true(derived, params, qv):
    args = (qv, params.L, params.xc, params.m, *params.inertia)
    return {k: np.array(f(*args), dtype=float) for k, f in derived.items()}


def test_corrected_form_equals_the_sympy_derivation(derived):
    for params, qv in _points():
        true = _true(derived, params, qv)
        e = eom(params, qv, np.zeros(4))
        for k in ("H", "B", "G", "A"):
            assert np.allclose(getattr(e, k), true[k], rtol=0, atol=1e-12), k


def test_errata_status_agrees_with_the_sympy_derivation(derived):
    """Which printed entries are wrong is decided here from sympy alone, then compared with errata()."""
    wrong_by_sympy = set()
    for params, qv in _points():
        true = _true(derived, params, qv)
        ns = eqs.symbols(params, qv[None])
        for entry in eqs.ENTRIES:
            head, idx = eqs._parse(entry.name)
            if head == "gravity_direction":
                continue
            val = 0.0 if entry.published is None else float(eqs.evaluate(entry.published, ns, 1)[0])
            if abs(val - true[head][idx]) > 1e-9 * max(1.0, np.abs(true[head]).max()):
                wrong_by_sympy.add(entry.name)
    records = {r.entry: r.status for r in errata(n_samples=20, seed=1, include_ik=False)}
    flagged = {name for name, status in records.items() if status != "ok" and name[0] in "HBGA"}
    assert flagged == wrong_by_sympy
    assert wrong_by_sympy  # the paper does have errors
