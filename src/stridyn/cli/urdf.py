"""``stridyn urdf ROBOT [--set NAME=VALUE ...] [-o FILE]``: write the expanded URDF."""

from __future__ import annotations

import sys
from pathlib import Path

from stridyn.cli._common import add_robot_argument, parse_assignments


def register(sub) -> None:
    p = sub.add_parser("urdf", help="expand a bundled robot's Xacro to URDF",
                       description="Expand a bundled robot's Xacro description (with argument overrides) "
                                   "to URDF, checked by building it in Pinocchio.")
    add_robot_argument(p)
    p.add_argument("--set", action="append", metavar="NAME=VALUE", default=[],
                   help="override a xacro argument (lengths [m], masses [kg], angles [rad])")
    p.add_argument("-o", "--output", metavar="FILE", help="write here instead of standard output")
    p.set_defaults(func=run)


def run(args) -> int:
    from stridyn.descriptions import load

    robot = load(args.robot, parse_assignments(args.set))  # building it validates the text
    if args.output:
        Path(args.output).write_text(robot.urdf)
        print(f"wrote {args.output} ({robot.model.njoints - 1} joints, nq={robot.model.nq})", file=sys.stderr)
    else:
        sys.stdout.write(robot.urdf)
    return 0
