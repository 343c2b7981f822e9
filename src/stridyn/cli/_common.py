"""What every ``stridyn`` sub-command shares: the robot argument, where outputs go, help conventions.

Rules a sub-command module follows (``register(subparsers)`` in ``stridyn/cli/<name>.py``):

- **Robots**: take the robot with :func:`add_robot_argument` and load it with
  :func:`stridyn.load`: a bundled name (``wright``, ``strider``), an example-robot-data name
  (``solo12``, ``talos``, ...) or a URDF/Xacro file all work, and an unknown name is a one-line error.
- **Outputs**: a file or folder the user names is used as given (missing parent folders are
  created); a default goes under :data:`OUTPUT_DIR` (``./stridyn-out/``, relative to the working
  folder). Resolve every output through :func:`output_file` / :func:`output_dir` (``"-"`` means
  standard output where :func:`output_file` allows it). ``make demo`` / ``make errata`` pass
  ``docs/figures`` / ``docs/errata`` explicitly.
- **Standard output** may be a pipe closed early (``stridyn ... | head -1``). :func:`stridyn.cli.main`
  handles it like a Unix tool: no traceback, exit 0, or 141 (128 + SIGPIPE) when standard output was
  the command's only product. A command that also writes files sets
  ``parser.set_defaults(keeps_working=lambda args: True)`` (or a test on its arguments): the rest of
  its text output is dropped and its files are still written.
- **Help**: every option says what it does and its default (``%(default)s`` or words); plain text,
  no reStructuredText markup. ``tests/cli/test_help.py`` walks the parser and checks both.
- **Errors**: raise :mod:`stridyn.errors` types; ``main`` turns them into exit status 2 and one line.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from stridyn.errors import InputError, XacroArgumentError

#: What every robot-file argument's help says about trust (docs/security.md).
XACRO_NOTE = ("a .xacro file is a program: loading one runs the Python in its expressions, in a child process "
              "limited to 30 s and 1024 MiB (STRIDYN_XACRO_TIMEOUT, STRIDYN_XACRO_MEMORY_MIB); a .urdf file runs "
              "nothing")

#: Folder (relative to the working folder) where outputs go when the user names none.
OUTPUT_DIR = Path("stridyn-out")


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


def add_robot_argument(parser: argparse.ArgumentParser, *, what: str = "robot") -> None:
    """Add the positional ``ROBOT``: a bundled name, an example-robot-data name or a URDF/Xacro file
    (anything :func:`stridyn.load` takes; an unknown one is reported when it is loaded). Its help says
    that a .xacro is a program (:data:`XACRO_NOTE`)."""
    from stridyn.descriptions import bundled_robots

    parser.add_argument("robot", metavar="ROBOT",
                        help=f"{what}: a bundled robot ({', '.join(bundled_robots())}), an example-robot-data "
                             "robot (solo12, anymal, talos, ur5, ...; stridyn.descriptions.robot_names() lists "
                             f"them) or a URDF/Xacro file; {XACRO_NOTE}")


def default_output(*parts: str) -> str:
    """The default path of an output, under :data:`OUTPUT_DIR` (as a string, for argparse defaults)."""
    return str(OUTPUT_DIR.joinpath(*parts))


def output_dir(path: str | Path, option: str) -> Path:
    """The folder ``path`` for outputs, created with its parents if missing.

    Args:
        path: the folder (relative to the working folder or absolute).
        option: the option it came from (for the message), e.g. ``"--out"``.

    Raises:
        InputError: ``path`` or one of its parents is an existing file.
    """
    p = Path(path)
    _make_folder(p, option, p)
    return p


def _make_folder(folder: Path, option: str, given: Path) -> None:
    for parent in (folder, *folder.parents):
        if parent.exists() and not parent.is_dir():
            raise InputError(f"{option} {str(given)!r}: {str(parent)!r} is a file, not a folder", str(given))
    folder.mkdir(parents=True, exist_ok=True)


def output_file(path: str | Path, option: str, *, stdout_ok: bool = False) -> Path | None:
    """The file ``path`` for an output, its folder created if missing; ``None`` for ``"-"`` (standard
    output) when ``stdout_ok``.

    Raises:
        InputError: ``path`` is a folder, one of its parents is a file, or ``"-"`` where standard
            output is not allowed.
    """
    if str(path) == "-":
        if stdout_ok:
            return None
        raise InputError(f"{option} cannot write to standard output ('-'); give a file", str(path))
    p = Path(path)
    if p.is_dir():
        raise InputError(f"{option} {str(path)!r} is a folder, not a file", str(path))
    _make_folder(p.parent, option, p)
    return p
