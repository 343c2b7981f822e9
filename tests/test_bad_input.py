"""The bad-input table: every public function and CLI command fails loudly on bad input.

Rows live in ``tests/bad_input_cases/<area>.py``; each must raise a :class:`stridyn.errors.StridynError`
subclass whose message names the offending value. CLI rows must exit with status 2 and print one line
(no traceback). They run through :func:`stridyn.cli.main` in this process (the console script's whole
body, without an interpreter start per row); one row also runs as ``python -m stridyn``, so the exit
status and stderr of the real entry point are checked too.
"""

from __future__ import annotations

import importlib
import pkgutil
import subprocess
import sys

import pytest

import bad_input_cases
from bad_input_cases import Case, CliCase
from stridyn.cli import main
from stridyn.errors import StridynError


def _collect(kind):
    rows = []
    for info in sorted(pkgutil.iter_modules(bad_input_cases.__path__), key=lambda m: m.name):
        mod = importlib.import_module(f"bad_input_cases.{info.name}")
        rows += [c for c in getattr(mod, "CASES", []) if isinstance(c, kind)]
    return rows


API_CASES = _collect(Case)
CLI_CASES = _collect(CliCase)


def test_table_is_not_empty():
    assert len(API_CASES) >= 10 and len(CLI_CASES) >= 3


@pytest.mark.parametrize("case", API_CASES, ids=[c.id for c in API_CASES])
def test_api_bad_input(case: Case):
    assert issubclass(case.error, StridynError)
    with pytest.raises(case.error) as info:
        case.call()
    assert case.fragment in str(info.value), f"message {str(info.value)!r} does not name {case.fragment!r}"


def _check_cli(case: CliCase, status: int, stderr: str) -> None:
    assert status == 2, stderr
    lines = [ln for ln in stderr.splitlines() if ln.strip()]
    assert "Traceback" not in stderr
    # one error line naming the value (argparse puts its usage lines before it; our errors print only it)
    assert lines[-1].startswith("stridyn") and case.fragment in lines[-1], stderr
    assert all(ln.startswith(("usage:", " ")) for ln in lines[:-1]), stderr


@pytest.mark.parametrize("case", CLI_CASES, ids=[c.id for c in CLI_CASES])
def test_cli_bad_input(case: CliCase, capsys):
    status = main(list(case.argv))
    _check_cli(case, status, capsys.readouterr().err)


@pytest.mark.parametrize("case", CLI_CASES[:1] + CLI_CASES[-1:], ids=[c.id for c in CLI_CASES[:1] + CLI_CASES[-1:]])
def test_cli_bad_input_through_the_console_entry_point(case: CliCase):
    proc = subprocess.run([sys.executable, "-m", "stridyn", *case.argv], capture_output=True, text=True,
                          timeout=120)
    _check_cli(case, proc.returncode, proc.stderr)
