"""Benchmarks of stridyn's closed-form models against Pinocchio and against each other.

A run measures every selected :class:`~stridyn.bench.harness.Case` (median and spread of repeated
``perf_counter_ns`` samples), forms speed :class:`~stridyn.bench.harness.Ratio` s against baselines
measured in the same run, and judges the speed :class:`~stridyn.bench.harness.Target` s of the
issues. ``stridyn bench`` is the command line; the suites live in :mod:`stridyn.bench.suites`.
"""

from stridyn.bench.harness import Budget, Case, Ratio, Result, Target, Unavailable, Verdict, measure, require
from stridyn.bench.runner import Plan, Report, load_suites, plan, run
from stridyn.bench.stats import Summary, speed_ratio, summarize

__all__ = ["Budget", "Case", "Plan", "Ratio", "Report", "Result", "Summary", "Target", "Unavailable", "Verdict",
           "load_suites", "measure", "plan", "require", "run", "speed_ratio", "summarize"]
