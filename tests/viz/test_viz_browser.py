"""stridyn's meshcat scenes in a real headless chromium: served live and exported as static HTML.

Each test waits until the geometry has arrived (JS condition on the three.js scene), then asserts on
what a person would see: the expected objects are in the scene tree, at the positions Pinocchio
computes, and the robot's pixels differ from the same view without it. Screenshots are kept under the
test's tmp_path (their paths are printed).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from stridyn.viz import Scene
from stridyn.viz import scenes

pytestmark = pytest.mark.browser

# three.js works in float32: positions agree with Pinocchio to ~1e-6 m.
POS_TOL = 2e-5


def _visual_positions(view) -> dict[str, np.ndarray]:
    """Pinocchio's placement of each visual geometry of a RobotView at its displayed configuration."""
    model, vmodel = view.model, view.viz.visual_model
    data, gdata = model.createData(), vmodel.createData()
    pin.forwardKinematics(model, data, view.q)
    pin.updateGeometryPlacements(model, data, vmodel, gdata)
    return {f"/meshcat/{view.name}/visuals/{g.name}": gdata.oMg[i].translation.copy()
            for i, g in enumerate(vmodel.geometryObjects)}


def _by_path(objects: list[dict]) -> dict[str, dict]:
    return {o["path"]: o for o in objects}


def _assert_placed(objects: dict[str, dict], expected: dict[str, np.ndarray]) -> None:
    missing = sorted(set(expected) - set(objects))
    assert not missing, f"not in the browser's scene: {missing}"
    for path, pos in expected.items():
        assert objects[path]["visible"], path
        np.testing.assert_allclose(objects[path]["position"], pos, atol=POS_TOL, err_msg=path)


def test_served_wright_scene(meshcat_page, tmp_path):
    """Live page from the 127.0.0.1 server: robot where Pinocchio puts it, visible against the ground."""
    with Scene(serve=True) as scene:
        view = scenes.show_wright(scene, frames=True)
        expected = _visual_positions(view)
        objects = _by_path(meshcat_page.open(scene.url, min_objects=len(expected) + 6))
        _assert_placed(objects, expected)
        frames = {"/meshcat/wright/frames/q1", "/meshcat/wright/frames/foot_point", "/meshcat/wright_ground"}
        assert frames <= set(objects)
        with_robot = meshcat_page.screenshot(tmp_path / "wright_served.png")

        scene.set_visible("wright", False)  # goes through the websocket like any live update
        meshcat_page.wait_for("""() => !viewer.scene.getObjectByName("meshcat").getObjectByName("wright").visible""")
        without = meshcat_page.screenshot(tmp_path / "wright_served_hidden.png")
    changed = meshcat_page.changed(with_robot, without)
    assert changed.mean() > 0.005, f"robot covers only {changed.mean():.2%} of the view"
    rows, cols = np.nonzero(changed)
    assert 0.2 < cols.mean() / changed.shape[1] < 0.8  # the camera is aimed at the robot: near the centre
    assert not meshcat_page.errors, meshcat_page.errors


def test_static_html_animation(meshcat_page, tmp_path):
    """The exported page opens from file:// (no server) and its animation replays the IK path."""
    scene = Scene()
    q_leg = scenes.animate_wright_ik(scene, n=20, fps=10)
    view = scene.robots["wright"]
    html = scene.save_html(tmp_path / "wright.html")
    objects = _by_path(meshcat_page.open(html.as_uri(), min_objects=len(view.viz.visual_model.geometryObjects) + 2,
                                         pause=True))
    assert "/meshcat/wright_foot_path" in objects and objects["/meshcat/wright_foot_path"]["kind"] == "line"
    qs = scenes.wright_q(view.model, q_leg)
    for frame in (0, 7, 13):
        meshcat_page.page.evaluate("(t) => viewer.animator.seek(t)", frame / 10)
        view.display(qs[frame])
        _assert_placed(_by_path(meshcat_page.objects()), _visual_positions(view))
    shot = meshcat_page.screenshot(tmp_path / "wright_static.png")
    empty = Scene().save_html(tmp_path / "empty.html")
    meshcat_page.open(empty.as_uri(), min_objects=0)
    blank = meshcat_page.screenshot(tmp_path / "empty.png")
    assert meshcat_page.changed(shot, blank).mean() > 0.005
    assert not meshcat_page.errors, meshcat_page.errors


@pytest.fixture(scope="module")
def strider():
    from stridyn.strider import Strider

    return Strider()


@pytest.fixture(scope="module")
def table6_solutions(strider):
    """The paper's 2-2-2 example (Table 6): sensed angles from the exact inverse displacement."""
    from stridyn.strider import forward_displacement, inverse_displacement, sensed_from_angles
    from stridyn.strider.model.paper_data import PAPER_FEET, PAPER_POSE, TABLE6_UNSENSED

    angles = inverse_displacement(strider, PAPER_POSE, PAPER_FEET)
    return forward_displacement(strider, sensed_from_angles(angles, TABLE6_UNSENSED), PAPER_FEET).solutions


def test_served_strider_on_its_footholds(meshcat_page, tmp_path, strider):
    """STriDER at the paper's pose: feet on the footholds, support triangle and ground in the view."""
    from stridyn.strider.model.paper_data import PAPER_FEET

    with Scene(serve=True) as scene:
        view = scenes.show_strider(scene, strider)
        expected = _visual_positions(view)
        objects = _by_path(meshcat_page.open(scene.url, min_objects=len(expected) + 8))
        _assert_placed(objects, expected)
        for i, foot in enumerate(PAPER_FEET):
            np.testing.assert_allclose(objects[f"/meshcat/strider/footholds/{i}"]["position"], foot, atol=POS_TOL)
            np.testing.assert_allclose(objects[f"/meshcat/strider/robot/visuals/leg{i + 1}_foot_0"]["position"],
                                       foot, atol=1e-4)  # the robot's foot sphere sits on its foothold
        for part in ("support_triangle/fill", "support_triangle/outline", "ground", "com/0", "com_projection"):
            assert f"/meshcat/strider/{part}" in objects, part
        with_robot = meshcat_page.screenshot(tmp_path / "strider_served.png")
        scene.set_visible("strider/robot", False)
        meshcat_page.wait_for("""() => !viewer.scene.getObjectByName("meshcat").getObjectByName("strider")
                                     .getObjectByName("robot").visible""")
        without = meshcat_page.screenshot(tmp_path / "strider_served_no_robot.png")
    assert meshcat_page.changed(with_robot, without).mean() > 0.003
    assert not meshcat_page.errors, meshcat_page.errors


_MATERIAL_JS = """
(path) => { const parts = path.split("/").filter(p => p);
            let o = viewer.scene;  // child by child: getObjectByName would search the whole subtree
            for (const p of parts) { o = o.children.find(c => c.name === p); if (!o) return null; }
            const colors = []; o.traverse(c => { if (c.isMesh) colors.push(c.material.color.getHex()); });
            return colors; }
"""


def test_static_table6_side_by_side_coloured_by_stability(meshcat_page, tmp_path, strider, table6_solutions):
    from stridyn.viz.meshcat_viewer import COLORS

    def rgb(hex_color: int) -> np.ndarray:
        return np.array([(hex_color >> 16) & 255, (hex_color >> 8) & 255, hex_color & 255])

    scene = Scene()
    paths = scenes.show_solutions(scene, strider, table6_solutions)
    html = scene.save_html(tmp_path / "table6.html")
    n_geoms = len(strider.description.visual_model.geometryObjects)
    objects = _by_path(meshcat_page.open(html.as_uri(), min_objects=len(paths) * (n_geoms + 6)))
    for path, sol in zip(paths, table6_solutions):
        colors = meshcat_page.page.evaluate(_MATERIAL_JS, f"/meshcat/{path}/robot/visuals")
        want = 255 * np.array(COLORS["stable" if sol.stable else "unstable"][:3])
        assert colors and all(np.abs(rgb(c) - want).max() <= 1 for c in colors), (path, colors)
        assert objects[f"/meshcat/{path}/robot/visuals/body_0"]["visible"]
        assert objects[f"/meshcat/{path}/label"]["kind"] == "mesh"  # "k: stable" / "k: unstable" card
    shot = meshcat_page.screenshot(tmp_path / "table6_side_by_side.png")
    red = (shot[..., 0] > 150) & (shot[..., 1] < 90) & (shot[..., 2] < 90)
    green = (shot[..., 1] > 120) & (shot[..., 0] < 100) & (shot[..., 2] < 110)
    assert red.sum() > 50 and green.sum() > 50  # both kinds are visible to a person
    assert not meshcat_page.errors, meshcat_page.errors


def test_static_table6_stepped_shows_one_at_a_time(meshcat_page, tmp_path, strider, table6_solutions):
    scene = Scene()
    paths = scenes.show_solutions(scene, strider, table6_solutions, layout="stepped", seconds_per_solution=1.0)
    html = scene.save_html(tmp_path / "table6_stepped.html")
    meshcat_page.open(html.as_uri(), min_objects=20, pause=True)
    for k in range(len(paths)):
        meshcat_page.page.evaluate("(t) => viewer.animator.seek(t)", k + 0.5)
        visible = {p for p in paths
                   if any(o["visible"] for o in meshcat_page.objects() if o["path"].startswith(f"/meshcat/{p}/robot/"))}
        assert visible == {paths[k]}, (k, visible)
    meshcat_page.screenshot(tmp_path / "table6_stepped.png")
    assert not meshcat_page.errors, meshcat_page.errors


def test_cli_view_solutions_in_the_browser(meshcat_page, tmp_path):
    """The user's path: ``stridyn view strider --solutions 2-2-2`` serves, the page shows every solution
    with its label, and SIGTERM ends it cleanly."""
    import subprocess
    import sys

    proc = subprocess.Popen([sys.executable, "-m", "stridyn", "view", "strider", "--solutions", "2-2-2",
                             "--no-browser"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            stdin=subprocess.DEVNULL, text=True)
    try:
        head = [proc.stdout.readline(), proc.stdout.readline()]
        url = next(line.split()[2] for line in head if line.startswith("serving at"))
        n = int(head[0].split(": ")[1].split()[0])  # "... forward displacement: 6 real solutions of 16, ..."
        objects = _by_path(meshcat_page.open(url, min_objects=n * 20))
        for k in range(1, n + 1):
            for part in ("robot/visuals/body_0", "label", "support_triangle/fill", "footholds/2"):
                assert f"/meshcat/solutions/{k}/{part}" in objects, (k, part)
        assert f"/meshcat/solutions/{n + 1}/label" not in objects
        meshcat_page.screenshot(tmp_path / "cli_view_222.png")
        proc.terminate()
        assert proc.wait(timeout=20) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert not meshcat_page.errors, meshcat_page.errors


def _hide(meshcat_page, path: list[str]) -> None:
    meshcat_page.page.evaluate("(p) => viewer.set_property(p, 'visible', false)", path)


def test_any_robot_fills_the_page(meshcat_page, tmp_path):
    """solo12 (a 0.45 m quadruped) with the camera fitted covers a good part of the 800x600 page, and
    the page carries its title (it used to be a speck at the origin)."""
    import stridyn

    scene = Scene()
    scenes.show_robot(scene, stridyn.load("solo12"))
    scene.set_title("solo12", "neutral configuration")
    html = scene.save_html(tmp_path / "solo12.html")
    meshcat_page.open(html.as_uri(), min_objects=17)
    with_robot = meshcat_page.screenshot(tmp_path / "solo12.png")
    _hide(meshcat_page, ["meshcat", "robot"])
    without = meshcat_page.screenshot(tmp_path / "solo12_hidden.png")
    mask = meshcat_page.changed(with_robot, without)
    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    height, width = (rows[-1] - rows[0]) / mask.shape[0], (cols[-1] - cols[0]) / mask.shape[1]
    assert height > 0.5 and width > 0.35, f"the robot spans only {width:.0%} x {height:.0%} of the page"
    centre = np.array([(rows[0] + rows[-1]) / 2 / mask.shape[0], (cols[0] + cols[-1]) / 2 / mask.shape[1]])
    assert np.all(np.abs(centre - 0.5) < 0.2), f"the robot is off-centre at {centre}"
    assert meshcat_page.page.inner_text("#stridyn-title").startswith("solo12")
    assert not meshcat_page.errors, meshcat_page.errors


def test_a_solution_below_the_ground_shows_through_it(meshcat_page, tmp_path, strider, table6_solutions):
    """Table 6 solutions with the body below the ground are seen through the see-through tiles:
    hiding such a robot changes the pixels (an opaque tile would hide it, and nothing would change)."""
    from stridyn.strider.paper.table6 import paper_order

    solutions, rows = paper_order(table6_solutions, strider)
    scene = Scene()
    paths = scenes.show_solutions(scene, strider, solutions)
    below = [p for p, s in zip(paths, solutions) if s.pose.translation[2] < 0]
    assert below  # rows 3 and 6 of the paper: the body under the footholds
    html = scene.save_html(tmp_path / "below.html")
    n_geoms = len(strider.description.visual_model.geometryObjects)
    meshcat_page.open(html.as_uri(), min_objects=len(paths) * (n_geoms + 6))
    shot = meshcat_page.screenshot(tmp_path / "below.png")
    for path in below:
        _hide(meshcat_page, ["meshcat", *path.split("/"), "robot"])
    hidden = meshcat_page.screenshot(tmp_path / "below_hidden.png")
    assert meshcat_page.changed(shot, hidden).sum() > 200
    assert not meshcat_page.errors, meshcat_page.errors
