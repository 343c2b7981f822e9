"""stridyn.sweep: grids, input order, chunking invariance, failures by index, Dask clusters.

The reference for every sweep is a plain Python loop over the same points. The Dask tests share one
loopback LocalCluster of two worker processes (starting one costs seconds).
"""

from __future__ import annotations

import functools
import itertools
import os
import socket
import time

import numpy as np
import pytest

from stridyn import sweep
from stridyn.errors import InputError, SchedulerError, UnknownOptionError


# Module-level functions: picklable by reference, importable by the spawned workers.
def _point_fn(p):
    x, y = p["x"], p["y"]
    return {"r": np.hypot(x, y) * np.sin(3.0 * x) + np.exp(-y), "v": np.array([np.cos(x * y), x**3 - y]),
            "i": int(round(10 * x))}


def _batch_fn(c):
    x, y = c["x"], c["y"]
    return {"r": np.hypot(x, y) * np.sin(3.0 * x) + np.exp(-y), "v": np.stack([np.cos(x * y), x**3 - y], axis=-1)}


def _faulty_point(p):
    if p["x"] == 0.5 and p["y"] == -1.0:
        raise ZeroDivisionError("pole at (0.5, -1)")
    if p["x"] == -1.0 and p["y"] == 2.0:
        return {"r": float("nan"), "v": np.zeros(2), "i": 0}
    return _point_fn(p)


def _faulty_batch(c):
    if np.any((c["x"] == 0.5) & (c["y"] == -1.0)):
        raise ZeroDivisionError("pole at (0.5, -1)")
    return _batch_fn(c)


def _killing_point(p, marker):
    """Kill the worker process running the first evaluation of point 7 (the marker makes it once)."""
    if p["x"] == GRID[7]["x"] and p["y"] == GRID[7]["y"]:
        try:
            fd = os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            pass
        else:
            os.close(fd)
            os._exit(1)
    return _point_fn(p)


GRID = sweep.grid(x=np.linspace(-1.0, 1.0, 5), y=np.array([-1.0, 0.25, 2.0]))


def _loop(fn, points):
    rows = [fn(p) for p in points]
    return {k: np.array([r[k] for r in rows]) for k in rows[0]}


def _equal(a: dict, b: dict) -> bool:
    """Bit-for-bit equality of two value dicts (NaNs in the same places count as equal)."""
    return a.keys() == b.keys() and all(a[k].dtype == b[k].dtype and a[k].shape == b[k].shape
                                        and np.array_equal(a[k], b[k], equal_nan=True) for k in a)


# ------------------------------------------------------------------------------------------------ grid
def test_grid_is_the_cartesian_product_last_axis_fastest():
    g = sweep.grid(a=[1, 2], b=[10.0, 20.0, 30.0], c=["p", "q"])
    expected = [dict(a=a, b=b, c=c) for a, b, c in itertools.product([1, 2], [10.0, 20.0, 30.0], ["p", "q"])]
    assert len(g) == 12 and list(g) == expected
    assert g[-1] == expected[-1] and g[5] == expected[5]
    assert list(g[3:10:2]) == expected[3:10:2] and isinstance(g[3:10:2], sweep.Grid)
    cols = g[2:7].columns()
    assert cols["b"].tolist() == [e["b"] for e in expected[2:7]] and cols["c"].tolist() == [e["c"] for e in expected[2:7]]


def test_grid_of_a_million_points_stays_lazy():
    g = sweep.grid(a=np.arange(1000.0), b=np.arange(1000.0))
    assert len(g) == 10**6 and g[123_456] == {"a": 123.0, "b": 456.0}
    assert g[999_000:][0] == {"a": 999.0, "b": 0.0}


# ------------------------------------------------------------------------------------------------ serial
def test_serial_values_are_in_input_order_and_equal_a_plain_loop():
    res = sweep.run(_point_fn, GRID, scheduler="serial", progress=False)
    assert _equal(res.values, _loop(_point_fn, GRID)) and not res.failures and res.ok.all()
    as_list = sweep.run(_point_fn, list(GRID), scheduler="serial", progress=False)
    as_cols = sweep.run(_point_fn, GRID.columns(), scheduler="serial", progress=False)
    assert _equal(as_list.values, res.values) and _equal(as_cols.values, res.values)


@pytest.mark.parametrize("batch", [False, True])
def test_serial_result_does_not_depend_on_the_chunking(batch):
    fn = _batch_fn if batch else _point_fn
    runs = [sweep.run(fn, GRID, scheduler="serial", batch=batch, chunk_size=c, progress=False) for c in (1, 4, 7, 15, 99)]
    assert all(_equal(r.values, runs[0].values) for r in runs)
    assert np.array_equal(runs[0].values["r"], _loop(_point_fn, GRID)["r"])


def test_default_chunk_rule():
    assert sweep.default_chunk_size(10, 2, False) == 1
    assert sweep.default_chunk_size(3200, 2, False) == 100
    assert sweep.default_chunk_size(10**6, 2, False) == 5000 and sweep.default_chunk_size(10**6, 2, True) == 31250
    assert sweep.default_chunk_size(10**8, 2, True) == 50000


@pytest.mark.parametrize("batch", [False, True])
def test_failing_points_are_reported_by_index_and_values_and_nothing_else_is_lost(batch):
    fn = _faulty_batch if batch else _faulty_point
    res = sweep.run(fn, GRID, scheduler="serial", batch=batch, chunk_size=4, progress=False)
    pole = next(i for i, p in enumerate(GRID) if p == {"x": 0.5, "y": -1.0})
    nan = next(i for i, p in enumerate(GRID) if p == {"x": -1.0, "y": 2.0})
    by_index = {f.index: f for f in res.failures}
    expected = {pole} if batch else {pole, nan}
    assert set(by_index) == expected
    assert by_index[pole].point == {"x": 0.5, "y": -1.0} and "ZeroDivisionError: pole" in by_index[pole].error
    if not batch:
        assert "NaN" in by_index[nan].error and "'r'" in by_index[nan].error
    ref = _loop(_point_fn, GRID)
    good = np.array([i not in expected for i in range(len(GRID))])
    assert np.array_equal(res.ok, good)
    assert np.array_equal(res.values["r"][good], ref["r"][good]) and np.isnan(res.values["r"][~good]).all()
    assert np.array_equal(res.values["v"][good], ref["v"][good])
    if not batch:  # an integer result is promoted to float so that the failed rows can be NaN
        assert res.values["i"].dtype == np.float64 and np.array_equal(res.values["i"][good], ref["i"][good])


def test_batch_nan_row_is_a_failure_of_that_point_only():
    def fn(c):
        return {"r": np.where(c["x"] > 0.9, np.nan, c["x"] * c["y"])}
    res = sweep.run(fn, GRID, scheduler="serial", batch=True, progress=False)
    assert [f.index for f in res.failures] == [i for i, p in enumerate(GRID) if p["x"] > 0.9]
    assert all("NaN in 'r'" in f.error for f in res.failures)


def test_save_and_load_round_trip(tmp_path):
    res = sweep.run(_faulty_point, GRID, scheduler="serial", progress=False)
    path = res.save(tmp_path / "sweep")
    back = sweep.SweepResult.load(path)
    assert path.suffix == ".npz" and _equal(back.values, res.values)
    assert _equal(back.points.columns(), res.points.columns())
    assert [(f.index, f.point, f.error) for f in back.failures] == [(f.index, f.point, f.error) for f in res.failures]
    assert (back.workers, back.scheduler, back.chunk_size) == (res.workers, res.scheduler, res.chunk_size)


# ------------------------------------------------------------------------------------------------ bad input
@pytest.mark.parametrize("make, fragment", [
    (lambda: sweep.grid(), "at least one axis"),
    (lambda: sweep.grid(a=[1, 2], b=[]), "'b' is empty"),
    (lambda: sweep.grid(a=[[1, 2], [3, 4]]), "(2, 2)"),
    (lambda: sweep.grid(a="abc"), "'abc'"),
    (lambda: sweep.run(_point_fn, {"x": [1.0, 2.0], "y": [1.0]}, scheduler="serial"), "'x': 2, 'y': 1"),
    (lambda: sweep.run(_point_fn, [], scheduler="serial"), "empty"),
    (lambda: sweep.run(_point_fn, [{"x": 1.0, "y": 1.0}, {"x": 2.0}], scheduler="serial"), "points[1]"),
    (lambda: sweep.run(_point_fn, [{"x": [1.0, 2.0], "y": 1.0}], scheduler="serial"), "points[0]['x']"),
    (lambda: sweep.run(lambda p: p["x"], GRID, scheduler="serial"), "got float"),
    (lambda: sweep.run(lambda c: [c["x"]], GRID, scheduler="serial", batch=True), "got list"),
    (lambda: sweep.run(lambda c: {"r": c["x"][:2]}, GRID, scheduler="serial", batch=True, chunk_size=5),
     "leading axis 5"),
    (lambda: sweep.run(lambda p: {"r": 1.0} if p["x"] < 0 else {"s": 1.0}, GRID, scheduler="serial"), "keys"),
    (lambda: sweep.run(_point_fn, GRID, scheduler="serial", chunk_size=0), "chunk_size"),
    (lambda: sweep.run(42, GRID, scheduler="serial"), "42"),
])
def test_bad_grids_points_and_results_raise_input_error(make, fragment):
    with pytest.raises(InputError) as info:
        make()
    assert fragment in str(info.value)


def test_unknown_scheduler_option():
    with pytest.raises(UnknownOptionError, match="'seriall'"):
        sweep.run(_point_fn, GRID, scheduler="seriall")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_unreachable_scheduler_address_fails_quickly_with_a_stridyn_error():
    address = f"tcp://127.0.0.1:{_free_port()}"  # bound then released: nobody listens there
    with pytest.raises(SchedulerError) as info:
        sweep.run(_point_fn, GRID, scheduler=address, connect_timeout=1.0, progress=False)
    assert address in str(info.value) and info.value.value == address


# ------------------------------------------------------------------------------------------------ Dask
@pytest.fixture(scope="module")
def cluster():
    with sweep.local_cluster(2) as cl:  # loopback, random ports
        yield cl


@pytest.fixture(scope="module")
def client(cluster):
    import distributed
    with distributed.Client(cluster, set_as_default=False) as c:
        yield c


def test_two_worker_cluster_equals_serial_bit_for_bit(client, cluster):
    serial_pt = sweep.run(_faulty_point, GRID, scheduler="serial", progress=False)
    serial_b = sweep.run(_batch_fn, GRID, scheduler="serial", batch=True, progress=False)
    for chunk in (1, 4, None):
        by_client = sweep.run(_faulty_point, GRID, scheduler=client, chunk_size=chunk, progress=False)
        assert by_client.workers == 2 and _equal(by_client.values, serial_pt.values)
        assert [(f.index, f.error) for f in by_client.failures] == [(f.index, f.error) for f in serial_pt.failures]
        by_address = sweep.run(_batch_fn, GRID, scheduler=cluster.scheduler_address, batch=True, chunk_size=chunk,
                               progress=False)
        assert _equal(by_address.values, serial_b.values) and by_address.scheduler == cluster.scheduler_address
    by_cluster = sweep.run(_batch_fn, GRID, scheduler=cluster, batch=True, progress=False)
    assert _equal(by_cluster.values, serial_b.values) and by_cluster.workers == 2


def test_sweep_survives_a_worker_killed_mid_sweep(client, tmp_path):
    marker = tmp_path / "killed-once"
    fn = functools.partial(_killing_point, marker=str(marker))
    before = set(client.nthreads())
    res = sweep.run(fn, GRID, scheduler=client, chunk_size=2, progress=False)
    assert marker.exists()  # the worker running point 7 did call os._exit
    assert _equal(res.values, _loop(_point_fn, GRID)) and not res.failures
    client.wait_for_workers(2, timeout=60)  # the nanny restarts the killed worker under a new address
    assert set(client.nthreads()) != before


def test_embedded_cluster_by_default_equals_serial():
    start = time.perf_counter()
    res = sweep.run(_point_fn, GRID, n_workers=1, progress=False)
    assert res.scheduler.startswith("tcp://127.0.0.1:") and res.workers == 1
    assert _equal(res.values, sweep.run(_point_fn, GRID, scheduler="serial", progress=False).values)
    assert res.elapsed <= time.perf_counter() - start
