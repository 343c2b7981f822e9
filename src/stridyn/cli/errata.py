"""``stridyn errata {wright,strider} [--out DIR] [--samples N] [--seed S]``: compute and write errata."""

from __future__ import annotations

import importlib

from stridyn.cli._common import default_output, output_dir

#: paper name -> module providing ``errata(n_samples=, seed=)`` and ``TITLE`` / ``PREAMBLE``.
PAPERS = {"wright": "stridyn.wright.errata", "strider": "stridyn.strider.paper.errata"}
#: Random samples per entry and seed when none are given (what docs/errata/ is generated with).
DEFAULT_SAMPLES, DEFAULT_SEED = 200, 0


def register(sub) -> None:
    p = sub.add_parser("errata", help="compare a paper's published equations with Pinocchio",
                       description="Compute the errata of a paper by comparing every published entry with the "
                                   "Pinocchio reference; print a table and write <paper>.md and <paper>.json "
                                   "(reproducible byte for byte for the same samples and seed).")
    p.add_argument("paper", choices=tuple(PAPERS), help="which paper: wright (four-link leg, eqs 18-43) or "
                                                        "strider (STriDER displacement analysis)")
    p.add_argument("--out", default=default_output("errata"), metavar="DIR",
                   help="folder for <paper>.md and <paper>.json, created if missing (default: %(default)s; "
                        "make errata writes docs/errata)")
    p.add_argument("--samples", type=int, default=DEFAULT_SAMPLES, metavar="N",
                   help="random samples (parameter sets / configurations) per entry (default: %(default)s)")
    p.add_argument("--seed", type=int, default=DEFAULT_SEED, metavar="S",
                   help="seed (>= 0) of the random samples; the same seed gives the same report (default: %(default)s)")
    p.set_defaults(func=run, keeps_working=lambda args: True)


def run(args) -> int:
    from stridyn.errata import format_table, write_report
    from stridyn.errors import InputError

    if args.samples < 1:
        raise InputError(f"--samples must be >= 1, got {args.samples}", args.samples)
    if args.seed < 0:
        raise InputError(f"--seed must be >= 0, got {args.seed}", args.seed)
    out = output_dir(args.out, "--out")
    mod = importlib.import_module(PAPERS[args.paper])
    records = mod.errata(n_samples=args.samples, seed=args.seed)
    md, js = write_report(records, args.paper, out, title=mod.TITLE, preamble=mod.PREAMBLE)
    print(format_table(records))
    print(f"wrote {md} and {js}")
    return 0
