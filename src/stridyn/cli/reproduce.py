"""``stridyn reproduce [--out DIR] [--figures DIR] [--json FILE|-] [--quick]``: reproduce both papers
(the job ``make demo`` runs)."""

from __future__ import annotations

import json
import sys

from stridyn.cli._common import add_progress_argument, default_output, output_dir, output_file, progress_on


def register(sub) -> None:
    p = sub.add_parser("reproduce", help="reproduce both papers: tables, errata, figures, HTML scenes",
                       description="Reproduce both papers on the bundled robots: model summaries, Table 5 and "
                                   "Table 6 next to the printed values, the errata of both papers, the figures "
                                   "and static HTML scenes, and a summary of what matched and what did not. "
                                   "Figures are reproducible byte for byte. Measured on the 2-core machine: 78 s "
                                   "with warm caches (after stridyn warmup), 183 s in a fresh environment; --quick "
                                   "saves little (81 s: only the errata sample is smaller).")
    p.add_argument("--out", default=default_output(), metavar="DIR",
                   help="folder for the HTML scenes and the demos' outputs, created if missing "
                        "(default: %(default)s)")
    p.add_argument("--figures", default=default_output("figures"), metavar="DIR",
                   help="folder for the PNG figures, created if missing (default: %(default)s; make demo "
                        "writes docs/figures)")
    p.add_argument("--json", metavar="FILE", default=None,
                   help="also write everything machine-readably to FILE, or to standard output with - "
                        "(the text report then goes to standard error) (default: no JSON)")
    p.add_argument("--quick", action="store_true",
                   help="20 errata samples per entry instead of 200: the same checks, a smoke run (saves a few "
                        "seconds, the rest of the run is unchanged) (default: off, full samples)")
    add_progress_argument(p)
    p.set_defaults(func=run, keeps_working=lambda args: True)


def run(args) -> int:
    from stridyn.reproduce import reproduce

    to_stdout = args.json == "-"
    json_path = (output_file(args.json, "--json", default_name="reproduce.json", stdout_ok=True)
                 if args.json else None)  # before the long run
    out, figures = output_dir(args.out, "--out"), output_dir(args.figures, "--figures")

    def echo(text: str) -> None:
        print(text, file=sys.stderr if to_stdout else sys.stdout)

    report = reproduce(out, figures, quick=args.quick, progress=progress_on(args),
                       echo=echo)
    text = json.dumps(report, indent=1, ensure_ascii=False) + "\n"
    if to_stdout:
        sys.stdout.write(text)
    elif json_path is not None:
        json_path.write_text(text, encoding="utf-8")
        print(f"wrote {json_path}")
    return 0
