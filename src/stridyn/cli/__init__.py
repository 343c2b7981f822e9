"""The ``stridyn`` command line.

Each sub-command lives in its own module of this package with a ``register(subparsers)`` function
that adds its parser and sets ``func``. Errors from :mod:`stridyn.errors` end the program with exit
status 2 and a one-line message (no traceback), like argparse's own usage errors.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import sys

from stridyn.errors import StridynError

#: Sub-command modules, in the order ``stridyn --help`` lists them.
COMMANDS = ("urdf", "errata", "reproduce", "view", "bench", "generate", "stance", "study")


def build_parser() -> argparse.ArgumentParser:
    from stridyn import __version__

    parser = argparse.ArgumentParser(prog="stridyn", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"stridyn {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMANDS:
        modname = f"stridyn.cli.{name}"
        if importlib.util.find_spec(modname) is None:
            continue
        importlib.import_module(modname).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``stridyn`` console script; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except StridynError as exc:
        print(f"stridyn {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except (FileNotFoundError, PermissionError, IsADirectoryError) as exc:
        print(f"stridyn {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
