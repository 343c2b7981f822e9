"""The MuJoCo studies' command-line sweep (``--seed``/``--seeds`` on ``--scheduler``): the seeds after
the figure's run each run once, in order, with what the study function returns for that seed."""

import argparse
import json

import pytest

from stridyn.errors import InputError, SolverError
from stridyn.studies.mujoco_plant import further_seeds, seed_summaries, seeded_study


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


class _FakeRun:
    def __init__(self, seed, gain):
        self.seed, self.gain = seed, gain

    def summary(self):
        return _fake_summary(self.seed, gain=self.gain)


def _fake_summary(seed, *, gain):
    return {"error": gain * float(seed)}


def test_a_seeded_study_prints_the_first_run_then_one_line_per_further_seed(tmp_path, capsys):
    args = argparse.Namespace(**vars(_args(4, 3)), output=str(tmp_path))
    drawn = []

    def figure(res, path):
        drawn.append((res.seed, path))
        return path

    assert seeded_study(args, "test", lambda seed, gain: _FakeRun(seed, gain), _fake_summary, figure, "f.png",
                        gain=0.5) == 0
    out = capsys.readouterr().out
    first, rest = out[:out.index("}\n") + 1], out[out.index("}\n") + 2:].splitlines()
    assert json.loads(first) == {"error": 2.0} and drawn == [(4, tmp_path / "f.png")]
    assert [json.loads(line) for line in rest[:-1]] == [{"seed": 5, "error": 2.5}, {"seed": 6, "error": 3.0}]
    assert rest[-1] == f"wrote {tmp_path / 'f.png'}"
