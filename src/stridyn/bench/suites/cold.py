"""Cold start: what the first public call of a fresh process costs, before and after ``stridyn warmup``.

Every step of :func:`stridyn.warmup.steps` (Wright's ``eom``, ``forward_displacement`` of each STriDER
sensing case, the batched 2-2-2) runs in a new Python process, twice over: first in an environment
whose numba and stridyn caches are empty, the steps one after another in one process (each pays the
compilation of the kernels no earlier step compiled: the first-call cost a user meets without a
warm-up), then each step alone in its own fresh process on the caches the first pass filled (what a
call costs after ``stridyn warmup``: import, load the machine code, run). Full run only: the first
pass compiles every kernel (minutes on 2 cores).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import textwrap

from stridyn.bench.harness import Case, Target, Verdict
from stridyn.bench.suite import Suite, Table

#: No first call after a warm-up may cost more than this [s] (issue 22: "a few seconds").
AFTER_WARMUP_S = 5.0

_FIRST_CALLS = textwrap.dedent("""
    import json, sys, time
    t0 = time.perf_counter()
    from stridyn.warmup import run_step, steps
    out = {"import_s": time.perf_counter() - t0, "steps": {}}
    for label in sys.argv[1:] or [label for label, _ in steps()]:
        t = time.perf_counter()
        run_step(label)
        out["steps"][label] = time.perf_counter() - t
    print(json.dumps(out))
""")


def _python(args: list[str], env: dict) -> dict:
    proc = subprocess.run([sys.executable, "-c", _FIRST_CALLS, *args], capture_output=True, text=True, env=env,
                          timeout=3600)
    if proc.returncode != 0:
        raise RuntimeError(proc.stderr.strip().splitlines()[-1] if proc.stderr.strip() else "cold start failed")
    return json.loads(proc.stdout)


def _setup():
    return {}


def _run(state):
    from stridyn.warmup import steps

    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "NUMBA_CACHE_DIR": os.path.join(tmp, "numba"),
               "STRIDYN_CACHE_DIR": os.path.join(tmp, "stridyn")}
        state["cold"] = _python([], env)
        state["warm"] = {label: _python([label], env) for label, _ in steps()}


def _collect(state) -> dict:
    cold, warm = state["cold"], state["warm"]
    return {"import_s": cold["import_s"], "first_call_compile_s": cold["steps"],
            "first_call_after_warmup_s": {k: v["steps"][k] for k, v in warm.items()},
            "import_after_warmup_s": {k: v["import_s"] for k, v in warm.items()}}


def cases() -> list[Case]:
    """One case: every warm-up step's first call, cold and after warm-up, each in a fresh process."""
    return [Case("cold.first_calls", "first public calls in fresh processes: empty caches, then after a warm-up",
                 _setup, _run, unit="run", calls_per_sample=1, repeats=1, collect=_collect, quick=False)]


def _judge(results) -> Verdict:
    after = results["cold.first_calls"].extra["first_call_after_warmup_s"]
    worst = max(after, key=after.get)
    return Verdict("met" if after[worst] <= AFTER_WARMUP_S else "not met",
                   f"slowest first call after warm-up: {worst} {after[worst]:.2f} s (need <= {AFTER_WARMUP_S:g} s); "
                   f"without warm-up it compiled for up to "
                   f"{max(results['cold.first_calls'].extra['first_call_compile_s'].values()):.0f} s")


def targets() -> list[Target]:
    """Issue 22: no public call pays more than a few seconds of compilation once warmed up."""
    return [Target("cold.after_warmup", f"every first public call after stridyn warmup <= {AFTER_WARMUP_S:g} s",
                   ("cold.first_calls",), _judge)]


def tables(results) -> list[Table]:
    """First call of each step [s]: empty caches (compiling) vs after the warm-up."""
    r = results.get("cold.first_calls")
    if r is None or not r.ok:
        return []
    cold, warm = r.extra["first_call_compile_s"], r.extra["first_call_after_warmup_s"]
    rows = tuple((k, cold[k], warm[k], r.extra["import_after_warmup_s"][k]) for k in cold)
    return [Table("Cold start: first call in a fresh process [s]",
                  ("step", "empty caches", "after warm-up", "import stridyn"), rows,
                  "empty caches: steps in order in one process, each compiling what earlier steps did not; "
                  "after warm-up: each step alone in a new process")]


SUITE = Suite("cold", "first public calls in fresh processes, before and after stridyn warmup", cases,
              targets=targets, tables=tables)
