"""The stridyn command line.

Each sub-command lives in its own module of this package with a ``register(subparsers)`` function
that adds its parser and sets ``func`` (conventions in :mod:`stridyn.cli._common`). Errors from
:mod:`stridyn.errors` end the program with exit status 2 and a one-line message (no traceback), like
argparse's own usage errors. A standard output closed by its reader (``stridyn ... | head -1``) ends
the text output quietly, as in any Unix tool: a command whose product is files finishes writing them
and exits 0; one whose only product is standard output stops with status 141 (128 + SIGPIPE).
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import os
import sys
from collections.abc import Callable

from stridyn.errors import StridynError

#: Sub-command modules, in the order ``stridyn --help`` lists them.
COMMANDS = ("urdf", "errata", "reproduce", "view", "bench", "generate", "stance", "study", "warmup")

#: Exit status of a command stopped because its standard output was closed (a shell reports a
#: process killed by SIGPIPE the same way).
SIGPIPE_STATUS = 128 + 13

DESCRIPTION = ("stridyn: legged-robot models from the literature (Wright's four-link leg, STriDER) checked "
               "against Pinocchio, on the command line. Outputs go where the options say, by default under "
               "./stridyn-out/; every command takes --help.")


def build_parser() -> argparse.ArgumentParser:
    from stridyn import __version__

    parser = argparse.ArgumentParser(prog="stridyn", description=DESCRIPTION)
    parser.add_argument("--version", action="version", version=f"stridyn {__version__}",
                        help="print the version and exit")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True,
                                help="one of the commands below (stridyn COMMAND --help for its options)")
    for name in COMMANDS:
        modname = f"stridyn.cli.{name}"
        if importlib.util.find_spec(modname) is None:
            continue
        importlib.import_module(modname).register(sub)
    return parser


class _StdoutClosed(BaseException):
    """Standard output was closed by its reader and the command has nothing else to produce
    (a BaseException, so that no ``except Exception`` on the way swallows it)."""


class _ReaderMayClose:
    """``sys.stdout`` for a command: a write into a pipe its reader has closed does not raise
    ``BrokenPipeError``; the stream is pointed at the null device instead, and unless the command
    ``keeps_working()`` (it writes files too) the command is stopped (:class:`_StdoutClosed`)."""

    def __init__(self, stream, keeps_working: Callable[[], bool]):
        self._stream = stream
        self.keeps_working = keeps_working
        self.closed_by_reader = False

    def _reader_closed(self) -> None:
        self.closed_by_reader = True
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            try:
                os.dup2(devnull, self._stream.fileno())  # what is still buffered now drains there
            finally:
                os.close(devnull)
        except (OSError, ValueError, AttributeError):
            pass
        if not self.keeps_working():
            raise _StdoutClosed

    def write(self, text: str) -> int:
        if not self.closed_by_reader:
            try:
                return self._stream.write(text)
            except BrokenPipeError:
                self._reader_closed()
        return len(text)

    def writelines(self, lines) -> None:
        for line in lines:
            self.write(line)

    def flush(self) -> None:
        try:
            self._stream.flush()
        except BrokenPipeError:
            if not self.closed_by_reader:
                self._reader_closed()
            try:
                self._stream.flush()  # what was buffered drains to the null device now
            except (BrokenPipeError, OSError, ValueError):
                pass

    def __getattr__(self, name):
        return getattr(self._stream, name)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``stridyn`` console script; returns the exit status."""
    args = None
    out = _ReaderMayClose(sys.stdout, lambda: args is not None and bool(
        getattr(args, "keeps_working", lambda _a: False)(args)))
    saved, sys.stdout = sys.stdout, out
    try:
        try:
            parser = build_parser()
            args = parser.parse_args(argv)
            status = int(args.func(args) or 0)
            out.flush()
            return status
        except StridynError as exc:
            print(f"stridyn {args.command}: error: {exc}", file=sys.stderr)
            return 2
        except (FileNotFoundError, PermissionError, IsADirectoryError, NotADirectoryError) as exc:
            print(f"stridyn {args.command}: error: {exc}", file=sys.stderr)
            return 2
        except KeyboardInterrupt:
            return 130
        except SystemExit as exc:  # argparse: --help, --version, usage errors
            out.flush()
            return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    except _StdoutClosed:
        return SIGPIPE_STATUS
    finally:
        sys.stdout = saved


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
