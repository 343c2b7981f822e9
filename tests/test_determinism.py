"""Determinism: the same input gives the same output, ordering included, within a process and across
processes with different hash seeds (dict/set iteration order must not leak into results)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from stridyn import strider, wright

SCRIPT = textwrap.dedent("""
    import json, numpy as np
    from stridyn import strider, wright
    p = wright.LegParameters.example()
    rng = np.random.default_rng(7)
    q, qd = rng.normal(size=(5, 4)), rng.normal(size=(5, 4))
    eq = wright.eom(p, q, qd, wright.BaseMotion(euler=[0.1, 0.2, 0.3], omega=[0.3, -0.2, 0.1],
                                                 alpha=[1, 2, 3], accel=[0.5, -1, 2]))
    robot = strider.Strider()
    angles = strider.inverse_displacement(robot, strider.PAPER_POSE, strider.PAPER_FEET)
    sensed = strider.sensed_from_angles(angles, unsensed=[(1, 2), (2, 3), (3, 4)])
    out = {"H": eq.H.tolist(), "coriolis": eq.coriolis.tolist(), "d": eq.d.tolist()}
    for method in ("analytic", "numeric"):
        res = strider.forward_displacement(robot, sensed, strider.PAPER_FEET, method=method)
        out[method] = [s.angles.tolist() for s in res.solutions]
    from stridyn.wright.errata import errata
    out["errata"] = [(r.entry, r.status, r.max_abs_error) for r in errata(n_samples=8, seed=3)]
    print(json.dumps(out))
""")


def _run(hashseed: str) -> dict:
    env = dict(os.environ, PYTHONHASHSEED=hashseed)
    proc = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


def test_same_output_across_processes_and_hash_seeds():
    a, b = _run("1"), _run("12345")
    assert a == b  # bit-for-bit, solution order included
    assert len(a["analytic"]) == 6 and len(a["numeric"]) == 6  # the paper's six real 2-2-2 solutions


def test_repeated_calls_in_one_process_are_identical():
    robot = strider.Strider()
    rng = np.random.default_rng(11)
    angles = strider.inverse_displacement(robot, strider.PAPER_POSE, strider.PAPER_FEET)
    for unsensed in ([(1, 2), (2, 3), (3, 4)], [(3, 2), (3, 4)], [(2, 3), (3, 2), (3, 4)]):
        sensed = strider.sensed_from_angles(angles, unsensed=unsensed)
        first = strider.forward_displacement(robot, sensed, strider.PAPER_FEET)
        again = strider.forward_displacement(robot, dict(reversed(list(sensed.items()))), strider.PAPER_FEET)
        assert [s.angles.tobytes() for s in first.solutions] == [s.angles.tobytes() for s in again.solutions]
        assert [s.stable for s in first.solutions] == [s.stable for s in again.solutions]
    p = wright.LegParameters.random(rng)
    q = rng.normal(size=(3, 4))
    e1, e2 = wright.eom(p, q, q), wright.eom(p, q.copy(), q.copy())
    for field in ("H", "B", "G", "A", "d", "coriolis", "gravity", "spring"):
        assert np.array_equal(getattr(e1, field), getattr(e2, field)), field


@pytest.mark.parametrize("seed", [0, 5])
def test_errata_is_a_function_of_its_seed(seed):
    from stridyn.strider.paper import errata as strider_errata

    one = [r.to_dict() for r in strider_errata.errata(n_samples=5, seed=seed)]
    two = [r.to_dict() for r in strider_errata.errata(n_samples=5, seed=seed)]
    assert json.dumps(one, sort_keys=True) == json.dumps(two, sort_keys=True)
