"""``stridyn`` behaves like a Unix tool when its standard output is a pipe that closes early.

``stridyn ... | head -1``: no traceback, no "Exception ignored", exit 0 or 141 (128 + SIGPIPE), and a
command whose product is files still writes them. Each command runs twice through a real pipe: into
``head -1`` (the reader leaves after one line, the race a user sees) and into a pipe whose reader is
already gone (every write fails: the handling is exercised deterministically).
"""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from stridyn.cli import COMMANDS, SIGPIPE_STATUS, _ReaderMayClose, build_parser

OK_STATUS = (0, SIGPIPE_STATUS)


def _cases(tmp):
    out = {
        "help": (["--help"], []),
        "version": (["--version"], []),
        "urdf wright": (["urdf", "wright"], []),
        "urdf solo12": (["urdf", "solo12"], []),
        "errata wright": (["errata", "wright", "--samples", "2", "--out", f"{tmp}/errata"],
                          [f"{tmp}/errata/wright.md", f"{tmp}/errata/wright.json"]),
        "errata strider": (["errata", "strider", "--samples", "2", "--out", f"{tmp}/errata"],
                           [f"{tmp}/errata/strider.md", f"{tmp}/errata/strider.json"]),
        "bench list": (["bench", "--list"], []),
        "view wright html": (["view", "wright", "--no-animation", "--html", f"{tmp}/new/wright.html"],
                             [f"{tmp}/new/wright.html"]),
        "reproduce": (["reproduce", "--quick", "--no-progress", "--out", f"{tmp}/rep", "--figures", f"{tmp}/rep/fig",
                       "--json", "-"], [f"{tmp}/rep/fig/errata_magnitude.png", f"{tmp}/rep/table6_solutions.html"]),
    }
    registered = {name for name in COMMANDS if any(name in a.choices for a in build_parser()._actions
                                                   if hasattr(a, "choices") and isinstance(a.choices, dict))}
    for name in registered:  # every command, also those added later, at least through its help
        out[f"{name} --help"] = ([name, "--help"], [])
    return out


CASE_NAMES = sorted(_cases("T"))
#: the deterministic variant for the commands with their own output code (help is argparse's; a
#: reproduce run is long, and into head its JSON on stdout meets the closed pipe for certain)
CLOSED_NAMES = [n for n in CASE_NAMES if not n.endswith("--help") and n != "reproduce"]


def _check(proc_returncode: int, stderr: str, files, what: str) -> None:
    assert proc_returncode in OK_STATUS or proc_returncode == -13, f"{what}: exit {proc_returncode}\n{stderr}"
    for bad in ("Traceback", "BrokenPipeError", "Exception ignored"):
        assert bad not in stderr, f"{what}: {bad} on stderr:\n{stderr}"
    for f in files:
        assert os.path.getsize(f) > 0, f"{what}: {f} not written"


@pytest.mark.parametrize("name", CASE_NAMES)
def test_piped_into_head(name, tmp_path):
    argv, files = _cases(tmp_path)[name]
    with open(tmp_path / "stderr", "w+") as err:
        writer = subprocess.Popen([sys.executable, "-m", "stridyn", *argv], stdout=subprocess.PIPE, stderr=err)
        head = subprocess.Popen(["head", "-1"], stdin=writer.stdout, stdout=subprocess.PIPE)
        writer.stdout.close()  # head holds the only read end
        first, _ = head.communicate(timeout=300)
        status = writer.wait(timeout=300)
        err.seek(0)
        stderr = err.read()
    assert first.strip(), f"{name}: nothing reached head"
    _check(status, stderr, files, name)


@pytest.mark.parametrize("name", CLOSED_NAMES)
def test_into_a_pipe_whose_reader_is_gone(name, tmp_path):
    argv, files = _cases(tmp_path)[name]
    read_end, write_end = os.pipe()
    os.close(read_end)  # every write to the pipe now fails with EPIPE
    try:
        proc = subprocess.run([sys.executable, "-m", "stridyn", *argv], stdout=write_end, stderr=subprocess.PIPE,
                              text=True, timeout=300)
    finally:
        os.close(write_end)
    _check(proc.returncode, proc.stderr, files, name)


class _Closing:
    """A stream whose reader has left: every write and flush raises BrokenPipeError."""

    def write(self, text):
        raise BrokenPipeError(32, "Broken pipe")

    def flush(self):
        raise BrokenPipeError(32, "Broken pipe")

    def fileno(self):
        raise OSError("not a file")


def test_a_command_that_writes_files_keeps_working_after_the_reader_leaves():
    out = _ReaderMayClose(_Closing(), keeps_working=lambda: True)
    assert out.write("first line\n") == len("first line\n")
    out.write("more\n")
    out.flush()
    assert out.closed_by_reader


def test_a_command_whose_product_is_stdout_stops():
    from stridyn.cli import _StdoutClosed

    out = _ReaderMayClose(_Closing(), keeps_working=lambda: False)
    with pytest.raises(_StdoutClosed):
        out.write("first line\n")
