"""``stridyn warmup [--only PART ...]``: compile the numba kernels ahead of their first use.

In a fresh environment the first calls would each pay numba's compilation (minutes for the STriDER
kernels and Wright's generated leg on 2 cores); ``warmup`` pays it once, up front, with a progress
bar, running the calls of :func:`stridyn.warmup.steps`, so that every public call afterwards loads
cached machine code. ``make demo``, ``make test`` and ``.ci/run`` run it first; a second run only
loads the caches.
"""

from __future__ import annotations

import sys
import time

from stridyn.cli._common import add_progress_argument, progress_on
from stridyn.warmup import PARTS, steps


def register(sub) -> None:
    """Add the ``warmup`` sub-command to the ``stridyn`` parser."""
    p = sub.add_parser("warmup", help="compile the numba kernels now, so that no first call pays it later",
                       description="Compile and cache on disk the numba kernels of Wright's generated leg, of "
                                   "every STriDER forward-displacement case, the pose tracker and posture paths, so "
                                   "that the first public call of a new environment loads machine code instead of "
                                   "compiling it. make demo, make test and CI run it first; a second run only loads "
                                   "the caches. Measured on the idle 2-core machine: 68 s with empty caches, 2 s once "
                                   "cached.")
    p.add_argument("--only", nargs="+", choices=tuple(PARTS), metavar="PART", default=None,
                   help=f"the parts to warm, of {', '.join(PARTS)} (default: all of them)")
    add_progress_argument(p)
    p.set_defaults(func=run)


def run(args) -> int:
    """Run every step of the chosen parts, timing each; prints one line per step."""
    from tqdm import tqdm

    parts = args.only or list(PARTS)
    todo = steps(parts)
    print(f"warmup: {len(todo)} steps ({', '.join(parts)}); each compiles its kernels once and caches them "
          f"on disk (a fresh environment: minutes; cached: seconds)", flush=True)
    total = time.perf_counter()
    bar = tqdm(todo, desc="warmup", unit="step", file=sys.stderr, disable=not progress_on(args), leave=False)
    for label, call in bar:
        bar.set_postfix_str(label)
        t0 = time.perf_counter()
        call()
        print(f"  {label:32s} {time.perf_counter() - t0:7.2f} s", flush=True)
    print(f"warmup done in {time.perf_counter() - total:.1f} s")
    return 0
