"""The MuJoCo studies' command-line sweep (``--seed``/``--seeds`` on ``--scheduler``): the seeds after
the figure's run each run once, in order, with what the study function returns for that seed."""

import argparse

import pytest

from stridyn.errors import InputError, SolverError
from stridyn.studies.mujoco_plant import seed_summaries


def _args(seed, seeds):
    return argparse.Namespace(seed=seed, seeds=seeds, scheduler="serial", connect_timeout=10.0, progress=False)


def _fake_run(seed):
    return {"seed_squared": float(seed) ** 2, "odd": int(seed) % 2}


def _failing_run(seed):
    if seed == 6:
        raise RuntimeError("the plant diverged")
    return {"x": 1.0}


def test_seed_summaries_run_every_seed_after_the_first_once():
    rows = seed_summaries(_fake_run, _args(4, 3), "test")
    assert rows == [{"seed": s, **_fake_run(s)} for s in (5, 6)]
    assert seed_summaries(_fake_run, _args(4, 1), "test") == []


def test_bad_seed_counts_and_failed_runs_are_errors_naming_them():
    with pytest.raises(InputError, match="--seeds must be at least 1, got 0"):
        seed_summaries(_fake_run, _args(0, 0), "test")
    with pytest.raises(SolverError, match="the plant diverged") as err:
        seed_summaries(_failing_run, _args(4, 4), "test")
    assert "'seed': 6" in str(err.value) and "1 run(s) failed" in str(err.value)
