"""``stridyn reproduce [--out DIR] [--figures DIR] [--json FILE] [--quick]``: reproduce both papers
(the job ``make demo`` runs)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from stridyn.errors import InputError


def register(sub) -> None:
    p = sub.add_parser("reproduce", help="reproduce both papers: tables, errata, figures, HTML scenes",
                       description="Reproduce both papers on the bundled robots: model summaries, Table 5 and "
                                   "Table 6 next to the printed values, the errata of both papers, the figures "
                                   "and static HTML scenes, and a summary of what matched and what did not.")
    p.add_argument("--out", default="out", metavar="DIR", help="folder for the HTML scenes (default out/)")
    p.add_argument("--figures", default="docs/figures", metavar="DIR",
                   help="folder for the PNG figures (default docs/figures/)")
    p.add_argument("--json", metavar="FILE", help="also write everything machine-readably to FILE")
    p.add_argument("--quick", action="store_true", help="fewer errata samples (a smoke run; same checks)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def _check_writable_file(path: str) -> Path:
    p = Path(path)
    if p.is_dir():
        raise InputError(f"--json {path!r} is a folder", path)
    if not p.parent.is_dir():
        raise InputError(f"folder of --json {path!r} does not exist", path)
    return p


def run(args) -> int:
    from stridyn.reproduce import reproduce

    json_path = _check_writable_file(args.json) if args.json else None  # fail before the long run
    for name in ("out", "figures"):
        if Path(getattr(args, name)).is_file():
            raise InputError(f"--{name} {getattr(args, name)!r} is a file, not a folder", getattr(args, name))
    report = reproduce(args.out, args.figures, quick=args.quick,
                       progress=not args.no_progress and sys.stderr.isatty())
    if json_path is not None:
        json_path.write_text(json.dumps(report, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
        print(f"wrote {json_path}")
    return 0
