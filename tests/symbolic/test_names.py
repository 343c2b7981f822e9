"""Names read from a robot file are data: quotes, triple quotes, backslashes, newlines and unicode in the
robot, link, joint and file names never run as code through derive -> compile -> to_python -> import,
the generated constants hold the names exactly, and the numbers are those of the same chain with plain
names (bit for bit). The emitter's own check refuses a module whose top level is not what it wrote."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from stridyn import descriptions
from stridyn.errors import GenerationError
from stridyn.symbolic import derive, emit

from .names import PLAIN, write_chain


def _payload(marker) -> str:
    return f'open({str(marker)!r}, "w").write("ran")'


def _crafted(marker) -> dict[str, str]:
    code = _payload(marker)
    return {"robot": f'r"""; {code}; """\\', "root": f'base""";{code};"""', "mid": f"up'\n{code}\n'é中",
            "tip": f"tip\\\"\\'\n#{code}", "j1": f'\'\'\'; {code}; \'\'\'', "j2": f"j2\u2028{code}\r\t"}


def _import_standalone(path, name):
    """Import a to_python module (numpy only, as stridyn's C backend imports it)."""
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    mod._USE_NUMBA = False
    spec.loader.exec_module(mod)
    return mod


def _states(n, seed=0):
    from stridyn.symbolic import BaseState

    rng = np.random.default_rng(seed)
    q, qd = rng.uniform(-1, 1, (3, n)) * 0.1, rng.normal(size=(3, n))
    return q, qd, BaseState(omega=rng.normal(size=3), alpha=rng.normal(size=3), accel=rng.normal(size=3))


def _check(tmp_path, names, file_name, backend, plain_values=None):
    marker = tmp_path / "MARKER"
    path = write_chain(tmp_path, file_name, names)
    desc = descriptions.load(str(path))
    tip = desc.model.frames[-1].name
    der = derive(desc, tip)
    f = der.compile(backend)
    q, qd, base = _states(der.n)
    got = f(q, qd, base, with_B=True)
    mod = _import_standalone(der.to_python(tmp_path / "standalone.py"), f"standalone_{abs(hash(tip))}")
    assert not marker.exists(), "a name ran as code"
    assert (mod.ROBOT, mod.ROOT, mod.TIP, mod.JOINTS) == (desc.name, der.chain.root, tip, der.joints)
    assert f.joints == der.joints and f.module.ROOT == der.chain.root
    standalone = mod.evaluate(q, qd, base.packed, np.concatenate([f.gravity, f.parameters]))
    for a, b in zip(standalone, got):
        assert np.allclose(a, b, rtol=1e-13, atol=1e-13)
    if plain_values is not None:
        for a, b in zip(got, plain_values):
            assert np.array_equal(a, b)
    return got


@pytest.fixture(scope="module")
def plain(tmp_path_factory):
    folder = tmp_path_factory.mktemp("plain")
    desc = descriptions.load(str(write_chain(folder, "plain.urdf")))
    f = derive(desc, PLAIN["tip"]).compile("numpy")
    return f(*_states(f.n), with_B=True)


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_crafted_names_in_every_field_and_the_file_name_never_run(tmp_path, backend, plain):
    names = _crafted(tmp_path / "MARKER")
    file_name = f"robot\"\"\"'{_payload(tmp_path / 'MARKER')}\\ é.urdf".replace("/", "∕")
    _check(tmp_path, names, file_name, backend, plain)


def test_a_name_xml_cannot_hold_is_refused_before_anything_runs(tmp_path):
    """XML 1.0 has no form feed: a file naming a joint with one is not a URDF, whatever urdfdom would do."""
    from stridyn.errors import DescriptionError

    names = {**_crafted(tmp_path / "MARKER"), "j2": f"j2\x0c{_payload(tmp_path / 'MARKER')}"}
    path = write_chain(tmp_path, "formfeed.urdf", names)
    with pytest.raises(DescriptionError, match="not well-formed XML"):
        descriptions.load(str(path))
    assert not (tmp_path / "MARKER").exists()


_NAME = st.text(st.characters(blacklist_categories=("Cs", "Cc", "Co", "Cn"), whitelist_characters="\n\t\"'\\"),
                min_size=1, max_size=10).filter(lambda s: s.strip() == s and s not in ("universe", "root_joint"))


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                  HealthCheck.too_slow])
@given(st.lists(_NAME, min_size=6, max_size=6, unique=True), _NAME)
def test_random_unicode_names_never_escape_and_give_identical_numbers(tmp_path, plain, names, file_stem):
    keys = ("robot", "root", "mid", "tip", "j1", "j2")
    file_name = file_stem.replace("/", "_").replace("\x00", "_") + ".urdf"
    sub = tmp_path / f"case{abs(hash((tuple(names), file_stem)))}"
    sub.mkdir()
    _check(sub, dict(zip(keys, names)), file_name, "numpy", plain)


def test_a_module_whose_structure_was_changed_is_refused(tmp_path):
    desc = descriptions.load(str(write_chain(tmp_path, "plain.urdf")))
    der = derive(desc, PLAIN["tip"])
    source = emit.module_source(der)
    emit.check_source(source, der)  # what it wrote passes
    escaped = source.replace(f"ROOT = {der.chain.root!r}", f"ROOT = {der.chain.root!r}; import os")
    with pytest.raises(GenerationError, match="top-level statement"):
        emit.check_source(escaped, der)
    changed = source.replace(f"TIP = {der.chain.tip!r}", "TIP = 'elsewhere'")
    with pytest.raises(GenerationError, match="TIP"):
        emit.check_source(changed, der)
    with pytest.raises(GenerationError, match="parse"):
        emit.check_source(source + '\n"""', der)
