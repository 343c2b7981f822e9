"""The compiled module is cached on disk under a name made of what it was generated from: a second
request loads it without deriving; another cache folder (or another description) derives again."""

import importlib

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
    monkeypatch.setattr(importlib.import_module("stridyn.symbolic.derive"), "derive", refuse)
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
