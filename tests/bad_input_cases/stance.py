"""Bad inputs of stridyn.Stance (construction, inverse and forward displacement) and ``stridyn stance``."""

import functools

import numpy as np

from bad_input_cases import Case, CliCase
from stridyn.errors import (DescriptionError, InputError, SensingError, UnknownOptionError, UnknownRobotError,
                            UnreachableError)

SOLO_FEET = ("FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT")


@functools.lru_cache(maxsize=1)
def _solo():
    import stridyn
    from stridyn.stance.sampling import random_stance

    robot = stridyn.load("solo12")
    q, feet = random_stance(robot, SOLO_FEET, np.random.default_rng(0))
    return robot, q, feet


def _stance(**feet_override):
    import stridyn

    robot, _, feet = _solo()
    return lambda: stridyn.Stance(robot, {**feet, **feet_override})


def _new(source="solo12", feet=None, **kw):
    import stridyn

    return lambda: stridyn.Stance(source, _solo()[2] if feet is None else feet, **kw)


def _forward(sensed=None, drop=(), **kw):
    import stridyn

    def call():
        robot, q, feet = _solo()
        st = stridyn.Stance(robot, feet)
        readings = {n: float(q[robot.model.joints[robot.model.getJointId(n)].idx_q]) for n in st.joints
                    if n not in drop}
        return st.forward_displacement(readings if sensed is None else sensed, **kw)
    return call


def _inverse(pose):
    import stridyn

    return lambda: stridyn.Stance(_solo()[0], _solo()[2]).inverse_displacement(pose)


def _covariance(sigma):
    def call():
        robot, q, feet = _solo()
        import stridyn

        st = stridyn.Stance(robot, feet)
        readings = {n: float(q[robot.model.joints[robot.model.getJointId(n)].idx_q]) for n in st.joints
                    if n != "FL_KFE"}
        return st.forward_displacement(readings).solutions[0].covariance(sigma)
    return call


FOOT = "--foot=FL_FOOT=0.2,0.15,0"

CASES = [
    Case("stance.unknown-robot", _new("no_such_robot"), UnknownRobotError, "no_such_robot"),
    Case("stance.feet-empty", _new(feet={}), InputError, "feet"),
    Case("stance.unknown-frame", _new(feet={"FL_TOE": [0, 0, 0]}), InputError, "'FL_TOE'"),
    Case("stance.base-frame", _new(feet={"base_link": [0, 0, 0]}), InputError, "'base_link' is not on a leg chain"),
    Case("stance.shared-chain", _stance(FL_LOWER_LEG=[0.2, 0.1, 0.0]), InputError, "'FL_LOWER_LEG'"),
    Case("stance.foothold-nan", _stance(FL_FOOT=[0.0, np.nan, 0.0]), InputError, "foothold of 'FL_FOOT'"),
    Case("stance.foothold-shape", _stance(FL_FOOT=[0.0, 0.0]), InputError, "foothold of 'FL_FOOT'"),
    Case("stance.foothold-far", _stance(HR_FOOT=[-5.0, 0.0, 0.0]), UnreachableError, "'HR_FOOT'"),
    Case("stance.contact", _new(contact="patch"), UnknownOptionError, "patch"),
    Case("stance.fixed-base", lambda: __import__("stridyn").Stance(__import__("stridyn").load("solo12", free_flyer=False),
                                                                   {"FL_FOOT": [0, 0, 0]}), DescriptionError, "free-flyer"),
    Case("stance.stability-unknown", _new(stability=("com", "knees")), InputError, "'knees'"),
    Case("stance.stability-empty", _new(stability=()), InputError, "stability criteria"),
    Case("stance.ground-height-nan", _new(ground_height=float("nan")), InputError, "ground_height"),
    Case("stance.reference-joint", _new(reference={"FL_KNEE": 0.0}), InputError, "'FL_KNEE'"),
    Case("stance.forward.unknown-joint", _forward({"FL_KNEE": 0.0}), InputError, "'FL_KNEE'"),
    Case("stance.forward.not-mapping", _forward([("FL_KFE", 0.0)]), SensingError, "mapping"),
    Case("stance.forward.nan", _forward({"FL_KFE": float("nan")}), SensingError, "'FL_KFE'"),
    Case("stance.forward.text", _forward({"FL_KFE": "x"}), SensingError, "'x'"),
    Case("stance.forward.underdetermined", _forward(drop=SOLO_FEET[:0] + ("FL_HAA", "FL_HFE", "FL_KFE", "FR_HAA",
                                                                          "FR_HFE", "FR_KFE", "HL_KFE")),
         SensingError, "sense 1 more joint"),
    Case("stance.forward.residual-tol", _forward(residual_tol=0.0), InputError, "residual_tol"),
    Case("stance.forward.starts", _forward(starts=0), InputError, "starts"),
    Case("stance.covariance.negative", _covariance(-1e-3), InputError, "sigma must be >= 0, got -0.001"),
    Case("stance.covariance.nan", _covariance(float("nan")), InputError, "sigma"),
    Case("stance.covariance.text", _covariance("small"), InputError, "'small'"),
    Case("stance.inverse.bad-rotation", _inverse((np.ones((3, 3)), np.zeros(3))), InputError, "orthonormal"),
    Case("stance.inverse.bad-matrix", _inverse(np.eye(3)), InputError, "pose"),
    Case("stance.inverse.unreachable", _inverse((np.eye(3), np.array([0.0, 0.0, 2.0]))), UnreachableError,
         "cannot reach its foothold"),
]

CASES += [
    CliCase("cli.stance.unknown-robot", ("stance", "no_such_robot", FOOT, "--sensed", "FL_KFE=0"), "no_such_robot"),
    CliCase("cli.stance.bad-foot", ("stance", "solo12", "--foot", "FL_FOOT=1,2", "--sensed", "FL_KFE=0"), "FL_FOOT"),
    CliCase("cli.stance.bad-sensed", ("stance", "solo12", FOOT, "--sensed", "FL_KFE"), "FL_KFE"),
    CliCase("cli.stance.underdetermined", ("stance", "solo12", FOOT, "--sensed", "FL_KFE=-1.6"), "under-determined"),
    CliCase("cli.stance.bad-stability", ("stance", "solo12", FOOT, "--sensed", "FL_KFE=0", "--stability", "com,toes"),
            "toes"),
    CliCase("cli.stance.bad-pose", ("stance", "solo12", "--foot", "FL_FOOT", "--pose", "0,0,0.3"), "--pose"),
    CliCase("cli.stance.broken-not-a-joint", ("stance", "solo12", "--foot", "FL_FOOT", "--foot", "FR_FOOT", "--foot",
                                              "HL_FOOT", "--pose", "0,0,0.25,0,0,0", "--broken", "HR_KFE"), "HR_KFE"),
]

# issue 21/22: one validation layer — strings and booleans are not angles, degrees are caught
CASES += [
    Case("stance.forward.numeric-string", _forward({"FL_KFE": "0.5"}), SensingError, "'0.5'"),
    Case("stance.forward.bool", _forward({"FL_KFE": True}), SensingError, "bool"),
    Case("stance.forward.degrees", _forward({"FL_KFE": 90.0}), SensingError, "90.0 rad is beyond ±2π: degrees?"),
    Case("stance.reference.numeric-string", _new(reference={"FL_KFE": "0.5"}), InputError, "'0.5'"),
    Case("stance.reference.degrees", _new(reference={"FL_KFE": -120.0}), InputError, "-120.0 rad"),
]
