"""``stridyn view ROBOT [--solutions CASE] [--html FILE] [--no-browser] [--host H] [--port P]``.

Serves a meshcat scene of a robot (bundled, example-robot-data or a URDF/Xacro file) on 127.0.0.1
(unless ``--host`` says otherwise, with a warning), prints a URL a browser can open and keeps serving until interrupted (Ctrl-C or
SIGTERM); or, with ``--html``, writes meshcat's self-contained static page and exits. The STriDER
solutions are numbered as everywhere else: the paper's Table 6 rows for its 2-2-2 example
(:func:`stridyn.strider.paper.table6.paper_order`).
"""

from __future__ import annotations

import signal
import sys
import threading

from stridyn.cli._common import add_robot_argument, output_file, output_name
from stridyn.errors import InputError, SensingError
from stridyn.viz.server import ServerError

#: ``--solutions`` case -> the joints left unsensed, as (leg, joint). 2-2-2 is the paper's Table 6.
CASE_UNSENSED = {
    "3-3-3": (),
    "3-3-2": ((3, 4),),
    "3-3-1": ((3, 3), (3, 4)),
    "3-2-2": ((2, 4), (3, 4)),
    "3-2-1": ((2, 4), (3, 3), (3, 4)),
    "2-2-2": ((1, 2), (2, 3), (3, 4)),
}


def register(sub) -> None:
    p = sub.add_parser("view", help="show a robot in the browser (meshcat)",
                       description="Show a robot in a meshcat scene, camera fitted, on a grid: served on "
                                   "127.0.0.1 until Ctrl-C / SIGTERM, or written as a self-contained HTML file "
                                   "(--html). wright and strider get their papers' scenes; any other robot is "
                                   "shown at its neutral configuration.")
    add_robot_argument(p, what="robot to show")
    p.add_argument("--solutions", metavar="CASE", default=None,
                   help="strider: show every forward displacement solution of a sensing case at the paper's "
                        "pose (" + ", ".join(CASE_UNSENSED) + "; or the unsensed joints as LEG.JOINT,... "
                        "e.g. 1.2,2.3,3.4), green stable, red unstable, numbered as the paper's Table 6 rows "
                        "for 2-2-2 (default: none, the robot at the paper's pose)")
    p.add_argument("--layout", choices=("side_by_side", "stepped"), default=None,
                   help="with --solutions: side by side or stepped through one at a time "
                        "(default: side_by_side)")
    p.add_argument("--frames", action="store_true", help="show the joint frames (default: off)")
    p.add_argument("--no-animation", action="store_true",
                   help="no animation (wright: IK stepping path; strider: the body shifting its weight) "
                        "(default: animated)")
    p.add_argument("--simulate", type=float, metavar="SECONDS", default=None,
                   help="wright: animate a simulation of SECONDS instead (eq 18, the leg swinging from a bent "
                        "pose under gravity and its foot spring, zero motor torque, body at rest) (default: none)")
    p.add_argument("--html", metavar="FILE", default=None,
                   help="write a self-contained HTML file (its folder created if missing; a path ending in / is a "
                        "folder to write ROBOT.html into) and exit "
                        "(default: serve the scene instead)")
    p.add_argument("--no-browser", action="store_true",
                   help="do not open a browser window (default: open one when there is a display)")
    p.add_argument("--host", default="127.0.0.1",
                   help="address of this machine the server listens on; 0.0.0.0 shares it on the network, "
                        "where whoever reaches the port sees the scene and can send it commands (a warning "
                        "says so); requests must name this machine in Host/Origin (default: %(default)s, this "
                        "machine only)")
    p.add_argument("--port", type=int, default=None,
                   help="server port, 0 for one the system picks (default: the first free one from 7000)")
    p.set_defaults(func=run, keeps_working=lambda args: True)


def parse_case(text: str) -> tuple[tuple[int, int], ...]:
    """The unsensed joints of a ``--solutions`` value (a case name or ``LEG.JOINT,...``).

    Raises:
        SensingError: unknown case or malformed joint list.
    """
    if text in CASE_UNSENSED:
        return CASE_UNSENSED[text]
    pairs = []
    for item in text.split(","):
        leg, dot, joint = item.strip().partition(".")
        if not dot or not leg.isdigit() or not joint.isdigit():
            raise SensingError(f"--solutions must be one of {', '.join(CASE_UNSENSED)} or unsensed joints "
                               f"LEG.JOINT,... (e.g. 1.2,2.3,3.4); got {text!r}", text)
        pairs.append((int(leg), int(joint)))
    return tuple(pairs)


def build_scene(args, scene) -> str:
    """Fill ``scene`` as the arguments ask (title included); return a one-line description."""
    what = _fill_scene(args, scene)
    scene.set_title(what, f"stridyn view {args.robot}" + (f" --solutions {args.solutions}" if args.solutions else ""))
    return what


def _fill_scene(args, scene) -> str:
    from stridyn.viz import scenes

    if args.robot not in ("wright", "strider"):
        from stridyn.descriptions import load

        for option in ("solutions", "layout", "simulate"):
            if getattr(args, option) is not None:
                raise InputError(f"--{option} applies to wright or strider only, got it for {args.robot!r}",
                                 getattr(args, option))
        robot = load(args.robot)
        view = scenes.show_robot(scene, robot, frames=args.frames)
        return f"{robot.name}: {view.model.njoints - 1} joints (nq={view.model.nq}), neutral configuration"
    if args.robot == "wright":
        if args.solutions or args.layout:
            raise SensingError(f"--solutions / --layout apply to strider only, got them for {args.robot!r}",
                               args.solutions or args.layout)
        scenes.show_wright(scene, frames=args.frames)
        if args.simulate is not None:
            return _simulate_wright(scene, args.simulate)
        if not args.no_animation:
            n = len(scenes.animate_wright_ik(scene))
            return f"Wright leg following an IK stepping path ({n} frames)"
        return "Wright leg"
    from stridyn.strider import Strider, forward_displacement, inverse_displacement, sensed_from_angles
    from stridyn.strider.model.paper_data import PAPER_FEET, PAPER_POSE
    from stridyn.strider.paper.table6 import paper_order

    if args.simulate is not None:
        raise InputError(f"--simulate applies to wright only, got it for {args.robot!r}", args.simulate)
    if args.layout and not args.solutions:
        raise InputError(f"--layout {args.layout} needs --solutions CASE", args.layout)
    robot = Strider()
    if not args.solutions:
        scenes.show_strider(scene, robot, PAPER_POSE, None, PAPER_FEET, frames=args.frames)
        if not args.no_animation:
            n = scenes.animate_strider_sway(scene, robot)
            return (f"STriDER at the paper's pose (Table 3) on the footholds of Table 4, shifting its weight "
                    f"({n} frames, inverse displacement per frame)")
        return "STriDER at the paper's pose (Table 3) on the footholds of Table 4"
    unsensed = parse_case(args.solutions)
    layout = args.layout or "side_by_side"
    angles = inverse_displacement(robot, PAPER_POSE, PAPER_FEET, elbow="down")
    result = forward_displacement(robot, sensed_from_angles(angles, unsensed), PAPER_FEET)
    if not result.solutions:
        raise SensingError(f"sensing case {result.case} has no real solution at the paper's pose", args.solutions)
    solutions, rows = paper_order(result, robot)
    paper = any(r is not None for r in rows)
    labels = [scenes.solution_title(k, row, sol, paper=paper, reason=False)
              for k, (sol, row) in enumerate(zip(solutions, rows), start=1)]
    scenes.show_solutions(scene, robot, solutions, PAPER_FEET, layout=layout, labels=labels)
    stable = sum(s.stable for s in result.solutions)
    total = f" of {result.n_total}" if result.n_total is not None else ""
    n = len(result.solutions)
    numbering = ", numbered as the rows of the paper's Table 6" if paper else ""
    return (f"STriDER {result.case} forward displacement: {n} real solution{'s' if n != 1 else ''}{total}, "
            f"{stable} stable{numbering}")


#: Initial joint angles [rad] of ``--simulate``: a bent leg that swings when released.
SIMULATE_Q0 = (0.3, 0.8, -1.2, 0.4)


def _simulate_wright(scene, seconds: float) -> str:
    import numpy as np

    from stridyn._validation import as_positive
    from stridyn.viz import scenes
    from stridyn.wright import LegParameters
    from stridyn.wright.simulation import simulate

    seconds = as_positive(seconds, "--simulate")
    params = LegParameters.example()
    t_eval = np.linspace(0.0, seconds, max(2, int(seconds * 100) + 1))
    # tolerances for the eye, not for the energy budget: a 3 s swing takes a few seconds to integrate
    result = simulate(params, SIMULATE_Q0, np.zeros(4), (0.0, seconds), t_eval=t_eval, rtol=1e-6, atol=1e-8)
    n = scenes.animate_wright_simulation(scene, result, repetitions=1000)
    return f"Wright leg released from q = {SIMULATE_Q0} rad, simulated for {seconds:g} s ({n} frames)"


def _open_browser(url: str) -> None:
    """Open ``url`` in a browser window, unless there is no display to show it on (then Python's
    webbrowser would start a text-mode browser in this terminal, or fail noisily)."""
    import os
    import webbrowser

    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        print("(no display: open the URL in a browser yourself)", flush=True)
        return
    webbrowser.open(url, new=2)


def run(args) -> int:
    import warnings

    from stridyn.viz.meshcat_viewer import Scene
    from stridyn.viz.server import NetworkExposureWarning, check_host_is_local

    if args.html:
        path = output_file(args.html, "--html", default_name=output_name(args.robot, ".html"))
        scene = Scene()
        what = build_scene(args, scene)
        path = scene.save_html(path)
        print(f"wrote {path}: {what}")
        return 0
    check_host_is_local(args.host)  # before any scene work: a wrong address is the user's first error
    stop = threading.Event()
    previous = {sig: signal.signal(sig, lambda *_: stop.set()) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:  # handlers first: a SIGTERM right after the URL is printed must still stop cleanly
        with warnings.catch_warnings(record=True) as said:
            warnings.simplefilter("always", NetworkExposureWarning)
            scene = Scene(serve=True, host=args.host, port=args.port)
        for w in said:  # ours: one plain line, not Python's file:line warning format; others as they were
            if issubclass(w.category, NetworkExposureWarning):
                print(f"warning: {w.message}", file=sys.stderr, flush=True)
            else:
                warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
        with scene:
            what = build_scene(args, scene)
            print(f"{what}\nserving at {scene.url}  (Ctrl-C or SIGTERM to stop)", flush=True)
            if not args.no_browser:
                _open_browser(scene.url)
            while not stop.wait(0.5):  # signals only; stdin is never read
                if not scene.server.running():
                    raise ServerError(f"the meshcat server at {scene.url} stopped unexpectedly", scene.url)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    print("stopped", file=sys.stderr)
    return 0
