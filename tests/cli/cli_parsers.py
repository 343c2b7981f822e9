"""Every ``stridyn`` parser, nested ones too (``stridyn study wright-control``), for the CLI tests."""

from __future__ import annotations

import argparse

from stridyn.cli import build_parser


def every_parser(prog: str = "stridyn", parser: argparse.ArgumentParser | None = None):
    """``(prog, parser)`` for the top parser and, depth first, every sub-command's."""
    parser = build_parser() if parser is None else parser
    yield prog, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from every_parser(f"{prog} {name}", sub)
