"""Bad inputs of the Wright equations of motion, reference, model and errata."""

import numpy as np

from bad_input_cases import Case
from stridyn.errors import InputError, ParameterError, UnknownOptionError
from stridyn.wright import BaseMotion, LegParameters, eom, reference_eom, wright_model
from stridyn.wright.errata import errata

P = LegParameters.example()
Q = np.zeros(4)


def _params(**kw):
    ex = LegParameters.example()
    args = dict(L=ex.L, xc=ex.xc, m=ex.m, inertia=ex.inertia, k=ex.k, X0=ex.X0, g=ex.g)
    args.update(kw)
    return LegParameters(**args)


CASES = [
    Case("wright.eom.q-shape", lambda: eom(P, np.zeros(3), np.zeros(3)), InputError, "(3,)"),
    Case("wright.eom.q-nan", lambda: eom(P, [0.0, np.nan, 0.0, 0.0], Q), InputError, "nan"),
    Case("wright.eom.qd-inf", lambda: eom(P, Q, [0.0, 0.0, np.inf, 0.0]), InputError, "inf"),
    Case("wright.eom.qd-shape-mismatch", lambda: eom(P, np.zeros((2, 4)), np.zeros((3, 4))), InputError, "(3, 4)"),
    Case("wright.eom.q-text", lambda: eom(P, "q", Q), InputError, "'q'"),
    Case("wright.eom.unknown-form", lambda: eom(P, Q, Q, form="printed"), UnknownOptionError, "printed"),
    Case("wright.eom.params-not-legparameters", lambda: eom({"L": 1}, Q, Q), ParameterError, "dict"),
    Case("wright.eom.base-not-basemotion", lambda: eom(P, Q, Q, base=(0, 0, 0)), ParameterError, "(0, 0, 0)"),
    Case("wright.eom.residual-qdd-shape", lambda: eom(P, Q, Q).residual(np.zeros(5), np.zeros(3), np.zeros(3)),
         InputError, "(5,)"),
    Case("wright.eom.residual-tau-size", lambda: eom(P, Q, Q).residual(Q, np.zeros(2), np.zeros(3)), InputError,
         "(2,)"),
    Case("wright.eom.residual-force-nan", lambda: eom(P, Q, Q).residual(Q, np.zeros(3), [0, np.nan, 0]),
         InputError, "nan"),
    Case("wright.reference.q-nan", lambda: reference_eom(P, [np.nan, 0, 0, 0], Q), InputError, "nan"),
    Case("wright.reference.q-shape", lambda: reference_eom(P, np.zeros((2, 5)), np.zeros((2, 5))), InputError,
         "(2, 5)"),
    Case("wright.params.negative-mass", lambda: _params(m=[0.6, -1.5, 1.2, 0.3]), ParameterError, "-1.5"),
    Case("wright.params.zero-length", lambda: _params(L=[0.08, 0.0, 0.4, 0.12]), ParameterError, "L[2]"),
    Case("wright.params.inertia-triangle", lambda: _params(inertia=np.r_[[[1.0, 0.1, 0.1]], P.inertia[1:]]),
         ParameterError, "triangle"),
    Case("wright.params.inertia-negative", lambda: _params(inertia=np.r_[P.inertia[:3], [[-0.01, 0.1, 0.1]]]),
         ParameterError, "-0.01"),
    Case("wright.params.nan-offset", lambda: _params(X0=[0.1, np.nan, 0.0]), ParameterError, "nan"),
    Case("wright.base.nan-omega", lambda: BaseMotion(omega=[0.0, np.nan, 0.0]), InputError, "nan"),
    Case("wright.model.params-type", lambda: wright_model("example"), ParameterError, "example"),
    Case("wright.errata.unknown-entry", lambda: errata(n_samples=1, published={"H[5,1]": "0"}), InputError,
         "H[5,1]"),
    Case("wright.errata.params-type", lambda: errata(n_samples=1, params="example"), ParameterError, "example"),
    Case("wright.errata.negative-seed", lambda: errata(n_samples=1, seed=-3), InputError, "-3"),
    Case("wright.errata.zero-samples", lambda: errata(n_samples=0), InputError, "n_samples"),
]

CASES += [
    Case("wright.errata.planted-syntax-error", lambda: errata(2, published={"H[2,2]": "J3 + m3*("}), InputError,
         "H[2,2]"),
    Case("wright.errata.planted-unknown-symbol", lambda: errata(2, published={"B[4,5]": "m4*xC5"}), InputError,
         "xC5"),
]

# issue 21/22: one validation layer — string and bool arrays refused, degrees caught
CASES += [
    Case("wright.eom.q-string-array", lambda: eom(P, np.array(["0.1", "0.2", "0.3", "0.4"]), Q), InputError, "<U3"),
    Case("wright.eom.q-bool-array", lambda: eom(P, np.array([True, False, True, False]), Q), InputError, "bool"),
    Case("wright.eom.q-degrees", lambda: eom(P, np.array([0.0, 90.0, -45.0, 0.0]), Q), InputError,
         "q[1] = 90.0 rad is beyond ±2π: degrees?"),
    Case("wright.eom.q-degrees-batch", lambda: eom(P, np.array([[0.0] * 4, [0.0, 0.0, 200.0, 0.0]]), np.zeros((2, 4))),
         InputError, "q[1, 2] = 200.0 rad"),
    Case("wright.params.string-lengths", lambda: _params(L=np.array(["0.1", "0.2", "0.3", "0.4"])), ParameterError,
         "<U3"),
    Case("wright.params.bool-masses", lambda: _params(m=[True, True, True, True]), ParameterError, "bool"),
    Case("wright.base.euler-degrees", lambda: BaseMotion(euler=[0.0, 0.0, 30.0]), InputError, "30.0 rad"),
    Case("wright.errata.n-samples-cap", lambda: errata(n_samples=10**9), InputError, "n_samples=1000000000 is above the cap"),
    Case("wright.errata.n-samples-float", lambda: errata(n_samples=20.5), InputError, "float 20.5"),
]
