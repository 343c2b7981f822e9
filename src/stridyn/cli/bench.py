"""``stridyn bench [--quick] [--only NAME ...] [--json FILE] [--plot FILE] [--list]``: time every way of
computing the same thing, as ratios against baselines measured in the same run."""

from __future__ import annotations

import sys
from pathlib import Path

from stridyn.errors import StridynError


def register(sub) -> None:
    """Add the ``bench`` sub-command to the ``stridyn`` parser."""
    p = sub.add_parser("bench", help="benchmark the closed-form models against Pinocchio and each other",
                       description="Time each case (median and interquartile range of repeated samples), form "
                                   "speed ratios against baselines measured in the same run, and judge the speed "
                                   "targets. Absolute times are for context; the ratios are the result.")
    p.add_argument("--quick", action="store_true", help="short budgets and fewer cases (about a minute)")
    p.add_argument("--only", nargs="+", action="extend", metavar="NAME", default=[],
                   help="case names, dotted prefixes (wright, wright.eom) or globs ('*.n10000'); the baselines "
                        "of their ratios are added")
    p.add_argument("--json", metavar="FILE", help="write the results as JSON here")
    p.add_argument("--plot", metavar="FILE",
                   help="write the scaling plot here (default with --json: <FILE stem>_scaling.png beside it)")
    p.add_argument("--list", action="store_true", help="list the cases and exit")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def _check_writable(path: str | None, what: str) -> None:
    if path is None:
        return
    parent = Path(path).resolve().parent
    if not parent.is_dir():
        raise StridynError(f"cannot write {what} to {path!r}: folder {str(parent)!r} does not exist", path)


def run(args) -> int:
    """Plan, run and report; returns 1 if a case raised, else 0.

    Raises:
        UnknownOptionError: an ``--only`` name matches no case.
        StridynError: the folder of ``--json`` / ``--plot`` does not exist, or a file cannot be written.
    """
    from stridyn.bench import report as fmt
    from stridyn.bench.runner import plan, run as run_plan

    the_plan = plan(args.only or None, quick=args.quick)
    if args.list:
        for c in the_plan.cases:
            print(f"{c.name:48s} {'quick' if c.quick else 'full '}  {c.description}")
        return 0
    plot = args.plot
    if plot is None and args.json:
        plot = str(Path(args.json).with_name(Path(args.json).stem + "_scaling.png"))
    _check_writable(args.json, "benchmark results")
    _check_writable(plot, "the scaling plot")
    argv = ["stridyn", "bench", *(["--quick"] if args.quick else []), *(["--only", *args.only] if args.only else []),
            *(["--json", args.json] if args.json else [])]
    rep = run_plan(the_plan, quick=args.quick, progress=not args.no_progress, argv=argv)
    print(fmt.format_report(rep))
    if args.json:
        fmt.write_json(rep, args.json)
        print(f"\nwrote {args.json}", file=sys.stderr)
    if plot and rep.scaling():
        fmt.plot_scaling(rep, plot)
        print(f"wrote {plot}", file=sys.stderr)
    errors = [r.case.name for r in rep.results if r.status == "error"]
    if errors:
        print(f"stridyn bench: {len(errors)} case(s) failed: {', '.join(errors)}", file=sys.stderr)
        return 1
    return 0
