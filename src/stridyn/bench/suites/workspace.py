"""STriDER workspace maps through :mod:`stridyn.sweep`: throughput per core and scaling 1 -> 2 workers.

Every case maps a grid of body poses around Table 3 on Table 4's footholds with
:func:`stridyn.strider.workspace.maps.pose_map` (2-2-2 sensing of Table 6: reach, σ_min, every real forward
solution and its stability). ``workspace.map.serial`` runs in this process (no Dask), the ``w1`` /
``w2`` cases on an embedded loopback :class:`distributed.LocalCluster` of one and two single-threaded
worker processes, started in the untimed setup (and warmed up: imports and robot built on each worker);
``workspace.map.big`` maps >= 10^6 poses on two workers (full run only; 2000 in ``--quick``). The
target: 2 workers >= 1.6x one. On a machine shared with other jobs the ratio is noisy (say so).
"""

from __future__ import annotations

import numpy as np

from stridyn.bench.harness import Case, Ratio, Target, Unavailable, Verdict, require_api
from stridyn.bench.suite import Suite, Table

#: Poses of the scaling cases (full, quick) and of the big map (full, quick).
SCALING_POSES = {"full": 20_000, "quick": 1_000}
BIG_POSES = {"full": 1_000_000, "quick": 2_000}
TARGET_SCALING = 1.6
_AXES_COUNT = 6


def _counts(n: int) -> list[int]:
    """Values per axis (x, y, z, roll, pitch, yaw) of the smallest such grid with >= ``n`` poses."""
    k = 2
    while k**_AXES_COUNT < n:
        k += 1
    counts = [k] * _AXES_COUNT
    for i in reversed(range(_AXES_COUNT)):       # trim the last axes while the grid stays >= n
        while counts[i] > 2 and int(np.prod(counts)) // counts[i] * (counts[i] - 1) >= n:
            counts[i] -= 1
    return counts


def _grid(n: int):
    """A grid of at least ``n`` body poses around Table 3 (every axis varied)."""
    (grid,) = require_api("stridyn.strider.workspace.maps", "grid")
    c = _counts(n)
    return grid(x=np.linspace(-0.2, 0.2, c[0]), y=np.linspace(-0.2, 0.2, c[1]), z=np.linspace(1.25, 1.55, c[2]),
                roll=np.radians(np.linspace(0.0, 20.0, c[3])), pitch=np.radians(np.linspace(-5.0, 15.0, c[4])),
                yaw=np.radians(np.linspace(-10.0, 10.0, c[5])))


def _setup(n: int, workers: int | None):
    def setup():
        pose_map, = require_api("stridyn.strider.workspace.maps", "pose_map")
        Strider, PAPER_FEET = require_api("stridyn.strider", "Strider", "PAPER_FEET")
        try:
            require_api("stridyn.sweep", "run")
            import distributed
        except (ImportError, Unavailable) as exc:
            raise Unavailable(f"stridyn.sweep / distributed not available: {exc}") from None
        robot, g = Strider(), _grid(n)
        state = {"robot": robot, "grid": g, "map": None, "cluster": None, "client": None}
        if workers is not None:
            cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1, host="127.0.0.1",
                                               dashboard_address=None, processes=True)
            state["cluster"], state["client"] = cluster, distributed.Client(cluster)
            pose_map(robot, PAPER_FEET, _grid(2 * workers), scheduler=state["client"])   # warm the workers up
        sched = state["client"]
        state["f"] = lambda: pose_map(robot, PAPER_FEET, g, scheduler=sched)
        return state
    return setup


def _run(state):
    state["map"] = state["f"]()


def _collect(state) -> dict:
    m = state["map"]
    for key in ("client", "cluster"):
        if state[key] is not None:
            state[key].close()
    s = m.summary()
    return {"poses": s["poses"], "reachable": s["reachable"], "stable": s["stable"], "truth_found": s["truth_found"],
            "n_real": {str(k): v for k, v in s["n_real"].items()}}


def _case(name: str, description: str, n: int, workers: int | None, *, quick: bool = True, repeats: int = 3,
          repeats_quick: int = 3) -> Case:
    units = int(np.prod(_counts(n)))
    return Case(name, f"{description} ({units} poses)", _setup(n, workers), _run, units=units, unit="pose",
                params={"N": units, "workers": workers or 0, "dask": workers is not None}, quick=quick,
                calls_per_sample=1, repeats=repeats, repeats_quick=repeats_quick, collect=_collect)


def cases() -> list[Case]:
    """Serial (no Dask), 1 and 2 workers on the same grid, and the 10^6-pose map on 2 workers."""
    out = []
    for mode, quick in (("full", False), ("quick", True)):
        n = SCALING_POSES[mode]
        tag = "" if mode == "full" else ".quick"
        out += [_case(f"workspace.map.serial{tag}", "pose_map in this process, no Dask", n, None, quick=quick),
                _case(f"workspace.map.w1{tag}", "pose_map via stridyn.sweep, LocalCluster 1 worker x 1 thread", n, 1,
                      quick=quick),
                _case(f"workspace.map.w2{tag}", "pose_map via stridyn.sweep, LocalCluster 2 workers x 1 thread", n, 2,
                      quick=quick)]
    out += [_case("workspace.map.big", "pose_map of >= 10^6 poses via stridyn.sweep on 2 workers", BIG_POSES["full"], 2,
                  quick=False, repeats=1, repeats_quick=1),
            _case("workspace.map.big.quick", "pose_map via stridyn.sweep on 2 workers (quick size)", BIG_POSES["quick"],
                  2, quick=True, repeats=1, repeats_quick=1)]
    return out


def ratios() -> list[Ratio]:
    """2 workers vs 1, and the sweep on 1 worker vs in process (the Dask overhead), full and quick sizes."""
    out = []
    for tag in ("", ".quick"):
        out += [Ratio(f"workspace.scaling.w2_vs_w1{tag}", f"workspace.map.w2{tag}", f"workspace.map.w1{tag}",
                      "pose_map: 2 workers vs 1 worker, per pose"),
                Ratio(f"workspace.dask.w1_vs_serial{tag}", f"workspace.map.w1{tag}", f"workspace.map.serial{tag}",
                      "pose_map on 1 Dask worker vs in process (1.0 = no overhead)")]
    return out


def _judge(tag: str):
    def judge(results) -> Verdict:
        w1, w2 = results[f"workspace.map.w1{tag}"], results[f"workspace.map.w2{tag}"]
        ratio = w1.per_unit.median / w2.per_unit.median
        per_core = 1.0 / w1.per_unit.median
        return Verdict("met" if ratio >= TARGET_SCALING else "not met",
                       f"{ratio:.3g}x with 2 workers (need >= {TARGET_SCALING:g}); {per_core:.4g} poses/s per core "
                       f"(1 worker), {w1.case.units} poses")
    return judge


def targets() -> list[Target]:
    """Issue 14: 2 workers >= 1.6x one worker."""
    return [Target(f"workspace.scaling{tag}", f"pose_map through stridyn.sweep: 2 workers >= {TARGET_SCALING:g}x 1 worker",
                   (f"workspace.map.w1{tag}", f"workspace.map.w2{tag}"), _judge(tag), quick=not tag,
                   not_quick=f"{SCALING_POSES['quick']} poses per map: Dask's fixed overhead dominates; the full run "
                             f"maps {SCALING_POSES['full']}") for tag in ("", ".quick")]


def tables(results) -> list[Table]:
    """Poses, reachable, throughput and assembly-mode histogram per case."""
    rows = []
    for name, r in results.items():
        if name.startswith("workspace.map.") and r.ok:
            e = r.extra
            rows.append((name, e["poses"], e["reachable"], 1.0 / r.per_unit.median, r.case.params["workers"],
                         ", ".join(f"{k}: {v}" for k, v in e["n_real"].items())))
    if not rows:
        return []
    return [Table("STriDER workspace maps (2-2-2 assembly modes included)",
                  ("case", "poses", "reachable", "poses/s", "workers", "n_real histogram (reachable poses)"),
                  tuple(rows), "workers 0 = in process; per core = poses/s of the 1-worker case")]


SUITE = Suite("workspace", "STriDER workspace maps through stridyn.sweep: throughput and 1 -> 2 worker scaling",
              cases, ratios, targets, tables)
