"""The workspace study command: its parser, its files and their agreement with the map."""

import argparse
import json

import numpy as np
import pytest

from stridyn.errors import InputError
from stridyn.strider import PAPER_FEET, Strider
from stridyn.strider.workspace import maps as ws
from stridyn.studies.strider_workspace import FILES, parse_slice, register_study


def _parser():
    parser = argparse.ArgumentParser(prog="stridyn study")
    register_study(parser.add_subparsers(dest="study", required=True))
    return parser


def test_command_writes_map_figure_clouds_and_report(tmp_path, capsys):
    args = _parser().parse_args(["strider-workspace", "--slice", "x=-0.3:0.3:9", "--slice", "y=-0.3:0.3:8",
                                 "--fix", "z=1.5", "--scheduler", "serial", "-o", str(tmp_path)])
    assert args.func(args) == 0
    assert "poses" in capsys.readouterr().out
    report = json.loads((tmp_path / FILES["report"]).read_text())
    saved = np.load(tmp_path / FILES["map"])
    assert (tmp_path / FILES["figure"]).stat().st_size > 10_000 and (tmp_path / FILES["cloud"]).exists()
    # the report is the map's: recompute it independently of the command
    m = ws.pose_map(Strider(), PAPER_FEET, ws.grid(x=np.linspace(-0.3, 0.3, 9), y=np.linspace(-0.3, 0.3, 8), z=1.5))
    np.testing.assert_array_equal(saved["n_real"], m.n_real)
    assert report["map"]["poses"] == 72 and report["map"]["reachable"] == int(m.reachable.sum())
    assert {int(k): v for k, v in report["map"]["n_real"].items()} == m.summary()["n_real"]
    assert report["fixed"]["z"] == 1.5 and report["changes_even"] is True


def test_slice_parsing():
    assert parse_slice(["x=-1:1:3", "roll=0:0.2:5"]) == {"x": (-1.0, 1.0, 3), "roll": (0.0, 0.2, 5)}
    for bad in (["x=0:1:3"], ["x=0:1:3", "w=0:1:3"], ["x=0:1", "y=0:1:3"], ["x=0:1:1", "y=0:1:3"]):
        with pytest.raises(InputError):
            parse_slice(bad)


def test_demo_step_maps_the_slice_and_checks_the_push(tmp_path):
    from stridyn.strider import PAPER_POSE, BodyPose, posture_path
    from stridyn.studies.strider_workspace_demo import PUSH_GOAL, PUSH_STEPS, RESOLUTION, demo

    report, text = demo(tmp_path / "out", tmp_path / "figs", quick=True)
    n = RESOLUTION["quick"]
    m = ws.pose_map(Strider(), PAPER_FEET, ws.grid(x=np.linspace(-0.4, 0.4, n), y=np.linspace(-0.4, 0.4, n)))
    assert report["map"]["reachable"] == int(m.reachable.sum())
    path = posture_path(Strider(), PAPER_FEET, PAPER_POSE, BodyPose(PAPER_POSE.rotation, PUSH_GOAL), steps=PUSH_STEPS)
    assert report["posture_change"]["first_failure"]["index"] == path.first_failure.index
    assert report["posture_change"]["first_failure"]["check"] == "stability" and "stability" in text
    assert (tmp_path / "figs" / "strider_workspace_slice.png").exists()
    assert (tmp_path / "figs" / "strider_posture_margins.png").exists()
