"""Errata records: one per published entry of a paper, computed by comparing it with Pinocchio.

Both papers' errata use this record format; :func:`write_report` turns a list of records into
``docs/errata/<paper>.md`` and ``docs/errata/<paper>.json``. Records are produced by code
(``stridyn.wright.errata``, ``stridyn.strider.paper.errata``), never typed in by hand.

The written reports are reproducible byte for byte: every number is reported to
:data:`REPORT_DIGITS` significant digits and a magnitude below :data:`ROUNDING_FLOOR` (floating-point
rounding, which can change with the BLAS build or the order of a sum) is reported as 0, so that a diff
in ``docs/errata`` means a changed result (:meth:`ErrataRecord.reported`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Literal

Status = Literal["ok", "wrong", "missing"]

#: Significant digits of the numbers in a written report (Table 5 / 6 angles of 100-odd degrees keep
#: their printed 3 decimals and one more).
REPORT_DIGITS = 6
#: Magnitudes below this are rounding noise and reported as 0 (units of the entry; every entry checked
#: is O(1e-3) or larger, and "ok" means agreement to 1e-9 relative).
ROUNDING_FLOOR = 1e-12


def reported_number(x: float) -> float:
    """``x`` as reports give it: :data:`REPORT_DIGITS` significant digits, 0 below :data:`ROUNDING_FLOOR`."""
    x = float(x)
    if not math.isfinite(x):
        return x
    if abs(x) < ROUNDING_FLOOR:
        return 0.0
    return float(f"{x:.{REPORT_DIGITS}g}")


def _reported(value: Any) -> Any:
    if isinstance(value, bool) or value is None or isinstance(value, (str, int)):
        return value
    if isinstance(value, float):
        return reported_number(value)
    if isinstance(value, dict):
        return {k: _reported(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_reported(v) for v in value]
    try:  # numpy scalars
        return reported_number(float(value))
    except (TypeError, ValueError):
        return value


@dataclass
class ErrataRecord:
    """One published entry and how it compares with the reference.

    Attributes:
        entry: identifier with the paper's 1-based indices, e.g. ``"H[2,2]"``, ``"Table 2 link 2 alpha"``.
        published: the expression or value exactly as printed.
        status: ``"ok"`` (agrees), ``"wrong"`` (disagrees), ``"missing"`` (needed but not printed).
        corrected: the expression or value that agrees with the reference (same as published if ok).
        max_abs_error: largest absolute difference from the reference over the samples (units of the
            entry); ``None`` where no number applies.
        evidence: free-form, machine-readable details (sample counts, residuals, notes).
    """

    entry: str
    published: str
    status: Status
    corrected: str
    max_abs_error: float | None = None
    evidence: dict[str, Any] = field(default_factory=dict)

    def reported(self) -> ErrataRecord:
        """This record with its numbers as reports give them (:func:`reported_number`)."""
        err = None if self.max_abs_error is None else reported_number(self.max_abs_error)
        return ErrataRecord(self.entry, self.published, self.status, self.corrected, err,
                            _reported(dict(self.evidence)))

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        if d["max_abs_error"] is not None and not math.isfinite(d["max_abs_error"]):
            d["max_abs_error"] = str(d["max_abs_error"])
        return d


#: Most random samples one errata computation draws (each a few model evaluations).
MAX_SAMPLES = 100_000


def check_sampling(n_samples, seed) -> tuple[int, int]:
    """``(n_samples, seed)`` of an errata computation as integers: 1 <= n_samples <= :data:`MAX_SAMPLES`,
    seed >= 0.

    Raises:
        InputError: not integers, or out of range (the message names the value).
    """
    from stridyn._validation import as_count, as_int

    return as_count(n_samples, "n_samples", low=1, cap=MAX_SAMPLES, what="samples"), as_int(seed, "seed", low=0)


def summary(records: Sequence[ErrataRecord]) -> dict[str, Any]:
    """Counts per status and the worst error among the wrong entries."""
    wrong = [r for r in records if r.status == "wrong"]
    errs = [r.max_abs_error for r in wrong if r.max_abs_error is not None]
    return {
        "entries": len(records),
        "ok": sum(r.status == "ok" for r in records),
        "wrong": len(wrong),
        "missing": sum(r.status == "missing" for r in records),
        "worst_entry": max(wrong, key=lambda r: r.max_abs_error or 0.0).entry if wrong else None,
        "worst_error": max(errs) if errs else None,
    }


def _fmt_err(x: float | None) -> str:
    return "" if x is None else f"{x:.3g}"


def format_table(records: Sequence[ErrataRecord], *, only_problems: bool = False) -> str:
    """Plain-text table (entry, status, max error, published -> corrected)."""
    rows = [r for r in records if not only_problems or r.status != "ok"]
    w = max([len("entry")] + [len(r.entry) for r in rows])
    lines = [f"{'entry':<{w}}  status   max|err|   published  ->  corrected"]
    for r in rows:
        change = r.published if r.status == "ok" else f"{r.published}  ->  {r.corrected}"
        lines.append(f"{r.entry:<{w}}  {r.status:<7}  {_fmt_err(r.max_abs_error):>9}   {change}")
    s = summary(records)
    lines.append(f"{s['entries']} entries: {s['ok']} ok, {s['wrong']} wrong, {s['missing']} missing"
                 + (f"; worst {s['worst_entry']} ({_fmt_err(s['worst_error'])})" if s["wrong"] else ""))
    return "\n".join(lines)


def _md_cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def to_markdown(records: Sequence[ErrataRecord], title: str, preamble: str = "") -> str:
    """Markdown report: summary, then one table row per entry."""
    s = summary(records)
    out = [f"# {title}", "", "_Generated by `stridyn errata` (`make errata`); do not edit by hand. Errors to 3 "
                             f"significant digits here, {REPORT_DIGITS} in the JSON; below {ROUNDING_FLOOR:g} "
                             "(rounding) shown as 0._", ""]
    if preamble:
        out += [preamble.strip(), ""]
    out += [f"**{s['entries']} entries: {s['ok']} ok, {s['wrong']} wrong, {s['missing']} missing.**", ""]
    out += ["| entry | status | max abs error | published | corrected |", "|---|---|---|---|---|"]
    for r in records:
        out.append(f"| {_md_cell(r.entry)} | {r.status} | {_fmt_err(r.max_abs_error)} | "
                   f"`{_md_cell(r.published)}` | `{_md_cell(r.corrected)}` |")
    notes = [(r.entry, r.evidence.get("note")) for r in records if r.evidence.get("note")]
    if notes:
        out += ["", "## Notes", ""] + [f"- **{_md_cell(e)}**: {n}" for e, n in notes]
    return "\n".join(out) + "\n"


def write_report(records: Sequence[ErrataRecord], paper: str, out_dir: str | Path, *, title: str,
                 preamble: str = "") -> tuple[Path, Path]:
    """Write ``<out_dir>/<paper>.md`` and ``<out_dir>/<paper>.json`` (numbers as :meth:`ErrataRecord.reported`
    gives them, so that the same records always give the same bytes); return both paths."""
    records = [r.reported() for r in records]
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    md, js = out / f"{paper}.md", out / f"{paper}.json"
    md.write_text(to_markdown(records, title, preamble), encoding="utf-8")
    js.write_text(json.dumps({"paper": paper, "summary": summary(records),
                              "records": [r.to_dict() for r in records]}, indent=2) + "\n", encoding="utf-8")
    return md, js
