"""The benchmark harness: cases, timing, ratios and targets.

A :class:`Case` is one way of computing something (a setup that builds its inputs, a call that is
timed, and how many units of work one call does). :func:`measure` times it with
``time.perf_counter_ns``: warm-up calls, a calibrated number of calls per sample so that one sample
lasts long enough for the clock, the garbage collector paused, repeats until a time budget is spent.
A :class:`Ratio` divides a baseline's time per unit by a case's, both measured in the same run; a
:class:`Target` turns results into a verdict ("met" / "not met"), never a test assertion; a target that
a ``--quick`` run measures too little for (a recall over a handful of poses, a count that needs 200
stances) says "not judged (quick)" there instead of a verdict it has no evidence for.
"""

from __future__ import annotations

import gc
import importlib
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from stridyn.bench.stats import Summary, speed_ratio, summarize


class Unavailable(Exception):
    """The API a case times does not exist (yet) in this checkout; the case is reported, not faked."""


def require(module: str, *names: str) -> list[Any]:
    """Import ``module`` and fetch ``names`` from it, or raise :class:`Unavailable` saying which is missing.

    Args:
        module: dotted module name, e.g. ``"stridyn.wright"``.
        names: attributes that must exist in it.

    Returns:
        The attributes, in order.

    Raises:
        Unavailable: the module cannot be imported because it (or a submodule) does not exist, or an
            attribute is missing.
    """
    try:
        mod = importlib.import_module(module)
    except ModuleNotFoundError as exc:
        raise Unavailable(f"{module} not importable ({exc})") from None
    missing = [n for n in names if not hasattr(mod, n)]
    if missing:
        raise Unavailable(f"{module} has no {', '.join(missing)}")
    return [getattr(mod, n) for n in names]


def require_api(package: str, *names: str) -> list[Any]:
    """Public ``names`` of ``package`` (the contract of an issue), also found in its submodules while the
    package does not re-export them yet.

    Raises:
        Unavailable: some name is in neither the package nor any of its submodules.
    """
    try:
        return require(package, *names)
    except Unavailable:
        pkg = importlib.import_module(package)
        found: dict[str, Any] = {n: getattr(pkg, n) for n in names if hasattr(pkg, n)}
        import pkgutil

        for info in pkgutil.iter_modules(getattr(pkg, "__path__", [])):
            if len(found) == len(names):
                break
            try:
                mod = importlib.import_module(f"{package}.{info.name}")
            except ImportError:
                continue
            found.update({n: getattr(mod, n) for n in names if n not in found and hasattr(mod, n)})
        if len(found) < len(names):
            missing = ", ".join(n for n in names if n not in found)
            raise Unavailable(f"{package} (and its submodules) has no {missing}") from None
        return [found[n] for n in names]


@dataclass(frozen=True)
class Budget:
    """How long to measure one case.

    Attributes:
        min_sample_s: calibrate the calls per sample so a sample lasts at least this long [s].
        time_s: stop adding samples once the case has been measured this long [s] ...
        min_repeats: ... but never with fewer samples than this ...
        max_repeats: ... nor more than this.
        warmup_calls: untimed calls before measuring (caches, lazy imports, first-call allocations).
    """

    min_sample_s: float = 0.005
    time_s: float = 1.0
    min_repeats: int = 5
    max_repeats: int = 30
    warmup_calls: int = 2
    quick: bool = False


#: ``--quick``: a smoke run of every suite in about two minutes on 2 cores, its times rough (3-7 samples).
QUICK = Budget(min_sample_s=0.001, time_s=0.1, min_repeats=3, max_repeats=7, warmup_calls=1, quick=True)
FULL = Budget(min_sample_s=0.01, time_s=2.0, min_repeats=7, max_repeats=40, warmup_calls=3)


@dataclass
class Case:
    """One timed way of computing something.

    Attributes:
        name: dotted identifier, e.g. ``"wright.eom.corrected.n10000"`` (``--only`` selects by it or a
            dotted prefix of it).
        description: one line for the table.
        setup: builds the inputs; returns a state passed to ``run``. May raise :class:`Unavailable`.
        run: one timed call ``run(state)``.
        units: units of work done by one call (configurations, poses).
        unit: name of that unit, for the table ("config", "pose", "call").
        params: parameters shown in the JSON (e.g. ``{"N": 100}``).
        quick: included in ``--quick`` runs.
        calls_per_sample: fix the calls per sample instead of calibrating (1 for per-pose cases whose
            samples are different poses).
        repeats: fix the number of samples (e.g. the number of poses in a pose set).
        repeats_quick: the same in ``--quick`` runs (defaults to ``repeats``).
        collect: after timing, ``collect(state)`` returns extra results for the JSON (solutions found...).
        scaling: ``(path, N)`` if the case is a point of a scaling curve.
    """

    name: str
    description: str
    setup: Callable[[], Any]
    run: Callable[[Any], Any]
    units: int = 1
    unit: str = "call"
    params: dict = field(default_factory=dict)
    quick: bool = True
    calls_per_sample: int | None = None
    repeats: int | None = None
    repeats_quick: int | None = None
    collect: Callable[[Any], dict] | None = None
    scaling: tuple[str, int] | None = None


@dataclass
class Result:
    """What measuring a case gave.

    Attributes:
        case: the :class:`Case`.
        status: ``"ok"``, ``"unavailable"`` (API missing) or ``"error"`` (setup or a call raised).
        reason: why not ok.
        per_call: statistics of the time per call [s].
        calls_per_sample: calls averaged in one sample.
        extra: what ``case.collect`` returned (keys starting with ``_`` stay out of the JSON).
        elapsed_s: wall time spent on the case, setup included [s].
    """

    case: Case
    status: str
    reason: str = ""
    per_call: Summary | None = None
    calls_per_sample: int = 0
    extra: dict = field(default_factory=dict)
    elapsed_s: float = 0.0

    @property
    def ok(self) -> bool:
        """True when the case ran and was timed."""
        return self.status == "ok"

    @property
    def per_unit(self) -> Summary | None:
        """Statistics of the time per unit of work [s/unit]."""
        return self.per_call.scaled(1.0 / self.case.units) if self.per_call else None

    def to_dict(self) -> dict:
        """The result as JSON-ready data: statistics per call and per unit [s], rates [1/s], extras."""
        c = self.case
        out = {"name": c.name, "description": c.description, "status": self.status, "units": c.units,
               "unit": c.unit, "params": dict(c.params), "elapsed_s": self.elapsed_s}
        if self.reason:
            out["reason"] = self.reason
        if self.per_call is not None:
            out["calls_per_sample"] = self.calls_per_sample
            out["per_call_s"] = self.per_call.to_dict()
            out["per_unit_s"] = self.per_unit.to_dict()
            out["calls_per_s"] = 1.0 / self.per_call.median
            out["units_per_s"] = c.units / self.per_call.median
        if c.scaling:
            out["scaling"] = {"path": c.scaling[0], "N": c.scaling[1]}
        public = {k: v for k, v in self.extra.items() if not k.startswith("_")}
        if public:
            out["extra"] = public
        return out


def _sample(run: Callable[[Any], Any], state: Any, calls: int) -> int:
    t0 = time.perf_counter_ns()
    for _ in range(calls):
        run(state)
    return time.perf_counter_ns() - t0


def measure(case: Case, budget: Budget = FULL) -> Result:
    """Set up and time one case.

    Exceptions from the case become a result with status ``"error"`` (the message kept), and
    :class:`Unavailable` one with status ``"unavailable"``: one broken case does not stop a run.

    Args:
        case: what to time.
        budget: how long and how often.

    Returns:
        The :class:`Result`; ``per_call`` in [s].
    """
    t_start = time.perf_counter()
    try:
        state = case.setup()
    except Unavailable as exc:
        return Result(case, "unavailable", str(exc), elapsed_s=time.perf_counter() - t_start)
    except Exception as exc:  # noqa: BLE001 - reported in the table, the run goes on
        return Result(case, "error", f"setup: {type(exc).__name__}: {exc}", elapsed_s=time.perf_counter() - t_start)
    gc_was_enabled = gc.isenabled()
    try:
        calls = case.calls_per_sample
        if calls != 1:  # (one call per sample = one pose per sample: no pose is spent on warming up)
            first = _sample(case.run, state, 1) * 1e-9
            if calls is None and first >= budget.min_sample_s:
                calls = 1  # a slow call: the first one was the warm-up and the calibration
            else:
                for _ in range(budget.warmup_calls - 1):
                    case.run(state)
        if calls is None:  # multiply until one sample lasts min_sample_s
            calls = 1
            while True:
                dt = _sample(case.run, state, calls) * 1e-9
                if dt >= budget.min_sample_s or calls >= 1 << 20:
                    break
                calls *= 2 if dt > 0.2 * budget.min_sample_s else 8
        samples: list[float] = []
        t0 = time.perf_counter()
        n_target = case.repeats_quick if budget.quick and case.repeats_quick is not None else case.repeats
        gc.collect()
        gc.disable()
        while True:
            samples.append(_sample(case.run, state, calls) * 1e-9 / calls)
            n = len(samples)
            if n_target is not None:
                if n >= n_target:
                    break
            elif n >= budget.max_repeats or (n >= budget.min_repeats and time.perf_counter() - t0 >= budget.time_s):
                break
    except Exception as exc:  # noqa: BLE001
        return Result(case, "error", f"run: {type(exc).__name__}: {exc}", elapsed_s=time.perf_counter() - t_start)
    finally:
        if gc_was_enabled:
            gc.enable()
    extra = {}
    if case.collect is not None:
        try:
            extra = case.collect(state)
        except Exception as exc:  # noqa: BLE001
            return Result(case, "error", f"collect: {type(exc).__name__}: {exc}",
                          elapsed_s=time.perf_counter() - t_start)
    return Result(case, "ok", per_call=summarize(samples), calls_per_sample=calls, extra=extra,
                  elapsed_s=time.perf_counter() - t_start)


@dataclass(frozen=True)
class Ratio:
    """Speed of ``case`` relative to ``baseline``: baseline time per unit / case time per unit.

    A value of 12 means ``case`` does the same work 12 times faster. Both must be measured in the same
    run (the harness always adds the baseline when the case is selected).
    """

    name: str
    case: str
    baseline: str
    description: str

    def evaluate(self, results: Mapping[str, Result]) -> dict | None:
        """The ratio and its quartile range, or ``None`` if either side did not run."""
        a, b = results.get(self.case), results.get(self.baseline)
        if a is None or b is None or not (a.ok and b.ok):
            return None
        value, low, high = speed_ratio(b.per_unit, a.per_unit)
        return {"name": self.name, "case": self.case, "baseline": self.baseline, "description": self.description,
                "value": value, "low": low, "high": high}


#: The verdict of a target a ``--quick`` run cannot judge.
NOT_JUDGED_QUICK = "not judged (quick)"


@dataclass(frozen=True)
class Verdict:
    """A target's outcome: ``"met"``, ``"not met"``, ``"unavailable"`` or ``"not judged (quick)"``, with
    the measured evidence."""

    status: str
    detail: str


@dataclass(frozen=True)
class Target:
    """A speed goal from the issues, judged on this run's results (never a test assertion).

    Attributes:
        name: identifier.
        description: the goal in words.
        needs: cases it reads (added to a run that selects any of them).
        judge: ``judge(results) -> Verdict``; only called when every needed case ran ok.
        quick: whether a ``--quick`` run can judge it; ``False`` for a target whose evidence needs the full
            run's sample (then :attr:`not_quick` says why, and the quick verdict is "not judged (quick)").
        not_quick: why a quick run cannot judge it (shown with the verdict).
    """

    name: str
    description: str
    needs: tuple[str, ...]
    judge: Callable[[Mapping[str, Result]], Verdict]
    quick: bool = True
    not_quick: str = ""

    def evaluate(self, results: Mapping[str, Result], *, quick: bool = False) -> Verdict | None:
        """The verdict; ``None`` if none of ``needs`` was selected; "unavailable" if one did not run ok;
        "not judged (quick)" in a quick run (``quick``) for a target that needs the full run."""
        present = [results.get(n) for n in self.needs]
        if all(r is None for r in present):
            return None
        if quick and not self.quick:
            return Verdict(NOT_JUDGED_QUICK, self.not_quick or "a quick run measures too little for it; run it "
                                                                "without --quick")
        bad = [n for n, r in zip(self.needs, present) if r is None or not r.ok]
        if bad:
            reasons = "; ".join(f"{n}: {results[n].status} ({results[n].reason})" if n in results else f"{n}: not run"
                                for n in bad)
            return Verdict("unavailable", reasons)
        return self.judge(results)
