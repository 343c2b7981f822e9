"""The command line is one tool: the same flags mean the same thing in every command.

- a progress bar is ``--progress/--no-progress`` (argparse's ``BooleanOptionalAction``) wherever there is one;
- every study takes ``--scheduler`` (local, serial or an address) and ``--connect-timeout`` alike;
- an angle on the command line is radians, or degrees with a ``deg`` suffix, and its help says which;
- messages name the robot as the user gave it.
"""

from __future__ import annotations

import argparse

import numpy as np
import pytest

from cli_parsers import every_parser
from stridyn.cli import main
from stridyn.cli._common import parse_angle
from stridyn.errors import InputError


PARSERS = dict(every_parser())
STUDIES = {name: p for name, p in PARSERS.items() if name.startswith("stridyn study ")}


def _option(parser, flag):
    return next((a for a in parser._actions if flag in a.option_strings), None)


@pytest.mark.parametrize("name", sorted(PARSERS))
def test_a_progress_bar_is_switched_by_progress_and_no_progress(name):
    parser = PARSERS[name]
    for action in parser._actions:
        if any("progress" in flag for flag in action.option_strings):
            assert isinstance(action, argparse.BooleanOptionalAction), f"{name}: {action.option_strings}"
            assert action.option_strings == ["--progress", "--no-progress"], f"{name}: {action.option_strings}"


def test_the_long_commands_all_have_the_progress_switch():
    long = ["stridyn reproduce", "stridyn bench", *STUDIES]
    assert len(STUDIES) >= 3
    for name in long:
        assert _option(PARSERS[name], "--no-progress") is not None, name


@pytest.mark.parametrize("name", sorted(STUDIES))
def test_every_study_takes_the_same_scheduler_options(name):
    reference = STUDIES["stridyn study wright-control"]
    for flag in ("--scheduler", "--connect-timeout"):
        ours, theirs = _option(STUDIES[name], flag), _option(reference, flag)
        assert ours is not None, f"{name} has no {flag}"
        assert (ours.default, ours.help, ours.type) == (theirs.default, theirs.help, theirs.type), (name, flag)
    assert STUDIES[name].parse_args(["--scheduler", "serial"]).scheduler == "serial"


@pytest.mark.parametrize("text, radians", [("0.3", 0.3), ("0.3rad", 0.3), ("-90deg", -np.pi / 2), ("10 deg", None),
                                           ("10°", None), ("1e-2", 0.01)])
def test_an_angle_is_radians_or_degrees_with_deg(text, radians):
    expected = np.radians(float(text.rstrip("deg° "))) if radians is None else radians
    assert parse_angle(text, "--x") == pytest.approx(expected, rel=1e-15)


@pytest.mark.parametrize("text", ["ten", "10 degrees", "nan", "inf deg", ""])
def test_a_malformed_angle_is_one_error_naming_it(text):
    with pytest.raises(InputError, match="deg") as err:
        parse_angle(text, "--fix roll")
    assert repr(text) in str(err.value)


def test_the_workspace_defaults_in_the_help_are_the_radians_it_uses():
    from stridyn.strider.workspace import DEFAULTS

    text = _option(STUDIES["stridyn study strider-workspace"], "--fix").help
    for axis in ("roll", "pitch"):
        assert f"{axis}={DEFAULTS[axis]:.4g} rad" in text
    assert "10 deg" not in text  # the option never took degrees without the suffix


def test_workspace_fix_and_slice_take_degrees_with_deg():
    from stridyn.studies.strider_workspace import parse_fixed, parse_slice

    assert parse_fixed(["roll=10deg", "z=1.5"]) == pytest.approx({"roll": np.radians(10.0), "z": 1.5})
    assert parse_fixed(["pitch=0.1"]) == {"pitch": 0.1}
    axes = parse_slice(["roll=-10deg:10deg:5", "x=-0.1:0.1:3"])
    assert axes["roll"] == pytest.approx((np.radians(-10.0), np.radians(10.0), 5)) and axes["x"] == (-0.1, 0.1, 3)
    with pytest.raises(InputError, match="--fix"):
        parse_fixed(["tilt=3"])


def test_stance_pose_and_readings_take_degrees_with_deg():
    import pinocchio as pin

    from stridyn.cli.stance import _rpy_pose, parse_sensed

    pose = _rpy_pose("0.1,0,0.25,0,0,90deg")
    assert np.allclose(pose.rotation, pin.rpy.rpyToMatrix(0.0, 0.0, np.pi / 2), atol=1e-15)
    assert np.allclose(pose.translation, [0.1, 0.0, 0.25])
    assert parse_sensed(["FL_KFE=-90deg", "FL_HFE=0.5"]) == pytest.approx({"FL_KFE": -np.pi / 2, "FL_HFE": 0.5})


def test_workspace_crossing_changes_are_reported_by_size():
    from stridyn.studies.strider_workspace import _changes

    crossings = [{"kind": "modes", "change": 2, "n_minus": 8, "n_plus": 6},
                 {"kind": "modes", "change": -2, "n_minus": 4, "n_plus": 6},
                 {"kind": "modes", "change": 0, "n_minus": 6, "n_plus": 6},
                 {"kind": "modes", "change": 2, "n_minus": -1, "n_plus": 6},   # one side unsolved: not counted
                 {"kind": "singular", "change": 0, "n_minus": 6, "n_plus": 6}]
    report = {"crossings": crossings}
    assert _changes(report, "modes") == "by 2 at 2 crossings, by 0 at 1 crossing"
    assert _changes(report, "singular") == "by 0 at 1 crossing"
    assert _changes({"crossings": []}, "modes") == "no crossing stepped"


def test_an_unknown_foot_names_the_robot_as_given_and_lists_leg_frames_only(capsys):
    import pinocchio as pin

    from stridyn import load

    status = main(["stance", "solo12", "--foot", "FL_TOE=0.2,0.1,0", "--sensed", "FL_KFE=0.1"])
    err = capsys.readouterr().err
    assert status == 2 and "'FL_TOE'" in err and "'solo12'" in err, err
    listed = err.split("on a leg: ")[1].strip().split(", ")
    model = load("solo12").model
    expected = [f.name for f in model.frames if f.parentJoint > 1 and f.type != pin.FrameType.JOINT]
    assert listed == expected and "FL_FOOT" in listed
    assert "root_joint" not in listed and "FL_KFE" not in listed and "base_link" not in listed
