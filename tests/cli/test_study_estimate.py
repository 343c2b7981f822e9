"""``stridyn study wright-control`` says up front what it will run and how long it should take.

The estimate comes from a short run of the costliest point measured at the start (no timing is
asserted: the machine's speed is not the test's business); the run then writes where ``-o`` says.
"""

from __future__ import annotations

import re

import numpy as np

from stridyn.cli import main


def test_wright_control_prints_its_plan_and_estimate_before_the_table(tmp_path, capsys):
    status = main(["study", "wright-control", "--models", "corrected,no-disturbance", "--scales", "1",
                   "--frequencies", "1.5", "--t-final", "0.02", "--scheduler", "serial", "--no-progress",
                   "-o", f"{tmp_path}/ctl/"])
    out = capsys.readouterr().out
    assert status == 0, out
    first = out.splitlines()[0]
    assert first.startswith("wright-control: 2 runs (2 models x 1 scales x 1 frequencies), 0.04 s simulated")
    assert re.search(r"estimated about [\d.]+ min on 1 worker", first)
    assert out.index("estimated") < out.index("max |q - q_ref|")  # the estimate comes before the work's table
    npz = tmp_path / "ctl" / "wright-control.npz"
    assert (tmp_path / "ctl" / "wright-control.png").stat().st_size > 0
    with np.load(npz, allow_pickle=False) as data:
        models = data["point/model"].tolist()
        err = dict(zip(models, data["value/max_error"].tolist()))
    # computed torque with the model that includes the body motion tracks; without d it does not
    assert err["corrected"] < 1e-6 < err["no-disturbance"]
