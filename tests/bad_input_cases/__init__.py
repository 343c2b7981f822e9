"""Rows of the bad-input table (``tests/test_bad_input.py``), one module per area.

Each module defines ``CASES``: a list of :class:`Case`. A case calls a public function (or the CLI)
with one bad argument and states the :mod:`stridyn.errors` type it must raise and a fragment of the
offending value that the message must contain.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

#: A path below an existing file (the Python interpreter): no output can be created there, whoever runs
#: the tests (a missing folder would simply be created: outputs create their folders).
UNDER_A_FILE = str(Path(sys.executable).resolve())
#: An existing folder, where a file was expected.
A_FOLDER = str(Path(sys.executable).resolve().parent)


@dataclass(frozen=True)
class Case:
    """One bad input.

    Attributes:
        id: short test id, e.g. ``"wright.eom.q-nan"``.
        call: zero-argument callable performing the bad call.
        error: the exception type expected (a StridynError subclass).
        fragment: text the message must contain (the offending value or argument name).
    """

    id: str
    call: Callable[[], object]
    error: type
    fragment: str


@dataclass(frozen=True)
class CliCase:
    """A CLI invocation that must exit with status 2 and a one-line message containing ``fragment``."""

    id: str
    argv: tuple[str, ...]
    fragment: str
