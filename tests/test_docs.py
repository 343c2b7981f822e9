"""The documentation is tested: every example in README.md and docs/*.md runs as printed.

- Every fenced ``python`` block runs with mktestdocs (``check_md_file(..., memory=True)``): the blocks
  of one page share one namespace, in page order, so a later block may use what an earlier one made.
  The blocks carry their own asserts (against Pinocchio, the papers or round trips).
- Every fenced ``bash`` block runs in ``bash -e -u`` (mktestdocs' executor): each command must exit 0.
  They are the quick CLI examples; a command that serves forever or runs for minutes is shown in a
  ``text`` block instead.
- Every fence names its language, so that a runnable block cannot hide in a bare fence.

Each page runs in a fresh working folder (its examples write files where they say).
"""

import os
import re
import subprocess
import sys
from pathlib import Path

import mktestdocs
import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")), ROOT / "benchmarks" / "README.md"]
#: fence languages: the two that run, and the ones that show text (output, synopsis, long commands)
RUN, SHOW = ("python", "bash"), ("text", "pycon", "json", "xml", "toml", "make", "diff")
FENCE = re.compile(r"^```(\S*)", re.M)
#: an absolute path into a home, work or mount folder: exists on one machine only
MACHINE_PATH = re.compile(r"(?<![\w.~-])/(?:work|home|Users|mnt|opt|root|srv)/[\w.-]+")


def _page_id(page: Path) -> str:
    return str(page.relative_to(ROOT))


def _opening_fences(text: str) -> list[str]:
    """The language of every opening fence (closing fences alternate with them)."""
    return FENCE.findall(text)[::2]


@pytest.mark.parametrize("page", PAGES, ids=_page_id)
def test_every_fence_names_its_language(page):
    langs = _opening_fences(page.read_text(encoding="utf-8"))
    bad = [lang or "(bare)" for lang in langs if lang not in RUN + SHOW]
    assert not bad, f"{_page_id(page)}: fences {bad}; use python/bash to run, text for what does not run"


RUNNABLE = [p for p in PAGES if "python" in _opening_fences(p.read_text(encoding="utf-8"))]
SHELL = [p for p in PAGES if "bash" in _opening_fences(p.read_text(encoding="utf-8"))]


@pytest.mark.parametrize("page", RUNNABLE, ids=_page_id)
def test_python_blocks_of_the_page_run(page, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    mktestdocs.check_md_file(page, memory=True)


@pytest.mark.parametrize("page", SHELL, ids=_page_id)
def test_command_line_examples_of_the_page_exit_0(page, tmp_path, monkeypatch):
    # the stridyn of this interpreter's environment first on PATH; its source tree importable
    monkeypatch.setenv("PATH", f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}")
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(filter(None, [str(ROOT / "src"), os.environ.get("PYTHONPATH")])))
    monkeypatch.chdir(tmp_path)
    mktestdocs.check_md_file(page, lang="bash")


def test_the_readme_and_docs_have_runnable_examples():
    assert ROOT / "README.md" in RUNNABLE and len(RUNNABLE) >= 8 and len(SHELL) >= 3


# --- what the text must not say ------------------------------------------------------------------------
def _tracked_text_files():
    names = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    for name in names.splitlines():
        path = ROOT / name
        if path.suffix in (".png", ".jpg", ".ico") or not path.is_file():
            continue
        try:
            yield name, path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue


def test_no_tracked_file_names_a_machine_path():
    hits = [f"{name}: {m.group(0)}" for name, text in _tracked_text_files() for m in MACHINE_PATH.finditer(text)]
    assert not hits, "absolute machine paths (cite papers by reference instead): " + "; ".join(hits)


def test_the_docs_cite_both_papers_by_reference():
    wright = (ROOT / "docs/wright.md").read_text()
    strider = (ROOT / "docs/strider.md").read_text()
    assert "Derivation of Equations of Motion for a Four Link Robotic Leg for Walking Vehicle" in wright
    assert "University of Arkansas at Little Rock" in wright
    assert "DETC2007-34606" in strider and "Ren, I. Morazzani, D. Hong" in strider and "2007" in strider
