"""Sweeps: a Wright design sweep (each point a stride's torque envelope) through ``stridyn.sweep.run``.

The same grid of designs (links 2-3 lengths x body-motion scale x stride frequency, 16 samples per
stride, sagittal gait) is evaluated four ways: a plain in-process loop calling the batch function chunk
by chunk (the baseline, no sweep machinery), ``sweep.run(scheduler="serial")``, and ``sweep.run`` on a
loopback ``LocalCluster`` of one and of two worker processes (started in the setup, not timed). The
ratios give the throughput from 1 to 2 workers (target >= 1.6x on 10^5 points) and the table the
overhead per point of the sweep against the plain loop. One call per case (a full sweep), one sample:
on a machine shared with other jobs the numbers are noisy.
"""

from __future__ import annotations

import functools

import numpy as np

from stridyn.bench.harness import Case, Ratio, Target, Verdict, require
from stridyn.bench.suite import Suite, Table

QUICK_N = 4_000
FULL_N = 100_000
SAMPLES = 16
TARGET_SPEEDUP = 1.6


def _grid(n: int):
    (grid,) = require("stridyn.sweep", "grid")
    return grid(L2=np.linspace(0.34, 0.46, 10), L3=np.linspace(0.34, 0.46, 10), scale=np.linspace(0.0, 2.0, n // 1000),
                frequency=np.linspace(0.6, 1.4, 10))


def _fn():
    design_batch, = require("stridyn.studies.wright", "design_batch")
    from stridyn.wright import LegParameters
    from stridyn.wright.trajectory import Stride

    params = LegParameters.example()
    return functools.partial(design_batch, params=params, stride=Stride.nominal(params), samples=SAMPLES, sagittal=True)


def _setup(n: int, how: str):
    def setup():
        run, default_chunk_size = require("stridyn.sweep", "run", "default_chunk_size")
        state = {"grid": _grid(n), "fn": _fn(), "how": how, "run": run, "cluster": None, "client": None}
        state["chunk"] = default_chunk_size(n, 1, True)
        if how.startswith("dask"):
            import distributed

            (local_cluster,) = require("stridyn.sweep", "local_cluster")
            state["cluster"] = local_cluster(int(how[-1]))  # the embedded cluster of run(scheduler=None)
            state["client"] = distributed.Client(state["cluster"], set_as_default=False)
            state["client"].run(lambda: __import__("stridyn.studies.wright"))  # imports outside the timing
        return state
    return setup


def _run(state):
    g, fn = state["grid"], state["fn"]
    if state["how"] == "loop":
        size = state["chunk"]
        parts = [fn(g[s:s + size].columns()) for s in range(0, len(g), size)]
        state["out"] = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    else:
        sched = "serial" if state["how"] == "serial" else state["client"]
        res = state["run"](fn, g, scheduler=sched, batch=True, progress=False)
        state["out"], state["result"] = res.values, res


def _collect(state):
    out = {"points": len(state["grid"])}
    res = state.get("result")
    if res is not None:
        out.update(workers=res.workers, chunk_size=res.chunk_size, failures=len(res.failures))
    out["_values"] = state.pop("out", None)
    if state["client"] is not None:
        state["client"].close()
        state["cluster"].close()
    return out


def _case(n: int, how: str) -> Case:
    what = {"loop": "plain in-process loop over chunks (no sweep)", "serial": 'sweep.run(scheduler="serial")',
            "dask1": "sweep.run on a loopback LocalCluster, 1 worker", "dask2": "sweep.run, LocalCluster of 2 workers"}
    return Case(f"sweep.design.{how}.n{n}", f"design sweep of {n} torque envelopes: {what[how]}", _setup(n, how), _run,
                units=n, unit="point", params={"N": n, "how": how, "samples": SAMPLES}, quick=n == QUICK_N,
                calls_per_sample=1, repeats=1, collect=_collect)


def cases() -> list[Case]:
    return [_case(n, how) for n in (QUICK_N, FULL_N) for how in ("loop", "serial", "dask1", "dask2")]


def ratios() -> list[Ratio]:
    out = []
    for n in (QUICK_N, FULL_N):
        out += [Ratio(f"sweep.design.2_vs_1_workers.n{n}", f"sweep.design.dask2.n{n}", f"sweep.design.dask1.n{n}",
                      "throughput of 2 workers vs 1 worker"),
                Ratio(f"sweep.design.dask1_vs_loop.n{n}", f"sweep.design.dask1.n{n}", f"sweep.design.loop.n{n}",
                      "1-worker sweep vs the plain loop (< 1: the sweep's overhead)"),
                Ratio(f"sweep.design.serial_vs_loop.n{n}", f"sweep.design.serial.n{n}", f"sweep.design.loop.n{n}",
                      "serial sweep vs the plain loop")]
    return out


def _judge(results) -> Verdict:
    a, b = results[f"sweep.design.dask2.n{FULL_N}"], results[f"sweep.design.dask1.n{FULL_N}"]
    ratio = b.per_unit.median / a.per_unit.median
    return Verdict("met" if ratio >= TARGET_SPEEDUP else "not met",
                   f"{ratio:.3g}x ({1 / a.per_unit.median:.4g} vs {1 / b.per_unit.median:.4g} points/s; need >= "
                   f"{TARGET_SPEEDUP:g}x)")


def targets() -> list[Target]:
    return [Target("sweep.design.2_workers_1.6x",
                   f"design sweep of {FULL_N} points: 2 workers >= {TARGET_SPEEDUP:g}x the throughput of 1",
                   (f"sweep.design.dask2.n{FULL_N}", f"sweep.design.dask1.n{FULL_N}"), _judge)]


def tables(results) -> list[Table]:
    rows = []
    for n in (QUICK_N, FULL_N):
        loop = results.get(f"sweep.design.loop.n{n}")
        if loop is None or not loop.ok:
            continue
        ref = loop.extra.get("_values")
        for how in ("serial", "dask1", "dask2"):
            r = results.get(f"sweep.design.{how}.n{n}")
            if r is None or not r.ok:
                continue
            vals = r.extra.get("_values") or {}
            same = bool(ref) and all(np.array_equal(vals[k], ref[k], equal_nan=True) for k in ref)
            overhead = (r.per_call.median - loop.per_call.median) / n
            rows.append((n, how, r.extra.get("workers", 1), r.extra.get("chunk_size", "-"),
                         round(n / r.per_call.median, 1), round(overhead * 1e6, 2), same))
    if not rows:
        return []
    return [Table("Design sweep: throughput and overhead per point against the plain loop",
                  ("N", "how", "workers", "chunk", "points/s", "overhead/point [us]", "== loop bit for bit"),
                  tuple(rows), "overhead = (sweep time - loop time) / N; cluster start-up not included")]


SUITE = Suite("sweep", "Wright design sweep through stridyn.sweep: 1 vs 2 Dask workers, overhead per point",
              cases, ratios, targets, tables)
