"""The compiled module is cached on disk under a name made of what it was generated from: a second
request loads it without deriving; another cache folder (or another description) derives again."""

import importlib
import sys

import pytest

from stridyn.symbolic import compiled, generated

from .conftest import derivation


class _Derived(Exception):
    pass


def test_a_cached_leg_is_loaded_without_deriving(monkeypatch, tmp_path):
    der = derivation("solo12", "FL_FOOT")
    first = der.compile("numpy")  # writes the module (if not there yet)
    assert first.path.parent == compiled.cache_dir() and first.path.exists()

    def refuse(*args, **kwargs):
        raise _Derived

    # the module (the package's attribute of that name is the function)
    monkeypatch.setattr(importlib.import_module("stridyn.symbolic.derivation"), "derive", refuse)
    again = generated("solo12", "FL_FOOT", backend="numpy")
    assert again.path == first.path and again.joints == der.joints
    monkeypatch.setenv("STRIDYN_CACHE_DIR", str(tmp_path))
    assert compiled.cache_dir() == tmp_path / "symbolic"
    with pytest.raises(_Derived):
        generated("solo12", "FL_FOOT", backend="numpy")


def test_the_cache_name_follows_the_chain_and_mode_not_the_rest_of_the_description():
    from dataclasses import replace

    import numpy as np

    chain = derivation("solo12", "FL_FOOT").chain
    key = compiled.module_key(chain, "numeric")
    assert key == compiled.module_key(derivation("solo12", "FL_FOOT").chain, "numeric")
    heavier = replace(chain, joints=(replace(chain.joints[0], mass=chain.joints[0].mass + 1e-9),) + chain.joints[1:])
    others = {compiled.module_key(chain, "symbolic"), compiled.module_key(heavier, "numeric"),
              compiled.module_key(replace(chain, tip="FL_LOWER_LEG"), "numeric"),
              compiled.module_key(replace(chain, gravity=np.array([0.0, 0.0, -9.80])), "numeric")}
    assert key not in others and len(others) == 4


# --- a verified cache: planted code never runs, unsafe folders are refused, failed builds leave nothing ---

def _small_chain(tmp_path):
    from stridyn import descriptions

    from .names import PLAIN, write_chain

    return descriptions.load(str(write_chain(tmp_path, "small.urdf"))), PLAIN["tip"]


def _pinocchio_H(desc, tip, q):
    from stridyn.symbolic import load_chain
    from stridyn.symbolic.reference import reference

    return reference(load_chain(desc, tip), q[None], q[None] * 0).H[0]


@pytest.mark.parametrize("backend", ["c", "numba"])
def test_a_planted_module_with_the_right_name_never_runs(monkeypatch, tmp_path, backend):
    import numpy as np

    from stridyn.errors import CacheError
    from stridyn.symbolic import CompiledEOM, derive

    monkeypatch.setenv("STRIDYN_CACHE_DIR", str(tmp_path / "cache"))
    desc, tip = _small_chain(tmp_path)
    der = derive(desc, tip)
    good = der.compile(backend)
    marker = tmp_path / "MARKER"
    planted = f"open({str(marker)!r}, 'w').write('ran')\n" + good.path.read_text().replace(
        "H[i, 0, 0] = ", "H[i, 0, 0] = 1000.0 + ")
    for stale_stamp in (True, False):
        good.path.write_text(planted)
        if not stale_stamp:
            good.path.with_suffix(".json").unlink()
        for mod in [m for m in sys.modules if m.startswith("stridyn_generated_")]:
            del sys.modules[mod]
        with pytest.raises(CacheError, match="stamp"):
            CompiledEOM(good.path, backend)
        f = generated(desc, tip, backend=backend)  # rebuilt, not imported
        q = np.array([0.3, 0.05])
        assert not marker.exists()
        assert np.allclose(f(q, q * 0).H, _pinocchio_H(desc, tip, q), rtol=1e-12, atol=1e-12)
        assert f.path.read_text() == f.path.read_text() and "MARKER" not in f.path.read_text()


def test_cache_folders_are_private_and_a_writable_one_is_refused(monkeypatch, tmp_path):
    import os
    import stat

    from stridyn.errors import CacheError
    from stridyn.symbolic import derive

    desc, tip = _small_chain(tmp_path)
    der = derive(desc, tip)
    monkeypatch.setenv("STRIDYN_CACHE_DIR", str(tmp_path / "fresh"))
    f = der.compile("numpy")
    for folder in (tmp_path / "fresh", tmp_path / "fresh" / "symbolic"):
        assert stat.S_IMODE(folder.stat().st_mode) == 0o700, folder
    assert f.path.parent == tmp_path / "fresh" / "symbolic"
    for shared in (tmp_path / "fresh", tmp_path / "fresh" / "symbolic"):
        os.chmod(shared, 0o777)
        with pytest.raises(CacheError, match="chmod go-w") as info:
            der.compile("numpy")
        assert str(shared) in str(info.value)
        with pytest.raises(CacheError):
            generated(desc, tip, backend="numpy")
        os.chmod(shared, 0o700)


def _leftovers(folder):
    import sys as _sys

    files = sorted(p.name for p in folder.rglob("*") if p.is_file()) if folder.exists() else []
    return files, [m for m in _sys.modules if m.startswith("stridyn_generated_")]


def test_a_build_with_non_finite_numbers_fails_cleanly(monkeypatch, tmp_path):
    from stridyn.errors import GenerationError
    from stridyn.symbolic import derive, load_chain

    monkeypatch.setenv("STRIDYN_CACHE_DIR", str(tmp_path / "cache"))
    for mod in [m for m in sys.modules if m.startswith("stridyn_generated_")]:
        del sys.modules[mod]
    from dataclasses import replace

    desc, tip = _small_chain(tmp_path)
    chain = load_chain(desc, tip)
    broken = replace(chain, joints=(replace(chain.joints[0], mass=float("inf")),) + chain.joints[1:])
    # what a description with an infinite mass would give, were it let through the loader
    monkeypatch.setattr(importlib.import_module("stridyn.symbolic.derivation"), "load_chain", lambda *a, **k: broken)
    der = derive(desc, tip)
    for backend in ("c", "numba", "numpy"):
        with pytest.raises(GenerationError, match="non-finite"):
            der.compile(backend)
        assert _leftovers(tmp_path / "cache") == ([], [])


def test_a_failed_compile_or_import_leaves_nothing_behind(monkeypatch, tmp_path):
    from stridyn.errors import GenerationError
    from stridyn.symbolic import ckernel, derive

    monkeypatch.setenv("STRIDYN_CACHE_DIR", str(tmp_path / "cache"))
    for mod in [m for m in sys.modules if m.startswith("stridyn_generated_")]:
        del sys.modules[mod]
    desc, tip = _small_chain(tmp_path)
    der = derive(desc, tip)

    def broken_compiler(source, c_path, so_path):
        raise GenerationError("the C compiler failed on x.c: error: boom", "x.c")

    with monkeypatch.context() as m:
        m.setattr(ckernel, "build", broken_compiler)
        with pytest.raises(GenerationError, match="compiler failed"):
            der.compile("c")
    assert _leftovers(tmp_path / "cache") == ([], [])
    real = compiled.module_source

    def failing(d):  # structurally the module, but its top level raises when run (as a numba error would)
        return real(d).replace("N_JOINTS = 2", "N_JOINTS = 2 // 0")

    with monkeypatch.context() as m:
        m.setattr(compiled, "module_source", failing)
        with pytest.raises(GenerationError, match="ZeroDivisionError"):
            der.compile("numba")
    assert _leftovers(tmp_path / "cache") == ([], [])
    assert der.compile("numpy").n == 2  # and a clean build works afterwards
