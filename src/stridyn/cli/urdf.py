"""``stridyn urdf ROBOT [--set NAME=VALUE ...] [-o FILE]``: write the expanded URDF."""

from __future__ import annotations

import sys

from stridyn.cli._common import add_robot_argument, output_file, output_name, parse_assignments


def register(sub) -> None:
    p = sub.add_parser("urdf", help="write a robot's URDF (a bundled Xacro expanded, or any robot stridyn loads)",
                       description="Write the URDF of a robot, checked by building it in Pinocchio: a bundled "
                                   "robot's Xacro expanded with argument overrides, an example-robot-data robot "
                                   "or a URDF/Xacro file.")
    add_robot_argument(p)
    p.add_argument("--set", action="append", metavar="NAME=VALUE", default=[],
                   help="override a xacro argument (lengths [m], masses [kg], angles [rad]); repeatable; "
                        "Xacro robots only (default: none, the description's own defaults)")
    p.add_argument("-o", "--output", metavar="FILE", default="-",
                   help="write the URDF to FILE, its folder created if missing; a path ending in / is a folder to "
                        "write ROBOT.urdf into (default: - , standard output)")
    p.set_defaults(func=run, keeps_working=lambda args: args.output != "-")


def run(args) -> int:
    from stridyn.descriptions import load

    path = output_file(args.output, "--output", default_name=output_name(args.robot, ".urdf"), stdout_ok=True)
    robot = load(args.robot, parse_assignments(args.set) or None)  # building it validates the text
    if path is not None:
        path.write_text(robot.urdf)
        print(f"wrote {path} ({robot.model.njoints - 1} joints, nq={robot.model.nq})", file=sys.stderr)
    else:
        sys.stdout.write(robot.urdf)
    return 0
