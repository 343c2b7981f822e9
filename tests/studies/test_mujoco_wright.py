"""Wright's computed torque on MuJoCo's integrator against the same controllers on stridyn's ABA plant:
the model errors (no-disturbance, published) agree between the two plants, and the corrected model
tracks at least 100x better than the no-disturbance one on MuJoCo too."""

import pytest

from stridyn.studies import mujoco_wright


@pytest.fixture(scope="module")
def runs():
    return {r.model: r for r in mujoco_wright.run(t_final=0.12, samples=13, models=("corrected", "no-disturbance"))}


def test_the_no_disturbance_error_is_the_same_on_both_plants(runs):
    r = runs["no-disturbance"]
    assert r.max_mujoco == pytest.approx(r.max_aba, rel=0.02)
    assert abs(r.error_mujoco - r.error_aba).max() < 0.02 * r.max_aba


def test_corrected_model_beats_no_disturbance_by_100x_on_mujoco(runs):
    assert runs["corrected"].max_mujoco * 100 < runs["no-disturbance"].max_mujoco
    assert runs["corrected"].max_aba < runs["corrected"].max_mujoco    # the ABA run: integrator precision


def test_the_command_lines_sweep_over_models_returns_the_same_runs(runs):
    """``sweep_models`` (the ``--scheduler`` path of ``stridyn study mujoco-wright``) gives, model by
    model, the errors of :func:`run_model` called directly: the sweep only distributes the runs."""
    import argparse

    args = argparse.Namespace(scheduler="serial", connect_timeout=10.0, progress=False)
    swept = mujoco_wright.sweep_models(args, models=("no-disturbance", "corrected"), t_final=0.12, samples=13)
    assert [r.model for r in swept] == ["no-disturbance", "corrected"]
    for r in swept:
        direct = runs[r.model]
        assert (r.t == direct.t).all() and (r.error_mujoco == direct.error_mujoco).all()
        assert (r.error_aba == direct.error_aba).all() and r.max_mujoco == direct.max_mujoco
