"""The calls that compile stridyn's numba kernels, for ``stridyn warmup`` and the cold-start benchmark.

stridyn's hot paths are numba kernels compiled on first call and cached on disk (``cache=True``:
numba's machine code beside the sources, in ``__pycache__``, or under ``$NUMBA_CACHE_DIR``; the
generated equations under ``$STRIDYN_CACHE_DIR``, else ``~/.cache/stridyn``). :func:`steps` lists one
public call per kernel path (Wright's generated leg, every STriDER forward-displacement case, the
batched 2-2-2, the pose tracker, the numeric method, a posture path): ``stridyn warmup`` runs them all
once so that no later call compiles, and ``stridyn bench --only cold`` times each in a fresh process,
with empty caches and with warm ones.
"""

from __future__ import annotations

from collections.abc import Callable

#: STriDER sensing cases (and sub-cases) warmed, each a path of the analytic forward displacement:
#: name -> unsensed (leg, joint) pairs. The costliest first: later ones reuse their kernels.
STRIDER_CASES = {
    "2-2-2": ((1, 2), (2, 3), (3, 4)),
    "3-2-1.torus": ((2, 4), (3, 2), (3, 4)),
    "3-3-1.sphere": ((3, 2), (3, 3)),
    "3-3-1.torus": ((3, 2), (3, 4)),
    "3-3-1.plane": ((3, 3), (3, 4)),
    "3-2-2": ((2, 4), (3, 4)),
    "3-3-2": ((3, 4),),
    "3-3-3": (),
}


def _paper_reading(unsensed):
    """``(robot, sensed, feet)``: STriDER, the joint readings of Table 3's pose with ``unsensed`` left out,
    and Table 4's footholds [m]."""
    from stridyn.strider import PAPER_FEET, PAPER_POSE, Strider, inverse_displacement, sensed_from_angles

    robot = Strider()
    return robot, sensed_from_angles(inverse_displacement(robot, PAPER_POSE, PAPER_FEET), unsensed), PAPER_FEET


def _strider_steps() -> list[tuple[str, Callable[[], None]]]:
    def case(unsensed, **options):
        def run():
            from stridyn.strider import forward_displacement

            forward_displacement(*_paper_reading(unsensed), **options)
        return run

    def batch():
        import numpy as np

        from stridyn.strider import forward_displacement_batch

        robot, sensed, feet = _paper_reading(STRIDER_CASES["2-2-2"])
        forward_displacement_batch(robot, {k: np.array([v]) for k, v in sensed.items()}, feet)

    def tracker():
        from stridyn.strider import PAPER_POSE, PoseTracker

        robot, sensed, feet = _paper_reading(STRIDER_CASES["2-2-2"])
        PoseTracker(robot, feet, STRIDER_CASES["2-2-2"], initial=PAPER_POSE).update(sensed)

    def posture():  # its own kernels: 6 s of compilation on first use without this step
        import numpy as np

        from stridyn.strider import PAPER_FEET, PAPER_POSE, BodyPose, Strider, posture_path

        goal = BodyPose(PAPER_POSE.rotation, PAPER_POSE.translation + np.array([0.01, 0.0, 0.02]))
        posture_path(Strider(), PAPER_FEET, PAPER_POSE, goal, steps=3)

    return [*((f"strider forward {name}", case(u)) for name, u in STRIDER_CASES.items()),
            ("strider forward batch 2-2-2", batch), ("strider tracker 2-2-2", tracker),
            ("strider forward numeric 2-2-2", case(STRIDER_CASES["2-2-2"], method="numeric")),
            ("strider posture path", posture)]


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


def steps(parts=None) -> list[tuple[str, Callable[[], None]]]:
    """The (label, call) steps of ``parts`` (default every part), in run order."""
    return [step for part in (parts or PARTS) for step in PARTS[part]()]


def run_step(label: str) -> None:
    """Run the step called ``label`` (for a fresh process: ``python -c`` of the cold-start benchmark).

    Raises:
        KeyError: no such step.
    """
    dict(steps())[label]()
