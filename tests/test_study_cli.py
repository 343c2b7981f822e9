"""``stridyn study``: the registry of studies adds one parser per importable entry, skips the others."""

from __future__ import annotations

import argparse
import sys
import types

from stridyn.cli import study


def _names(parser: argparse.ArgumentParser) -> set[str]:
    sub = next(a for a in parser._subparsers._group_actions if isinstance(a, argparse._SubParsersAction))
    return set(sub.choices)


def _study_parser(monkeypatch, studies):
    monkeypatch.setattr(study, "STUDIES", studies)
    root = argparse.ArgumentParser()
    study.register(root.add_subparsers(dest="command"))
    return root._subparsers._group_actions[0].choices["study"]


def test_registry_adds_the_wright_studies_and_skips_missing_modules(monkeypatch):
    parser = _study_parser(monkeypatch, {**study.STUDIES, "nowhere": "stridyn.no_such_module:register_study"})
    names = _names(parser)
    assert {"wright-control", "wright-design"} <= names and "nowhere" not in names
    assert study.STUDIES["strider-workspace"] == "stridyn.strider.workspace_study:register_study"


def test_a_plugged_in_study_is_called_with_the_subparsers(monkeypatch):
    mod = types.ModuleType("fake_workspace_study")
    mod.register_study = lambda sub: sub.add_parser("fake-workspace").set_defaults(func=lambda args: 7)
    monkeypatch.setitem(sys.modules, "fake_workspace_study", mod)
    monkeypatch.setattr(study.importlib.util, "find_spec", lambda name: object())
    parser = _study_parser(monkeypatch, {"fake-workspace": "fake_workspace_study:register_study"})
    assert _names(parser) == {"fake-workspace"}
    assert parser.parse_args(["fake-workspace"]).func(None) == 7
