"""``stridyn warmup [--only PART ...]``: compile the numba kernels ahead of their first use.

stridyn's hot paths are numba kernels compiled on first call and cached on disk (``cache=True``:
numba's machine code beside the sources, in ``__pycache__``, or under ``$NUMBA_CACHE_DIR``; the
generated equations under ``$STRIDYN_CACHE_DIR``, else ``~/.cache/stridyn``). In a fresh environment
the first calls would each pay that compilation (a minute for the STriDER kernels, tens of seconds
for Wright's generated leg); ``warmup`` pays it once, up front, with a progress bar, so that every
public call afterwards loads the machine code in a fraction of a second. ``make demo``, ``make test``
and ``.ci/run`` run it first. Running it again is quick: it only loads the caches.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable

from stridyn.cli._common import add_progress_argument, progress_on

#: STriDER sensing cases warmed: each kernel path of the analytic forward displacement (unsensed joints).
STRIDER_CASES = {
    "2-2-2": ((1, 2), (2, 3), (3, 4)),
    "3-2-1": ((2, 4), (3, 2), (3, 4)),
    "3-3-1": ((3, 2), (3, 3)),
    "3-2-2": ((2, 4), (3, 4)),
    "3-3-2": ((3, 4),),
    "3-3-3": (),
}


def _strider_steps() -> list[tuple[str, Callable[[], None]]]:
    def case(unsensed):
        def run():
            from stridyn.strider import PAPER_FEET, PAPER_POSE, Strider, forward_displacement
            from stridyn.strider import inverse_displacement, sensed_from_angles

            robot = Strider()
            th = inverse_displacement(robot, PAPER_POSE, PAPER_FEET)
            forward_displacement(robot, sensed_from_angles(th, unsensed), PAPER_FEET)
        return run

    def batch():
        import numpy as np

        from stridyn.strider import PAPER_FEET, PAPER_POSE, Strider, forward_displacement_batch
        from stridyn.strider import inverse_displacement, sensed_from_angles

        robot = Strider()
        th = inverse_displacement(robot, PAPER_POSE, PAPER_FEET)
        keep = {k: np.array([v]) for k, v in sensed_from_angles(th, STRIDER_CASES["2-2-2"]).items()}
        forward_displacement_batch(robot, keep, PAPER_FEET)

    return [*((f"strider forward {name}", case(u)) for name, u in STRIDER_CASES.items()),
            ("strider forward batch 2-2-2", batch)]


def _wright_steps() -> list[tuple[str, Callable[[], None]]]:
    def eom():
        import numpy as np

        from stridyn import wright

        p = wright.LegParameters.example()
        q, qd = np.array([0.1, 0.4, -0.8, 0.3]), np.array([0.5, -0.2, 0.3, 0.1])
        for form in ("corrected", "published"):
            wright.eom(p, q, qd, form=form)
            wright.eom(p, np.tile(q, (2, 1)), np.tile(qd, (2, 1)), form=form)

    return [("wright eom (generated leg)", eom)]


#: part name -> its steps (label, call), in the order they run.
PARTS: dict[str, Callable[[], list[tuple[str, Callable[[], None]]]]] = {
    "wright": _wright_steps, "strider": _strider_steps}


def register(sub) -> None:
    """Add the ``warmup`` sub-command to the ``stridyn`` parser."""
    p = sub.add_parser("warmup", help="compile the numba kernels now, so that no first call pays it later",
                       description="Compile and cache on disk the numba kernels of Wright's generated leg and of "
                                   "every STriDER forward-displacement case, so that the first public call of a new "
                                   "environment loads machine code instead of compiling it. make demo, make test "
                                   "and CI run it first; a second run only loads the caches.")
    p.add_argument("--only", nargs="+", choices=tuple(PARTS), metavar="PART", default=None,
                   help=f"the parts to warm, of {', '.join(PARTS)} (default: all of them)")
    add_progress_argument(p)
    p.set_defaults(func=run)


def run(args) -> int:
    """Run every step of the chosen parts, timing each; prints one line per step."""
    from tqdm import tqdm

    parts = args.only or list(PARTS)
    steps = [step for part in parts for step in PARTS[part]()]
    print(f"warmup: {len(steps)} steps ({', '.join(parts)}); each compiles its kernels once and caches them "
          f"on disk (a fresh environment: about a minute per part on 2 cores; cached: seconds)", flush=True)
    total = time.perf_counter()
    bar = tqdm(steps, desc="warmup", unit="step", file=sys.stderr, disable=not progress_on(args), leave=False)
    for label, call in bar:
        bar.set_postfix_str(label)
        t0 = time.perf_counter()
        call()
        print(f"  {label:32s} {time.perf_counter() - t0:7.2f} s", flush=True)
    print(f"warmup done in {time.perf_counter() - total:.1f} s")
    return 0
