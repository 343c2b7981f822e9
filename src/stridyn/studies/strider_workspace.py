"""The STriDER workspace study: one 2-D slice of poses mapped, its singular loci read and drawn.

``stridyn study strider-workspace`` maps a slice (two of x, y, z, roll, pitch, yaw varied, the others
fixed, default Table 3's pose) on the paper's footholds (Table 4) with :func:`~stridyn.strider.
workspace.pose_map` (optionally on a Dask cluster), finds the singular curves (σ_min = 0) and the
curves where the number of assembly modes changes, steps across both to count the modes on each side,
checks the most singular poses for a continuum of solutions (the paper's infinite-solution case), and
writes the map (``.npz``), a figure, meshcat point clouds and a JSON report. It adds no physics.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from stridyn.errors import InputError

#: Default slice: body centre over the footholds, Table 3's height and orientation.
DEFAULT_SLICE = {"x": (-0.4, 0.4, 41), "y": (-0.4, 0.4, 41)}
#: Output files inside the output folder.
FILES = {"map": "strider_workspace_map.npz", "figure": "strider_workspace_slice.png",
         "cloud": "strider_workspace_points.html", "report": "strider_workspace.json"}
#: Most singular poses checked for a continuum of solutions.
SELF_MOTION_CHECKS = 3


#: Axes that are angles: their values on the command line are radians, or degrees with ``deg``.
ANGLE_AXES = ("roll", "pitch", "yaw")


def _axis_value(name: str, text: str, what: str) -> float:
    """A value of axis ``name`` from the command line: [m] for x, y, z; an angle for roll, pitch, yaw
    (radians, or degrees with a ``deg`` suffix: ``10deg``)."""
    from stridyn.cli._common import parse_angle

    if name in ANGLE_AXES:
        return parse_angle(text, what)
    try:
        return float(text.removesuffix("m"))
    except ValueError:
        raise InputError(f"{what} must be a number [m], got {text!r}", text) from None


def parse_fixed(items) -> dict[str, float]:
    """``["z=1.5", "roll=10deg"]`` -> ``{"z": 1.5, "roll": 0.1745...}`` ([m], [rad]).

    Raises:
        InputError: not of the form AXIS=VALUE with a known axis and a number (an angle may say ``deg``).
    """
    from stridyn.strider.workspace import AXES

    fixed = {}
    for item in items or []:
        name, sep, value = str(item).partition("=")
        if not sep or name not in AXES:
            raise InputError(f"--fix expects AXIS=VALUE with AXIS one of {', '.join(AXES)}, got {item!r}", item)
        fixed[name] = _axis_value(name, value, f"--fix {name}")
    return fixed


def parse_slice(items) -> dict[str, tuple[float, float, int]]:
    """``["x=-0.4:0.4:41", "roll=-10deg:10deg:21"]`` -> ``{"x": (-0.4, 0.4, 41), ...}`` (start, stop
    [m or rad], count); an angle axis takes radians, or degrees with ``deg``.

    Raises:
        InputError: not two items of the form AXIS=START:STOP:N with a known axis and N >= 2.
    """
    from stridyn.strider.workspace.maps import AXES

    out = {}
    for item in items:
        name, sep, spec = str(item).partition("=")
        parts = spec.split(":")
        if not sep or name not in AXES or len(parts) != 3:
            raise InputError(f"--slice expects AXIS=START:STOP:N with AXIS one of {', '.join(AXES)}, got {item!r}",
                             item)
        try:
            n = int(parts[2])
            a, b = (_axis_value(name, v, f"--slice {item!r}") for v in parts[:2])
        except (ValueError, InputError):
            raise InputError(f"--slice {item!r}: START and STOP must be numbers and N an integer", item) from None
        if n < 2 or not np.isfinite([a, b]).all() or a == b:
            raise InputError(f"--slice {item!r}: need N >= 2 and START != STOP", item)
        out[name] = (a, b, n)
    if len(out) != 2:
        raise InputError(f"a slice varies exactly two axes, got {list(out) or 'none'}", list(out))
    return out


def study(robot, feet, slice_axes: dict, *, fixed: dict | None = None, unsensed=None, elbow: str = "down",
          scheduler=None, out_dir: str | Path | None = None, figures_dir: str | Path | None = None,
          progress: bool = False) -> dict:
    """Map one slice and read its singular loci.

    Args:
        robot: the :class:`~stridyn.strider.model.robot.Strider`.
        feet: (3, 3) footholds in the ground frame [m].
        slice_axes: two axes ``name -> (start, stop, count)`` ([m] or [rad]).
        fixed: values of other axes (default Table 3's pose).
        unsensed: unsensed ``(leg, joint)`` pairs (default the paper's Θ21, Θ32, Θ43).
        elbow: ``"down"`` or ``"up"``.
        scheduler: as :func:`~stridyn.strider.workspace.maps.pose_map`.
        out_dir: folder for the map, point clouds and report (nothing written if None).
        progress: show the sweep's progress bar while mapping (with a scheduler).
        figures_dir: folder for the figure (default ``out_dir``).

    Returns:
        The JSON-ready report: map summary, curves, crossings, continuum check, timings, files.
    """
    import time

    from stridyn.strider.workspace import maps as ws
    from stridyn.strider.workspace.singularity import self_motion
    from stridyn.strider.model.pose import BodyPose

    unsensed = ws.PAPER_UNSENSED if unsensed is None else unsensed
    axes = {**(fixed or {}), **{k: np.linspace(a, b, int(n)) for k, (a, b, n) in slice_axes.items()}}
    t0 = time.perf_counter()
    m = ws.pose_map(robot, feet, ws.grid(**axes), unsensed=unsensed, elbow=elbow, scheduler=scheduler,
                    progress=progress)
    t_map = time.perf_counter() - t0
    square = len(m.unsensed) == 3
    singular = ws.singular_curves(m) if square else []
    modes = ws.mode_curves(m)
    cross = ws.crossings(robot, m, singular + modes, per_curve=3, offset=0.5)
    both = [c for c in cross if min(c.n_minus, c.n_plus) >= 0]
    # the most singular reachable poses: a continuum of solutions through them (infinitely many)?
    reach = np.flatnonzero(m.reachable)
    checks = []
    for i in reach[np.argsort(m.min_singular_value[reach])[:SELF_MOTION_CHECKS]]:
        pose = BodyPose(m.rotations[i], m.translations[i])
        sm = self_motion(robot, m.feet, pose, m.angles[i], m.unsensed)
        checks.append({"pose_index": int(i), "translation": m.translations[i].tolist(), "sigma": sm.sigma,
                       "continuum": sm.continuum, "kind": sm.kind, "residual": sm.residual.tolist()})
    continuum = [c for c in checks if c["continuum"]]
    infinite = np.flatnonzero(m.infinite)
    if infinite.size:
        verdict = (f"infinitely many solutions (a locus lying on another) at {infinite.size} poses of the slice, "
                   f"first at body centre {np.round(m.translations[infinite[0]], 4).tolist()} m")
    elif continuum:
        verdict = (f"infinitely many solutions (a locus lying on another): a {continuum[0]['kind']} self-motion at "
                   f"pose {continuum[0]['pose_index']}")
    else:
        verdict = (f"no pose of the slice has infinitely many solutions, and the {len(checks)} most singular are "
                   f"isolated double solutions (no continuum along the Jacobian's kernel)")
    report = {
        "slice": {k: list(v) for k, v in slice_axes.items()},
        "fixed": {k: float(v[0]) for k, v in m.axes.items() if len(v) == 1},
        "unsensed": [list(k) for k in m.unsensed], "elbow": elbow, "map": m.summary(), "map_seconds": t_map,
        "singular_curves": [c.points.tolist() for c in singular],
        "mode_curves": [c.points.tolist() for c in modes],
        "crossings": [{"kind": c.kind, "point": c.point.tolist(), "n_minus": c.n_minus, "n_plus": c.n_plus,
                       "change": c.change} for c in cross],
        "changes_even": all(c.change % 2 == 0 for c in both),
        "singular_changes": sorted({c.change for c in both if c.kind == "singular"}),
        "mode_changes": sorted({c.change for c in both if c.kind == "modes"}),
        "self_motion": checks, "infinite_poses": infinite.tolist(), "infinite_solutions": verdict, "files": {},
    }
    if out_dir is not None:
        from stridyn.viz.meshcat_viewer import Scene
        from stridyn.viz.workspace_view import add_point_cloud, slice_figure

        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        figs = Path(figures_dir) if figures_dir is not None else out
        files = report["files"]
        files["map"] = str(m.save(out / FILES["map"]))
        files["figure"] = str(slice_figure(m, figs / FILES["figure"], singular=singular, modes=modes))
        scene = Scene()
        pos = None
        names = [k for k, _ in m.slice_axes()]
        if not set(names) <= {"x", "y", "z"}:   # orientation slices: lay the slice out flat at z = 0
            grid_uv = np.array(np.meshgrid(*[vals for _, vals in m.slice_axes()], indexing="ij")).reshape(2, -1).T
            pos = np.column_stack([grid_uv, np.zeros(len(grid_uv))])
        # three clouds side by side (1.2 m apart in y): assembly modes, sigma_min, stability
        for fld, offset in (("n_real", 0.0), ("min_singular_value", 1.2), ("stable", 2.4)):
            shifted = (m.translations if pos is None else pos) + [0.0, offset, 0.0]
            add_point_cloud(scene, m, fld, positions=shifted)
        files["cloud"] = str(scene.save_html(out / FILES["cloud"]))
        files["report"] = str(out / FILES["report"])
        # the file leaves out the run time so that a re-run writes the same bytes
        kept = {k: v for k, v in report.items() if k != "map_seconds"}
        Path(files["report"]).write_text(json.dumps(_jsonable(kept), indent=1) + "\n", encoding="utf-8")
    return report


def _jsonable(value):
    from stridyn.reproduce import jsonable

    return jsonable(value)


def _changes(report: dict, kind: str) -> str:
    """How n_real changes across the crossings of one kind of curve: ``"by 2 at 5 crossings, by 0 at 1"``
    (the size of the change, both sides solved; its sign only says which way the step went)."""
    sizes = [abs(c["change"]) for c in report["crossings"] if c["kind"] == kind and min(c["n_minus"], c["n_plus"]) >= 0]
    if not sizes:
        return "no crossing stepped"
    counts = {k: sizes.count(k) for k in sorted(set(sizes), reverse=True)}
    return ", ".join(f"by {k} at {n} crossing{'s' if n != 1 else ''}" for k, n in counts.items())


def format_report(report: dict) -> str:
    """A few lines for the terminal."""
    s = report["map"]
    lines = [f"slice {report['slice']} at {report['fixed']}, unsensed {report['unsensed']}, elbow {report['elbow']}",
             f"  {s['poses']} poses, {s['reachable']} reachable, {s['stable']} stable; real assembly modes "
             f"{s['n_real']} ({report['map_seconds']:.2f} s)",
             f"  {len(report['mode_curves'])} mode boundary curve(s), where two real solutions meet: n_real changes "
             f"{_changes(report, 'modes')}",
             f"  {len(report['singular_curves'])} singular curve(s) of the pose itself (σ_min = 0): n_real changes "
             f"{_changes(report, 'singular')} (the pose's own fold keeps the count); every change even: "
             f"{report['changes_even']}",
             f"  {report['infinite_solutions']}"]
    lines += [f"  wrote {k}: {v}" for k, v in report["files"].items()]
    return "\n".join(lines)


def _run(args) -> int:
    from stridyn.cli._common import connected_scheduler, output_dir, progress_on
    from stridyn.strider import PAPER_FEET, Strider

    out = output_dir(args.output, "--output")  # the one output rule: before any work
    slice_axes = parse_slice(args.slice or [f"{k}={a}:{b}:{n}" for k, (a, b, n) in DEFAULT_SLICE.items()])
    fixed = parse_fixed(args.fix)
    unsensed = None
    if args.unsensed:
        try:
            unsensed = tuple(tuple(int(x) for x in k.split(",")) for k in args.unsensed)
        except ValueError:
            raise InputError(f"--unsensed expects LEG,JOINT pairs such as 1,2, got {args.unsensed!r}",
                             args.unsensed) from None
    n = int(np.prod([c for _, _, c in slice_axes.values()]))
    print(f"mapping {n} poses ({' x '.join(f'{k} {c}' for k, (_, _, c) in slice_axes.items())}) on "
          f"{args.scheduler}, then stepping across the curves; writes {out}/", flush=True)
    with connected_scheduler(args) as scheduler:
        report = study(Strider(), PAPER_FEET, slice_axes, fixed=fixed, unsensed=unsensed, elbow=args.elbow,
                       scheduler=scheduler, out_dir=out, progress=progress_on(args))
    print(format_report(report))
    return 0


def register_study(subparsers) -> argparse.ArgumentParser:
    """Add ``strider-workspace`` to the ``stridyn study`` sub-commands."""
    p = subparsers.add_parser(
        "strider-workspace", help="map a 2-D slice of STriDER body poses on the paper's footholds",
        description="Map a 2-D slice of STriDER body poses on the paper's footholds (Table 4): reach, "
                    "forward singularity, real assembly modes and stability; singular curves and a figure.")
    p.add_argument("--slice", action="append", metavar="AXIS=START:STOP:N",
                   help="a varied axis: x, y, z in m; roll, pitch, yaw in rad, or in degrees with a deg suffix "
                        "(roll=-10deg:10deg:21); give it twice (default: x=-0.4:0.4:41 and y=-0.4:0.4:41)")
    p.add_argument("--fix", action="append", metavar="AXIS=VALUE",
                   help="value of an axis that is not varied: x, y, z in m; roll, pitch, yaw in rad, or in "
                        "degrees with a deg suffix (--fix roll=10deg) (default: the paper's Table 3 pose, "
                        "x=0, y=0, z=1.6 m, roll=0.1745 rad (10deg), pitch=0.08727 rad (5deg), yaw=0)")
    p.add_argument("--unsensed", nargs="+", metavar="LEG,JOINT",
                   help="unsensed joints of the sensing pattern (default: 1,2 2,3 3,4, the paper's 2-2-2)")
    p.add_argument("--elbow", choices=("down", "up"), default="down", help="leg branch (default: down)")
    from stridyn.cli._common import add_progress_argument, add_scheduler_argument, default_output

    add_scheduler_argument(p)
    add_progress_argument(p)

    out = default_output("studies", "strider-workspace")
    p.add_argument("-o", "--output", metavar="DIR", default=out,
                   help=f"output folder, created if missing (default {out})")
    p.set_defaults(func=_run)
    return p
