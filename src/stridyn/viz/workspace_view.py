"""Pictures of STriDER workspace maps: matplotlib panels of a 2-D slice and coloured meshcat point clouds.

A slice of :func:`stridyn.strider.workspace.maps.pose_map` is drawn as four panels (reachable region,
σ_min of the sensing pattern, number of real assembly modes, stable region) with the singular curves
(σ_min = 0) and the assembly-mode boundaries over them; the same fields can be put in a meshcat scene
as point clouds at the body centres, one colour per value.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from stridyn.errors import InputError
from stridyn.viz.figures import _pyplot, _save

_UNITS = {"x": "m", "y": "m", "z": "m", "roll": "rad", "pitch": "rad", "yaw": "rad"}


def _extent(u: np.ndarray, v: np.ndarray) -> list[float]:
    du, dv = (u[1] - u[0]) / 2, (v[1] - v[0]) / 2
    return [float(v[0] - dv), float(v[-1] + dv), float(u[0] - du), float(u[-1] + du)]


def slice_figure(pmap, path: str | Path, *, singular=(), modes=(), title: str | None = None) -> Path:
    """Four panels of a 2-D slice: reachable, σ_min, n_real, stable; curves drawn over them.

    Args:
        pmap: a :class:`~stridyn.strider.workspace.maps.PoseMap` of a grid with exactly two varying axes.
        path: PNG file to write (its folder is created).
        singular: :class:`~stridyn.strider.workspace.maps.Curve` s where σ_min = 0 (drawn solid black).
        modes: curves where n_real changes (drawn dashed white on black).
        title: figure title (default: the pattern and elbow).

    Returns:
        ``path``.
    """
    axes = pmap.slice_axes()
    if len(axes) != 2:
        raise InputError(f"slice_figure needs a map with two varying grid axes, got {[k for k, _ in axes]}", axes)
    (a, u), (b, v) = axes
    su, sv = _shown(a), _shown(b)  # [rad] axes drawn in [deg]
    plt = _pyplot()
    from matplotlib.colors import BoundaryNorm, ListedColormap, LogNorm
    from matplotlib.patches import Patch

    reach = pmap.field("reachable")
    n_real = np.where(reach, pmap.field("n_real"), -1).astype(int)
    counts = sorted(int(c) for c in np.unique(n_real[reach])) if reach.any() else []
    palette = plt.get_cmap("tab10")
    count_colors = [palette(k % 10) for k in range(len(counts))]
    sigma_max = max(1e-3, float(np.nanmax(pmap.min_singular_value))) if reach.any() else 1.0
    # (title, values, imshow style, legend: [(colour, text)] for a categorical map, or a colour-bar label)
    fields = [
        ("reachable (every leg, elbow " + pmap.elbow + ")", reach.astype(float),
         dict(cmap=ListedColormap(["#dddddd", "#3a9d4a"]), vmin=0, vmax=1),
         [("#dddddd", "unreachable"), ("#3a9d4a", "reachable")]),
        ("σ_min of the tripod Jacobian", np.where(reach, pmap.field("min_singular_value"), np.nan),
         dict(cmap="viridis", norm=LogNorm(vmin=1e-4, vmax=sigma_max)), "σ_min [lengths in m]"),
        ("n_real: real assembly modes",
         np.where(reach, np.searchsorted(counts, n_real), np.nan).astype(float) if counts else np.full(reach.shape, np.nan),
         dict(cmap=ListedColormap(count_colors or ["#ffffff"]),
              norm=BoundaryNorm(np.arange(len(counts) + 1) - 0.5, max(len(counts), 1))),
         [(c, f"{n} real mode{'s' if n != 1 else ''}") for c, n in zip(count_colors, counts)]),
        ("stable (body and centre of mass over the feet)",
         np.where(reach, pmap.field("stable"), np.nan).astype(float),
         dict(cmap=ListedColormap(["#d1432e", "#3a9d4a"]), vmin=0, vmax=1),
         [("#d1432e", "unstable"), ("#3a9d4a", "stable"), ("#ffffff", "unreachable")]),
    ]
    fig, grid = plt.subplots(2, 2, figsize=(11, 9.4), layout="constrained")
    for ax, (label, z, style, key) in zip(grid.ravel(), fields):
        im = ax.imshow(z, origin="lower", extent=_extent(u * su, v * sv), aspect="auto", interpolation="nearest", **style)
        if isinstance(key, str):
            fig.colorbar(im, ax=ax, shrink=0.85, label=key)
        else:
            ax.legend(handles=[Patch(facecolor=c, edgecolor="0.5", label=t) for c, t in key],
                      loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
        for c in singular:
            ax.plot(c.points[:, 1] * sv, c.points[:, 0] * su, "k-", lw=1.4)
        for c in modes:
            ax.plot(c.points[:, 1] * sv, c.points[:, 0] * su, color="k", lw=2.2)
            ax.plot(c.points[:, 1] * sv, c.points[:, 0] * su, color="w", lw=1.0, ls="--")
        ax.set_title(label, fontsize=10)
        ax.set_xlabel(_axis_label(b))
        ax.set_ylabel(_axis_label(a))
    fixed = ", ".join(_fixed_value(k, vals[0]) for k, vals in pmap.axes.items() if len(vals) == 1)
    fig.suptitle(title or f"STriDER workspace slice, unsensed {pmap.unsensed}\n{fixed}; black: σ_min = 0, "
                          f"dashed: n_real changes", fontsize=10)
    return _save(plt, fig, path, dpi=110)


def _shown(name: str) -> float:
    """Factor from a map axis' stored unit to the drawn one."""
    return float(np.degrees(1.0)) if _UNITS.get(name) == "rad" else 1.0


def _axis_label(name: str) -> str:
    """A map axis as drawn: angles are stored in [rad] and shown in [deg], lengths in [m]."""
    return f"{name} [deg]" if _UNITS.get(name) == "rad" else f"{name} [{_UNITS.get(name, '-')}]"


def _fixed_value(name: str, value: float) -> str:
    return f"{name} = {np.degrees(value):.4g} deg" if _UNITS.get(name) == "rad" else \
        f"{name} = {value:.4g} {_UNITS.get(name, '')}".rstrip()


def _colors(values: np.ndarray, cmap: str, vmin: float, vmax: float) -> np.ndarray:
    import matplotlib

    span = vmax - vmin if vmax > vmin else 1.0
    return matplotlib.colormaps[cmap](np.clip((values - vmin) / span, 0.0, 1.0))[:, :3]


def add_point_cloud(scene, pmap, field: str = "n_real", *, name: str | None = None, size: float = 0.02,
                    positions: np.ndarray | None = None) -> int:
    """The reachable poses of a map as a meshcat point cloud coloured by one field.

    Args:
        scene: a :class:`~stridyn.viz.meshcat_viewer.Scene`.
        pmap: the :class:`~stridyn.strider.workspace.maps.PoseMap`.
        field: ``"n_real"`` (tab10 colours by count), ``"min_singular_value"`` (viridis, log scale),
            ``"stable"`` (green / red) or ``"com_margin"`` (viridis) [m].
        name: scene path (default ``"workspace/<field>"``).
        size: point size [m].
        positions: (N, 3) where to draw each pose [m] (default: the body centres in the ground frame).

    Returns:
        The number of points drawn.

    Raises:
        InputError: unknown field.
    """
    import meshcat.geometry as mg

    reach = pmap.reachable
    if field == "n_real":
        values, cmap, lo, hi = pmap.n_real.astype(float), "tab10", -0.5, 9.5
    elif field == "min_singular_value":
        values, cmap = np.log10(np.maximum(pmap.min_singular_value, 1e-6)), "viridis"
        lo, hi = -4.0, float(np.nanmax(values[reach])) if reach.any() else 0.0
    elif field == "stable":
        values, cmap, lo, hi = pmap.stable.astype(float), "RdYlGn", 0.0, 1.0
    elif field == "com_margin":
        values, cmap = pmap.com_margin, "viridis"
        lo, hi = (float(np.nanmin(values)), float(np.nanmax(values))) if reach.any() else (0.0, 1.0)
    else:
        raise InputError(f"unknown point-cloud field {field!r}; use n_real, min_singular_value, stable or com_margin",
                         field)
    pos = pmap.translations if positions is None else np.asarray(positions, dtype=float)
    pts = pos[reach]
    if len(pts) == 0:
        return 0
    colors = _colors(values[reach], cmap, lo, hi)
    scene[name or f"workspace/{field}"].set_object(
        mg.PointCloud(pts.T.astype(np.float32), colors.T.astype(np.float32), size=float(size)))
    return int(len(pts))
