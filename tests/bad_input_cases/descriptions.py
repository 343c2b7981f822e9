"""Bad inputs of stridyn.descriptions and ``stridyn urdf``."""

from bad_input_cases import Case, CliCase
from stridyn import descriptions
from stridyn.errors import DescriptionError, UnknownRobotError, XacroArgumentError

CASES = [
    Case("descriptions.load.unknown-name", lambda: descriptions.load("tripod9000"), UnknownRobotError, "tripod9000"),
    Case("descriptions.load.missing-file", lambda: descriptions.load("/nonexistent/robot.urdf"), DescriptionError,
         "/nonexistent/robot.urdf"),
    Case("descriptions.example.unknown", lambda: descriptions.load_example_robot("robodog"), UnknownRobotError,
         "robodog"),
    Case("descriptions.xacro.unknown-arg", lambda: descriptions.expand_xacro("strider", {"no_such_arg": 1.0}),
         XacroArgumentError, "no_such_arg"),
    Case("descriptions.xacro.nan-arg", lambda: descriptions.expand_xacro("wright", {"L2": float("nan")}),
         XacroArgumentError, "nan"),
    Case("descriptions.xacro.text-for-number", lambda: descriptions.expand_xacro("wright", {"L2": "long"}),
         XacroArgumentError, "long"),
    Case("descriptions.build.bad-urdf", lambda: descriptions.build_models("<robot name='x'><link/></robot>"),
         DescriptionError, "x"),
]

CLI_CASES = [
    CliCase("cli.urdf.unknown-robot", ("urdf", "tripod9000"), "tripod9000"),
    CliCase("cli.urdf.bad-set", ("urdf", "wright", "--set", "L2"), "L2"),
    CliCase("cli.urdf.unknown-arg", ("urdf", "strider", "--set", "zzz=1"), "zzz"),
    CliCase("cli.urdf.unwritable", ("urdf", "wright", "-o", "/nonexistent-dir/x.urdf"), "/nonexistent-dir/x.urdf"),
]
CASES = CASES + CLI_CASES
