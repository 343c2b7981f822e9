"""numba's disk cache stays true to the sources (stridyn._jit): a kernel compiled with a kernel of another
file is recompiled when that file changes, which numba alone does not do."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import pytest

from stridyn import _jit

CALLEE = "from numba import njit\n\n\n@njit(cache=True)\ndef g():\n    return {value}\n"
CALLER = "from numba import njit\n\nfrom b_jit import g\n\n\n@njit(cache=True)\ndef f():\n    return g() + 0.5\n"
RUN = textwrap.dedent("""
    import sys
    from pathlib import Path
    sys.path.insert(0, sys.argv[1])
    from stridyn import _jit
    if sys.argv[2] == "guard":
        _jit.clear_stale(_jit.kernel_sources(Path(sys.argv[1])))
    import a_jit
    print(a_jit.f())
""")


def _call(folder, guard: bool, env) -> float:
    proc = subprocess.run([sys.executable, "-c", RUN, str(folder), "guard" if guard else "none"],
                          capture_output=True, text=True, timeout=300, env=env)
    assert proc.returncode == 0, proc.stderr
    return float(proc.stdout)


@pytest.mark.parametrize("where", ["beside the sources", "NUMBA_CACHE_DIR"])
def test_a_changed_callee_in_another_file_recompiles_its_caller(tmp_path, where):
    src = tmp_path / "src"
    src.mkdir()
    env = dict(os.environ)
    if where == "NUMBA_CACHE_DIR":
        env["NUMBA_CACHE_DIR"] = str(tmp_path / "numba-cache")
    (src / "a_jit.py").write_text(CALLER)
    (src / "b_jit.py").write_text(CALLEE.format(value="1.0"))
    assert _call(src, True, env) == 1.5

    def compiled():  # every cache file with its modification time
        return {f: f.stat().st_mtime_ns for f in tmp_path.rglob("*.nb[ic]")}

    first = compiled()
    assert first and _call(src, True, env) == 1.5
    assert compiled() == first  # a second process loads what the first compiled into a new cache folder
    (src / "b_jit.py").write_text(CALLEE.format(value="20.0  # changed"))
    assert _call(src, False, env) == 1.5  # numba alone: the caller's stale machine code, the old callee in it
    assert _call(src, True, env) == 20.5  # with the guard: recompiled from the current sources
    assert _call(src, True, env) == 20.5  # and cached again under the new stamp


def test_only_stale_kernel_files_are_removed_and_the_folder_is_stamped(tmp_path):
    src, cache = tmp_path / "pkg", tmp_path / "cache"
    src.mkdir()
    cache.mkdir()
    for name in ("a_jit.py", "b_jit.py", "plain.py"):
        (src / name).write_text(f"# {name}\n")
    kernels = _jit.kernel_sources(src)
    assert [k.name for k in kernels] == ["a_jit.py", "b_jit.py"]
    files = ["a_jit.f-8.py311.nbi", "a_jit.f-8.py311.1.nbc", "b_jit.g-3.py311.nbi", "plain.h-2.py311.nbi",
             "a_jit.cpython-311.pyc"]
    for name in files:
        (cache / name).write_text("x")
    removed = _jit.clear_stale(kernels, folders_of=lambda s: [cache, tmp_path / "missing"])
    assert sorted(p.name for p in removed) == sorted(files[:3])
    assert sorted(p.name for p in cache.iterdir()) == sorted([_jit.STAMP, *files[3:]])
    assert (cache / _jit.STAMP).read_text().strip() == _jit.digest(kernels)
    (cache / files[0]).write_text("x")  # compiled again from the same sources: kept
    assert _jit.clear_stale(kernels, folders_of=lambda s: [cache]) == []
    (src / "b_jit.py").write_text("# changed\n")
    assert [p.name for p in _jit.clear_stale(kernels, folders_of=lambda s: [cache])] == [files[0]]


def test_the_package_kernels_are_the_ones_guarded():
    names = {p.name for p in _jit.kernel_sources()}
    assert {"cases_jit.py", "verify_jit.py", "hessenberg_jit.py", "pose_jit.py"} <= names
    folders = _jit.cache_folders(_jit.kernel_sources()[0])
    assert folders[0].name == "__pycache__" and folders[0].parent == _jit.kernel_sources()[0].parent
