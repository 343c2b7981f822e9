"""Posture-change animation and workspace point clouds in meshcat."""

import numpy as np

from stridyn.strider import PAPER_FEET, PAPER_POSE, BodyPose, Strider, posture_path
from stridyn.strider.workspace import maps as ws
from stridyn.viz.meshcat_viewer import Scene
from stridyn.viz.posture_view import animate_posture, posture_page
from stridyn.viz.workspace_view import add_point_cloud


def test_animation_stops_before_first_unreachable_sample(tmp_path):
    robot = Strider()
    path = posture_path(robot, PAPER_FEET, PAPER_POSE, BodyPose(PAPER_POSE.rotation, [0.3, 0.1, 2.3]), steps=30)
    scene = Scene()
    frames = animate_posture(scene, robot, path)
    assert frames == path.unreachable.index > 0
    page = posture_page(robot, path, tmp_path / "posture.html").read_text()
    assert "<iframe" in page and "srcdoc=" in page and "data:image/png;base64," in page
    assert len(page) > len(scene.static_html())          # the animated scene is embedded, plus the plot


def test_point_cloud_has_one_point_per_reachable_pose():
    m = ws.pose_map(Strider(), PAPER_FEET, ws.grid(x=np.linspace(-0.5, 0.5, 7), y=[0.0, 0.2]))
    scene = Scene()
    assert add_point_cloud(scene, m, "n_real") == int(m.reachable.sum()) > 0
    assert "/meshcat/workspace/n_real" in scene.object_paths()
