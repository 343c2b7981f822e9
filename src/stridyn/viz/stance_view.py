"""Every forward displacement solution of a stance side by side in one meshcat scene, for any robot.

Solution k is drawn under ``stance/k``: the robot at its configuration (green when statically stable,
red when not), its footholds and support polygon, a see-through ground and a label. The solutions sit on a grid whose
spacing comes from the robot's own extent (joint origins and footholds of every solution), so a 0.3 m
solo12 and a 2 m STriDER are both framed; the camera looks at the grid from a distance sized from it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from stridyn._validation import as_positive
from stridyn.errors import InputError
from stridyn.viz.meshcat_viewer import Scene, grid_offsets

#: Grid spacing = this x the largest horizontal extent of a solution (robot and footholds) [m / m].
SPACING_FACTOR = 1.6


def solution_extent(stance, solutions: Sequence) -> tuple[float, float]:
    """``(horizontal, vertical)`` extent [m] of the solutions: the widest x/y span and the height span of
    their joint origins and footholds, each solution taken about its own footholds' centre."""
    model, data = stance.model, stance.model.createData()
    centre = stance.footholds.mean(axis=0)
    spans_xy, spans_z = [float(np.ptp(stance.footholds[:, :2], axis=0).max())], [1e-3]
    for sol in solutions:
        pin.forwardKinematics(model, data, sol.q)
        pts = np.vstack([np.array([M.translation for M in data.oMi[1:]]), stance.footholds]) - centre
        spans_xy.append(float(np.ptp(pts[:, :2], axis=0).max()))
        spans_z.append(float(np.ptp(pts[:, 2])))
    return max(max(spans_xy), 1e-2), max(spans_z)


def show_stance_solutions(scene: Scene, stance, result, *, spacing: float | None = None,
                          labels: Sequence[str] | None = None) -> list[str]:
    """Draw every solution of a stance side by side.

    Args:
        scene: the :class:`~stridyn.viz.Scene`.
        stance: the :class:`stridyn.Stance` the solutions belong to.
        result: a :class:`stridyn.stance.ForwardResult` or a sequence of its solutions.
        spacing: grid spacing [m] (default :data:`SPACING_FACTOR` x the solutions' horizontal extent).
        labels: one label per solution (default ``"k: stable, margin 0.05 m"``).

    Returns:
        The scene paths of the solutions (``stance/1``, ...), in order.

    Raises:
        InputError: no solutions, or ``labels`` of the wrong length.
    """
    solutions = list(getattr(result, "solutions", result))
    if not solutions:
        raise InputError("there are no stance solutions to show", result)
    if labels is not None and len(labels) != len(solutions):
        raise InputError(f"labels must have one entry per solution ({len(solutions)}), got {len(labels)}", labels)
    width, height = solution_extent(stance, solutions)
    spacing = SPACING_FACTOR * width if spacing is None else as_positive(spacing, "spacing")
    centre = stance.footholds.mean(axis=0)
    offsets = grid_offsets(len(solutions), spacing) - np.r_[centre[:2], 0.0]
    ground = float(stance.footholds[:, 2].min())
    paths = []
    for k, (sol, off) in enumerate(zip(solutions, offsets), start=1):
        path = f"stance/{k}"
        color = "stable" if sol.stable else "unstable"
        q = np.array(sol.q, dtype=float)
        q[:3] += off
        scene.add_robot(stance.description, f"{path}/robot", color=color, q=q)
        feet = stance.footholds + off
        scene.add_points(f"{path}/footholds", feet, radius=0.03 * width, color="foothold")
        if len(sol.support.support) >= 3:
            poly = np.column_stack([sol.support.support, np.full(len(sol.support.support), ground)])
            scene.add_polygon(f"{path}/support", poly + off, color="triangle")
        text = labels[k - 1] if labels else f"{k}: {'stable' if sol.stable else 'unstable'}, margin {sol.margin:.3g} m"
        scene.add_label(f"{path}/label", text, off + centre + [0.0, -0.3 * width, height + 0.15 * width],
                        height=0.05 * width, color=color)
        # a see-through ground per solution (meshcat's own grid stays at z = 0 when the camera target moves)
        scene.add_ground(0.9 * spacing, z=ground - 0.002, center=(off + centre)[:2], name=f"{path}/ground",
                         color="ground_see_through")
        paths.append(path)
    scene.hide_grid()
    span = float(np.ptp(offsets[:, 0])) + spacing
    look = np.array([0.0, 0.0, ground + 0.5 * height])
    scene.set_camera(look + [0.25 * span, -0.65 * span, 0.45 * span], target=look)
    return paths
