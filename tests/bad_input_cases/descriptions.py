"""Bad inputs of stridyn.descriptions and ``stridyn urdf``."""

from bad_input_cases import UNDER_A_FILE, Case, CliCase
from stridyn import descriptions
from stridyn.errors import DescriptionError, UnknownRobotError, XacroArgumentError

def _urdf_with(mass: float = 1.0, ixx: float = 0.1) -> str:
    """A two-link URDF whose moving link has the given mass [kg] and I_xx [kg m^2] (I_yy = I_zz = 0.1)."""
    return f"""<robot name="probe"><link name="base"/>
      <link name="arm"><inertial><mass value="{mass}"/>
        <inertia ixx="{ixx}" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"""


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
    Case("descriptions.xacro.negative-length", lambda: descriptions.load("strider", {"L3": -0.5}),
         XacroArgumentError, "L3=-0.5"),
    Case("descriptions.xacro.zero-mass", lambda: descriptions.load("wright", {"m2": 0.0}), XacroArgumentError,
         "m2=0.0"),
    Case("descriptions.build.negative-mass", lambda: descriptions.build_models(_urdf_with(mass=-1.0)),
         DescriptionError, "negative mass -1.0"),
    Case("descriptions.build.triangle-inequality", lambda: descriptions.build_models(_urdf_with(ixx=5.0)),
         DescriptionError, "non-physical principal moments"),
    Case("descriptions.build.bad-urdf", lambda: descriptions.build_models("<robot name='x'><link/></robot>"),
         DescriptionError, "x"),
]

CLI_CASES = [
    CliCase("cli.urdf.unknown-robot", ("urdf", "tripod9000"), "tripod9000"),
    CliCase("cli.urdf.bad-set", ("urdf", "wright", "--set", "L2"), "L2"),
    CliCase("cli.urdf.unknown-arg", ("urdf", "strider", "--set", "zzz=1"), "zzz"),
    CliCase("cli.urdf.negative-mass", ("urdf", "wright", "--set", "m2=-1"), "m2=-1.0"),
    CliCase("cli.errata.unknown-paper", ("errata", "nosuchpaper"), "nosuchpaper"),
    CliCase("cli.errata.zero-samples", ("errata", "wright", "--samples", "0"), "0"),
    CliCase("cli.errata.negative-seed", ("errata", "wright", "--samples", "1", "--seed", "-1"), "-1"),
    CliCase("cli.urdf.under-a-file", ("urdf", "wright", "-o", f"{UNDER_A_FILE}/x.urdf"), f"{UNDER_A_FILE}/x.urdf"),
    CliCase("cli.errata.out-under-a-file", ("errata", "wright", "--samples", "1", "--out", f"{UNDER_A_FILE}/e"),
            "is a file, not a folder"),
    CliCase("cli.urdf.unknown-file", ("urdf", "./no-such-robot.urdf"), "no-such-robot.urdf"),
]
CASES = CASES + CLI_CASES
