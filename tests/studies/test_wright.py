"""The studies layer: the vectorised design sweep equals the per-stride envelope, unreachable designs are
reported, and the CLI parses its grid and runs end to end (serially, tiny)."""

from __future__ import annotations

import dataclasses
import subprocess
import sys

import numpy as np
import pytest

from stridyn import sweep
from stridyn.errors import InputError
from stridyn.wright import LegParameters
from stridyn.wright.design import torque_envelope, with_design
from stridyn.studies.wright import design_batch, design_study, design_table, parse_axis
from stridyn.wright.trajectory import BodyTrajectory, Stride

PARAMS = LegParameters.example()


def test_design_batch_equals_the_envelope_of_each_stride():
    stride = Stride.nominal(PARAMS)
    g = sweep.grid(L2=[0.36, 0.44], m3=[0.9, 1.5], scale=[0.0, 1.5], frequency=[0.8, 1.2])
    out = design_batch(g.columns(), params=PARAMS, stride=stride, samples=16, sagittal=False)
    for i, p in enumerate(g):
        leg = with_design(PARAMS, L2=p["L2"], m3=p["m3"])
        env = torque_envelope(leg, dataclasses.replace(stride, period=1 / p["frequency"]),
                              BodyTrajectory.gait(p["scale"], p["frequency"]), samples=16)
        assert np.allclose(out["peak"][i], env.peak, rtol=1e-10) and np.allclose(out["rms"][i], env.rms, rtol=1e-10)
        assert np.isclose(out["energy"][i], env.energy, rtol=1e-10) and out["gap"][i] == 0


def test_unreachable_designs_are_failures_with_their_gap():
    L2, L3 = PARAMS.L[1], PARAMS.L[2]
    res = design_study({"L2": [0.2 * L2, L2], "L3": [0.2 * L3, L3]}, PARAMS, samples=12, scheduler="serial",
                       progress=False)
    cols = res.points.columns()
    # the stance is centred where the full leg stands with its knee bent 1.5 rad: a link cut to a fifth
    # leaves links 2-3 too short to span joint 2 to the wrist there
    short = (cols["L2"] < L2) | (cols["L3"] < L3)
    assert np.array_equal(res.values["gap"] > 0, short)
    assert [f.index for f in res.failures] == np.flatnonzero(short).tolist()
    assert np.isfinite(res.values["peak"][~short]).all()
    assert f"{int(short.sum())} design(s) cannot reach" in design_table(res)


def test_parse_axis():
    name, values = parse_axis("L2=0.3:0.5:5")
    assert name == "L2" and np.allclose(values, [0.3, 0.35, 0.4, 0.45, 0.5])
    assert parse_axis("scale=2")[1].tolist() == [2.0]
    for bad in ("L9=0:1:3", "L2=0.3:0.5", "L2=a:b:3", "L2=0:1:0"):
        with pytest.raises(InputError) as info:
            parse_axis(bad)
        assert repr(bad) in str(info.value)


def test_cli_design_study_writes_the_sweep_and_figure(tmp_path):
    out = tmp_path / "d.npz"
    proc = subprocess.run([sys.executable, "-m", "stridyn", "study", "wright-design", "--grid", "L2=0.36:0.44:2",
                           "--grid", "L3=0.4", "--samples", "8", "--scheduler", "serial", "--no-progress", "-o",
                           str(out)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    res = sweep.SweepResult.load(out)
    assert res.points.columns()["L2"].tolist() == [0.36, 0.44] and (tmp_path / "d.png").stat().st_size > 1000
    expected = design_batch(res.points.columns(), params=PARAMS, stride=Stride.nominal(PARAMS), samples=8)
    assert np.array_equal(res.values["peak"], expected["peak"])
    assert f"{res.values['peak'][:, :3].max(1).min():11.4g}" in proc.stdout
