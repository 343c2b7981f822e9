"""Bad inputs of the equation generator (stridyn.symbolic) and its CLI commands."""

from pathlib import Path

import numpy as np
import pinocchio as pin

from bad_input_cases import Case, CliCase
from stridyn.descriptions import RobotDescription
from stridyn.errors import InputError, UnknownOptionError
from stridyn.symbolic import BaseState, derive, generated
from stridyn.symbolic.table_check import check

SKEW = str(Path(__file__).parents[1] / "symbolic" / "data" / "skew_leg.urdf")


def _ball_leg() -> RobotDescription:
    """A leg whose hip is a spherical joint (URDF has none; Pinocchio models do)."""
    model = pin.Model()
    ff = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root_joint")
    model.appendBodyToJoint(ff, pin.Inertia.FromBox(5.0, 0.4, 0.3, 0.1), pin.SE3.Identity())
    model.addBodyFrame("body", ff, pin.SE3.Identity(), 0)
    ball = model.addJoint(ff, pin.JointModelSpherical(), pin.SE3(np.eye(3), np.array([0.2, 0.1, 0.0])), "ball_hip")
    model.appendBodyToJoint(ball, pin.Inertia.FromCylinder(1.0, 0.03, 0.3), pin.SE3.Identity())
    knee = model.addJoint(ball, pin.JointModelRY(), pin.SE3(np.eye(3), np.array([0.0, 0.0, -0.3])), "knee")
    model.appendBodyToJoint(knee, pin.Inertia.FromCylinder(0.5, 0.02, 0.3), pin.SE3.Identity())
    model.addFrame(pin.Frame("toe", knee, 0, pin.SE3(np.eye(3), np.array([0.0, 0.0, -0.3])), pin.FrameType.OP_FRAME))
    return RobotDescription("ball_leg", "", model, pin.GeometryModel(), pin.GeometryModel())


def _solo():
    return generated("solo12", "FL_FOOT")


Q3 = np.zeros(3)

CASES = [
    Case("symbolic.derive.unknown-tip", lambda: derive("solo12", "FL_TOE"), InputError, "FL_TOE"),
    Case("symbolic.derive.unknown-root", lambda: derive("solo12", "FL_FOOT", root="torso"), InputError, "torso"),
    Case("symbolic.derive.tip-not-below-root", lambda: derive("solo12", "FL_FOOT", root="HR_UPPER_LEG"),
         InputError, "FL_FOOT"),
    Case("symbolic.derive.planar-joint-in-chain", lambda: derive(SKEW, "hand"), InputError, "arm_planar"),
    Case("symbolic.derive.floating-joint-in-chain", lambda: derive(SKEW, "rotor"), InputError, "drone_float"),
    Case("symbolic.derive.spherical-joint-in-chain", lambda: derive(_ball_leg(), "toe"), InputError, "ball_hip"),
    Case("symbolic.derive.free-flyer-in-chain", lambda: derive(SKEW, "foot", root="universe"), InputError,
         "root_joint"),
    Case("symbolic.derive.hold-a-chain-joint", lambda: derive("solo12", "FL_FOOT", hold={"FL_KFE": 0.1}),
         InputError, "FL_KFE"),
    Case("symbolic.derive.hold-off-the-chain", lambda: derive("solo12", "FL_FOOT", hold={"HR_KFE": 0.1}),
         InputError, "HR_KFE"),
    Case("symbolic.derive.hold-outside-limits", lambda: derive("ur5", "wrist_2_link", hold={"wrist_3_joint": 90.0}),
         InputError, "90.0"),
    Case("symbolic.derive.hold-nan", lambda: derive("ur5", "wrist_2_link", hold={"wrist_3_joint": np.nan}),
         InputError, "nan"),
    Case("symbolic.derive.unknown-parameters-mode", lambda: derive("solo12", "FL_FOOT", parameters="half"),
         UnknownOptionError, "half"),
    Case("symbolic.compiled.q-nan", lambda: _solo()(np.array([0.0, np.nan, 0.0]), Q3), InputError, "nan"),
    Case("symbolic.compiled.qd-inf", lambda: _solo()(Q3, np.array([0.0, 0.0, np.inf])), InputError, "inf"),
    Case("symbolic.compiled.batch-nan", lambda: _solo()(np.array([[0.0, 0.1, 0.2], [np.nan, 0, 0]]), np.zeros((2, 3))),
         InputError, "nan"),
    Case("symbolic.compiled.q-shape", lambda: _solo()(np.zeros(4), np.zeros(4)), InputError, "(4,)"),
    Case("symbolic.compiled.q-text", lambda: _solo()("q", Q3), InputError, "'q'"),
    Case("symbolic.compiled.q-string-array", lambda: _solo()(np.array(["0.1", "0.2", "0.3"]), Q3), InputError,
         "<U3"),
    Case("symbolic.compiled.q-string-in-list", lambda: _solo()(["0.1", 0.2, 0.3], Q3), InputError, "'0.1'"),
    Case("symbolic.compiled.qd-bool", lambda: _solo()(Q3, np.array([True, False, True])), InputError, "bool"),
    Case("symbolic.compiled.base-size", lambda: _solo()(np.zeros((2, 3)), np.zeros((2, 3)),
                                                        BaseState(omega=np.zeros((3, 3)))), InputError, "3 states"),
    Case("symbolic.compiled.base-not-basestate", lambda: _solo()(Q3, Q3, base=np.eye(3)), InputError, "BaseState"),
    Case("symbolic.compiled.unknown-parameter", lambda: generated("solo12", "FL_FOOT", parameters="symbolic")(
        Q3, Q3, parameters={"L9": 1.0}), InputError, "L9"),
    Case("symbolic.base.omega-nan", lambda: BaseState(omega=[0.0, np.nan, 0.0]), InputError, "nan"),
    Case("symbolic.base.not-a-rotation", lambda: BaseState(rotation=2 * np.eye(3)), InputError, "orthonormal"),
    Case("symbolic.check.unknown-symbol", lambda: check({"H[1,1]": "Lthigh*cos(q2)"}, "solo12", "FL_FOOT"),
         InputError, "H[1,1]"),
    Case("symbolic.check.syntax-error", lambda: check({"B[2,1]": "cos(q2) *"}, "solo12", "FL_FOOT"),
         InputError, "B[2,1]"),
    Case("symbolic.check.entry-out-of-range", lambda: check({"H[4,1]": "0"}, "solo12", "FL_FOOT"), InputError,
         "H[4,1]"),
]

CASES += [
    CliCase("cli.generate.unknown-tip", ("generate", "solo12", "--tip", "FL_TOE"), "FL_TOE"),
    CliCase("cli.generate.hold-without-value", ("generate", "ur5", "--tip", "wrist_2_link", "--hold", "wrist_3_joint"),
            "wrist_3_joint"),
    CliCase("cli.check-eom.missing-table", ("check-eom", "no_such_table.txt", "--source", "solo12", "--tip",
                                            "FL_FOOT"), "no_such_table.txt"),
]
