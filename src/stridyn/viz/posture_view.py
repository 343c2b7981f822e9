"""A STriDER posture change in meshcat with its margins plotted beside it.

:func:`margins_figure` plots the margins of a :class:`~stridyn.strider.workspace.posture.PosturePath` against the
path parameter (leg margin [m], centre-of-mass and body-centre support margins [m], σ_min of the
sensing pattern) with the first
failure marked; :func:`animate_posture` plays the body moving along the path (up to the last reachable
sample) in a :class:`~stridyn.viz.meshcat_viewer.Scene`; :func:`posture_page` writes both side by side in
one self-contained HTML page.
"""

from __future__ import annotations

import base64
import html
import io
from pathlib import Path

import numpy as np

from stridyn.errors import InputError
from stridyn.viz.figures import _pyplot
from stridyn.viz.scenes import show_strider, strider_q


#: First failures drawn as vertical lines: (attribute of the path, colour, legend text).
_FAILURES = (("unreachable", "#d1432e", "first unreachable"), ("unstable", "#e69f00", "first unstable"),
             ("ill_conditioned", "#7b3294", "first ill-conditioned"))


def _margins_fig(path):
    plt = _pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(6.0, 7.0), sharex=True, layout="constrained")
    m = path.map
    series = [("leg margin [m]", [(m.leg_margin, "reach margin of the worst leg")], None, None),
              ("support margin [m]", [(m.com_margin, "centre of mass"), (m.body_margin, "body centre")], 0.0,
               "unstable below 0"),
              ("σ_min [lengths in m]", [(m.min_singular_value, f"tripod Jacobian, unsensed {m.unsensed}")],
               path.sigma_threshold, "ill-conditioned below")]
    for ax, (label, curves, limit, limit_label) in zip(axes, series):
        for (y, name), color in zip(curves, ("#2a6fb0", "#3a9d4a")):
            ax.plot(path.t, y, "-", color=color, lw=1.6, label=name)
        if limit is not None:
            ax.axhline(limit, color="#888888", lw=0.8, ls=":", label=limit_label)
        for attr, color, text in _FAILURES:
            f = getattr(path, attr)
            if f is not None:
                ax.axvline(f.t, color=color, lw=1.0, ls="--", label=f"{text} (t = {f.t:.3g})")
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6.5, loc="best")
    axes[-1].set_xlabel("path parameter t (0 = start, 1 = goal)")
    f = path.first_failure
    fig.suptitle("feasible" if f is None else f"first failure at t = {f.t:.3g}: {f.check}\n{f.detail}", fontsize=8)
    return plt, fig


def margins_figure(path, out: str | Path) -> Path:
    """PNG of the path's margins against t, failures marked (red reach, orange stability, purple
    conditioning). Returns ``out`` (its folder is created)."""
    from stridyn.viz.figures import _save

    plt, fig = _margins_fig(path)
    return _save(plt, fig, out, dpi=110)


def animate_posture(scene, robot, path, *, name: str = "strider", fps: float = 15.0) -> int:
    """Animate the reachable part of a posture path in ``scene``; the body centre's path is drawn.

    Returns:
        The number of frames (samples up to the last one before the first unreachable sample).

    Raises:
        InputError: the start pose itself is unreachable.
    """
    m = path.map
    stop = path.unreachable.index if path.unreachable is not None else len(path.t)
    if stop == 0:
        raise InputError("the start pose of the path is unreachable: nothing to animate", path.unreachable)
    qs = np.array([strider_q(robot, p, a) for p, a in zip(path.poses[:stop], m.angles[:stop])])
    view = show_strider(scene, robot, path.poses[0], m.angles[0], m.feet, name=name)
    body = np.array([p.translation for p in path.poses])
    if len(body) >= 2:
        scene.add_line(f"{name}/body_path", body)
    com = np.array([robot.center_of_mass(q) for q in qs])
    return scene.animate({view.name: qs}, fps=fps, repetitions=1,
                         markers={f"{name}/com": com, f"{name}/com_projection": com})


def posture_page(robot, path, out: str | Path) -> Path:
    """One self-contained HTML page: the meshcat animation (left) and the margins plot (right).

    Args:
        robot: the :class:`~stridyn.strider.model.robot.Strider`.
        path: the :class:`~stridyn.strider.workspace.posture.PosturePath`.
        out: HTML file to write (its folder is created).

    Returns:
        ``out``.
    """
    from stridyn.viz.meshcat_viewer import Scene

    scene = Scene()
    animate_posture(scene, robot, path)
    plt, fig = _margins_fig(path)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    plt.close(fig)
    png = base64.b64encode(buf.getvalue()).decode("ascii")
    page = ("<!DOCTYPE html><html><head><meta charset='utf-8'><title>STriDER posture change</title></head>"
            "<body style='margin:0;display:flex;height:100vh;font-family:sans-serif'>"
            f"<iframe style='flex:1;border:0' srcdoc=\"{html.escape(scene.static_html(), quote=True)}\"></iframe>"
            f"<div style='width:560px;overflow:auto'><img alt='margins along the path' style='width:100%' "
            f"src='data:image/png;base64,{png}'></div></body></html>")
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(page, encoding="utf-8")
    return out
