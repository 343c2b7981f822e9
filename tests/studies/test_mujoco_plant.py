"""The MuJoCo studies' command-line sweep (``--seed``/``--seeds`` on ``--scheduler``): the seeds after
the figure's run each run once, in order, with what the study function returns for that seed."""

import argparse

import pytest

from stridyn.errors import InputError, SolverError
from stridyn.studies.mujoco_plant import further_seeds, seed_summaries


def _args(seed, seeds):
    return argparse.Namespace(seed=seed, seeds=seeds, scheduler="serial", connect_timeout=10.0, progress=False)


def _fake_run(seed):
    return {"seed_squared": float(seed) ** 2, "odd": int(seed) % 2}


def _failing_run(seed):
    if seed == 6:
        raise RuntimeError("the plant diverged")
    return {"x": 1.0}


def test_seed_summaries_run_every_seed_after_the_first_once():
    args = _args(4, 3)
    assert further_seeds(args) == [5, 6] and further_seeds(_args(4, 1)) == []
    rows = seed_summaries(_fake_run, further_seeds(args), args, "test")
    assert rows == [{"seed": s, **_fake_run(s)} for s in (5, 6)]
    assert seed_summaries(_fake_run, [], args, "test") == []


def test_bad_seed_counts_and_failed_runs_are_errors_naming_them():
    with pytest.raises(InputError, match="--seeds must be at least 1, got 0"):
        further_seeds(_args(0, 0))
    with pytest.raises(SolverError, match="the plant diverged") as err:
        seed_summaries(_failing_run, [5, 6, 7], _args(4, 4), "test")
    assert "'seed': 6" in str(err.value) and "1 run(s) failed" in str(err.value)


@pytest.mark.parametrize("study", ["mujoco-strider", "mujoco-solo"])
def test_a_bad_seed_count_is_refused_before_any_run(study, tmp_path, capsys):
    from stridyn.cli import main

    assert main(["study", study, "--seeds", "-2", "-o", str(tmp_path)]) == 2
    assert "--seeds must be at least 1, got -2" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())      # no figure: nothing ran
