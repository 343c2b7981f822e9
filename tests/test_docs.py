"""Tracked documents cite papers by reference, never by a path on someone's machine."""

import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: an absolute path into a home, work or mount folder: exists on one machine only
MACHINE_PATH = re.compile(r"(?<![\w.~-])/(?:work|home|Users|mnt|opt|root|srv)/[\w.-]+")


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
