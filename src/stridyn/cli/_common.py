"""What every ``stridyn`` sub-command shares: the robot argument, where outputs go, help conventions.

Rules a sub-command module follows (``register(subparsers)`` in ``stridyn/cli/<name>.py``):

- **Robots**: take the robot with :func:`add_robot_argument` and load it with
  :func:`stridyn.load`: a bundled name (``wright``, ``strider``), an example-robot-data name
  (``solo12``, ``talos``, ...) or a URDF/Xacro file all work, and an unknown name is a one-line error.
- **Outputs** (one rule for every command): resolve every output path through :func:`output_file`
  or :func:`output_dir` *before any work*, so that a mistyped path fails in a second, not after a
  long run. Missing folders are created up front; a path ending in ``/`` means a folder (a file
  output then goes inside it under the command's default name); an existing folder given where a
  file is expected is refused; ``"-"`` means standard output where :func:`output_file` allows it. A
  default goes under :data:`OUTPUT_DIR` (``./stridyn-out/``, relative to the working folder);
  ``make demo`` / ``make errata`` pass ``docs/figures`` / ``docs/errata`` explicitly.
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
import contextlib
from pathlib import Path
from typing import Any

import numpy as np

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
    """The folder ``path`` for outputs, created with its parents now (before any work).

    Args:
        path: the folder (relative to the working folder or absolute; a trailing slash changes nothing).
        option: the option it came from (for the message), e.g. ``"--out"``.

    Raises:
        InputError: ``path`` or one of its parents is an existing file.
    """
    p = Path(path)
    _make_folder(p, option, str(path))
    return p


def _make_folder(folder: Path, option: str, given: str) -> None:
    for parent in (folder, *folder.parents):
        if parent.exists() and not parent.is_dir():
            raise InputError(f"{option} {given!r}: {str(parent)!r} is a file, not a folder", given)
    folder.mkdir(parents=True, exist_ok=True)


def _names_folder(path: str) -> bool:
    return path.endswith(("/", "\\")) or path in (".", "..") or path.endswith(("/.", "/.."))


def output_file(path: str | Path, option: str, *, default_name: str | None = None,
                stdout_ok: bool = False) -> Path | None:
    """The file an output goes to, resolved by the one output rule of every command.

    - ``"-"``: standard output (``None`` is returned) where ``stdout_ok``, else refused.
    - a path ending in ``/`` names a folder: the file is ``default_name`` inside it (refused when the
      command has no default name);
    - an existing folder without the trailing slash is refused (the user may have meant a file);
    - otherwise the file itself; its folder is created now, before any work, so that a long run never
      fails at the end on a missing folder.

    Args:
        path: what the user gave (relative to the working folder or absolute).
        option: the option it came from (for the message), e.g. ``"--output"``.
        default_name: the file name used when ``path`` names a folder.
        stdout_ok: whether ``"-"`` (standard output) is allowed.

    Raises:
        InputError: ``path`` is an existing folder (without a trailing slash), a folder where the command
            has no default file name, lies under an existing file, or is ``"-"`` where standard output
            is not allowed.
    """
    text = str(path)
    if text == "-":
        if stdout_ok:
            return None
        raise InputError(f"{option} cannot write to standard output ('-'); give a file", text)
    p = Path(text)
    if _names_folder(text):
        if default_name is None:
            raise InputError(f"{option} {text!r} names a folder; give a file name", text)
        _make_folder(p, option, text)
        return p / default_name
    if p.is_dir():
        hint = f" (write {text.rstrip('/')}/ to put {default_name} inside it)" if default_name else ""
        raise InputError(f"{option} {text!r} is a folder that exists, not a file{hint}", text)
    _make_folder(p.parent, option, text)
    return p


def output_name(source: str, suffix: str, *parts: str) -> str:
    """A default file name for an output about ``source`` (a robot name or a description file):
    ``output_name("solo12", ".py", "FL_FOOT")`` -> ``"solo12_FL_FOOT.py"``,
    ``output_name("legs/my.urdf", ".html")`` -> ``"my.html"``."""
    stem = Path(str(source)).name.split(".")[0]
    return "_".join((stem or "output", *parts)) + suffix


# --- options every long command shares ------------------------------------------------------------------
def add_progress_argument(parser: argparse.ArgumentParser) -> None:
    """``--progress/--no-progress`` (argparse's ``BooleanOptionalAction``): a tqdm bar with an ETA on
    standard error; by default shown when standard error is a terminal. Read it with :func:`progress_on`."""
    parser.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                        help="a progress bar with an estimate of the time left, on standard error "
                             "(default: shown when standard error is a terminal)")


def progress_on(args) -> bool:
    """Whether to show the progress bar (``--progress``/``--no-progress``, else: standard error is a terminal)."""
    import sys

    return bool(args.progress) if args.progress is not None else sys.stderr.isatty()


#: ``--scheduler`` values besides a Dask address: an embedded loopback cluster, or this process.
SCHEDULERS = ("local", "serial")


def add_scheduler_argument(parser: argparse.ArgumentParser) -> None:
    """``--scheduler local|serial|tcp://host:port`` and ``--connect-timeout`` (the same in every study);
    read the scheduler with :func:`sweep_scheduler`."""
    parser.add_argument("--scheduler", metavar="ADDRESS", default="local",
                        help="where the sweep runs: 'local' (an embedded loopback Dask cluster, one worker per "
                             "core), 'serial' (in this process) or the address of a Dask scheduler, "
                             "tcp://host:port (default: %(default)s)")
    parser.add_argument("--connect-timeout", type=float, default=10.0, metavar="S",
                        help="seconds to wait for a scheduler address to answer (default: %(default)s)")


@contextlib.contextmanager
def connected_scheduler(args):
    """The ``--scheduler`` of ``args`` ready to use: ``"local"`` or ``"serial"`` as given, an address as
    a :class:`distributed.Client` connected within ``--connect-timeout`` seconds (closed on exit).

    Raises:
        SchedulerError: the address does not answer, or has no worker, within the timeout.
        UnknownOptionError: a value that is neither of the names nor an address.
    """
    if args.scheduler in SCHEDULERS:
        yield args.scheduler
        return
    from stridyn import sweep

    with sweep._client(args.scheduler, None, args.connect_timeout) as client:  # sweep's own checked connect
        yield client


def sweep_scheduler(value):
    """The ``scheduler=`` of :func:`stridyn.sweep.run` for a :func:`connected_scheduler` value
    (``"local"`` is its ``None``, the embedded cluster)."""
    return None if isinstance(value, str) and value == "local" else value


#: Angle units a command-line angle may carry, and their size in radians.
ANGLE_UNITS = {"deg": float(np.pi / 180.0), "°": float(np.pi / 180.0), "rad": 1.0}


def parse_angle(text: str, what: str) -> float:
    """An angle from the command line, in radians: ``"0.3"`` or ``"0.3rad"`` is 0.3 rad, ``"10deg"``
    (or ``"10°"``) is 10 degrees. A bare number is radians, as everywhere in stridyn.

    Raises:
        InputError: not a finite number with an optional unit.
    """
    s = str(text).strip()
    scale = 1.0
    for unit, size in ANGLE_UNITS.items():
        if s.endswith(unit):
            s, scale = s[: -len(unit)].strip(), size
            break
    try:
        value = float(s)
    except ValueError:
        value = float("nan")
    if not np.isfinite(value):
        raise InputError(f"{what} must be an angle: a number of radians, or of degrees with 'deg' "
                         f"(e.g. 0.17 or 10deg), got {text!r}", text)
    return value * scale
