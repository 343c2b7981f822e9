"""``make demo`` step for the STriDER workspace: one slice of body poses on the paper's footholds, and
one posture change checked along its path.

The body centre is swept over x, y at Table 3's height and orientation (2-2-2 sensing of Table 6);
the step writes the slice figure into the figures folder and the map, point clouds and report into the
output folder (:func:`stridyn.studies.strider_workspace.study`). Then the body is pushed forward over the
edge P2-P3 of the support triangle (paper FIG. 2 (b), pushing the centre of gravity forward), and
:func:`stridyn.strider.workspace.posture.posture_path` reports where that stops being stable; the margins figure
goes beside the other figures, the animation page into the output folder.
"""

from __future__ import annotations

from pathlib import Path

#: Slice resolution (points per axis): full run and ``quick``.
RESOLUTION = {"full": 41, "quick": 21}
#: The posture change: goal body centre [m] (Table 3's orientation kept), and path segments.
PUSH_GOAL = (-0.6, 0.0, 1.3)
PUSH_STEPS = 40
FILES = {"margins": "strider_posture_margins.png", "page": "strider_posture_change.html"}


def demo(out_dir: Path, figures_dir: Path, *, quick: bool) -> tuple[dict, str]:
    """Map the x-y slice, read its singular loci, check the push; returns the JSON-ready report and its text."""
    from stridyn.strider import PAPER_FEET, PAPER_POSE, BodyPose, Strider, posture_path
    from stridyn.studies.strider_workspace import format_report, study
    from stridyn.viz.posture_view import margins_figure, posture_page

    robot = Strider()
    n = RESOLUTION["quick" if quick else "full"]
    report = study(robot, PAPER_FEET, {"x": (-0.4, 0.4, n), "y": (-0.4, 0.4, n)}, out_dir=Path(out_dir),
                   figures_dir=Path(figures_dir))
    path = posture_path(robot, PAPER_FEET, PAPER_POSE, BodyPose(PAPER_POSE.rotation, PUSH_GOAL), steps=PUSH_STEPS)
    f = path.first_failure
    report["posture_change"] = {
        "goal": list(PUSH_GOAL), "steps": PUSH_STEPS, "feasible": path.feasible,
        "first_failure": None if f is None else {"index": f.index, "t": f.t, "check": f.check, "legs": list(f.legs),
                                                 "detail": f.detail},
        "files": {"margins": str(margins_figure(path, Path(figures_dir) / FILES["margins"])),
                  "page": str(posture_page(robot, path, Path(out_dir) / FILES["page"]))}}
    text = format_report(report) + "\n" + (
        f"posture change to body centre {list(PUSH_GOAL)} m: "
        + ("feasible" if f is None else f"stops at t = {f.t:.3g} (sample {f.index}/{PUSH_STEPS}): {f.check}, {f.detail}")
        + "".join(f"\n  wrote {k}: {v}" for k, v in report["posture_change"]["files"].items()))
    return report, text
