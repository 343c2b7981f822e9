"""Collect the suites, select cases, run them and gather a :class:`Report`.

Selection keeps the baseline of every ratio whose case is selected, so a ratio is always formed from
two measurements of the same run. Suites are found as modules of :mod:`stridyn.bench.suites` (they
ship inside the package, so an installed ``stridyn bench`` works outside the source tree).
"""

from __future__ import annotations

import fnmatch
import importlib
import sys
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from datetime import datetime, timezone

from stridyn.bench.harness import FULL, QUICK, Case, Ratio, Result, Target, Verdict, measure
from stridyn.bench.suite import Suite, Table
from stridyn.errors import StridynError, UnknownOptionError

SCHEMA = "stridyn-bench/1"


def load_suites(names: Iterable[str] | None = None) -> list[Suite]:
    """The suites, in run order.

    Raises:
        StridynError: a suite module is missing or defines no ``SUITE``.
    """
    from stridyn.bench import suites

    out = []
    for name in names or suites.NAMES:
        try:
            mod = importlib.import_module(f"stridyn.bench.suites.{name}")
        except ModuleNotFoundError as exc:
            raise StridynError(f"benchmark suite {name!r} not found ({exc})", name) from None
        suite = getattr(mod, "SUITE", None)
        if not isinstance(suite, Suite):
            raise StridynError(f"benchmark suite module {mod.__name__!r} defines no SUITE", name)
        out.append(suite)
    return out


@dataclass
class Plan:
    """The cases to run (in order) and the ratios and targets that apply to them."""

    cases: list[Case]
    ratios: list[Ratio]
    targets: list[Target]
    suites: list[Suite]


def _matches(pattern: str, name: str) -> bool:
    return name == pattern or name.startswith(pattern + ".") or fnmatch.fnmatchcase(name, pattern)


def plan(only: Sequence[str] | None = None, *, quick: bool = False, suites: list[Suite] | None = None) -> Plan:
    """Choose the cases of a run.

    Args:
        only: case names, dotted prefixes (``"wright"``, ``"wright.eom"``) or shell globs
            (``"*.n10000"``); ``None`` selects every case.
        quick: keep only cases marked quick, except those an ``only`` pattern names and that have no
            quick sibling under it (an explicit request wins).
        suites: defaults to :func:`load_suites`.

    Returns:
        The :class:`Plan`; baselines of selected ratios are added.

    Raises:
        UnknownOptionError: an ``only`` pattern matches no case (the pattern is named).
    """
    suites = load_suites() if suites is None else suites
    every: list[Case] = [c for s in suites for c in s.cases()]
    names = [c.name for c in every]
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise StridynError(f"duplicate benchmark case names: {', '.join(dup)}", dup)
    ratios = [r for s in suites for r in s.ratios()]
    targets = [t for s in suites for t in s.targets()]
    if only:
        chosen: set[str] = set()
        for pattern in only:
            hits = [c for c in every if _matches(pattern, c.name)]
            if not hits:
                raise UnknownOptionError(f"--only {pattern!r} matches no benchmark case (see stridyn bench --list)",
                                         pattern)
            quick_hits = [c for c in hits if c.quick]
            chosen.update(c.name for c in (quick_hits if quick and quick_hits else hits))
    else:
        chosen = {c.name for c in every if c.quick or not quick}
    for r in ratios:  # a ratio's baseline is measured in the same run as its case
        if r.case in chosen:
            chosen.add(r.baseline)
    selected = [c for c in every if c.name in chosen]
    return Plan(selected, [r for r in ratios if r.case in chosen and r.baseline in chosen],
                [t for t in targets if any(n in chosen for n in t.needs)], suites)


@dataclass
class Report:
    """Everything a run measured, ready for the table and the JSON file."""

    mode: str
    machine: dict
    results: list[Result]
    ratios: list[dict]
    missing_ratios: list[dict]
    verdicts: list[tuple[Target, Verdict]]
    tables: list[Table]
    started: str
    duration_s: float
    argv: list[str] = field(default_factory=list)

    def scaling(self) -> dict[str, list[dict]]:
        """Scaling curves: path -> points ``{"N", "per_call_s", "per_unit_s", "q1_s", "q3_s"}`` sorted by N."""
        curves: dict[str, list[dict]] = {}
        for r in self.results:
            if r.ok and r.case.scaling:
                path, n = r.case.scaling
                curves.setdefault(path, []).append({"N": n, "per_call_s": r.per_call.median,
                                                    "q1_s": r.per_call.q1, "q3_s": r.per_call.q3,
                                                    "per_unit_s": r.per_unit.median})
        for pts in curves.values():
            pts.sort(key=lambda p: p["N"])
        return curves

    def to_dict(self) -> dict:
        """The JSON document (schema :data:`SCHEMA`)."""
        return {
            "schema": SCHEMA,
            "mode": self.mode,
            "started": self.started,
            "duration_s": self.duration_s,
            "argv": self.argv,
            "machine": self.machine,
            "cases": [r.to_dict() for r in self.results],
            "ratios": self.ratios,
            "ratios_unavailable": self.missing_ratios,
            "targets": [{"name": t.name, "description": t.description, "verdict": v.status, "detail": v.detail}
                        for t, v in self.verdicts],
            "tables": [t.to_dict() for t in self.tables],
            "scaling": self.scaling(),
        }


def run(the_plan: Plan, *, quick: bool = False, progress: bool = True, argv: list[str] | None = None) -> Report:
    """Measure every case of a plan (progress bar on standard error) and evaluate ratios and targets."""
    from stridyn.bench.machine import machine_info

    budget = QUICK if quick else FULL
    started = datetime.now(timezone.utc).isoformat(timespec="seconds")
    t0 = time.perf_counter()
    results: dict[str, Result] = {}
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(the_plan.cases), unit="case", file=sys.stderr, dynamic_ncols=True, leave=False)
    try:
        for case in the_plan.cases:
            if bar is not None:
                bar.set_description(case.name)
            results[case.name] = measure(case, budget)
            if bar is not None:
                bar.update()
    finally:
        if bar is not None:
            bar.close()
    ratios, missing = [], []
    for r in the_plan.ratios:
        value = r.evaluate(results)
        if value is None:
            why = "; ".join(f"{n}: {results[n].status}" for n in (r.case, r.baseline) if not results[n].ok)
            missing.append({"name": r.name, "case": r.case, "baseline": r.baseline, "reason": why})
        else:
            ratios.append(value)
    verdicts = []
    for t in the_plan.targets:
        v = t.evaluate(results, quick=quick)
        if v is not None:
            verdicts.append((t, v))
    tables = []
    for s in the_plan.suites:
        mine = {n: r for n, r in results.items() if n.split(".")[0] == s.name or n.startswith(s.name + ".")}
        if mine:
            tables.extend(s.tables(results))
    return Report("quick" if quick else "full", machine_info(), list(results.values()), ratios, missing, verdicts,
                  tables, started, time.perf_counter() - t0, list(argv or []))
