"""Bad inputs of stridyn.strider (model, poses, inverse and forward displacement, sensing)."""

import functools

import numpy as np

from bad_input_cases import Case, CliCase
from stridyn.errors import (DegenerateGeometryError, InputError, ParameterError, SensingError, UnknownOptionError,
                            UnreachableError, XacroArgumentError)


@functools.lru_cache(maxsize=1)
def _robot():
    from stridyn.strider import Strider

    return Strider()


def _sensed(drop=()):
    from stridyn.strider import PAPER_FEET, PAPER_POSE, inverse_displacement, sensed_from_angles

    return sensed_from_angles(inverse_displacement(_robot(), PAPER_POSE, PAPER_FEET), drop)


def _inverse(**kw):
    from stridyn.strider import PAPER_FEET, PAPER_POSE, inverse_displacement

    args = {"pose": PAPER_POSE, "feet": PAPER_FEET, **kw}
    opts = {k: args.pop(k) for k in ("elbow", "form") if k in args}
    return lambda: inverse_displacement(_robot(), args["pose"], args["feet"], **opts)


def _forward(sensed=None, feet=None, **kw):
    from stridyn.strider import PAPER_FEET, forward_displacement

    return lambda: forward_displacement(_robot(), _sensed() if sensed is None else sensed,
                                        PAPER_FEET if feet is None else feet, **kw)


def _pose(R, p=(0.0, 0.0, 1.0)):
    from stridyn.strider import BodyPose

    return lambda: BodyPose(R, p)


def _geometry(**kw):
    from stridyn.strider import StriderGeometry

    return lambda: StriderGeometry(**kw)


def _angles():
    from stridyn.strider import PAPER_FEET, PAPER_POSE, inverse_displacement

    return inverse_displacement(_robot(), PAPER_POSE, PAPER_FEET)


def _drop(sensed, key):
    return {k: v for k, v in sensed.items() if k != key}


FAR = np.array([[2.5, 0.0, 0.0], [-0.358, 0.62, 0.0], [-0.358, -0.62, 0.0]])

CASES = [
    Case("strider.geometry.zero-L3", _geometry(L3=0.0), ParameterError, "L3"),
    Case("strider.geometry.negative-L2", _geometry(L2=-0.1), ParameterError, "-0.1"),
    Case("strider.geometry.nan-L0", _geometry(L0=float("nan")), ParameterError, "nan"),
    Case("strider.robot.unknown-arg", lambda: __import__("stridyn.strider", fromlist=["Strider"]).Strider(L9=1.0),
         XacroArgumentError, "L9"),
    Case("strider.robot.text-length", lambda: __import__("stridyn.strider", fromlist=["Strider"]).Strider(L3="long"),
         XacroArgumentError, "long"),
    Case("strider.robot.negative-mass", lambda: __import__("stridyn.strider", fromlist=["x"]).Strider(m_body=-1.0),
         ParameterError, "m_body"),
    Case("strider.robot.zero-radius", lambda: __import__("stridyn.strider", fromlist=["x"]).Strider(link_radius=0),
         ParameterError, "link_radius"),
    Case("strider.robot.negative-length", lambda: __import__("stridyn.strider", fromlist=["x"]).Strider(L4=-1.3),
         ParameterError, "L4"),
    Case("strider.pose.reflection", _pose(np.diag([1.0, 1.0, -1.0])), InputError, "reflection"),
    Case("strider.pose.not-orthonormal", _pose(np.diag([1.0, 2.0, 1.0])), InputError, "orthonormal"),
    Case("strider.pose.bad-translation-shape", _pose(np.eye(3), (0.0, 1.0)), InputError, "(2,)"),
    Case("strider.pose.nan-translation", _pose(np.eye(3), (0.0, float("nan"), 1.0)), InputError, "nan"),
    Case("strider.inverse.unreachable", _inverse(feet=FAR), UnreachableError, "leg 1"),
    Case("strider.inverse.feet-shape", _inverse(feet=np.zeros((2, 3))), InputError, "(2, 3)"),
    Case("strider.inverse.feet-inf", _inverse(feet=np.full((3, 3), np.inf)), InputError, "inf"),
    Case("strider.inverse.feet-dtype", _inverse(feet=[["a"] * 3] * 3), InputError, "feet"),
    Case("strider.inverse.elbow", _inverse(elbow="left"), UnknownOptionError, "left"),
    Case("strider.inverse.form", _inverse(form="typo"), UnknownOptionError, "typo"),
    Case("strider.inverse.pose-type", _inverse(pose="upright"), InputError, "str"),
    Case("strider.forward.too-few", lambda: _forward(sensed=dict(list(_sensed().items())[:5]))(), SensingError, "5"),
    Case("strider.forward.leg-without", lambda: _forward(sensed={k: v for k, v in _sensed().items()
                                                                 if k[0] != 2})(), SensingError, "leg 2"),
    Case("strider.forward.joint-index", lambda: _forward(sensed={**_drop(_sensed(), (1, 2)), (1, 5): 0.1})(),
         SensingError, "(1, 5)"),
    Case("strider.forward.leg-index", lambda: _forward(sensed={**_drop(_sensed(), (1, 2)), (4, 2): 0.1})(),
         SensingError, "(4, 2)"),
    Case("strider.forward.nan-angle", lambda: _forward(sensed={**_sensed(), (1, 2): float("nan")})(),
         SensingError, "nan"),
    Case("strider.forward.not-a-mapping", _forward(sensed=[0.1] * 9), SensingError, "list"),
    Case("strider.forward.coincident-feet", _forward(feet=np.zeros((3, 3))), DegenerateGeometryError, "coincident"),
    Case("strider.forward.collinear-feet", _forward(feet=[[0, 0, 0], [1, 0, 0], [2, 0, 0]]),
         DegenerateGeometryError, "collinear"),
    Case("strider.forward.method", _forward(method="guess"), UnknownOptionError, "guess"),
    Case("strider.forward.residual-tol", _forward(residual_tol=-1e-9), InputError, "residual_tol"),
    Case("strider.forward.grid", _forward(method="numeric", grid=1), InputError, "grid"),
    Case("strider.forward.333-needs-all", lambda: _forward(sensed=_sensed(((3, 4),)), method="3-3-3")(),
         SensingError, "3-3-2"),
    Case("strider.pose_from_feet.collinear", lambda: __import__("stridyn.strider", fromlist=["x"]).pose_from_feet(
        [[0, 0, 0], [1, 1, 1], [2, 2, 2]], [[0, 0, 0], [1, 1, 1], [2, 2, 2]]), DegenerateGeometryError, "collinear"),
    Case("strider.classify.duplicate-type", lambda: __import__("stridyn.strider", fromlist=["x"]).classify(
        {**{(leg, j): 0.0 for leg in (1, 2, 3) for j in (2, 3, 4) if (leg, j) != (3, 4)}, (3, "4"): 0.0}),
         SensingError, "'4'"),
    Case("strider.robot.q_from-shape", lambda: _robot().q_from(__import__("stridyn.strider", fromlist=["x"]).PAPER_POSE,
                                                                np.zeros((3, 2))), InputError, "(3, 2)"),
    Case("strider.robot.feet_world-nan", lambda: _robot().feet_world(np.full(16, np.nan)), InputError, "nan"),
    Case("strider.tripod.collinear", lambda: __import__("stridyn.strider", fromlist=["x"]).Tripod(
        _robot(), [[0, 0, 0], [1, 0, 0], [3, 0, 0]]), DegenerateGeometryError, "collinear"),
    Case("strider.finalize.candidates-shape", lambda: __import__("stridyn.strider", fromlist=["x"]).finalize(
        _robot(), __import__("stridyn.strider", fromlist=["x"]).classify(_sensed()),
        __import__("stridyn.strider", fromlist=["x"]).PAPER_FEET, np.zeros((2, 4))), InputError, "candidate_angles"),
    # issue 16: sensing maps from short angle arrays, poses from Pinocchio types, robots and geometries
    Case("strider.sensed_from_angles.two-legs", lambda: __import__("stridyn.strider", fromlist=["x"]).sensed_from_angles(
        _angles()[:2], unsensed=[(1, 2)]), InputError, "(2, 3)"),
    Case("strider.sensed_from_angles.pair-not-iterable", lambda: __import__(
        "stridyn.strider", fromlist=["x"]).sensed_from_angles(_angles(), unsensed=[5]), SensingError, "5"),
    Case("strider.sensed_from_angles.twice", lambda: __import__("stridyn.strider", fromlist=["x"]).sensed_from_angles(
        _angles(), unsensed=[(1, 2), (1, 2)]), SensingError, "twice"),
    Case("strider.pose.se3-and-translation", lambda: _pose(__import__("pinocchio").SE3.Identity(), [0, 0, 1])(),
         InputError, "pin.SE3"),
    Case("strider.pose.homogeneous-last-row", lambda: _pose(np.ones((4, 4)), None)(), InputError, "[1.0, 1.0, 1.0, 1.0]"),
    Case("strider.pose.as_pose-type", lambda: __import__("stridyn.strider.model.pose", fromlist=["x"]).as_pose(3.0),
         InputError, "float"),
    Case("strider.robot.q_from-pose-type", lambda: _robot().q_from("pose", np.zeros((3, 3))), InputError, "str"),
    Case("strider.tripod.robot-type", lambda: __import__("stridyn.strider", fromlist=["x"]).Tripod(
        None, np.eye(3)), ParameterError, "NoneType"),
    Case("strider.feet_in_body.geom-type", lambda: __import__("stridyn.strider", fromlist=["x"]).feet_in_body(
        "geom", np.zeros((3, 3))), ParameterError, "'geom'"),
    Case("strider.pose_from_feet.batches", lambda: __import__("stridyn.strider.model.pose", fromlist=["x"]).rigid_fit(
        np.zeros((2, 3, 3)) + np.eye(3), np.zeros((3, 3, 3)) + np.eye(3)), InputError, "(2,)"),

    # issue 14: per-item inverse displacement, workspace maps, posture paths
    Case("strider.inverse.batch-mismatch", lambda: _inverse(pose=[_paper_pose()] * 3,
                                                            feet=np.stack([FAR, FAR]))(), InputError, "(2, 3, 3)"),
    Case("strider.inverse_all.elbow", lambda: _ws("inverse_displacement_all")(_robot(), _paper_pose(), FAR,
                                                                             elbow="sideways"),
         UnknownOptionError, "sideways"),
    Case("strider.workspace.grid-axis", lambda: _ws("grid")(heave=[0.0]), InputError, "heave"),
    Case("strider.workspace.transform-row", lambda: _ws("pose_map")(_robot(), FAR, _bad_transforms()), InputError,
         "poses[1]"),
    Case("strider.workspace.unsensed-leg", lambda: _ws("pose_map")(_robot(), FAR, [_paper_pose()], unsensed=((4, 2),)),
         InputError, "(4, 2)"),
    Case("strider.workspace.too-few-sensed", lambda: _ws("pose_map")(_robot(), FAR, [_paper_pose()],
                                                                     unsensed=((1, 2), (1, 3), (2, 3), (3, 4))),
         SensingError, "5"),
    Case("strider.workspace.collinear-feet", lambda: _ws("pose_map")(_robot(), [[0, 0, 0], [1, 0, 0], [2, 0, 0]],
                                                                     [_paper_pose()]), DegenerateGeometryError,
         "collinear"),
    Case("strider.workspace.elbow", lambda: _ws("pose_map")(_robot(), FAR, [_paper_pose()], elbow="middle"),
         UnknownOptionError, "middle"),
    Case("strider.posture.steps", lambda: _ws("posture_path")(_robot(), FAR, _paper_pose(), _paper_pose(), steps=0),
         InputError, "steps"),
    Case("strider.posture.threshold", lambda: _ws("posture_path")(_robot(), FAR, _paper_pose(), _paper_pose(),
                                                                  sigma_threshold=-1.0), InputError, "-1"),
    # the study command (registered in stridyn.cli.study's STUDIES)
    CliCase("cli.study.strider-workspace.slice", ("study", "strider-workspace", "--slice", "x=0:1"), "x=0:1"),
    CliCase("cli.study.strider-workspace.fix-axis", ("study", "strider-workspace", "--fix", "heave=1",
                                                     "--scheduler", "serial"), "heave"),
    CliCase("cli.study.strider-workspace.unsensed", ("study", "strider-workspace", "--unsensed", "1,9",
                                                     "--scheduler", "serial"), "(1, 9)"),
    Case("strider.posture.goal-shape", lambda: _ws("posture_path")(_robot(), FAR, _paper_pose(), np.eye(3)),
         InputError, "(3, 3)"),
]


def _ws(name):
    import stridyn.strider.workspace.posture
    import stridyn.strider.workspace.maps
    from stridyn import strider

    return getattr(strider, name, None) or getattr(stridyn.strider.workspace.maps, name)


def _paper_pose():
    from stridyn.strider import PAPER_POSE

    return PAPER_POSE


def _bad_transforms():
    H = np.tile(np.eye(4), (2, 1, 1))
    H[1, 3, 0] = 1.0
    return H


def _batch(sensed_map):
    from stridyn.strider import PAPER_FEET, forward_displacement_batch

    return lambda: forward_displacement_batch(_robot(), sensed_map, PAPER_FEET)


def _tracker(unsensed):
    from stridyn.strider import PAPER_FEET, PoseTracker

    return lambda: PoseTracker(_robot(), PAPER_FEET, unsensed)


# issue 21/22: types, sizes and units through the one validation layer (stridyn._validation)
CASES += [
    Case("strider.forward.numeric-string", lambda: _forward(sensed={**_sensed(), (1, 2): "0.5"})(), SensingError,
         "'0.5'"),
    Case("strider.forward.bool-angle", lambda: _forward(sensed={**_sensed(), (1, 2): True})(), SensingError, "bool"),
    Case("strider.forward.degrees", lambda: _forward(sensed={k: float(np.degrees(v)) for k, v in _sensed().items()})(),
         SensingError, "rad is beyond ±2π: degrees? use np.radians"),
    Case("strider.forward.1e12", lambda: _forward(sensed={k: v + 1e12 for k, v in _sensed().items()})(), SensingError,
         "rad is beyond ±2π"),
    Case("strider.forward.grid-cap", lambda: _forward(sensed=_sensed(((1, 2), (2, 2), (3, 2))), method="numeric",
                                                      grid=10**9)(), InputError,
         "grid=1000000000 is above the cap of 46 for 3 unsensed angle(s)"),
    Case("strider.forward.grid-float", _forward(method="numeric", grid=16.0), InputError, "grid"),
    Case("strider.batch.1e12", lambda: _batch({k: np.array([v + 1e12]) for k, v in _sensed().items()})(), InputError,
         "rad is beyond ±2π"),
    Case("strider.batch.string-array", lambda: _batch({k: np.array([str(v)]) for k, v in _sensed().items()})(),
         InputError, "<U"),
    Case("strider.batch.bool-array", lambda: _batch({k: np.array([True]) for k in _sensed()})(), InputError, "bool"),
    Case("strider.batch.text", lambda: _batch({k: "0.1" for k in _sensed()})(), SensingError, "'0.1'"),
    Case("strider.sensed_from_angles.degrees", lambda: __import__("stridyn.strider", fromlist=["x"]).sensed_from_angles(
        np.degrees(_angles()), [(1, 2), (2, 2), (3, 2)]), InputError, "degrees?"),
    Case("strider.sensed_from_angles.float-pair", lambda: __import__("stridyn.strider", fromlist=["x"]).sensed_from_angles(
        _angles(), [(1.7, 2.2)]), SensingError, "(1.7, 2.2)"),
    Case("strider.tracker.float-pair", _tracker([(1.7, 2.2), (2, 2), (3, 2)]), SensingError,
         "(1.7, 2.2) is not a (leg, joint) pair of integers"),
    Case("strider.tracker.string-reading", lambda: __import__("stridyn.strider", fromlist=["x"]).PoseTracker(
        _robot(), __import__("stridyn.strider", fromlist=["x"]).PAPER_FEET, [(1, 2), (2, 2), (3, 2)]).update(
        {**_sensed(((1, 2), (2, 2), (3, 2))), (1, 3): "0.5"}), SensingError, "'0.5'"),
    Case("strider.posture.steps-cap", lambda: _ws("posture_path")(_robot(), FAR, _paper_pose(), _paper_pose(),
                                                                  steps=10**7), InputError,
         "steps=10000000 is above the cap of 100000"),
    Case("strider.feet_in_body.degrees", lambda: __import__("stridyn.strider", fromlist=["x"]).feet_in_body(
        _robot().geometry, np.full((3, 3), 45.0)), InputError, "45.0 rad"),
]
