"""``make demo`` step for the STriDER workspace: one slice of body poses on the paper's footholds.

The body centre is swept over x, y at Table 3's height and orientation (2-2-2 sensing of Table 6);
the step writes the slice figure into the figures folder and the map, point clouds and report into the
output folder (:func:`stridyn.strider.workspace_study.study`).
"""

from __future__ import annotations

from pathlib import Path

#: Slice resolution (points per axis): full run and ``quick``.
RESOLUTION = {"full": 41, "quick": 21}


def demo(out_dir: Path, figures_dir: Path, *, quick: bool) -> tuple[dict, str]:
    """Map the x-y slice and read its singular loci; returns the JSON-ready report and its text."""
    from stridyn.strider import PAPER_FEET, Strider
    from stridyn.strider.workspace_study import format_report, study

    n = RESOLUTION["quick" if quick else "full"]
    report = study(Strider(), PAPER_FEET, {"x": (-0.4, 0.4, n), "y": (-0.4, 0.4, n)}, out_dir=Path(out_dir),
                   figures_dir=Path(figures_dir))
    return report, format_report(report)
