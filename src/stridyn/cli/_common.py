"""Helpers shared by the sub-commands."""

from __future__ import annotations

import argparse
from typing import Any

from stridyn.errors import XacroArgumentError


def parse_assignments(items: list[str] | None) -> dict[str, Any]:
    """Turn ``["L3=0.6", "name=x"]`` into ``{"L3": 0.6, "name": "x"}`` (numbers parsed as float).

    Raises:
        XacroArgumentError: an item is not of the form NAME=VALUE.
    """
    out: dict[str, Any] = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        if not sep or not name:
            raise XacroArgumentError(f"--set expects NAME=VALUE, got {item!r}", item)
        try:
            out[name] = float(value)
        except ValueError:
            out[name] = value
    return out


def add_robot_argument(parser: argparse.ArgumentParser) -> None:
    from stridyn.descriptions import bundled_robots

    parser.add_argument("robot", choices=bundled_robots(), help="bundled robot")
