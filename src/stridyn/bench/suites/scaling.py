"""Scaling: time of one batched call against the batch size N = 1 ... 10^5, for every batched path.

A flat time per item means the batch is dominated by numpy's per-element work (good vectorisation);
a time per item falling like 1/N means per-call overhead dominates. The points are printed, written
to the JSON (``"scaling"``) and plotted by ``stridyn bench --json``.
"""

from __future__ import annotations

from stridyn.bench.harness import Case
from stridyn.bench.suite import Suite

SIZES = (1, 10, 100, 1_000, 10_000, 100_000)
#: Largest N kept in ``--quick`` runs (slow paths stop earlier).
QUICK_MAX = {"default": 10_000, "strider.fd.batch": 100}
#: Largest N in full runs: one batched 2-2-2 call over 10^4 poses took ~40 s (4 ms/pose) on the 2-core
#: machine, 10^5 would take minutes and gigabytes, so that path stops at 10^3.
FULL_MAX = {"default": 100_000, "strider.fd.batch": 1_000}


def _paths() -> dict:
    from stridyn.bench.suites import strider, wright

    return {**wright.scaling_paths(), **strider.scaling_paths()}


def cases() -> list[Case]:
    """One case per batched path and batch size of :data:`SIZES` (up to the path's largest N)."""
    out = []
    for path, factory in _paths().items():
        qmax = QUICK_MAX.get(path, QUICK_MAX["default"])
        fmax = FULL_MAX.get(path, FULL_MAX["default"])
        for n in SIZES:
            if n > fmax:
                continue
            case = factory(n, f"scaling.{path}.n{n}")
            case.quick = n <= qmax
            case.scaling = (path, n)
            if n >= 10_000 or (path == "strider.fd.batch" and n >= 1_000):
                # one call already lasts long; a few samples give a median and quartiles
                case.repeats, case.repeats_quick = (3, 3) if path == "strider.fd.batch" else (5, 3)
            out.append(case)
    return out


SUITE = Suite("scaling", "time vs batch size for the batched paths", cases)
