"""Context: Pinocchio's own speed per call (CRBA, RNEA, ABA) on real and bundled robots.

These are the engine's C++ algorithms called once from Python, on example-robot-data quadrupeds
(solo12, anymal) and on stridyn's own Xacro models; they show where the closed-form leg models sit
against the engine (a Python call costs ~1 us however little it computes).
"""

from __future__ import annotations

import functools

import numpy as np

from stridyn.bench.harness import Case, Unavailable
from stridyn.bench.suite import Suite

#: (robot, loader) in table order: example-robot-data robots, then stridyn's bundled ones.
ROBOTS = (("solo12", "example"), ("anymal", "example"), ("wright", "bundled"), ("strider", "bundled"))
ALGORITHMS = ("crba", "rnea", "aba")
_POOL = 64  # distinct configurations cycled through, so no call sees the previous one's input


@functools.lru_cache(maxsize=None)
def _load(robot: str, loader: str):
    from stridyn import descriptions
    from stridyn.errors import DescriptionError

    try:
        if loader == "example":
            return descriptions.load_example_robot(robot)
        return descriptions.load(robot)
    except DescriptionError as exc:
        if loader == "bundled":  # the Xacro has not landed in this checkout
            raise Unavailable(str(exc)) from None
        raise


def _setup(robot: str, loader: str, algorithm: str):
    import pinocchio as pin

    def setup():
        model = _load(robot, loader).model
        data = model.createData()
        rng = np.random.default_rng(0)
        q0 = pin.neutral(model)
        inputs = [(pin.integrate(model, q0, 0.3 * rng.standard_normal(model.nv)), rng.standard_normal(model.nv),
                   rng.standard_normal(model.nv)) for _ in range(_POOL)]
        fn = {"crba": lambda q, v, a: pin.crba(model, data, q),
              "rnea": lambda q, v, a: pin.rnea(model, data, q, v, a),
              "aba": lambda q, v, tau: pin.aba(model, data, q, v, tau)}[algorithm]
        return {"fn": fn, "inputs": inputs, "i": 0, "nv": model.nv}
    return setup


def _run(state):
    i = state["i"]
    state["i"] = (i + 1) % _POOL
    state["fn"](*state["inputs"][i])


def _collect(state):
    return {"nv": int(state["nv"])}


def cases() -> list[Case]:
    """CRBA, RNEA and ABA for each robot of :data:`ROBOTS`, one call per sample loop iteration."""
    out = []
    for robot, loader in ROBOTS:
        for algorithm in ALGORITHMS:
            out.append(Case(f"engine.{robot}.{algorithm}",
                            f"Pinocchio {algorithm.upper()} on {robot} (free flyer), one call",
                            _setup(robot, loader, algorithm), _run, units=1, unit="call",
                            params={"robot": robot, "algorithm": algorithm}, collect=_collect))
    return out


SUITE = Suite("engine", "Pinocchio CRBA/RNEA/ABA per call on example-robot-data and bundled robots", cases)
