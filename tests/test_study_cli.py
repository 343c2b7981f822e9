"""``stridyn study``: the registry of studies adds one parser per entry; an entry whose module is missing
is a packaging error that fails loudly, not a study that silently disappears."""

from __future__ import annotations

import argparse
import sys
import types

import pytest

from stridyn.cli import study


def _names(parser: argparse.ArgumentParser) -> set[str]:
    sub = next(a for a in parser._subparsers._group_actions if isinstance(a, argparse._SubParsersAction))
    return set(sub.choices)


def _study_parser(monkeypatch, studies):
    monkeypatch.setattr(study, "STUDIES", studies)
    root = argparse.ArgumentParser()
    study.register(root.add_subparsers(dest="command"))
    return root._subparsers._group_actions[0].choices["study"]


def test_registry_adds_every_study(monkeypatch):
    parser = _study_parser(monkeypatch, dict(study.STUDIES))
    assert _names(parser) == {"wright-control", "wright-design", "strider-workspace", "mujoco-strider",
                                "mujoco-solo", "mujoco-wright"} == set(study.STUDIES)


def test_a_missing_study_module_fails_loudly(monkeypatch):
    with pytest.raises(ModuleNotFoundError, match="no_such_module"):
        _study_parser(monkeypatch, {**study.STUDIES, "nowhere": "stridyn.no_such_module:register_study"})


def test_a_plugged_in_study_is_called_with_the_subparsers(monkeypatch):
    mod = types.ModuleType("fake_workspace_study")
    mod.register_study = lambda sub: sub.add_parser("fake-workspace").set_defaults(func=lambda args: 7)
    monkeypatch.setitem(sys.modules, "fake_workspace_study", mod)
    parser = _study_parser(monkeypatch, {"fake-workspace": "fake_workspace_study:register_study"})
    assert _names(parser) == {"fake-workspace"}
    assert parser.parse_args(["fake-workspace"]).func(None) == 7
