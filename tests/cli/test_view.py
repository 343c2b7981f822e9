"""``stridyn view``: the scene it builds, checked against the paper and Pinocchio."""

from __future__ import annotations

import argparse

import numpy as np
import pytest

from stridyn.cli import build_parser
from stridyn.cli.view import build_scene
from stridyn.strider import Strider
from stridyn.strider.model.paper_data import TABLE6_PRINTED, TABLE6_UNSENSED
from stridyn.strider.paper.table6 import reproduce_table6
from stridyn.viz import Scene


def _args(*argv) -> argparse.Namespace:
    return build_parser().parse_args(["view", *argv])


def _wrapped(a):
    return (np.asarray(a) + 180.0) % 360.0 - 180.0


def test_solutions_2_2_2_are_numbered_as_the_rows_of_table6():
    """Solution k of the view is the paper's row k: its unsensed angles round to the printed row where
    the errata find the printed row right, and over all rows (misprinted ones included) the numbering
    is the one-to-one matching with the least total difference (brute force over all orders)."""
    from itertools import permutations

    scene = Scene()
    build_scene(_args("strider", "--solutions", "2-2-2"), scene)
    robot = Strider()
    rows_ok = {r.number: r.ok for r in reproduce_table6(robot).rows}
    cols = [(leg - 1, j - 2) for leg, j in TABLE6_UNSENSED]
    n = len(TABLE6_PRINTED)
    shown = np.array([np.degrees([robot.angles_from(scene.robots[f"solutions/{k}/robot"].q)[c] for c in cols])
                      for k in range(1, n + 1)])
    for k, printed in enumerate(TABLE6_PRINTED, start=1):
        if rows_ok[k]:
            np.testing.assert_allclose(_wrapped(shown[k - 1] - printed), 0.0, atol=5e-4 + 1e-9)
    cost = np.abs(_wrapped(shown[None, :, :] - TABLE6_PRINTED[:, None, :])).sum(-1)  # [row, solution]
    best = min(permutations(range(n)), key=lambda perm: sum(cost[r, perm[r]] for r in range(n)))
    assert best == tuple(range(n))
    assert "Table 6" in (scene.title or "")


def test_any_robot_is_shown_with_the_camera_on_it():
    """solo12 (example-robot-data) fills the view: the camera looks at the centre of its Pinocchio
    geometry and its bounding sphere spans most of the field of view."""
    scene = Scene()
    what = build_scene(_args("solo12", "--no-animation"), scene)
    assert what.startswith("solo12")
    view = scene.robots["robot"]
    lo, hi = view.bounds()
    assert lo[2] == pytest.approx(0.0, abs=1e-9)  # standing on the grid
    position, target = scene.fit_camera()
    np.testing.assert_allclose(target, (lo + hi) / 2, atol=1e-12)
    radius = np.linalg.norm(hi - lo) / 2
    half_angle = np.degrees(np.arcsin(radius / np.linalg.norm(position - target)))
    assert 0.6 * 37.5 < half_angle < 37.5  # meshcat's vertical field of view is 75 deg


@pytest.mark.parametrize("option", [["--solutions", "2-2-2"], ["--simulate", "1"]])
def test_robot_specific_options_are_refused_for_other_robots(option):
    from stridyn.errors import InputError

    with pytest.raises(InputError, match="solo12"):
        build_scene(_args("solo12", *option), Scene())
