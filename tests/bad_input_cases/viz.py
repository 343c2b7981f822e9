"""Bad inputs of stridyn.viz, ``stridyn view`` and ``stridyn reproduce``."""

import numpy as np

from bad_input_cases import UNDER_A_FILE, Case, CliCase
from stridyn.errors import InputError, SensingError, UnknownOptionError
from stridyn.viz import MeshcatServer, Scene, scenes


def _wright_scene():
    scene = Scene()
    return scene, scene.add_robot(scenes.wright_description(), "w")


def _with_point():
    scene = Scene()
    scene.add_points("p", [[0.0, 0.0, 0.0]])
    return scene


def _bad_quaternion():
    scene, view = _wright_scene()
    q = view.q.copy()
    q[3:7] = [0.0, 0.0, 0.0, 3.0]
    view.display(q)


CASES = [
    Case("viz.display.wrong-shape", lambda: _wright_scene()[1].display(np.zeros(3)), InputError, "(11,)"),
    Case("viz.display.nan", lambda: _wright_scene()[1].display(np.full(11, np.nan)), InputError, "nan"),
    Case("viz.display.quaternion", _bad_quaternion, InputError, "3.0"),
    Case("viz.frames.unknown", lambda: _wright_scene()[1].show_frames(True, frames=["nosuchframe"]), InputError,
         "nosuchframe"),
    Case("viz.add_robot.duplicate", lambda: _wright_scene()[0].add_robot(scenes.wright_description(), "w"),
         InputError, "'w'"),
    Case("viz.animate.unknown-robot", lambda: _wright_scene()[0].animate({"ghost": np.zeros((2, 11))}), InputError,
         "ghost"),
    Case("viz.points.shape", lambda: Scene().add_points("p", [[0.0, 1.0]]), InputError, "points"),
    Case("viz.color.unknown", lambda: Scene().add_points("p", [[0, 0, 0]], color="mauve"), InputError, "mauve"),
    Case("viz.camera.degenerate", lambda: Scene().set_camera([1, 2, 3], target=[1, 2, 3]), InputError, "[1.0, 2.0, 3.0]"),
    Case("viz.html.under-a-file", lambda: Scene().save_html(f"{UNDER_A_FILE}/scene.html"), InputError,
         "is a file, not a folder"),
    Case("viz.camera.fit-empty", lambda: Scene().fit_camera(), InputError, "no robot or marker"),
    Case("viz.camera.fit-zero-direction", lambda: _with_point().fit_camera([0, 0, 0]), InputError, "[0.0, 0.0, 0.0]"),
    Case("viz.camera.fit-margin", lambda: _with_point().fit_camera(margin=-1), InputError, "-1"),
    Case("viz.grid.too-dense", lambda: Scene().add_grid(100.0, 0.01), InputError, "0.01"),
    Case("viz.grid.spacing", lambda: Scene().add_grid(1.0, 0.0), InputError, "0.0"),
    Case("viz.title.empty", lambda: Scene().set_title("  "), InputError, "'  '"),
    Case("viz.server.host-not-here", lambda: MeshcatServer(host="10.9.9.9"), InputError,
         "10.9.9.9 is not an address of this machine"),
    Case("viz.show-robot.bad-q", lambda: scenes.show_robot(Scene(), __import__("stridyn").load("solo12"),
                                                           q=[0.0] * 5), InputError, "(5,)"),
    Case("viz.server.port", lambda: MeshcatServer(port=70000), InputError, "70000"),
    Case("viz.server.host", lambda: MeshcatServer(host="bad host"), InputError, "bad host"),
    Case("viz.solutions.layout", lambda: scenes.show_solutions(Scene(), None, [object()], layout="spiral"),
         UnknownOptionError, "spiral"),
    Case("viz.solutions.labels", lambda: scenes.show_solutions(Scene(), None, [object()], labels=["a", "b"]),
         InputError, "got 2"),
    Case("viz.label.height", lambda: Scene().add_label("l", "x", [0, 0, 0], height=-1), InputError, "-1"),
    Case("viz.roots.shape", lambda: __import__("stridyn.viz.figures", fromlist=["x"]).degree16_roots_figure(
        np.zeros((4, 2)), "/tmp/never.png"), InputError, "(4, 2)"),
    Case("viz.ik_path.samples", lambda: scenes.wright_ik_path(n=1), InputError, "1"),
    Case("viz.view.case", lambda: __import__("stridyn.cli.view", fromlist=["parse_case"]).parse_case("9-9-9"),
         SensingError, "9-9-9"),
]

CLI_CASES = [
    CliCase("cli.view.unknown-robot", ("view", "nosuchrobot"), "nosuchrobot"),
    CliCase("cli.view.unknown-case", ("view", "strider", "--solutions", "9-9-9", "--html", "/tmp/never.html"),
            "9-9-9"),
    CliCase("cli.view.leg-unsensed", ("view", "strider", "--solutions", "1.2,1.3,1.4", "--html", "/tmp/never.html"),
            "leg 1"),
    CliCase("cli.view.solutions-wright", ("view", "wright", "--solutions", "2-2-2", "--html", "/tmp/never.html"),
            "strider only"),
    CliCase("cli.view.layout-alone", ("view", "strider", "--layout", "stepped", "--html", "/tmp/never.html"),
            "needs --solutions"),
    CliCase("cli.view.simulate-strider", ("view", "strider", "--simulate", "1", "--html", "/tmp/never.html"),
            "wright only"),
    CliCase("cli.view.simulate-negative", ("view", "wright", "--simulate", "-1", "--html", "/tmp/never.html"), "-1"),
    CliCase("cli.view.html-under-a-file", ("view", "wright", "--html", f"{UNDER_A_FILE}/w.html"),
            f"{UNDER_A_FILE}/w.html"),
    CliCase("cli.view.host-not-here", ("view", "wright", "--no-browser", "--host", "10.9.9.9"),
            "10.9.9.9 is not an address of this machine"),
    CliCase("cli.view.bad-port", ("view", "wright", "--no-browser", "--port", "99999"), "99999"),
    CliCase("cli.reproduce.json-under-a-file", ("reproduce", "--quick", "--json", f"{UNDER_A_FILE}/r.json"),
            f"{UNDER_A_FILE}/r.json"),
    CliCase("cli.reproduce.figures-under-a-file", ("reproduce", "--quick", "--figures", f"{UNDER_A_FILE}/fig"),
            "is a file, not a folder"),
]
CASES = CASES + CLI_CASES
