"""stridyn.viz scenes without a browser: what is recorded equals what the meshcat server holds, robots
sit where Pinocchio places them, animations replay Pinocchio's forward kinematics frame by frame."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
import umsgpack

from stridyn.descriptions import load_example_robot
from stridyn.errors import InputError
from stridyn.viz import Scene
from stridyn.viz import scenes
from stridyn.viz.meshcat_viewer import RecordingWindow


def _node(window: RecordingWindow, path: str):
    from meshcat.servers.tree import find_node

    return find_node(window._bridge.tree, [p for p in path.split("/") if p])


def recorded_transform(scene: Scene, path: str) -> np.ndarray:
    """The 4x4 transform the scene holds for ``path`` (decoded from meshcat's own message)."""
    msg = umsgpack.unpackb(_node(scene.vis.window, path).transform)
    return np.array(msg["matrix"]).reshape(4, 4).T


def test_recording_equals_a_real_server():
    """The offline recording produces byte for byte the static HTML of meshcat's server."""
    import meshcat.geometry as mg
    from meshcat.commands import SetObject, SetProperty, SetTransform
    from meshcat.path import Path as MPath

    recorded = Scene()
    served = Scene(serve=True)
    try:
        T = np.eye(4)
        T[:3, 3] = [0.1, -0.2, 0.3]
        commands = [SetObject(mg.Box([0.1, 0.2, 0.3]), mg.MeshLambertMaterial(color=0xFF0000), MPath(("meshcat", "a"))),
                    SetTransform(T, MPath(("meshcat", "a"))),
                    SetProperty("visible", False, MPath(("meshcat", "b"))),
                    SetObject(mg.Sphere(0.5), None, MPath(("meshcat", "b", "c")))]
        for cmd in commands:
            recorded.vis.window.send(cmd)
            served.vis.window.send(cmd)
        assert recorded.static_html() == served.static_html()
    finally:
        served.close()


def test_robot_geometry_placed_by_pinocchio():
    robot = load_example_robot("solo12")
    scene = Scene()
    rng = np.random.default_rng(0)
    q = pin.randomConfiguration(robot.model, -np.ones(robot.model.nq), np.ones(robot.model.nq))
    q[:3] = rng.uniform(-1, 1, 3)
    view = scene.add_robot(robot, "solo", q=q)
    data, gdata = robot.model.createData(), robot.visual_model.createData()
    pin.forwardKinematics(robot.model, data, q)
    pin.updateGeometryPlacements(robot.model, data, robot.visual_model, gdata)
    for gid, geom in enumerate(robot.visual_model.geometryObjects):
        T = recorded_transform(scene, f"/meshcat/solo/visuals/{geom.name}")
        scale = np.diag(geom.meshScale)
        np.testing.assert_allclose(T[:3, 3], gdata.oMg[gid].translation, atol=1e-12)
        np.testing.assert_allclose(T[:3, :3], gdata.oMg[gid].rotation @ scale, atol=1e-12)
    assert np.array_equal(view.q, q)


def test_two_instances_of_one_model_are_independent():
    robot = load_example_robot("solo12")
    scene = Scene()
    q_b = pin.neutral(robot.model)
    q_b[0] = 2.0
    scene.add_robot(robot, "a")
    scene.add_robot(robot, "b", q=q_b, color="stable")
    ta = recorded_transform(scene, "/meshcat/a/visuals/base_link_0")
    tb = recorded_transform(scene, "/meshcat/b/visuals/base_link_0")
    np.testing.assert_allclose(tb[:3, 3] - ta[:3, 3], [2.0, 0.0, 0.0], atol=1e-12)
    with pytest.raises(InputError, match="'a'"):
        scene.add_robot(robot, "a")


def test_frames_toggle():
    robot = load_example_robot("solo12")
    scene = Scene()
    view = scene.add_robot(robot, "solo")
    shown = view.show_frames(True, frames=["FL_FOOT", "HR_FOOT"])
    assert shown == ["FL_FOOT", "HR_FOOT"]
    paths = scene.object_paths()
    assert {"/meshcat/solo/frames/FL_FOOT", "/meshcat/solo/frames/HR_FOOT"} <= set(paths)
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, view.q)
    np.testing.assert_allclose(recorded_transform(scene, "/meshcat/solo/frames/FL_FOOT")[:3, 3],
                               data.oMf[robot.model.getFrameId("FL_FOOT")].translation, atol=1e-12)
    view.show_frames(False)
    hidden = umsgpack.unpackb(_node(scene.vis.window, "/meshcat/solo/frames").properties[-1])
    assert hidden["property"] == "visible" and hidden["value"] is False


def test_wright_ik_path_reaches_every_target_by_pinocchio():
    """Each IK sample puts Pinocchio's foot point on the target, and the joint path is continuous."""
    q_leg, targets = scenes.wright_ik_path(n=40)
    robot = scenes.wright_description()
    model, data = robot.model, robot.model.createData()
    qs = scenes.wright_q(model, q_leg)
    e0 = model.getFrameId("e0")
    for q, target in zip(qs, targets):
        pin.framesForwardKinematics(model, data, q)
        rel = data.oMf[model.getFrameId("foot_point")].translation - data.oMf[model.getFrameId("q1")].translation
        np.testing.assert_allclose(data.oMf[e0].rotation.T @ rel, target, atol=1e-9)
    steps = np.abs((np.diff(q_leg, axis=0) + np.pi) % (2 * np.pi) - np.pi)
    assert steps.max() < 0.2  # [rad] per sample of a 40-sample cycle: no branch jump (those are ~pi)


def test_animation_frames_replay_pinocchio():
    scene = Scene()
    q_leg = scenes.animate_wright_ik(scene, n=12, fps=24)
    anim = scene._animation
    robot = scene.robots["wright"]
    model, data = robot.model, robot.model.createData()
    foot_geom = next(g for g in robot.viz.visual_model.geometryObjects if g.name.startswith("foot"))
    clip = next(c for p, c in anim.clips.items() if p.lower().endswith(f"visuals/{foot_geom.name}"))
    keys = clip.tracks["position"]
    assert keys.frames == list(range(12))
    gdata = robot.viz.visual_model.createData()
    gid = robot.viz.visual_model.getGeometryId(foot_geom.name)
    for i, q in enumerate(scenes.wright_q(model, q_leg)):
        pin.forwardKinematics(model, data, q)
        pin.updateGeometryPlacements(model, data, robot.viz.visual_model, gdata)
        np.testing.assert_allclose(keys.values[i], gdata.oMg[gid].translation, atol=1e-12)
    assert clip.fps == 24


def test_markers_are_where_asked():
    scene = Scene()
    pts = np.array([[0.1, 0.2, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.5]])
    scene.add_points("p", pts, radius=0.02)
    scene.add_polygon("tri", pts)
    for i, p in enumerate(pts):
        np.testing.assert_allclose(recorded_transform(scene, f"/meshcat/p/{i}")[:3, 3], p)
    fill = umsgpack.unpackb(_node(scene.vis.window, "/meshcat/tri/fill").object)["object"]
    verts = np.frombuffer(fill["geometries"][0]["data"]["attributes"]["position"]["array"].data, dtype=np.float32)
    np.testing.assert_allclose(verts.reshape(-1, 3), pts, atol=1e-7)


def test_save_html_is_self_contained(tmp_path):
    scene = Scene()
    scene.add_points("p", [[0, 0, 0]])
    path = scene.save_html(tmp_path / "x.html")
    text = path.read_text()
    assert "new MeshCat.Viewer" in text and "handle_command_bytearray" in text
    assert "<script src" not in text.replace(" ", "")  # nothing to fetch: opens offline


def test_bad_configuration_rejected():
    robot = load_example_robot("solo12")
    scene = Scene()
    view = scene.add_robot(robot, "solo")
    with pytest.raises(InputError, match=r"\(19,\)"):
        view.display(np.zeros(12))
    q = pin.neutral(robot.model)
    q[3:7] = [0, 0, 0, 2.0]
    with pytest.raises(InputError, match="unit quaternion"):
        view.display(q)
    q = pin.neutral(robot.model)
    q[8] = np.nan
    with pytest.raises(InputError, match="finite"):
        view.display(q)
    with pytest.raises(InputError, match="same non-zero number of frames"):
        scene.add_robot(robot, "b")
        scene.animate({"solo": np.tile(pin.neutral(robot.model), (3, 1)),
                       "b": np.tile(pin.neutral(robot.model), (4, 1))})


def test_simulation_replayed_at_its_own_times():
    """A simulate() result becomes one frame per 1/fps s; frame 0 is q0, the last the final state."""
    from stridyn.wright import LegParameters
    from stridyn.wright.simulation import simulate

    params = LegParameters.example()
    q0 = np.array([0.3, 0.8, -1.2, 0.4])
    result = simulate(params, q0, np.zeros(4), (0.0, 0.2), t_eval=np.linspace(0, 0.2, 21), rtol=1e-6, atol=1e-8)
    scene = Scene()
    n = scenes.animate_wright_simulation(scene, result, fps=50)
    assert n == 11  # 0, 0.02, ..., 0.2 s
    view = scene.robots["wright"]
    clip = next(c for p, c in scene._animation.clips.items() if p.lower().endswith("visuals/foot_0"))
    model, data = view.model, view.model.createData()
    gmodel = view.viz.visual_model
    gdata = gmodel.createData()
    for frame, q_leg in ((0, q0), (n - 1, result.q[-1])):
        pin.forwardKinematics(model, data, scenes.wright_q(model, q_leg))
        pin.updateGeometryPlacements(model, data, gmodel, gdata)
        np.testing.assert_allclose(clip.tracks["position"].values[frame],
                                   gdata.oMg[gmodel.getGeometryId("foot_0")].translation, atol=1e-12)
    assert np.linalg.norm(result.q[-1] - q0) > 1e-3  # it did move: the test would see a frozen replay


def test_strider_sway_keeps_the_feet_on_the_footholds_and_the_com_marker_on_the_com():
    from stridyn.strider import Strider
    from stridyn.strider.model.paper_data import PAPER_FEET

    robot = Strider()
    scene = Scene()
    n = scenes.animate_strider_sway(scene, robot, n=8)
    assert n == 8
    poses, angles = scenes.strider_sway_path(robot, n=8)
    model, data = robot.model, robot.model.createData()
    clips = {str(p.lower()): c for p, c in scene._animation.clips.items()}
    com_track = next(c for p, c in clips.items() if p.endswith("strider/com")).tracks["position"]
    centres = np.array([p.translation for p in poses])
    assert np.ptp(centres[:, 0]) > 0.2  # the body really moves (2 x 0.15 m circle)
    for i, (pose, a) in enumerate(zip(poses, angles)):
        q = robot.q_from(pose, a)
        pin.framesForwardKinematics(model, data, q)
        feet = np.array([data.oMf[model.getFrameId(f"leg{k}_foot")].translation for k in (1, 2, 3)])
        np.testing.assert_allclose(feet, PAPER_FEET, atol=1e-9)
        np.testing.assert_allclose(com_track.values[i], pin.centerOfMass(model, data, q), atol=1e-12)
