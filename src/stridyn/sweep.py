"""Parameter sweeps on Dask: evaluate a function over many points, in parallel, reproducibly.

A sweep maps ``fn`` over points (a list of dicts, a lazy Cartesian :func:`grid`, or columns of
equal-length arrays). The points are cut into chunks, one Dask task per chunk, run on a
``dask.distributed`` cluster — an embedded loopback :class:`distributed.LocalCluster` by default, any
existing cluster by address or :class:`distributed.Client`, or in process with ``"serial"``. Every
chunk runs the same code whatever the cluster, and the results are put back in input order, so a
sweep gives bit-for-bit the serial result whatever the chunking or the number of workers. A point
whose ``fn`` raises or returns NaN is reported (index, values, error) and costs nothing else; a worker
that dies mid-sweep only costs a re-run of its chunk.

Default chunking: ``chunk_size = ceil(N / (16 × workers))``, clipped to ``[1, 5000]`` points for
``batch=False`` and ``[1, 50000]`` for ``batch=True``. Sixteen chunks per worker keep the workers
balanced and the progress bar fine-grained; the caps bound a lost chunk's cost and a batch's memory.
A Dask task costs about a millisecond of scheduling, so any chunk of more than a few points (or a
few hundred vectorised points) is worth it.

See ``docs/sweep.md`` for SLURM (dask-jobqueue) and Kubernetes (dask-kubernetes) clusters.
"""

from __future__ import annotations

import logging
import math
import os
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from stridyn._validation import as_flag, as_int, as_seconds
from stridyn.errors import InputError, SchedulerError, SweepError, UnknownOptionError

__all__ = ["Points", "Grid", "grid", "Failure", "SweepResult", "run", "default_chunk_size", "local_cluster"]

_MAX_CHUNK = {False: 5000, True: 50000}
_CHUNKS_PER_WORKER = 16


# --------------------------------------------------------------------------------------------- points
class Points(Sequence):
    """Sweep points as a sequence of dicts backed by equal-length 1-D columns.

    ``points[i]`` is a dict ``name -> Python scalar``; ``points[a:b]`` is a :class:`Points` of that
    range; :meth:`columns` returns the columns as arrays (leading axis = number of points).

    Args:
        columns: ``name -> 1-D array``, all of the same length > 0.

    Raises:
        InputError: no columns, a non-string name, a column that is not 1-D, of object dtype or of a
            different length than the others, or no points.
    """

    def __init__(self, columns: Mapping[str, Any]):
        self._cols = _check_columns(columns, "points")
        self._n = len(next(iter(self._cols.values())))

    @property
    def names(self) -> tuple[str, ...]:
        """The point coordinates' names, in order."""
        return tuple(self._cols)

    def __len__(self) -> int:
        return self._n

    def __getitem__(self, item):
        if isinstance(item, slice):
            idx = range(self._n)[item]
            if not len(idx):
                _empty_slice(self, item)
            return Points({k: v[np.asarray(idx)] for k, v in self._cols.items()})
        i = _index(item, self._n)
        return {k: v[i].item() for k, v in self._cols.items()}

    def columns(self) -> dict[str, np.ndarray]:
        """The points as ``name -> array`` of shape (N,) (copies: safe to modify)."""
        return {k: v.copy() for k, v in self._cols.items()}

    def __repr__(self) -> str:
        return f"Points(n={self._n}, names={list(self.names)})"


class Grid(Points):
    """The Cartesian product of named axes, last axis fastest, computed lazily.

    Built by :func:`grid`. Indexing computes the point from its flat index (``np.unravel_index``), so
    a grid of 10^6 points costs only its axes until :meth:`columns` is called; a slice is again a lazy
    :class:`Grid` (this is what a sweep ships to each worker).
    """

    def __init__(self, axes: Mapping[str, Any], _range: range | None = None):
        if not axes:
            raise InputError("a grid needs at least one axis, got none", dict(axes))
        checked = {}
        for name, values in axes.items():
            arr = _column(values, f"grid axis {name!r}", name)
            if arr.size == 0:
                raise InputError(f"grid axis {name!r} is empty (a grid needs at least one value per axis): "
                                 f"{values!r}", values)
            checked[name] = arr
        self._axes = checked
        self._shape = tuple(len(v) for v in checked.values())
        self._range = range(math.prod(self._shape)) if _range is None else _range
        self._n = len(self._range)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self._axes)

    @property
    def axes(self) -> dict[str, np.ndarray]:
        """The axes ``name -> 1-D array`` (copies)."""
        return {k: v.copy() for k, v in self._axes.items()}

    @property
    def shape(self) -> tuple[int, ...]:
        """Number of values per axis (the full grid's shape, whatever slice this is)."""
        return self._shape

    def __getitem__(self, item):
        if isinstance(item, slice):
            if not len(self._range[item]):
                _empty_slice(self, item)
            return Grid(self._axes, self._range[item])
        flat = self._range[_index(item, self._n)]
        sub = np.unravel_index(flat, self._shape)
        return {k: v[s].item() for (k, v), s in zip(self._axes.items(), sub)}

    def columns(self) -> dict[str, np.ndarray]:
        r = self._range
        flat = np.arange(r.start, r.stop, r.step, dtype=np.int64)
        sub = np.unravel_index(flat, self._shape)
        return {k: v[s] for (k, v), s in zip(self._axes.items(), sub)}

    def __repr__(self) -> str:
        return f"Grid(n={self._n}, axes={dict(zip(self.names, self._shape))})"


def grid(**axes: Any) -> Grid:
    """The Cartesian product of the named axes (last axis fastest), as a lazy :class:`Grid`.

    Args:
        **axes: ``name = 1-D sequence of values`` (numbers, or strings such as model names), each
            non-empty. Units are the caller's (a sweep passes the values to ``fn`` unchanged).

    Returns:
        A :class:`Grid` of ``prod(len(axis))`` points.

    Raises:
        InputError: no axes, an empty axis, an axis that is not 1-D or holds objects.
    """
    return Grid(axes)


def _empty_slice(points: Points, item: slice):
    raise InputError(f"slice {item} of {points!r} is empty (a sweep needs at least one point)", item)


def _index(item: Any, n: int) -> int:
    if isinstance(item, (bool, np.bool_)) or not isinstance(item, (int, np.integer)):
        raise InputError(f"points index must be an integer or a slice, got {item!r}", item)
    i = int(item)
    if not -n <= i < n:
        raise IndexError(f"point index {i} out of range for {n} points")
    return i % n


def _column(values: Any, what: str, name: Any) -> np.ndarray:
    if not isinstance(name, str):
        raise InputError(f"{what}: names must be strings, got {name!r}", name)
    if isinstance(values, (str, bytes)) or values is None:
        raise InputError(f"{what} must be a 1-D sequence of values, got {values!r}", values)
    try:
        arr = np.asarray(values)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{what} is not an array of values ({exc}): {values!r}", values) from None
    if arr.ndim != 1:
        raise InputError(f"{what} must be 1-D, got shape {arr.shape}: {values!r}", values)
    if arr.dtype == object:
        raise InputError(f"{what} must hold numbers, booleans or strings, got objects: {values!r}", values)
    return arr


def _check_columns(columns: Mapping[str, Any], what: str) -> dict[str, np.ndarray]:
    if not isinstance(columns, Mapping) or not columns:
        raise InputError(f"{what} must be a non-empty mapping name -> 1-D array, got {columns!r}", columns)
    out = {name: _column(v, f"{what} column {name!r}", name) for name, v in columns.items()}
    lengths = {name: len(v) for name, v in out.items()}
    if len(set(lengths.values())) != 1:
        raise InputError(f"{what} columns must have equal lengths, got {lengths}", lengths)
    if next(iter(lengths.values())) == 0:
        raise InputError(f"{what} has no points (columns of length 0): {list(out)}", columns)
    return out


def as_points(points: Any) -> Points:
    """Normalise a sweep's ``points`` argument to a :class:`Points` (a :class:`Grid` stays lazy).

    Args:
        points: a :class:`Points`/:class:`Grid`, a non-empty list of dicts with the same keys (scalar
            values), or a dict of equal-length 1-D arrays (columns).

    Raises:
        InputError: empty, dicts with different keys or non-scalar values, columns of unequal length.
    """
    if isinstance(points, Points):
        return points
    if isinstance(points, Mapping):
        return Points(points)
    if isinstance(points, (str, bytes)) or not isinstance(points, Sequence):
        raise InputError(f"points must be a list of dicts, a grid or a dict of columns, got {points!r}", points)
    if len(points) == 0:
        raise InputError("points is empty (a sweep needs at least one point): []", points)
    first = points[0]
    if not isinstance(first, Mapping) or not first:
        raise InputError(f"points[0] must be a non-empty dict name -> value, got {first!r}", first)
    keys = list(first)
    cols: dict[str, list] = {k: [] for k in keys}
    for i, p in enumerate(points):
        if not isinstance(p, Mapping) or list(p) != keys and set(p) != set(keys):
            raise InputError(f"points[{i}] must be a dict with the keys {keys} of points[0], got {p!r}", p)
        for k in keys:
            v = p[k]
            if np.ndim(v) != 0:
                raise InputError(f"points[{i}][{k!r}] must be a scalar, got {v!r}", v)
            cols[k].append(v)
    return Points(cols)


# --------------------------------------------------------------------------------------------- chunks
class _ContractError(Exception):
    """fn broke its contract (not a dict, wrong leading axis, ...): a programming error, not a failure."""


@dataclass
class _ChunkOut:
    start: int
    n: int
    values: dict[str, np.ndarray] | None  # None when every point of the chunk failed
    failed: dict[int, str]                # local index -> error text
    contract: tuple[int, str] | None = None
    valueless: frozenset = frozenset()    # failed points without values (fn raised): NaN rows


def _describe(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}"


def _as_value(v: Any, key: Any, where: Callable[[], str]) -> np.ndarray:
    if not isinstance(key, str):
        raise _ContractError(f"fn's result keys must be strings, got {key!r} {where()}")
    try:
        arr = np.asarray(v)
    except Exception as exc:  # noqa: BLE001 - anything numpy cannot hold is a contract error
        raise _ContractError(f"fn's result {key!r} is not an array ({_describe(exc)}) {where()}") from None
    if arr.dtype == object:
        raise _ContractError(f"fn's result {key!r} must be numeric, got {type(v).__name__} {v!r:.80} {where()}")
    return arr


def _nan_rows(values: Mapping[str, np.ndarray], n: int) -> dict[int, list[str]]:
    """Row -> keys holding a NaN in that row."""
    rows: dict[int, list[str]] = {}
    for k, v in values.items():
        if v.dtype.kind in "fc":
            for i in np.flatnonzero(np.isnan(v.reshape(n, -1)).any(axis=1)):
                rows.setdefault(int(i), []).append(k)
    return rows


def _result(fn: Callable, arg: dict, n: int | None, where: Callable[[], str]) -> dict[str, np.ndarray]:
    """``fn(arg)`` checked: a non-empty dict of arrays; with ``n`` (batch=True) each of leading axis n."""
    out = fn(arg)
    what = "fn" if n is None else "fn (batch=True)"
    if not isinstance(out, Mapping):
        raise _ContractError(f"{what} must return a dict name -> {'scalar | array' if n is None else 'array'}, got "
                             f"{type(out).__name__} {out!r:.80} {where()}")
    if not out:
        raise _ContractError(f"{what} returned an empty dict {where()}")
    res = {k: _as_value(v, k, where) for k, v in out.items()}
    for k, v in res.items():
        if n is not None and (v.ndim == 0 or v.shape[0] != n):
            raise _ContractError(f"{what} result {k!r} must have leading axis {n} (the chunk's number of points), "
                                 f"got shape {v.shape} {where()}")
    return res


def _stack(rows: list[dict[str, np.ndarray] | None], start: int) -> dict[str, np.ndarray] | None:
    ok = [(i, r) for i, r in enumerate(rows) if r is not None]
    if not ok:
        return None
    i0, ref = ok[0]
    for i, r in ok[1:]:
        if list(r) != list(ref) and set(r) != set(ref):
            raise _ContractError(f"fn returned keys {sorted(r)} at point {start + i} but {sorted(ref)} at point "
                                 f"{start + i0}")
        for k in ref:
            if r[k].shape != ref[k].shape:
                raise _ContractError(f"fn's result {k!r} has shape {r[k].shape} at point {start + i} but "
                                     f"{ref[k].shape} at point {start + i0}")
    out = {}
    for k in ref:
        dtype = np.result_type(*(r[k] for _, r in ok))
        arr = np.zeros((len(rows),) + ref[k].shape, dtype=dtype)
        for i, r in ok:
            arr[i] = r[k]
        out[k] = arr
    return out


def _run_chunk(fn: Callable, points: Points, batch: bool, start: int) -> _ChunkOut:
    """Evaluate ``fn`` on one chunk (the same code on a worker and in process)."""
    n = len(points)
    failed: dict[int, str] = {}
    try:
        if batch:
            cols = points.columns()
            try:
                values = _result(fn, cols, n, lambda: f"(chunk of points {start}..{start + n - 1})")
                rows = None
            except _ContractError:
                raise
            except Exception:  # noqa: BLE001 - isolate the failing point(s) by re-running one by one
                values, rows = None, []
                for i in range(n):
                    one = {k: v[i:i + 1] for k, v in cols.items()}
                    try:
                        where = lambda i=i: f"(point {start + i}: {points[i]})"  # noqa: E731
                        rows.append({k: v[0] for k, v in _result(fn, one, 1, where).items()})
                    except _ContractError:
                        raise
                    except Exception as exc:  # noqa: BLE001
                        failed[i] = _describe(exc)
                        rows.append(None)
                values = _stack(rows, start)
        else:
            rows = []
            lists = {k: v.tolist() for k, v in points.columns().items()}  # Python scalars, as points[i] gives
            for i in range(n):
                point = {k: v[i] for k, v in lists.items()}
                try:
                    rows.append(_result(fn, point, None, lambda i=i, p=point: f"(point {start + i}: {p})"))
                except _ContractError:
                    raise
                except Exception as exc:  # noqa: BLE001 - a failing point is reported, not fatal
                    failed[i] = _describe(exc)
                    rows.append(None)
            values = _stack(rows, start)
    except _ContractError as exc:
        return _ChunkOut(start, n, None, {}, contract=(start, str(exc)))
    valueless = frozenset(failed) if values is not None else frozenset(range(n))
    if values is not None:
        for i, keys in _nan_rows(values, n).items():
            failed.setdefault(i, f"fn returned NaN in {', '.join(map(repr, keys))}")
    return _ChunkOut(start, n, values, failed, valueless=valueless)


# --------------------------------------------------------------------------------------------- result
@dataclass(frozen=True)
class Failure:
    """A point whose ``fn`` raised, returned NaN, or whose worker kept dying.

    Args:
        index: position of the point in the sweep's input order.
        point: the point's values ``name -> value``.
        error: ``"ExceptionType: message"`` (or why the point was counted as failed).
    """

    index: int
    point: dict
    error: str


@dataclass
class SweepResult:
    """The outcome of :func:`run`.

    Attributes:
        values: ``key -> array`` in input order, leading axis N (one row per point). A point whose
            ``fn`` raised has NaN rows (integer or boolean results are then promoted to float64); a
            point that returned NaN keeps what it returned.
        points: the swept points (:class:`Points`/:class:`Grid`; ``.columns()`` gives arrays).
        failures: one :class:`Failure` per failed point, by increasing index.
        elapsed: wall time of the sweep [s], including starting an embedded cluster.
        workers: number of Dask workers at the start (1 for ``"serial"``).
        scheduler: ``"serial"`` or the scheduler's address.
        chunk_size: points per task.
    """

    values: dict[str, np.ndarray]
    points: Points
    failures: list[Failure] = field(default_factory=list)
    elapsed: float = 0.0
    workers: int = 1
    scheduler: str = "serial"
    chunk_size: int = 1

    def __len__(self) -> int:
        return len(self.points)

    @property
    def ok(self) -> np.ndarray:
        """Boolean mask (N,) of the points that succeeded."""
        mask = np.ones(len(self.points), dtype=bool)
        mask[[f.index for f in self.failures]] = False
        return mask

    @property
    def throughput(self) -> float:
        """Points per second of wall time [1/s]."""
        return len(self.points) / self.elapsed if self.elapsed > 0 else math.inf

    def save(self, path: str | Path) -> Path:
        """Write the sweep to a NumPy ``.npz`` archive (loadable with ``allow_pickle=False``).

        Arrays: ``point/<name>`` (N,), ``value/<key>`` (N, ...), ``failure/index``, ``failure/error``,
        and ``meta/elapsed`` [s], ``meta/workers``, ``meta/scheduler``, ``meta/chunk_size``.
        (Parquet is not offered: the values are N-dimensional arrays, which npz stores as they are.)

        Args:
            path: output file; ``.npz`` is appended if missing. Its folder must exist.

        Returns:
            The path written.

        Raises:
            InputError: the folder does not exist.
        """
        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_name(path.name + ".npz")
        if not path.parent.is_dir():
            raise InputError(f"cannot save the sweep to {str(path)!r}: folder {str(path.parent)!r} does not exist",
                             str(path))
        arrays: dict[str, np.ndarray] = {f"point/{k}": v for k, v in self.points.columns().items()}
        arrays.update({f"value/{k}": v for k, v in self.values.items()})
        arrays["failure/index"] = np.array([f.index for f in self.failures], dtype=np.int64)
        arrays["failure/error"] = np.array([f.error for f in self.failures], dtype=str)
        arrays.update({"meta/elapsed": np.float64(self.elapsed), "meta/workers": np.int64(self.workers),
                       "meta/scheduler": np.array(self.scheduler), "meta/chunk_size": np.int64(self.chunk_size)})
        with open(path, "wb") as fh:
            np.savez(fh, **arrays)
        return path

    @classmethod
    def load(cls, path: str | Path) -> SweepResult:
        """Read a sweep written by :meth:`save`.

        Raises:
            InputError: the file does not exist or is not a stridyn sweep archive.
        """
        path = Path(path)
        if not path.is_file():
            raise InputError(f"sweep file {str(path)!r} does not exist", str(path))
        with np.load(path, allow_pickle=False) as z:
            if "meta/scheduler" not in z.files:
                raise InputError(f"{str(path)!r} is not a stridyn sweep archive (no meta/scheduler)", str(path))
            pts = Points({k[len("point/"):]: z[k] for k in z.files if k.startswith("point/")})
            values = {k[len("value/"):]: z[k] for k in z.files if k.startswith("value/")}
            failures = [Failure(int(i), pts[int(i)], str(e)) for i, e in zip(z["failure/index"], z["failure/error"])]
            return cls(values, pts, failures, float(z["meta/elapsed"]), int(z["meta/workers"]),
                       str(z["meta/scheduler"]), int(z["meta/chunk_size"]))

    def __repr__(self) -> str:
        return (f"SweepResult(n={len(self.points)}, keys={list(self.values)}, failures={len(self.failures)}, "
                f"elapsed={self.elapsed:.3g} s, workers={self.workers}, scheduler={self.scheduler!r})")


# --------------------------------------------------------------------------------------------- run
def default_chunk_size(n_points: int, workers: int, batch: bool) -> int:
    """The default points per task: ``ceil(N / (16 × workers))`` clipped to [1, 5000] (or [1, 50000]
    for ``batch=True``); see the module docstring for why."""
    return int(min(max(1, math.ceil(n_points / (_CHUNKS_PER_WORKER * max(1, workers)))), _MAX_CHUNK[bool(batch)]))


def run(fn: Callable, points: Any, *, scheduler: Any = None, batch: bool = False, chunk_size: int | None = None,
        progress: bool = True, desc: str | None = None, n_workers: int | None = None,
        connect_timeout: float = 10.0, resubmits: int = 2, worker_timeout: float = 60.0) -> SweepResult:
    """Evaluate ``fn`` at every point, on Dask, and gather the results in input order.

    Args:
        fn: ``batch=False``: ``fn(point: dict) -> dict[str, scalar | array]``;
            ``batch=True``: ``fn(columns: dict[str, np.ndarray]) -> dict[str, np.ndarray]`` whose
            arrays have the chunk's length as leading axis (the fast way to 10^5-10^6 points). A
            ``batch=True`` fn must compute each row independently of the others (as elementwise numpy
            does) for the result not to depend on the chunking. ``fn`` must be picklable by
            cloudpickle for a cluster (module-level functions, closures, ``functools.partial``).
        points: a list of dicts, a :func:`grid`, :class:`Points`, or a dict of equal-length 1-D arrays.
        scheduler: ``None``: an embedded :class:`distributed.LocalCluster` on 127.0.0.1 (one worker
            process per core — or ``n_workers`` — one thread each, no dashboard), closed afterwards;
            ``"serial"``: in this process; ``"tcp://host:port"`` (any Dask address): an existing
            scheduler; a :class:`distributed.Client` (left open); or a Dask cluster object
            (``LocalCluster``, dask-jobqueue's ``SLURMCluster``, ...; a client is opened and closed on it).
        batch: how ``fn`` is called (see above).
        chunk_size: points per task; default :func:`default_chunk_size`.
        progress: show a tqdm progress bar (on stderr).
        desc: the progress bar's label.
        n_workers: worker processes of the embedded cluster (default: number of cores); only with
            ``scheduler=None``.
        connect_timeout: how long to wait for a scheduler address to answer and have a worker [s].
        resubmits: how many times (an integer >= 0) a chunk whose workers kept dying (Dask's
            ``KilledWorker``, after the scheduler's own ``allowed-failures`` retries) is submitted
            again before its points count as failed.
        worker_timeout: how long [s] the sweep waits with no worker at all (every worker lost
            mid-run, none coming back) before it gives up with :class:`~stridyn.errors.SweepError`;
            also how long it waits for a scheduler that stopped answering mid-run.

    Returns:
        A :class:`SweepResult`; bad points are in ``.failures``, never silently dropped.

    Raises:
        InputError: bad points, ``fn`` not callable, bad ``chunk_size``, or ``fn`` breaking its contract
            (not returning a dict, results of inconsistent keys or shapes, wrong leading axis).
        UnknownOptionError: ``scheduler`` is neither None, ``"serial"``, an address, a Client nor a cluster.
        SchedulerError: the scheduler cannot be reached within ``connect_timeout`` (nothing listens,
            a server that is not a Dask scheduler, a middlebox answering garbage) or has no workers,
            or the cluster failed in a way that is not a point's fault; or the embedded cluster's
            workers cannot start (a script without the ``if __name__ == "__main__":`` guard).
        SweepError: (a SchedulerError) every worker lost for ``worker_timeout``, or the scheduler
            lost mid-run; ``err.result`` is the :class:`SweepResult` of what completed.
    """
    t0 = time.perf_counter()
    if not callable(fn):
        raise InputError(f"fn must be callable, got {fn!r}", fn)
    pts = as_points(points)
    if chunk_size is not None and (isinstance(chunk_size, bool) or not isinstance(chunk_size, (int, np.integer))
                                   or chunk_size < 1):
        raise InputError(f"chunk_size must be a positive integer, got {chunk_size!r}", chunk_size)
    if n_workers is not None and (isinstance(n_workers, bool) or not isinstance(n_workers, (int, np.integer))
                                  or n_workers < 1):
        raise InputError(f"n_workers must be a positive integer, got {n_workers!r}", n_workers)
    if n_workers is not None and scheduler is not None:
        raise InputError(f"n_workers applies to the embedded cluster only (scheduler=None), got scheduler="
                         f"{scheduler!r}", n_workers)
    connect_timeout = as_seconds(connect_timeout, "connect_timeout")
    worker_timeout = as_seconds(worker_timeout, "worker_timeout")
    resubmits = as_int(resubmits, "resubmits", low=0)
    as_flag(batch, "batch")
    as_flag(progress, "progress")
    if _in_spawned_bootstrap():
        raise SchedulerError(_MAIN_GUARD + " (sweep.run was called while a Dask worker process was importing the "
                             "script)", None)

    if isinstance(scheduler, str) and scheduler == "serial":
        size = int(chunk_size or default_chunk_size(len(pts), 1, batch))
        outs = []
        with _bar(len(pts), progress, desc) as bar:
            for start in range(0, len(pts), size):
                outs.append(_run_chunk(fn, pts[start:start + size], batch, start))
                bar.update(outs[-1].n)
        return _assemble(outs, pts, time.perf_counter() - t0, 1, "serial", size)

    with _client(scheduler, n_workers, connect_timeout) as client:
        nthreads = client.nthreads()  # worker address -> threads (all workers, unlike scheduler_info)
        workers = len(nthreads)
        size = int(chunk_size or default_chunk_size(len(pts), sum(nthreads.values()), batch))
        address = client.scheduler.address if client.scheduler is not None else str(scheduler)
        try:
            outs = _run_distributed(client, fn, pts, batch, size, progress, desc, resubmits, worker_timeout, address)
        except _Lost as lost:
            partial = _partial(lost.outs, pts, size, time.perf_counter() - t0, workers, address, lost.why)
            raise SweepError(f"{lost.message}; {len(pts) - len(partial.failures)} of {len(pts)} points completed "
                             f"(err.result holds them, err.result.save(path) writes them)", address,
                             partial) from None
    return _assemble(outs, pts, time.perf_counter() - t0, workers, address, size)


#: Dask settings of :func:`local_cluster`. Dask's default MALLOC_TRIM_THRESHOLD_ for worker processes turns
#: off glibc's adaptive mmap threshold, so every large numpy temporary is mmap'ed and unmapped again:
#: +45 % CPU per point measured on the Wright design sweep; the statistical profiler samples every
#: worker thread every 10 ms. Both off, a 1-worker sweep costs ~5 % more CPU than the plain loop.
LOCAL_CLUSTER_CONFIG = {"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
                        "distributed.worker.profile.enabled": False,
                        "distributed.scheduler.allowed-failures": 3}


def local_cluster(n_workers: int | None = None):
    """The embedded cluster of ``run(scheduler=None)``: a :class:`distributed.LocalCluster` on 127.0.0.1.

    One worker process per core (or ``n_workers``), one thread each, the dashboard on a random
    loopback port, Dask's logs at ERROR, :data:`LOCAL_CLUSTER_CONFIG` applied. Close it (or use it
    as a context manager) when done.

    Args:
        n_workers: worker processes (default: ``os.cpu_count()``).

    Raises:
        InputError: ``n_workers`` is not a positive integer.
    """
    import dask
    import distributed

    if n_workers is not None and (isinstance(n_workers, bool) or not isinstance(n_workers, (int, np.integer))
                                  or n_workers < 1):
        raise InputError(f"n_workers must be a positive integer, got {n_workers!r}", n_workers)
    with dask.config.set(LOCAL_CLUSTER_CONFIG):
        return distributed.LocalCluster(n_workers=int(n_workers or os.cpu_count() or 1), threads_per_worker=1,
                                        processes=True, host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                        silence_logs=logging.ERROR)


def _bar(total: int, progress: bool, desc: str | None):
    from tqdm.auto import tqdm
    return tqdm(total=total, unit="pt", desc=desc or "sweep", disable=not progress, leave=False, smoothing=0.1)


#: The sentence that fixes a script whose sweep starts the embedded cluster at import time.
_MAIN_GUARD = ('put the code that calls sweep.run under  if __name__ == "__main__":  in your script: Dask starts '
               "its worker processes with 'spawn', which imports the script again in each worker")


def _in_spawned_bootstrap() -> bool:
    """True while a process started by multiprocessing's spawn is still importing its parent's script."""
    import multiprocessing

    return bool(getattr(multiprocessing.current_process(), "_inheriting", False))


def _script_main() -> bool:
    """True when ``__main__`` is a script file (a spawned worker re-imports it), not a REPL or ``-c``."""
    import sys

    main = sys.modules.get("__main__")
    return bool(getattr(main, "__file__", None)) and getattr(getattr(main, "__spec__", None), "name", None) is None


#: Largest handshake frame accepted from an address [bytes] (a Dask scheduler's is ~60 bytes).
_MAX_HANDSHAKE = 1 << 16


def _probe(address: str, timeout: float) -> None:
    """Check, within ``timeout`` [s], that a ``tcp://`` address is a Dask scheduler, before Dask connects.

    ``distributed.Client`` reads the peer's handshake without a deadline and allocates whatever length
    prefix it receives: a server that waits for a request (``python -m http.server``) hangs it, and a
    middlebox answering garbage makes it allocate exabytes. A Dask scheduler sends its handshake (one
    small msgpack dict with ``python`` and ``pickle-protocol``) as soon as a connection opens; read it
    here with a deadline and a size cap. Other schemes (``tls://``, ``ws://``, ...) are left to Dask.
    """
    import socket
    import struct

    scheme, _, rest = address.rpartition("://")
    if scheme not in ("", "tcp"):
        return
    host, _, port = rest.rpartition(":")
    host = host.strip("[]")
    try:
        port_no = int(port)
    except ValueError:
        raise SchedulerError(f"the Dask scheduler address {address!r} has no port number", address) from None
    deadline = time.monotonic() + timeout

    def left() -> float:
        t = deadline - time.monotonic()
        if t <= 0:
            raise TimeoutError(f"no Dask handshake within {timeout:g} s")
        return t

    def read(sock, n: int) -> bytes:
        buf = b""
        while len(buf) < n:
            sock.settimeout(left())
            part = sock.recv(n - len(buf))
            if not part:
                raise ConnectionError("the server closed the connection before a Dask handshake")
            buf += part
        return buf

    what = f"the Dask scheduler at {address!r}"
    try:
        with socket.create_connection((host, port_no), timeout=left()) as sock:
            (total,) = struct.unpack("<Q", read(sock, 8))
            if not 16 <= total <= _MAX_HANDSHAKE:
                raise SchedulerError(f"{what} is not a Dask scheduler: its first message announces {total} bytes "
                                     f"(a Dask handshake is a few dozen; a middlebox or another protocol?)", address)
            body = read(sock, total)
    except SchedulerError:
        raise
    except (OSError, TimeoutError) as exc:
        raise SchedulerError(f"cannot reach {what} within {timeout:g} s ({_describe(exc)}); is it a Dask scheduler?",
                             address) from None
    if not _is_handshake(body):
        raise SchedulerError(f"{what} is not a Dask scheduler: its first message is not a Dask handshake "
                             f"({body[:40]!r}...)", address)


def _is_handshake(body: bytes) -> bool:
    """Whether ``body`` (one framed message) is a Dask comm handshake: a msgpack dict naming python and pickle."""
    import struct

    import msgpack

    try:
        (n_frames,) = struct.unpack_from("<Q", body)
        if not 1 <= n_frames <= 8:
            return False
        lengths = struct.unpack_from(f"<{n_frames}Q", body, 8)
        first = 8 * (1 + n_frames)
        if first + sum(lengths) > len(body):
            return False
        info = msgpack.unpackb(body[first:first + lengths[0]])
    except Exception:  # noqa: BLE001 - anything unparsable is not a handshake
        return False
    return isinstance(info, dict) and "python" in info and "pickle-protocol" in info


def _connect(target, timeout: float, what: str, value=None):
    """``distributed.Client(target)``, given up after ``timeout`` [s] (plus a margin for Dask's own timeout).

    The connection runs in a helper thread: whatever Dask does inside (a handshake that never comes,
    a reconnect loop), this call returns within the deadline with a :class:`SchedulerError`.
    """
    import threading

    import distributed

    box: dict = {}
    finished = threading.Event()

    def connect():
        try:
            box["client"] = distributed.Client(target, timeout=timeout, set_as_default=False)
        except BaseException as exc:  # noqa: BLE001 - handed to the caller below
            box["error"] = exc
        finally:
            finished.set()

    threading.Thread(target=connect, name="stridyn-sweep-connect", daemon=True).start()
    if not finished.wait(timeout + 5.0):
        # the thread stays blocked inside Dask; if it ever returns a client, close it
        def close_late():
            finished.wait()
            if "client" in box:
                box["client"].close()
        threading.Thread(target=close_late, daemon=True).start()
        raise SchedulerError(f"cannot connect to {what} within {timeout:g} s (Dask's connection did not return)",
                             target if value is None else value)
    if "error" in box:
        exc = box["error"]
        raise SchedulerError(f"cannot connect to {what} within {timeout:g} s ({_describe(exc)})",
                             target if value is None else value) from None
    return box["client"]


class _client:
    """Context manager yielding a Client for ``scheduler``; closes only what it opened."""

    def __init__(self, scheduler, n_workers, timeout):
        self.scheduler, self.n_workers, self.timeout = scheduler, n_workers, timeout
        self.cluster = self.client = None
        self.owned = False

    def __enter__(self):
        import dask
        import distributed

        sched = self.scheduler
        if isinstance(sched, distributed.Client):
            if sched.status not in ("running", "connecting", "newly-created"):
                raise SchedulerError(f"the Dask client passed as scheduler is {sched.status}: {sched!r}", sched)
            self.client = sched
            return sched
        self.owned = True
        if hasattr(sched, "scheduler_address") and not isinstance(sched, str):  # a Cluster (LocalCluster, SLURM...)
            self.client = _connect(sched, self.timeout, f"the cluster {sched!r}")
            return self.client
        if sched is None:
            try:
                self.cluster = local_cluster(self.n_workers)
            except Exception as exc:  # noqa: BLE001 - Dask raises plain RuntimeErrors here
                raise SchedulerError(f"the embedded Dask cluster could not start its workers ({_describe(exc)}). "
                                     + (_MAIN_GUARD if _script_main() else "Check that worker processes can start "
                                        "(memory, file descriptors, a writable temporary folder)"), None) from None
            self.client = distributed.Client(self.cluster, set_as_default=False)
            return self.client
        if not isinstance(sched, str) or not sched or sched.strip() != sched or ("://" not in sched and ":" not in sched):
            raise UnknownOptionError(
                f"scheduler must be None (embedded loopback cluster), 'serial', a Dask scheduler address such as "
                f"'tcp://127.0.0.1:8786', or a distributed.Client; got {sched!r}", sched)
        _probe(sched, self.timeout)
        self.client = _connect(sched, self.timeout, f"the Dask scheduler at {sched!r}", sched)
        try:
            self.client.wait_for_workers(1, timeout=self.timeout)
        except (TimeoutError, OSError) as exc:
            self.client.close()
            raise SchedulerError(f"the Dask scheduler at {sched!r} has no worker after {self.timeout:g} s "
                                 f"({_describe(exc)})", sched) from None
        return self.client

    def __exit__(self, *exc):
        if self.owned:
            if self.client is not None:
                self.client.close(timeout=self.timeout)
            if self.cluster is not None:
                self.cluster.close()
        return False


class _Lost(Exception):
    """The cluster went away mid-run: what completed so far, and why the rest did not run."""

    def __init__(self, message: str, why: str, outs: list):
        super().__init__(message)
        self.message, self.why, self.outs = message, why, outs


#: How long one wait for a finished chunk lasts before the sweep checks its cluster's health [s].
_HEALTH_EVERY = 2.0


def _run_distributed(client, fn, pts: Points, batch: bool, size: int, progress: bool, desc: str | None,
                     resubmits: int, worker_timeout: float, address: str) -> list[_ChunkOut]:
    import queue

    from distributed.scheduler import KilledWorker

    starts = list(range(0, len(pts), size))
    finished: queue.Queue = queue.Queue()            # futures put here by Dask when done, failed or cancelled

    def submit(start):
        fut = client.submit(_run_chunk, fn, pts[start:start + size], batch, start, pure=False)
        futures[fut.key] = start
        fut.add_done_callback(finished.put)
        return fut

    futures: dict[str, int] = {}
    tries = dict.fromkeys(starts, 0)
    outs: list[_ChunkOut] = []
    pending = {submit(s) for s in starts}
    no_workers_since = unreachable_since = None
    with _bar(len(pts), progress, desc) as bar:
        while pending:
            # wait for the next finished chunk, at most _HEALTH_EVERY s: in between, the cluster's health
            # is checked so that a sweep whose workers or scheduler are all gone ends instead of hanging
            progressed = False
            try:
                done = [finished.get(timeout=_HEALTH_EVERY)]
            except queue.Empty:
                done = []
            for fut in done:
                if fut not in pending:
                    continue
                pending.discard(fut)
                start = futures.pop(fut.key)
                if fut.status == "cancelled":       # the scheduler forgot it: lost, not the point's fault
                    raise _Lost(f"the Dask scheduler at {address} was lost mid-sweep (its tasks were cancelled)",
                                "not computed: the scheduler was lost mid-sweep", outs)
                try:
                    if fut.status not in ("finished", "error"):
                        raise TimeoutError
                    exc = fut.exception(timeout=_HEALTH_EVERY)
                    out = fut.result(timeout=_HEALTH_EVERY) if exc is None else None
                except TimeoutError:
                    # finished, but its data sat on a worker that died: Dask recomputes it when a worker
                    # can; wait for it again (the health check below bounds the wait)
                    pending.add(fut)
                    futures[fut.key] = start
                    fut.add_done_callback(finished.put)
                    continue
                except BaseException as err:  # noqa: BLE001 - CommClosedError, CancelledError: not fn's fault
                    if isinstance(err, (KeyboardInterrupt, SystemExit)):
                        raise
                    raise _Lost(f"the Dask scheduler at {address} was lost mid-sweep ({_describe(err)})",
                                "not computed: the scheduler was lost mid-sweep", outs) from None
                if exc is None:
                    pass
                elif isinstance(exc, KilledWorker) and tries[start] < resubmits:
                    tries[start] += 1
                    pending.add(submit(start))
                    continue
                elif isinstance(exc, KilledWorker):
                    chunk = pts[start:start + size]
                    out = _ChunkOut(start, len(chunk), None,
                                    {i: f"KilledWorker: the workers running this point's chunk died "
                                        f"{tries[start] + 1} times ({exc})" for i in range(len(chunk))},
                                    valueless=frozenset(range(len(chunk))))
                else:
                    for other in pending:
                        other.cancel()
                    raise SchedulerError(f"the sweep's chunk at point {start} failed on the cluster, not in fn: "
                                         f"{_describe(exc)}", start) from exc
                fut.release()
                outs.append(out)
                bar.update(out.n)
                progressed = True
            if progressed or not pending:
                no_workers_since = unreachable_since = None
                continue
            now = time.monotonic()
            workers = _worker_count(client, min(_HEALTH_EVERY, worker_timeout))
            if workers is None:                                   # the scheduler does not answer
                unreachable_since = unreachable_since or now
                if now - unreachable_since >= worker_timeout:
                    raise _Lost(f"the Dask scheduler at {address} stopped answering mid-sweep (no answer for "
                                f"{worker_timeout:g} s, worker_timeout)",
                                "not computed: the scheduler was lost mid-sweep", outs)
                continue
            unreachable_since = None
            if workers == 0:
                no_workers_since = no_workers_since or now
                if now - no_workers_since >= worker_timeout:
                    for other in pending:
                        other.cancel()
                    raise _Lost(f"every worker of the Dask scheduler at {address} was lost mid-sweep and none "
                                f"came back within {worker_timeout:g} s (worker_timeout)",
                                "not computed: every worker was lost", outs)
            else:
                no_workers_since = None
    return outs


def _worker_count(client, timeout: float) -> int | None:
    """Number of workers the scheduler knows, or None if it does not answer within ``timeout`` [s]."""
    if client.status not in ("running",):
        return None
    try:
        info = client.sync(client.scheduler.identity, n_workers=0, callback_timeout=timeout)
    except Exception:  # noqa: BLE001 - OSError, CommClosedError, TimeoutError: not answering
        return None
    return int(info.get("n_workers", len(info.get("workers", {}))))


def _partial(outs: list[_ChunkOut], pts: Points, size: int, elapsed: float, workers: int, address: str,
             why: str) -> SweepResult:
    """The :class:`SweepResult` of the chunks that completed, the others' points failures saying ``why``."""
    have = {o.start for o in outs}
    missing = [_ChunkOut(s, min(size, len(pts) - s), None, dict.fromkeys(range(min(size, len(pts) - s)), why),
                         valueless=frozenset(range(min(size, len(pts) - s))))
               for s in range(0, len(pts), size) if s not in have]
    return _assemble(outs + missing, pts, elapsed, workers, address, size)


def _assemble(outs: list[_ChunkOut], pts: Points, elapsed: float, workers: int, scheduler: str,
              size: int) -> SweepResult:
    outs = sorted(outs, key=lambda o: o.start)
    for o in outs:
        if o.contract is not None:
            raise InputError(o.contract[1], o.contract[0])
    ref = next((o for o in outs if o.values is not None), None)
    values: dict[str, np.ndarray] = {}
    failures: list[Failure] = []
    valueless: list[int] = []
    for o in outs:
        failures += [Failure(o.start + i, pts[o.start + i], err) for i, err in sorted(o.failed.items())]
        valueless += [o.start + i for i in sorted(o.valueless)]
    if ref is not None:
        for o in outs:
            if o.values is None:
                continue
            if list(o.values) != list(ref.values) and set(o.values) != set(ref.values):
                raise InputError(f"fn returned keys {sorted(o.values)} at point {o.start} but {sorted(ref.values)} at "
                                 f"point {ref.start}", o.start)
            for k, v in o.values.items():
                if v.shape[1:] != ref.values[k].shape[1:]:
                    raise InputError(f"fn's result {k!r} has shape {v.shape[1:]} at point {o.start} but "
                                     f"{ref.values[k].shape[1:]} at point {ref.start}", o.start)
        for k, rv in ref.values.items():
            dtype = np.result_type(*(o.values[k] for o in outs if o.values is not None))
            if valueless and dtype.kind not in "fc":
                dtype = np.dtype(np.float64)
            parts = [o.values[k].astype(dtype, copy=False) if o.values is not None
                     else np.full((o.n,) + rv.shape[1:], np.nan, dtype=dtype) for o in outs]
            arr = np.concatenate(parts, axis=0)
            if valueless:
                arr[valueless] = np.nan
            values[k] = arr
    return SweepResult(values, pts, failures, elapsed, workers, scheduler, size)
