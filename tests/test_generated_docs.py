"""Generated documents are reproducible byte for byte: ``make errata`` and ``make demo`` regenerate
``docs/errata`` and ``docs/figures`` exactly as tracked, so a diff there means a changed result.

Both regenerations run twice into temporary folders (the two runs side by side, two processes); the
two runs must agree with each other and with the tracked files.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _start(argv, cwd):
    return subprocess.Popen([sys.executable, "-m", "stridyn", *argv], cwd=cwd, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)


def _finish(procs):
    for p in procs:
        _, err = p.communicate(timeout=600)
        assert p.returncode == 0, err


@pytest.fixture(scope="module")
def regenerated(tmp_path_factory):
    """Two independent regenerations (what the Makefile runs, into temporary folders)."""
    runs = [tmp_path_factory.mktemp(f"run{k}") for k in (1, 2)]
    procs = []
    for run in runs:  # the same commands as make errata / make demo, with the output folders moved
        procs.append(_start(["errata", "wright", "--out", str(run / "errata")], run))
        procs.append(_start(["errata", "strider", "--out", str(run / "errata")], run))
    _finish(procs)
    procs = [_start(["reproduce", "--no-progress", "--out", str(run / "out"), "--figures", str(run / "figures")], run)
             for run in runs]
    _finish(procs)
    return runs


@pytest.mark.parametrize("folder", ["errata", "figures"])
def test_regenerating_twice_gives_the_same_bytes_as_tracked(regenerated, folder):
    tracked = sorted(p.name for p in (ROOT / "docs" / folder).iterdir() if p.is_file())
    first, second = (sorted(p.name for p in (run / folder).iterdir()) for run in regenerated)
    assert tracked and first == second
    assert set(tracked) <= set(first), f"docs/{folder} files the generator no longer writes: " \
                                       f"{sorted(set(tracked) - set(first))}"
    for name in tracked:
        a, b = ((run / folder / name).read_bytes() for run in regenerated)
        assert a == b, f"{folder}/{name}: two regenerations differ"
        assert a == (ROOT / "docs" / folder / name).read_bytes(), \
            f"docs/{folder}/{name} differs from what the code generates (run make errata / make demo)"


def test_errata_numbers_are_rounded_for_the_report(regenerated):
    import json

    from stridyn.errata import REPORT_DIGITS, ROUNDING_FLOOR

    doc = json.loads((regenerated[0] / "errata" / "wright.json").read_text())
    for rec in doc["records"]:
        x = rec["max_abs_error"]
        if isinstance(x, float) and x != 0.0:
            assert abs(x) >= ROUNDING_FLOOR and float(f"{x:.{REPORT_DIGITS}g}") == x, rec["entry"]
