"""stridyn.sweep on a failing cluster: every fault ends within its bound, with a stridyn error.

Each test builds its fault on loopback with ephemeral ports (a non-Dask HTTP server, a middlebox
answering garbage, a scheduler and a worker started as ``dask`` processes and killed mid-run, a
worker killed on one chunk again and again, a script without the main guard). Every wait has a
deadline; the reference values are a plain loop over the same points.
"""

from __future__ import annotations

import functools
import http.server
import os
import selectors
import signal
import socketserver
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from stridyn import sweep
from stridyn.errors import InputError, SchedulerError, SweepError

GRID = sweep.grid(x=np.linspace(-1.0, 1.0, 6), y=np.array([0.5, 2.0]))
DASK = [sys.executable, "-m", "distributed.cli.dask_scheduler"]
#: The processes unpickle this module's functions by reference: they need this interpreter's path.
ENV = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}


def _value(p):
    return {"r": p["x"] * p["y"] + np.sin(p["x"])}


def _loop(points):
    return np.array([_value(p)["r"] for p in points])


# ------------------------------------------------------------------------------------ loopback servers
@pytest.fixture
def serve():
    """Start a threaded TCP server on 127.0.0.1:0 with a handler class; yields its tcp:// address."""
    servers = []

    def start(handler, cls=socketserver.ThreadingTCPServer):
        srv = cls(("127.0.0.1", 0), handler)
        srv.daemon_threads = True
        threading.Thread(target=srv.serve_forever, daemon=True).start()
        servers.append(srv)
        return f"tcp://127.0.0.1:{srv.server_address[1]}"

    yield start
    for srv in servers:
        srv.shutdown()
        srv.server_close()


class _Garbage(socketserver.BaseRequestHandler):
    """A middlebox: answers any connection with an 8-byte length prefix of 2**64 - 1 and noise."""

    def handle(self):
        self.request.sendall(b"\xff" * 8 + b"HTTP/1.1 400 Bad Request\r\n\r\n")


def test_a_non_dask_http_server_is_a_scheduler_error_within_connect_timeout(serve):
    address = serve(http.server.SimpleHTTPRequestHandler, http.server.ThreadingHTTPServer)
    with pytest.raises(SchedulerError) as info:
        sweep.run(_value, GRID, scheduler=address, connect_timeout=2.0, progress=False)
    assert address in str(info.value) and "2 s" in str(info.value) and info.value.value == address


def test_a_middlebox_answering_garbage_is_a_scheduler_error_not_an_exabyte_allocation(serve):
    address = serve(_Garbage)
    with pytest.raises(SchedulerError) as info:
        sweep.run(_value, GRID, scheduler=address, connect_timeout=5.0, progress=False)
    assert "not a Dask scheduler" in str(info.value) and str(2**64 - 1) in str(info.value)


@pytest.mark.parametrize("kw, fragment", [({"connect_timeout": True}, "connect_timeout must be a number"),
                                          ({"resubmits": -1}, "resubmits must be an integer >= 0, got -1"),
                                          ({"resubmits": 1.5}, "resubmits must be an integer, got float 1.5"),
                                          ({"worker_timeout": 0}, "worker_timeout must be > 0"),
                                          ({"progress": "no"}, "progress must be True or False")])
def test_bad_fault_options_are_refused_before_any_connection(kw, fragment):
    with pytest.raises(InputError) as info:
        sweep.run(_value, GRID, scheduler="tcp://127.0.0.1:1", **kw)
    assert fragment in str(info.value)


# ------------------------------------------------------------------------------------ dask processes
def _line(proc, marker: str, deadline: float = 120.0) -> str:
    """The first stderr line of ``proc`` containing ``marker``, waited for with a deadline."""
    sel = selectors.DefaultSelector()
    sel.register(proc.stderr, selectors.EVENT_READ)
    end = time.monotonic() + deadline
    seen = []
    while time.monotonic() < end:
        if not sel.select(timeout=end - time.monotonic()):
            break
        line = proc.stderr.readline()
        if not line:
            break
        seen.append(line)
        if marker in line:
            return line
    raise AssertionError(f"{marker!r} not printed within {deadline} s: {''.join(seen)[-2000:]}")


@pytest.fixture
def dask_scheduler():
    """A ``dask scheduler`` process on 127.0.0.1, ephemeral port; yields (address, process)."""
    procs = []

    def start_worker(address, *extra):
        w = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1",
                              "--host", "127.0.0.1", "--no-dashboard", *extra],
                             stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True, env=ENV)
        procs.append(w)
        return w

    sched = subprocess.Popen(DASK + ["--host", "127.0.0.1", "--port", "0", "--no-dashboard"],
                             stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True, env=ENV)
    procs.append(sched)
    address = _line(sched, "Scheduler at:").split("Scheduler at:")[1].strip()
    yield address, sched, start_worker
    for p in procs:
        if p.poll() is None:
            p.kill()
        p.wait(timeout=60)


def _kill_own_worker_at(p, last):
    """Kill the worker process evaluating a point with x == last (the worker runs without a nanny)."""
    if p["x"] == last:
        os._exit(1)
    return _value(p)


def _kill_scheduler_at(p, last, pid):
    if p["x"] == last:
        os.kill(pid, signal.SIGKILL)
    return _value(p)


def test_every_worker_lost_is_a_sweep_error_after_worker_timeout_with_the_completed_points(dask_scheduler):
    address, _, start_worker = dask_scheduler
    start_worker(address, "--no-nanny")
    last = float(GRID[len(GRID) - 1]["x"])
    fn = functools.partial(_kill_own_worker_at, last=last)
    with pytest.raises(SweepError) as info:
        sweep.run(fn, GRID, scheduler=address, chunk_size=2, worker_timeout=3.0, connect_timeout=60.0,
                  progress=False)
    err = info.value
    assert isinstance(err, SchedulerError) and "every worker" in str(err) and "3 s" in str(err)
    res = err.result
    ok = res.ok
    assert len(res) == len(GRID) and 0 < ok.sum() < len(GRID)          # chunks before the kill completed
    assert np.array_equal(res.values["r"][ok], _loop(GRID)[ok]) and np.isnan(res.values["r"][~ok]).all()
    assert all("every worker was lost" in f.error for f in res.failures)
    assert not ok[[i for i, p in enumerate(GRID) if p["x"] == last]].any()


def test_a_scheduler_killed_mid_run_is_a_scheduler_error(dask_scheduler):
    address, sched, start_worker = dask_scheduler
    start_worker(address)
    fn = functools.partial(_kill_scheduler_at, last=float(GRID[5]["x"]), pid=sched.pid)
    with pytest.raises(SchedulerError) as info:
        sweep.run(fn, GRID, scheduler=address, chunk_size=2, worker_timeout=5.0, connect_timeout=60.0,
                  progress=False)
    assert sched.wait(timeout=60) == -signal.SIGKILL
    assert "lost mid-sweep" in str(info.value) or "stopped answering" in str(info.value)
    assert isinstance(info.value, SweepError) and len(info.value.result) == len(GRID)


# ------------------------------------------------------------------------------------ resubmits (issue 24)
def _kill_on_point(p, target, folder):
    """Kill the worker evaluating ``target`` every time, leaving one marker file per death."""
    if p == target:
        n = len(os.listdir(folder))
        Path(folder, f"death-{n}").touch()
        os._exit(1)
    return _value(p)


def test_a_chunk_whose_worker_always_dies_is_resubmitted_then_its_points_fail(tmp_path):
    import dask
    import distributed

    target = GRID[7]
    fn = functools.partial(_kill_on_point, target=target, folder=str(tmp_path))
    # allowed-failures 0: the scheduler gives up (KilledWorker) on the first death, so every later death
    # is sweep.run's own resubmission of the chunk; worker-saturation 1: the worker holds only the chunk it
    # runs, so no other chunk dies with it (with the default 1.1 a second, queued chunk can, under load)
    with dask.config.set({"distributed.scheduler.allowed-failures": 0,
                          "distributed.scheduler.worker-saturation": 1.0}):
        cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1",
                                           dashboard_address=None)
    with cluster:
        res = sweep.run(fn, GRID, scheduler=cluster, chunk_size=3, resubmits=2, progress=False)
    deaths = sorted(os.listdir(tmp_path))
    assert deaths == ["death-0", "death-1", "death-2"]                     # 1 run + 2 resubmits
    chunk = {6, 7, 8}                                                       # chunk_size 3: points 6..8
    assert {f.index for f in res.failures} == chunk
    assert all("KilledWorker" in f.error and "died 3 times" in f.error for f in res.failures)
    ok = res.ok
    assert np.array_equal(res.values["r"][ok], _loop(GRID)[ok]) and ok.sum() == len(GRID) - 3


# ------------------------------------------------------------------------------------ main guard
def test_a_script_without_the_main_guard_gets_the_sentence_that_fixes_it(tmp_path):
    script = tmp_path / "no_guard.py"
    script.write_text("from stridyn import sweep\n\n"
                      "def f(p):\n    return {'y': p['x']}\n\n"
                      "sweep.run(f, [{'x': 1.0}], n_workers=1, progress=False)\n")
    proc = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=300, env=ENV,
                          cwd=tmp_path)
    assert proc.returncode != 0
    last = [ln for ln in proc.stderr.splitlines() if ln.strip()][-1]
    assert "SchedulerError" in last and 'if __name__ == "__main__":' in last, proc.stderr[-3000:]
