"""Bad inputs of STriDER's workspace maps and posture paths found by the API sweep
(``tests/test_api_bad_shapes.py``): robot and flag types, unsensed pairs with infinite entries."""

import functools

import numpy as np

from bad_input_cases import Case
from stridyn.errors import InputError, ParameterError, UnknownOptionError

INF_PAIRS = ((1, 2), (2, 3), (3, float("inf")))


@functools.lru_cache(maxsize=1)
def _robot():
    from stridyn.strider import Strider

    return Strider()


def _pose_map(robot=None, **kw):
    from stridyn.strider import PAPER_FEET, PAPER_POSE, pose_map

    return lambda: pose_map(_robot() if robot is None else robot, np.asarray(PAPER_FEET), [PAPER_POSE], **kw)


def _geometry():
    from stridyn.strider import StriderGeometry

    return StriderGeometry()


def _posture(**kw):
    from stridyn.strider import PAPER_FEET, PAPER_POSE, posture_path

    return lambda: posture_path(_robot(), np.asarray(PAPER_FEET), PAPER_POSE, PAPER_POSE, steps=1, **kw)


CASES = [
    Case("strider.workspace.robot-type-on-dask-path", lambda: _pose_map(_geometry(), scheduler="serial")(),
         ParameterError, "StriderGeometry"),
    Case("strider.workspace.progress-flag", _pose_map(progress="yes"), UnknownOptionError, "'yes'"),
    Case("strider.workspace.unsensed-inf", _pose_map(unsensed=INF_PAIRS), InputError, "inf"),
    Case("strider.posture.sensing-inf", _posture(sensing=INF_PAIRS), InputError, "inf"),
]
