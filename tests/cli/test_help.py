"""Every option of every ``stridyn`` command says what it does and its default, in plain text.

The parser is walked as built (``stridyn.cli.build_parser``), so commands added later are checked too.
"""

from __future__ import annotations

import argparse
import re

import pytest

from cli_parsers import every_parser

#: reStructuredText / Sphinx markup that must not reach a terminal
RST = re.compile(r"``|:(?:func|class|mod|meth|data|attr|exc):`|\\\\")


PARSERS = list(every_parser())


def _expanded(action: argparse.Action) -> str:
    params = {**vars(action), "prog": "stridyn", "default": action.default}
    if action.choices is not None:
        params["choices"] = ", ".join(map(str, action.choices))
    return (action.help or "") % params


def test_every_registered_command_is_walked():
    names = {name for name, _ in PARSERS}
    assert {"stridyn urdf", "stridyn errata", "stridyn reproduce", "stridyn view", "stridyn bench"} <= names


@pytest.mark.parametrize("name, parser", PARSERS, ids=[n for n, _ in PARSERS])
def test_every_option_says_what_it_does_and_its_default(name, parser):
    assert parser.description and not RST.search(parser.description), f"{name}: description {parser.description!r}"
    for action in parser._actions:
        if isinstance(action, (argparse._HelpAction, argparse._VersionAction)):
            continue
        label = "/".join(action.option_strings) or action.dest
        text = _expanded(action)
        assert text.strip() and action.help is not argparse.SUPPRESS, f"{name} {label}: no help"
        assert not RST.search(text), f"{name} {label}: reStructuredText in help {text!r}"
        if action.option_strings and not action.required:  # optional options have defaults to state
            assert "default" in text, f"{name} {label}: help does not state the default: {text!r}"
            if action.default not in (None, False, [], argparse.SUPPRESS):
                assert str(action.default) in text, f"{name} {label}: default {action.default!r} not in {text!r}"
        elif action.option_strings:  # a required option has no default: its help says it is required
            assert "required" in text, f"{name} {label}: required option whose help does not say so: {text!r}"


@pytest.mark.parametrize("name, parser", PARSERS, ids=[n for n, _ in PARSERS])
def test_rendered_help_is_plain_text(name, parser):
    text = parser.format_help()
    assert not RST.search(text), f"{name} --help shows markup:\n{text}"
