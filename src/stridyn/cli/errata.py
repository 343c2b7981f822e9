"""``stridyn errata {wright,strider} [--out DIR] [--samples N] [--seed S]``: compute and write errata."""

from __future__ import annotations

import importlib
from pathlib import Path

#: paper name -> module providing ``errata(n_samples=, seed=)`` and ``TITLE`` / ``PREAMBLE``.
PAPERS = {"wright": "stridyn.wright.errata", "strider": "stridyn.strider.errata"}


def register(sub) -> None:
    p = sub.add_parser("errata", help="compare a paper's published equations with Pinocchio",
                       description="Compute the errata of a paper by comparing every published entry "
                                   "with the Pinocchio reference; print a table and write "
                                   "docs/errata/<paper>.md and .json.")
    p.add_argument("paper", choices=tuple(PAPERS))
    p.add_argument("--out", default="docs/errata", metavar="DIR", help="output folder (default docs/errata)")
    p.add_argument("--samples", type=int, default=200, metavar="N", help="random samples per entry")
    p.add_argument("--seed", type=int, default=0)
    p.set_defaults(func=run)


def run(args) -> int:
    from stridyn.errata import format_table, write_report

    mod = importlib.import_module(PAPERS[args.paper])
    records = mod.errata(n_samples=args.samples, seed=args.seed)
    print(format_table(records))
    md, js = write_report(records, args.paper, Path(args.out), title=mod.TITLE, preamble=mod.PREAMBLE)
    print(f"wrote {md} and {js}")
    return 0
