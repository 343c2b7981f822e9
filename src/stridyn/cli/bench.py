"""``stridyn bench [--quick] [--only NAME ...] [--json FILE] [--plot FILE] [--list]``: time every way of
computing the same thing, as ratios against baselines measured in the same run."""

from __future__ import annotations

import sys
from stridyn.cli._common import add_progress_argument, output_file, progress_on


def register(sub) -> None:
    """Add the ``bench`` sub-command to the ``stridyn`` parser."""
    p = sub.add_parser("bench", help="benchmark the closed-form models against Pinocchio and each other",
                       description="Time each case (median and interquartile range of repeated samples), form "
                                   "speed ratios against baselines measured in the same run, and judge the speed "
                                   "targets. Absolute times are for context; the ratios are the result.")
    p.add_argument("--quick", action="store_true",
                   help="a smoke run of every suite: short budgets (3-7 samples), smaller sweeps, maps and stance "
                        "sets, no cold starts; targets it measures too little for say 'not judged (quick)'; measured "
                        "on the 2-core machine after stridyn warmup, at load 1-3: 103 s of wall time (105 s of "
                        "CPU; at load 12 the same CPU took 24 min of wall time) (default: off, the full run: "
                        "tens of minutes, a 10^6-pose map and a 10^5-point sweep)")
    p.add_argument("--only", nargs="+", action="extend", metavar="NAME", default=[],
                   help="case names, dotted prefixes (wright, wright.eom) or globs ('*.n10000'); the baselines "
                        "of their ratios are added (default: every case)")
    p.add_argument("--json", metavar="FILE", default=None,
                   help="write the results as JSON to FILE, its folder created if missing; a path ending in / is a "
                        "folder to write results.json into (default: none; "
                        "make bench writes benchmarks/results.json)")
    p.add_argument("--plot", metavar="FILE", default=None,
                   help="write the scaling plot to FILE (default: with --json, <FILE stem>_scaling.png beside "
                        "it; else none)")
    p.add_argument("--list", action="store_true", help="list the cases and exit (default: off, run them)")
    add_progress_argument(p)
    p.set_defaults(func=run, keeps_working=lambda args: bool(args.json or args.plot) and not args.list)


def run(args) -> int:
    """Plan, run and report; returns 1 if a case raised, else 0.

    Raises:
        UnknownOptionError: an ``--only`` name matches no case.
        InputError: ``--json`` / ``--plot`` is a folder or lies under a file.
    """
    from stridyn.bench import report as fmt
    from stridyn.bench.runner import plan, run as run_plan

    the_plan = plan(args.only or None, quick=args.quick)
    if args.list:
        for c in the_plan.cases:
            print(f"{c.name:48s} {'quick' if c.quick else 'full '}  {c.description}")
        return 0
    # the one output rule: folders made (and folders given as files refused) before the long run
    json_path = output_file(args.json, "--json", default_name="results.json") if args.json else None
    plot = output_file(args.plot, "--plot", default_name="results_scaling.png") if args.plot else None
    if plot is None and json_path is not None:
        plot = json_path.with_name(json_path.stem + "_scaling.png")
    argv = ["stridyn", "bench", *(["--quick"] if args.quick else []), *(["--only", *args.only] if args.only else []),
            *(["--json", str(json_path)] if json_path else [])]
    suites = sorted({c.name.split(".")[0] for c in the_plan.cases})
    print(f"bench: {len(the_plan.cases)} cases ({', '.join(suites)}), {len(the_plan.ratios)} ratios, "
          f"{len(the_plan.targets)} targets, {'quick' if args.quick else 'full'} run"
          + (f"; results -> {json_path}" if json_path else ""), file=sys.stderr, flush=True)
    rep = run_plan(the_plan, quick=args.quick, progress=progress_on(args), argv=argv)
    print(fmt.format_report(rep))
    if json_path is not None:
        fmt.write_json(rep, json_path)
        print(f"\nwrote {json_path}", file=sys.stderr)
    if plot and rep.scaling():
        fmt.plot_scaling(rep, plot)
        print(f"wrote {plot}", file=sys.stderr)
    errors = [r.case.name for r in rep.results if r.status == "error"]
    if errors:
        print(f"stridyn bench: {len(errors)} case(s) failed: {', '.join(errors)}", file=sys.stderr)
        return 1
    return 0
