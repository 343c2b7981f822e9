"""STriDER: inverse displacement per pose and batched; forward displacement per sensing case, analytic
against numeric, with the solutions each finds.

Poses are random feasible body poses around Table 3 on Table 4's footholds; their joint angles come
from the inverse displacement (elbow down), and each sensing case leaves the paper's joints unsensed.
A forward case times one pose per sample, on the same poses for both methods, and keeps the solutions:
recall is each method's share of the union of distinct solutions both found (a numeric start strategy
that misses roots, or an analytic branch that loses one, shows up here, not only in the time).
"""

from __future__ import annotations

import functools
import json
import os
import subprocess
import sys
import tempfile
import textwrap

import numpy as np

from stridyn.bench.harness import Case, Ratio, Target, Unavailable, Verdict, require_api
from stridyn.bench.suite import Suite, Table

#: Sensing cases: name -> unsensed (leg, joint). 2-2-2 is the paper's Table 6 choice (Θ21, Θ32, Θ43).
PATTERNS = {
    "3-3-3": (),
    "3-3-2": ((3, 4),),
    "3-3-1.sphere": ((3, 2), (3, 3)),
    "3-3-1.torus": ((3, 2), (3, 4)),
    "3-3-1.plane": ((3, 3), (3, 4)),
    "3-2-2": ((2, 4), (3, 4)),
    "3-2-1.torus": ((2, 4), (3, 2), (3, 4)),
    "2-2-2": ((1, 2), (2, 3), (3, 4)),
}
#: Poses per forward case (full run, quick run), per method; the numeric poses are the first of the analytic ones.
POSES = {"analytic": (200, 15), "numeric": (150, 5)}
TARGET_MS = 1.0
TARGET_SPEEDUP = 100.0
SAME_POSE_TOL = 1e-6  # [m] + [rad]: two solutions closer than this are one solution
_POOL = 64


def api(*names: str) -> list:
    """Names of the ``stridyn.strider`` contract (issues 4 and 5)."""
    return require_api("stridyn.strider", *names)


@functools.lru_cache(maxsize=1)
def _robot():
    (Strider,) = api("Strider")
    return Strider()


@functools.lru_cache(maxsize=4)
def _poses(n: int, seed: int = 7):
    """``n`` random feasible poses around PAPER_POSE with their elbow-down joint angles (3, 3) [rad]."""
    BodyPose, PAPER_POSE, PAPER_FEET, inverse_displacement = api("BodyPose", "PAPER_POSE", "PAPER_FEET",
                                                                 "inverse_displacement")
    from stridyn.errors import StridynError
    import pinocchio as pin

    robot, feet = _robot(), np.asarray(PAPER_FEET)
    rng = np.random.default_rng(seed)
    poses, angles = [], []
    tries = 0
    while len(poses) < n:
        tries += 1
        if tries > 50 * n:
            raise Unavailable(f"could not draw {n} feasible STriDER poses (got {len(poses)})")
        a = rng.uniform(-0.15, 0.15, 3)
        R = pin.rpy.rpyToMatrix(*a) @ PAPER_POSE.rotation  # Rz(a2) Ry(a1) Rx(a0)
        t = PAPER_POSE.translation + rng.uniform([-0.1, -0.1, -0.2], [0.1, 0.1, 0.1])
        pose = BodyPose(R, t)
        try:
            th = inverse_displacement(robot, pose, feet)
        except StridynError:
            continue
        poses.append(pose)
        angles.append(np.asarray(th))
    return robot, feet, tuple(poses), np.array(angles)


# --- inverse displacement ---------------------------------------------------------------------------

def _inv_single_setup():
    (inverse_displacement,) = api("inverse_displacement")
    robot, feet, poses, _ = _poses(_POOL)
    return {"f": lambda i: inverse_displacement(robot, poses[i], feet), "i": 0}


def _first_api(*names: str):
    """The first of ``names`` that ``stridyn.strider`` provides (the batch entry points' names are not fixed
    by the issues)."""
    for name in names:
        try:
            return api(name)[0]
        except Unavailable:
            continue
    raise Unavailable(f"stridyn.strider has none of {', '.join(names)}")


def _inv_batch_setup(n: int):
    def setup():
        (inverse_displacement,) = api("inverse_displacement")
        robot, feet, poses, _ = _poses(_POOL)
        R = np.array([poses[i % _POOL].rotation for i in range(n)])
        t = np.array([poses[i % _POOL].translation for i in range(n)])
        # the batch form of the contract: a (rotations (N, 3, 3), translations (N, 3)) pair
        return {"f": lambda i: inverse_displacement(robot, (R, t), feet), "i": 0}
    return setup


def _call_run(state):
    i = state["i"]
    state["i"] = (i + 1) % _POOL
    state["f"](i)


def inverse_case(n: int | None, *, name: str | None = None) -> Case:
    """Inverse displacement of one pose (``n=None``) or of a batch of ``n`` poses in one call."""
    if n is None:
        return Case(name or "strider.inverse.single", "inverse_displacement, one pose (eqs 1-8, elbow down)",
                    _inv_single_setup, _call_run, units=1, unit="pose", params={"N": 1, "batched": False})
    return Case(name or f"strider.inverse.n{n}", f"batched inverse displacement, one call over N={n} poses",
                _inv_batch_setup(n), _call_run, units=n, unit="pose", params={"N": n, "batched": True})


# --- forward displacement ---------------------------------------------------------------------------

def _method(pattern: str, method: str) -> str:
    # 3-3-3's analytic solution is the closed form of eqs 9-10, its own method name in the contract
    return "3-3-3" if method == "analytic" and pattern == "3-3-3" else method


def _fd_setup(pattern: str, method: str):
    def setup():
        from stridyn.errors import SolverError

        forward_displacement, sensed_from_angles = api("forward_displacement", "sensed_from_angles")
        n = max(POSES[method])
        robot, feet, poses, angles = _poses(max(POSES["analytic"]) + 1)
        sensed = [sensed_from_angles(angles[i], PATTERNS[pattern]) for i in range(len(poses))]
        how = _method(pattern, method)
        try:
            forward_displacement(robot, sensed[-1], feet, method=how)  # untimed warm-up on a spare pose
        except SolverError as exc:
            if "no analytic" in str(exc):  # the contract's way of saying this case is not implemented yet
                raise Unavailable(str(exc)) from None
            raise
        return {"i": 0, "n": n, "found": {}, "truth": poses, "sensed": sensed,
                "f": lambda s: forward_displacement(robot, s, feet, method=how)}
    return setup


def _fd_run(state):
    i = state["i"]
    state["i"] = (i + 1) % state["n"]
    state["found"][i] = state["f"](state["sensed"][i])


def _pose_vec(pose) -> np.ndarray:
    return np.concatenate([np.asarray(pose.rotation).ravel(), np.asarray(pose.translation)])


def _fd_collect(state) -> dict:
    found = {i: [_pose_vec(s.pose) for s in res.solutions] for i, res in state["found"].items()}
    n_total = [state["found"][i].n_total for i in sorted(found)]
    truth_found = sum(any(_close(v, _pose_vec(state["truth"][i])) for v in found[i]) for i in found)
    return {"poses": len(found), "solutions": [len(found[i]) for i in sorted(found)],
            "n_total": n_total, "true_pose_found": int(truth_found), "_found": found}


def _close(a: np.ndarray, b: np.ndarray) -> bool:
    return float(np.abs(a - b).max()) < SAME_POSE_TOL


def recall(analytic: dict, numeric: dict) -> dict:
    """Recall of each method against the union of distinct solutions, over the poses both solved.

    Args:
        analytic, numeric: ``_found`` maps of :func:`_fd_collect` (pose index -> solution pose vectors).

    Returns:
        ``{"poses", "union", "analytic", "numeric", "recall_analytic", "recall_numeric"}`` (recall in [0, 1]).
    """
    common = sorted(set(analytic) & set(numeric))
    union = hits_a = hits_n = 0
    for i in common:
        u: list[np.ndarray] = []
        for v in [*analytic[i], *numeric[i]]:
            if not any(_close(v, w) for w in u):
                u.append(v)
        union += len(u)
        hits_a += sum(any(_close(w, v) for v in analytic[i]) for w in u)
        hits_n += sum(any(_close(w, v) for v in numeric[i]) for w in u)
    return {"poses": len(common), "union": union, "analytic": hits_a, "numeric": hits_n,
            "recall_analytic": hits_a / union if union else float("nan"),
            "recall_numeric": hits_n / union if union else float("nan")}


def fd_case(pattern: str, method: str) -> Case:
    """Forward displacement of one sensing case of :data:`PATTERNS` by ``method``, one pose per sample."""
    full, quick = POSES[method]
    return Case(f"strider.fd.{pattern}.{method}",
                f"forward_displacement {pattern} (unsensed {', '.join(f'Θ{j}{l}' for l, j in PATTERNS[pattern]) or 'none'}),"
                f" method={_method(pattern, method)!r}, one pose, Pinocchio-verified", _fd_setup(pattern, method), _fd_run,
                units=1, unit="pose",
                params={"case": pattern.split(".")[0], "unsensed": [list(k) for k in PATTERNS[pattern]], "method": method},
                calls_per_sample=1, repeats=full, repeats_quick=quick, collect=_fd_collect,
                quick=pattern in ("3-3-3", "2-2-2") or method == "analytic")


# --- batched forward 2-2-2 ---------------------------------------------------------------------------

def _fd_batch_setup(n: int):
    def setup():
        f = _first_api("forward_displacement_batch", "batch_forward_displacement")
        robot, feet, poses, angles = _poses(_POOL)  # the first poses are those of the per-pose cases
        keep = [(l, j) for l in (1, 2, 3) for j in (2, 3, 4) if (l, j) not in PATTERNS["2-2-2"]]
        sensed = {k: np.array([angles[i % _POOL, k[0] - 1, k[1] - 2] for i in range(n)]) for k in keep}
        f(robot, {k: v[:1] for k, v in sensed.items()}, feet)  # warm-up
        return {"f": lambda: f(robot, sensed, feet), "out": None, "n": min(n, _POOL), "truth": poses}
    return setup


def _fd_batch_run(state):
    state["out"] = state["f"]()


def _fd_batch_read_run(state):
    # a ForwardBatch builds its ForwardResult / Solution objects when first read: read them all
    out = state["f"]()
    for res in out:
        for s in res.solutions:
            s.pose
    state["out"] = out


def _fd_batch_collect(state) -> dict:
    # the solutions of the distinct poses of the last call, in the per-pose cases' format (for recall)
    state["found"] = dict(enumerate(state["out"][:state["n"]]))
    return _fd_collect(state)


def fd_batch_case(n: int, *, name: str | None = None, read: bool = False) -> Case:
    """The batched analytic 2-2-2 entry point over ``n`` poses in one call (keeps the solutions for recall);
    ``read``: the timing includes reading every result (building the lazy ForwardResult and Solution
    objects), as a caller that uses them pays."""
    what = "every result read (Solution objects built)" if read else "results not read (arrays only)"
    return Case(name or f"strider.fd.2-2-2.{'batch_read' if read else 'batch'}.n{n}",
                f"forward_displacement_batch 2-2-2, verify='kinematic', one call over N={n} poses, {what}",
                _fd_batch_setup(n), _fd_batch_read_run if read else _fd_batch_run, units=n, unit="pose",
                params={"case": "2-2-2", "N": n, "batched": True, "verify": "kinematic", "read": read},
                collect=_fd_batch_collect)


# --- tracked 2-2-2 (issue 12) ------------------------------------------------------------------------

#: Cycles of the tracked trajectory (nearby poses, 1 mm and 0.05 deg apart).
TRACK_CYCLES = 400
TRACK_TARGET_MS = 0.3
#: Issue 12's per-pose targets [ms]: every case, and 2-2-2; batched 2-2-2 at N = 1000 per pose.
CASE_TARGET_MS, TARGET_222_MS, BATCH_TARGET_MS = 1.0, 0.5, 0.1


def _track_setup():
    (PoseTracker,) = api("PoseTracker")
    from stridyn.strider.inverse import inverse_displacement
    from stridyn.strider.model.pose import BodyPose
    from stridyn.strider.forward.sensing import sensed_from_angles

    robot, feet, poses, _ = _poses(1)
    p0 = poses[0]
    track = [BodyPose(p0.rotation, p0.translation + 1e-3 * k * np.array([0.6, -0.3, -0.7]))
             for k in range(TRACK_CYCLES)]
    sensed = [sensed_from_angles(inverse_displacement(robot, p, feet), PATTERNS["2-2-2"]) for p in track]
    tracker = PoseTracker(robot, feet, PATTERNS["2-2-2"], initial=track[0])
    tracker.update(sensed[0])                                   # the start (a full solve), untimed
    return {"tracker": tracker, "sensed": sensed, "truth": track, "i": 1, "err": 0.0}


def _track_run(state):
    i = state["i"]
    sol = state["tracker"].update(state["sensed"][i])
    state["err"] = max(state["err"], float(sol.pose.distance(state["truth"][i])))
    # back to the start, on the same branch, once the trajectory is used up
    state["i"] = i + 1 if i + 1 < TRACK_CYCLES else 1
    if state["i"] == 1:
        state["tracker"].update(state["sensed"][0])


def _track_collect(state) -> dict:
    return {"max_error": state["err"], "full_solves": state["tracker"].full_solves}


def track_case() -> Case:
    """PoseTracker.update on a 2-2-2 trajectory of nearby poses (Pinocchio-verified), one update per call."""
    return Case("strider.tracker.2-2-2.update", "PoseTracker.update, 2-2-2, nearby poses (warm start)", _track_setup,
                _track_run, units=1, unit="update", params={"case": "2-2-2", "tracked": True},
                collect=_track_collect, quick=True)


# --- cold start of the compiled kernels ----------------------------------------------------------------

_COLD = textwrap.dedent("""
    import json, time
    t0 = time.perf_counter()
    import numpy as np
    from stridyn.strider import PAPER_FEET, PAPER_POSE, Strider, forward_displacement, forward_displacement_batch
    from stridyn.strider import inverse_displacement, sensed_from_angles
    robot = Strider()
    th = inverse_displacement(robot, PAPER_POSE, PAPER_FEET)
    t1 = time.perf_counter()
    for unsensed in (((1, 2), (2, 3), (3, 4)), ((2, 4), (3, 2), (3, 4)), ((3, 2), (3, 3)), ((2, 4), (3, 4)), ()):
        forward_displacement(robot, sensed_from_angles(th, unsensed), PAPER_FEET)
    keep = {k: np.array([v]) for k, v in sensed_from_angles(th, ((1, 2), (2, 3), (3, 4))).items()}
    forward_displacement_batch(robot, keep, PAPER_FEET)
    print(json.dumps({"import_s": t1 - t0, "first_calls_s": time.perf_counter() - t1}))
""")


def _cold_setup():
    return {"runs": []}


def _cold_run(state):
    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "NUMBA_CACHE_DIR": tmp}
        runs = []
        for _ in range(2):  # 1: every kernel compiled; 2: a new process loading them from the disk cache
            proc = subprocess.run([sys.executable, "-c", _COLD], capture_output=True, text=True, env=env, timeout=1800)
            if proc.returncode != 0:
                raise RuntimeError(proc.stderr.strip().splitlines()[-1] if proc.stderr.strip() else "cold start failed")
            runs.append(json.loads(proc.stdout))
    state["runs"] = runs


def _cold_collect(state) -> dict:
    first, again = state["runs"]
    return {"first_calls_compile_s": first["first_calls_s"], "first_calls_from_disk_cache_s": again["first_calls_s"],
            "import_s": again["import_s"]}


def cold_case() -> Case:
    """The first forward-displacement calls of a fresh environment (every numba kernel compiled, then
    a second process loading them from the on-disk cache)."""
    return Case("strider.fd.cold_start", "first forward_displacement calls (2-2-2, 3-2-1, 3-3-1, 3-2-2, 3-3-3, "
                "batch): numba compile, then from the disk cache", _cold_setup, _cold_run, unit="run",
                calls_per_sample=1, repeats=1, collect=_cold_collect, quick=False)


def cases() -> list[Case]:
    """Inverse displacement (per pose, N=100, N=10^4), forward per case and method, batched 2-2-2
    (N = 100, 1000), the tracker's update, the kernels' cold start."""
    out = [inverse_case(None), inverse_case(100), inverse_case(10_000)]
    for pattern in PATTERNS:
        out += [fd_case(pattern, "analytic"), fd_case(pattern, "numeric")]
    out += [fd_batch_case(100), fd_batch_case(1000), fd_batch_case(1000, read=True), track_case(), cold_case()]
    return out


def ratios() -> list[Ratio]:
    """Batched vs per-pose, and analytic vs numeric per sensing case."""
    out = [Ratio("strider.inverse.batched_vs_single.n10000", "strider.inverse.n10000", "strider.inverse.single",
                 "batched vs per-pose inverse displacement, per pose")]
    out += [Ratio(f"strider.fd.{p}.analytic_vs_numeric", f"strider.fd.{p}.analytic", f"strider.fd.{p}.numeric",
                  f"forward {p}: analytic vs numeric, median per pose") for p in PATTERNS]
    out += [Ratio("strider.fd.2-2-2.batched_vs_single.n100", "strider.fd.2-2-2.batch.n100", "strider.fd.2-2-2.analytic",
                  "batched (kinematic verification, results not read) vs per-pose analytic 2-2-2 "
                  "(Pinocchio-verified), per pose"),
            Ratio("strider.fd.2-2-2.batch_read_vs_not.n1000", "strider.fd.2-2-2.batch_read.n1000",
                  "strider.fd.2-2-2.batch.n1000", "batched 2-2-2 N=1000: results read vs not read, per pose")]
    return out


def _judge_222(case: str):
    def judge(results) -> Verdict:
        a, n = results[case], results["strider.fd.2-2-2.numeric"]
        ms = a.per_unit.median * 1e3
        speedup = n.per_unit.median / a.per_unit.median
        rc = recall(a.extra["_found"], n.extra["_found"])
        ok = ms <= TARGET_MS and speedup >= TARGET_SPEEDUP and rc["recall_analytic"] >= rc["recall_numeric"]
        return Verdict("met" if ok else "not met",
                       f"{ms:.3g} ms/pose (need <= {TARGET_MS:g}), {speedup:.3g}x numeric (need >= {TARGET_SPEEDUP:g}), "
                       f"recall analytic {rc['recall_analytic']:.3f} vs numeric {rc['recall_numeric']:.3f} "
                       f"over {rc['poses']} poses ({rc['union']} distinct solutions)")
    return judge


def targets() -> list[Target]:
    """Issue 5's 2-2-2 speed target, judged for the per-pose and the batched analytic paths."""
    goal = f"<= {TARGET_MS:g} ms median per pose and >= {TARGET_SPEEDUP:g}x faster than numeric at equal recall"
    return [Target("strider.fd.2-2-2", f"analytic 2-2-2 (per pose, Pinocchio-verified) {goal}",
                   ("strider.fd.2-2-2.analytic", "strider.fd.2-2-2.numeric"), _judge_222("strider.fd.2-2-2.analytic"),
                   quick=False, not_quick=NOT_QUICK_RECALL),
            Target("strider.fd.2-2-2.batch",
                   f"batched analytic 2-2-2 (N=100, kinematic verification, results not read) {goal}",
                   ("strider.fd.2-2-2.batch.n100", "strider.fd.2-2-2.numeric"), _judge_222("strider.fd.2-2-2.batch.n100"),
                   quick=False, not_quick=NOT_QUICK_RECALL)
            ] + issue12_targets()


#: Why the recall targets are not judged in a quick run.
NOT_QUICK_RECALL = (f"recall against the numeric method over {POSES['numeric'][1]} poses means nothing; the full run "
                    f"compares {POSES['analytic'][0]} / {POSES['numeric'][0]} poses")


def _judge_ms(case: str, limit_ms: float, *, numeric: str | None = None):
    def judge(results) -> Verdict:
        a = results[case]
        ms = a.per_unit.median * 1e3
        ok = ms <= limit_ms
        extra = ""
        if numeric is not None and results.get(numeric) and results[numeric].ok and "_found" in a.extra:
            rc = recall(a.extra["_found"], results[numeric].extra["_found"])
            ok &= rc["recall_analytic"] >= rc["recall_numeric"]
            extra = f", recall analytic {rc['recall_analytic']:.3f} vs numeric {rc['recall_numeric']:.3f}"
        if "max_error" in a.extra:
            extra += f", largest error vs the true pose {a.extra['max_error']:.2g}, {a.extra['full_solves']} full solves"
        return Verdict("met" if ok else "not met", f"{ms:.3g} ms (need <= {limit_ms:g}){extra}")
    return judge


def issue12_targets() -> list[Target]:
    """Issue 12: every case <= 1 ms per pose (Pinocchio-verified), 2-2-2 <= 0.5 ms, batched 2-2-2 <= 0.1 ms
    per pose at N = 1000, the tracker's update <= 0.3 ms."""
    out = []
    for p in PATTERNS:
        limit = TARGET_222_MS if p == "2-2-2" else CASE_TARGET_MS
        out.append(Target(f"strider.fd12.{p}", f"analytic {p} per pose, Pinocchio-verified, <= {limit:g} ms median",
                          (f"strider.fd.{p}.analytic", f"strider.fd.{p}.numeric"),
                          _judge_ms(f"strider.fd.{p}.analytic", limit, numeric=f"strider.fd.{p}.numeric"),
                          quick=False, not_quick=NOT_QUICK_RECALL))
    out.append(Target("strider.fd12.batch", f"batched 2-2-2 at N=1000 (kinematic verification, results not read) "
                                            f"<= {BATCH_TARGET_MS:g} ms per pose",
                      ("strider.fd.2-2-2.batch.n1000",), _judge_ms("strider.fd.2-2-2.batch.n1000", BATCH_TARGET_MS)))
    out.append(Target("strider.fd12.batch_read", f"batched 2-2-2 at N=1000 (kinematic verification, every result "
                                                 f"read) <= {BATCH_TARGET_MS:g} ms per pose",
                      ("strider.fd.2-2-2.batch_read.n1000",),
                      _judge_ms("strider.fd.2-2-2.batch_read.n1000", BATCH_TARGET_MS)))
    out.append(Target("strider.tracker", f"PoseTracker.update 2-2-2, nearby poses, <= {TRACK_TARGET_MS:g} ms median",
                      ("strider.tracker.2-2-2.update",), _judge_ms("strider.tracker.2-2-2.update", TRACK_TARGET_MS)))
    return out


def _table_row(label: str, a, n) -> tuple:
    row = [label, a.extra["poses"], a.per_unit.median * 1e3, float(np.mean(a.extra["solutions"])),
           f"{a.extra['true_pose_found']}/{a.extra['poses']}"]
    if n and n.ok:
        rc = recall(a.extra["_found"], n.extra["_found"])
        row += [n.per_unit.median * 1e3, float(np.mean(n.extra["solutions"])),
                f"{n.extra['true_pose_found']}/{n.extra['poses']}", rc["poses"], rc["union"],
                rc["recall_analytic"], rc["recall_numeric"]]
    else:
        row += ["n/a"] * 7
    return tuple(row)


def tables(results) -> list[Table]:
    """The forward displacement table: time per pose, solutions per pose, truth found, recall."""
    rows = []
    for p in PATTERNS:
        a, n = results.get(f"strider.fd.{p}.analytic"), results.get(f"strider.fd.{p}.numeric")
        if a and a.ok:
            rows.append(_table_row(p, a, n))
    for name, label in (("strider.fd.2-2-2.batch.n100", "2-2-2 batch N=100 (kinematic, not read)"),
                        ("strider.fd.2-2-2.batch.n1000", "2-2-2 batch N=1000 (kinematic, not read)"),
                        ("strider.fd.2-2-2.batch_read.n1000", "2-2-2 batch N=1000 (kinematic, read)")):
        batch = results.get(name)
        if batch and batch.ok:
            rows.append(_table_row(label, batch, results.get("strider.fd.2-2-2.numeric")))
    if not rows:
        return []
    return [Table("STriDER forward displacement: time per pose [ms] and solutions found (per pose: Pinocchio-verified)",
                  ("case", "poses", "analytic ms", "sols/pose", "truth found", "numeric ms", "sols/pose",
                   "truth found", "common poses", "union", "recall analytic", "recall numeric"),
                  tuple(rows), "recall = distinct solutions a method found / distinct solutions either found, "
                               "on the poses both solved")]


def scaling_paths() -> dict:
    """Batched paths for the scaling suite: path -> ``factory(N, name)`` -> :class:`Case`."""
    return {"strider.inverse": lambda n, name: inverse_case(n, name=name),
            "strider.fd.batch": lambda n, name: fd_batch_case(n, name=name)}


SUITE = Suite("strider", "STriDER inverse and forward displacement: analytic vs numeric", cases, ratios, targets,
              tables)
