"""Bad inputs of the STriDER analytic forward displacement, its batch entry point and Table 6."""

import math

import numpy as np

from bad_input_cases import Case
from stridyn.errors import InputError, SensingError, SingularityError, UnknownOptionError
from stridyn.strider import PAPER_FEET, Strider, StriderGeometry, forward_displacement_batch, reproduce_table6
from stridyn.strider.forward.analytic import solve
from stridyn.strider.forward.sensing import classify, sensed_from_angles

_TH = np.radians([[-10.0, 59.628, -49.243], [0.802, 34.781, -38.275], [9.817, 61.252, -49.877]])
_222 = ((1, 2), (2, 3), (3, 4))
_ROBOT = []


def _robot():
    if not _ROBOT:
        _ROBOT.append(Strider())
    return _ROBOT[0]


def _batch(sensed=None, feet=PAPER_FEET, **kw):
    if sensed is None:
        sensed = {k: np.array([v, v]) for k, v in sensed_from_angles(_TH, _222).items()}
    return forward_displacement_batch(_robot(), sensed, feet, **kw)


def _nan_angle():
    s = {k: np.array([v, v]) for k, v in sensed_from_angles(_TH, _222).items()}
    s[(1, 3)] = np.array([0.1, math.nan])
    return s


def _ragged():
    s = {k: np.array([v, v]) for k, v in sensed_from_angles(_TH, _222).items()}
    s[(1, 3)] = np.array([0.1, 0.2, 0.3])
    return s


def _foot_on_axis():
    th = np.array([[0.3, math.pi / 2, 0.0], [0.1, 0.6, -0.8], [-0.2, 0.7, -0.9]])
    return solve(StriderGeometry(), classify(sensed_from_angles(th, _222)), PAPER_FEET)


CASES = [
    Case("strider.analytic.solve.feet-nan",
         lambda: solve(StriderGeometry(), classify(sensed_from_angles(_TH, _222)), [[0, 0, 0], [1, 0, 0], [0, math.nan, 0]]),
         InputError, "nan"),
    Case("strider.analytic.solve.feet-shape",
         lambda: solve(StriderGeometry(), classify(sensed_from_angles(_TH, _222)), np.zeros((2, 3))), InputError, "(2, 3)"),
    Case("strider.analytic.solve.foot-on-unsensed-axis", _foot_on_axis, SingularityError, "leg 1"),
    Case("strider.analytic.batch.not-a-mapping", lambda: _batch(sensed=[0.1] * 6), SensingError, "[0.1"),
    Case("strider.analytic.batch.nan-angle", lambda: _batch(sensed=_nan_angle()), InputError, "nan"),
    Case("strider.analytic.batch.ragged", lambda: _batch(sensed=_ragged()), InputError, "sensed[(1, 3)] has 3"),
    Case("strider.analytic.batch.too-few", lambda: _batch(sensed={(1, 2): np.zeros(2), (2, 2): np.zeros(2),
                                                                  (3, 2): np.zeros(2)}), SensingError, "3"),
    Case("strider.analytic.batch.feet-count", lambda: _batch(feet=np.zeros((5, 3, 3))), InputError, "(5, 3, 3)"),
    Case("strider.analytic.batch.verify-option", lambda: _batch(verify="approximate"), UnknownOptionError,
         "approximate"),
    Case("strider.table6.sensed-from", lambda: reproduce_table6(sensed_from="tabel5"), UnknownOptionError, "tabel5"),
]
CASES.append(Case("strider.analytic.batch.angle-columns",
                  lambda: _batch(sensed=([(1, 3), (1, 4), (2, 2), (2, 4), (3, 2), (3, 3)], np.zeros((2, 5)))),
                  InputError, "(2, 5)"))
CASES.append(Case("strider.analytic.solve.pattern-dict",
                  lambda: solve(StriderGeometry(), {(1, 3): 0.1}, PAPER_FEET), SensingError, "(1, 3)"))
