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

from stridyn.errors import InputError, SchedulerError, UnknownOptionError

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
        connect_timeout: float = 10.0, resubmits: int = 2) -> SweepResult:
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
        resubmits: how many times a chunk whose workers kept dying (Dask's ``KilledWorker``, after the
            scheduler's own ``allowed-failures`` retries) is submitted again before its points count
            as failed.

    Returns:
        A :class:`SweepResult`; bad points are in ``.failures``, never silently dropped.

    Raises:
        InputError: bad points, ``fn`` not callable, bad ``chunk_size``, or ``fn`` breaking its contract
            (not returning a dict, results of inconsistent keys or shapes, wrong leading axis).
        UnknownOptionError: ``scheduler`` is neither None, ``"serial"``, an address, a Client nor a cluster.
        SchedulerError: the scheduler cannot be reached within ``connect_timeout`` or has no workers,
            or the cluster failed in a way that is not a point's fault.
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
    if not (isinstance(connect_timeout, (int, float)) and connect_timeout > 0):
        raise InputError(f"connect_timeout must be > 0 [s], got {connect_timeout!r}", connect_timeout)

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
        outs = _run_distributed(client, fn, pts, batch, size, progress, desc, resubmits)
        address = client.scheduler.address if client.scheduler is not None else str(scheduler)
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
            try:
                self.client = distributed.Client(sched, timeout=self.timeout, set_as_default=False)
            except (OSError, TimeoutError) as exc:
                raise SchedulerError(f"cannot connect to the cluster {sched!r} within {self.timeout:g} s "
                                     f"({_describe(exc)})", sched) from None
            return self.client
        if sched is None:
            self.cluster = local_cluster(self.n_workers)
            self.client = distributed.Client(self.cluster, set_as_default=False)
            return self.client
        if not isinstance(sched, str) or not sched or sched.strip() != sched or ("://" not in sched and ":" not in sched):
            raise UnknownOptionError(
                f"scheduler must be None (embedded loopback cluster), 'serial', a Dask scheduler address such as "
                f"'tcp://127.0.0.1:8786', or a distributed.Client; got {sched!r}", sched)
        try:
            self.client = distributed.Client(sched, timeout=self.timeout, set_as_default=False)
        except (OSError, TimeoutError, ValueError) as exc:
            raise SchedulerError(f"cannot reach the Dask scheduler at {sched!r} within {self.timeout:g} s "
                                 f"({_describe(exc)})", sched) from None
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
                self.client.close()
            if self.cluster is not None:
                self.cluster.close()
        return False


def _run_distributed(client, fn, pts: Points, batch: bool, size: int, progress: bool, desc: str | None,
                     resubmits: int) -> list[_ChunkOut]:
    from distributed import as_completed
    from distributed.scheduler import KilledWorker

    starts = list(range(0, len(pts), size))

    def submit(start):
        fut = client.submit(_run_chunk, fn, pts[start:start + size], batch, start, pure=False)
        futures[fut.key] = start
        return fut

    futures: dict[str, int] = {}
    tries = dict.fromkeys(starts, 0)
    outs: list[_ChunkOut] = []
    queue = as_completed([submit(s) for s in starts], loop=client.loop)
    with _bar(len(pts), progress, desc) as bar:
        for fut in queue:
            start = futures.pop(fut.key)
            exc = fut.exception()
            if exc is None:
                out = fut.result()
            elif isinstance(exc, KilledWorker) and tries[start] < resubmits:
                tries[start] += 1
                queue.add(submit(start))
                continue
            elif isinstance(exc, KilledWorker):
                chunk = pts[start:start + size]
                out = _ChunkOut(start, len(chunk), None,
                                {i: f"KilledWorker: the workers running this point's chunk died "
                                    f"{tries[start] + 1} times ({exc})" for i in range(len(chunk))},
                                valueless=frozenset(range(len(chunk))))
            else:
                for other in list(queue.futures):
                    other.cancel()
                raise SchedulerError(f"the sweep's chunk at point {start} failed on the cluster, not in fn: "
                                     f"{_describe(exc)}", start) from exc
            fut.release()
            outs.append(out)
            bar.update(out.n)
    return outs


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
