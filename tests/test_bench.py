"""``stridyn bench``: the statistics against Python's ``statistics`` module, the harness on synthetic
cases, and a smoke run of the CLI whose JSON must have the documented shape and finite positive ratios.
No timing is asserted: speed targets are benchmark verdicts, not tests."""

from __future__ import annotations

import json
import math
import statistics
import subprocess
import sys

import numpy as np
import pytest

from stridyn.bench import Case, Ratio, Target, Unavailable, Verdict, measure, plan, speed_ratio, summarize
from stridyn.bench.harness import Budget
from stridyn.bench.suite import Suite
from stridyn.errors import InputError, UnknownOptionError

TINY = Budget(min_sample_s=1e-4, time_s=0.01, min_repeats=3, max_repeats=5, warmup_calls=1)


@pytest.mark.parametrize("seed", range(5))
def test_summary_matches_statistics_module(seed):
    rng = np.random.default_rng(seed)
    x = rng.lognormal(-10, 0.5, int(rng.integers(1, 60)))  # timing-like: positive, right-skewed
    s = summarize(x)
    data = list(map(float, x))
    assert s.n == len(data)
    assert s.median == pytest.approx(statistics.median(data), rel=1e-12)
    if len(data) >= 2:  # "inclusive" quartiles are numpy's linear interpolation
        q1, _, q3 = statistics.quantiles(data, n=4, method="inclusive")
        assert (s.q1, s.q3) == (pytest.approx(q1, rel=1e-12), pytest.approx(q3, rel=1e-12))
        assert s.iqr == pytest.approx(q3 - q1, rel=1e-9, abs=1e-300)
    assert s.mad == pytest.approx(statistics.median([abs(v - statistics.median(data)) for v in data]), rel=1e-12)
    assert (s.min, s.max) == (min(data), max(data))


def test_summary_on_known_samples_and_robust_to_an_outlier():
    s = summarize([1, 2, 3, 4, 5, 6, 7, 8, 9])
    assert (s.median, s.q1, s.q3, s.iqr, s.mad) == (5, 3, 7, 4, 2)
    t = summarize([1, 2, 3, 4, 5, 6, 7, 8, 1e6])  # one descheduled sample
    assert t.median == 5 and t.mad == 2  # the mean would be ~1e5
    assert s.scaled(0.5).median == 2.5 and s.scaled(0.5).iqr == 2


def test_speed_ratio_and_its_quartile_range():
    base, fast = summarize([9.0, 10.0, 11.0]), summarize([0.9, 1.0, 1.1])
    value, low, high = speed_ratio(base, fast)
    assert value == pytest.approx(10.0)
    assert low == pytest.approx(9.5 / 1.05) and high == pytest.approx(10.5 / 0.95)
    assert low < value < high
    with pytest.raises(InputError):
        speed_ratio(base, summarize([0.0, 0.0]))


def test_measure_counts_calls_and_units():
    calls = []
    case = Case("t.ok", "counts", setup=lambda: {"n": 0}, run=lambda st: calls.append(1), units=10, unit="item",
                collect=lambda st: {"calls": len(calls)})
    r = measure(case, TINY)
    assert r.ok and 3 <= r.per_call.n <= 5
    # every sample averages calls_per_sample calls; warm-up and calibration add more
    assert len(calls) >= r.per_call.n * r.calls_per_sample + TINY.warmup_calls
    assert r.per_unit.median == pytest.approx(r.per_call.median / 10)
    assert r.to_dict()["units_per_s"] == pytest.approx(10 / r.per_call.median)


def test_measure_reports_unavailable_and_errors_without_raising():
    def missing():
        raise Unavailable("stridyn.x has no y")

    def broken(state):
        raise RuntimeError("boom")

    r1 = measure(Case("t.missing", "", missing, lambda s: None), TINY)
    r2 = measure(Case("t.broken", "", lambda: None, broken), TINY)
    assert (r1.status, r1.reason) == ("unavailable", "stridyn.x has no y")
    assert r2.status == "error" and "boom" in r2.reason and r2.per_call is None


def test_fixed_repeats_give_one_sample_per_pose():
    seen = []
    case = Case("t.poses", "", lambda: None, lambda s: seen.append(len(seen)), calls_per_sample=1, repeats=7)
    r = measure(case, TINY)
    assert r.per_call.n == 7 and seen == list(range(7))  # no warm-up call consumed a pose


def _toy_suite():
    def case(name):
        return Case(name, name, lambda: None, lambda s: None)

    return Suite("toy", "", lambda: [case("toy.fast"), case("toy.slow"), case("toy.other")],
                 lambda: [Ratio("toy.fast_vs_slow", "toy.fast", "toy.slow", "")],
                 lambda: [Target("toy.t", "", ("toy.fast",), lambda res: Verdict("met", ""))])


def test_plan_adds_baselines_and_rejects_unknown_names():
    p = plan(["toy.fast"], suites=[_toy_suite()])
    assert [c.name for c in p.cases] == ["toy.fast", "toy.slow"]  # the ratio's baseline joins the run
    assert [r.name for r in p.ratios] == ["toy.fast_vs_slow"] and [t.name for t in p.targets] == ["toy.t"]
    assert [c.name for c in plan(["toy.o*"], suites=[_toy_suite()]).cases] == ["toy.other"]
    with pytest.raises(UnknownOptionError, match="nosuchcase"):
        plan(["nosuchcase"], suites=[_toy_suite()])


def test_every_case_name_is_unique_and_listed():
    p = plan()
    names = [c.name for c in p.cases]
    assert len(names) == len(set(names))
    for needed in ("wright.eom.corrected.n10000", "wright.eom.pinocchio_loop.n10000", "strider.fd.2-2-2.analytic",
                   "strider.fd.2-2-2.numeric", "engine.solo12.crba", "engine.anymal.aba"):
        assert needed in names
    for r in p.ratios:
        assert r.case in names and r.baseline in names


def test_cli_smoke_json_shape_and_ratios(tmp_path):
    out = tmp_path / "results.json"
    proc = subprocess.run([sys.executable, "-m", "stridyn", "bench", "--quick", "--no-progress",
                           "--only", "wright.ik.n100", "scaling.wright.ik.n10", "--json", str(out)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(out.read_text())
    assert doc["schema"] == "stridyn-bench/1" and doc["mode"] == "quick"
    assert {"cpu", "cores", "python", "versions", "blas"} <= set(doc["machine"])
    assert doc["machine"]["versions"]["pinocchio"]
    names = {c["name"] for c in doc["cases"]}
    assert {"wright.ik.n100", "wright.ik.scalar", "scaling.wright.ik.n10"} <= names  # baseline added
    for c in doc["cases"]:
        assert c["status"] == "ok", c
        stats = c["per_call_s"]
        assert stats["q1"] <= stats["median"] <= stats["q3"] and stats["n"] >= 3
        assert c["per_unit_s"]["median"] == pytest.approx(stats["median"] / c["units"])
    assert doc["ratios"], "the selected case has a ratio against its baseline"
    for r in doc["ratios"]:
        for key in ("value", "low", "high"):
            assert isinstance(r[key], float) and math.isfinite(r[key]) and r[key] > 0, r
        assert r["low"] <= r["value"] <= r["high"]
    assert doc["scaling"]["wright.ik"][0]["N"] == 10
    assert (tmp_path / "results_scaling.png").stat().st_size > 1000
    assert "wright.ik.batched_vs_scalar.n100" in proc.stdout  # the table names the ratio


def test_recall_counts_distinct_solutions_against_the_union():
    from stridyn.bench.suites.strider import SAME_POSE_TOL, recall

    a, b, c = np.zeros(12), np.ones(12), np.full(12, 2.0)
    near_a = a + 0.1 * SAME_POSE_TOL  # the same pose found twice is one solution
    rc = recall({0: [a, b], 1: [a], 7: [c]}, {0: [near_a, c], 1: [a]})
    assert rc["poses"] == 2  # pose 7 was solved by one method only: not compared
    assert rc["union"] == 4 and rc["analytic"] == 3 and rc["numeric"] == 3
    assert rc["recall_analytic"] == pytest.approx(0.75) and rc["recall_numeric"] == pytest.approx(0.75)
    assert recall({0: [a, b]}, {0: [a]})["recall_numeric"] == 0.5


def test_json_writes_non_finite_numbers_as_null(tmp_path):
    from stridyn.bench.report import _finite

    doc = _finite({"recall": float("nan"), "rows": [[1.0, float("inf")], (np.float64(2.5), np.int64(3))],
                   "n_total": np.array([16, 16])})
    assert doc == {"recall": None, "rows": [[1.0, None], [2.5, 3]], "n_total": [16, 16]}
    json.dumps(doc, allow_nan=False)


def _target_suite(judged_quick: bool) -> Suite:
    def judge(results):
        return Verdict("not met" if results["toy.fast"].extra["poses"] < 200 else "met", "recall over few poses")

    def setup():
        return None

    cases = [Case("toy.fast", "fast", setup=setup, run=lambda _s: None, collect=lambda _s: {"poses": 5})]
    target = Target("toy.recall", "recall over >= 200 poses", ("toy.fast",), judge, quick=judged_quick,
                    not_quick="needs >= 200 poses; a quick run measures 5")
    return Suite("toy", "toy", lambda: cases, targets=lambda: [target])


@pytest.mark.parametrize("quick", [False, True])
def test_a_target_a_quick_run_cannot_judge_says_so_instead_of_a_verdict(quick):
    from stridyn.bench import report as fmt
    from stridyn.bench.harness import NOT_JUDGED_QUICK
    from stridyn.bench.runner import run as run_plan

    rep = run_plan(plan(None, quick=quick, suites=[_target_suite(judged_quick=False)]), quick=quick, progress=False)
    (target, verdict), = rep.verdicts
    if quick:
        assert verdict.status == NOT_JUDGED_QUICK and "200 poses" in verdict.detail
        assert "[NOT JUDGED (QUICK)]" in fmt.format_report(rep)
    else:  # the full run judges it, by its own rule
        assert verdict.status == "not met"
    judged = run_plan(plan(None, quick=True, suites=[_target_suite(judged_quick=True)]), quick=True, progress=False)
    assert judged.verdicts[0][1].status == "not met"  # a target a quick run can judge is judged there


def test_the_recall_targets_are_not_judged_in_a_quick_run():
    import re

    names = {t.name: t for t in plan(quick=True).targets}
    for name in ("stance.solo12.broken2", "stance.talos.flat.broken2", "strider.fd.2-2-2", "strider.fd12.3-2-1.torus"):
        assert name in names and not names[name].quick and names[name].not_quick, name
    # every target that asks for a sample size (">= 200 stances") is one a quick run cannot judge
    sized = [t for t in names.values() if re.search(r">= \d+ (stances|poses)", t.description)]
    assert sized and all(not t.quick and t.not_quick for t in sized), [t.name for t in sized if t.quick]


def test_the_cold_start_suite_runs_every_warmup_step_cold_then_each_alone(monkeypatch):
    from stridyn import warmup
    from stridyn.bench.suites import cold

    labels = [label for label, _ in warmup.steps()]
    calls = []

    def fake_python(args, env):  # the subprocess, replaced: records what it was asked to run, and where
        calls.append((tuple(args), env["NUMBA_CACHE_DIR"], env["STRIDYN_CACHE_DIR"]))
        ran = args or labels
        return {"import_s": 0.5, "steps": {k: (60.0 if not args else 1.0 + labels.index(k)) for k in ran}}

    monkeypatch.setattr(cold, "_python", fake_python)
    (case,) = cold.cases()
    assert not case.quick  # compiles every kernel: a full-run case
    r = measure(case, TINY)
    assert r.ok, r.reason
    assert calls[0][0] == () and [c[0] for c in calls[1:]] == [(k,) for k in labels]  # cold pass, then one each
    assert len({c[1] for c in calls}) == 1 and len({c[2] for c in calls}) == 1  # one fresh cache for all
    assert r.extra["first_call_compile_s"] == dict.fromkeys(labels, 60.0)
    (target,) = cold.targets()
    verdict = target.evaluate({case.name: r})
    worst = labels[-1]  # 1 + index s: the last step is the slowest after warm-up
    expected = "met" if 1.0 + len(labels) - 1 <= cold.AFTER_WARMUP_S else "not met"
    assert verdict.status == expected and worst in verdict.detail
    (table,) = cold.tables({case.name: r})
    assert [row[0] for row in table.rows] == labels
