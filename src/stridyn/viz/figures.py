"""Matplotlib figures for the docs (``docs/figures/``): the errata of both papers as bar charts of
the error per published entry, the Table 6 postures as 3D line drawings with the support triangle,
and the Wright leg's inverse kinematics branches.

Every drawing is computed from the Pinocchio model (joint placements ``oMi`` and frames ``oMf``) at
the configuration being shown, so the pictures show the reference model, not a re-drawing of the
paper's equations. The Agg backend is used: no display needed.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin

from stridyn.errors import InputError

#: Floor [units of the entry] under which an error is drawn at the axis floor (log scale).
ERROR_FLOOR = 1e-16
_STATUS_COLOR = {"ok": "#3a9d4a", "wrong": "#d1432e", "missing": "#8c8c8c"}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _save(plt, fig, path: str | Path, *, dpi: int, rect=(0, 0, 1, 1)) -> Path:
    """Lay out (the figure's own layout engine, else ``tight_layout``), write the PNG (creating its
    folder) and close the figure."""
    path = Path(path)
    if path.is_dir():
        raise InputError(f"figure path {str(path)!r} is a folder", str(path))
    path.parent.mkdir(parents=True, exist_ok=True)
    if fig.get_layout_engine() is None:
        fig.tight_layout(rect=rect)
    # no "Software" (matplotlib version) entry: the same figure gives the same bytes
    fig.savefig(path, dpi=dpi, metadata={"Software": None})
    plt.close(fig)
    return path


def _is_colorbar(ax) -> bool:
    return getattr(ax, "_colorbar", None) is not None


def _axis_names(ax) -> tuple[str, ...]:
    return ("x", "y", "z") if getattr(ax, "name", "") == "3d" else ("x", "y")


def layout_problems(fig) -> list[str]:
    """What a reviewer would send back about a drawn figure, as sentences (empty: none).

    Checked on the rendered canvas (Agg), in display pixels: every axes with its tick labels, titles
    and legend lies inside the canvas (matplotlib's tight bounding box); so do the figure's own texts
    (suptitle, figure legends); no two label texts (titles, axis labels, colour-bar labels, suptitle)
    overlap; every axis whose tick labels are shown has a label, every colour bar has one; no text
    was cut short with an ellipsis.

    Args:
        fig: a ``matplotlib.figure.Figure``.

    Returns:
        One sentence per problem found.
    """
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    canvas = fig.bbox
    problems: list[str] = []

    def outside(bb) -> bool:
        return (bb.x0 < canvas.x0 - 1 or bb.y0 < canvas.y0 - 1 or bb.x1 > canvas.x1 + 1
                or bb.y1 > canvas.y1 + 1)

    labels = []  # (description, text artist)
    for i, ax in enumerate(fig.axes):
        if not ax.get_visible():
            continue
        name = f"axes {i} ({ax.get_title() or ax.get_label() or 'untitled'!r})"
        bb = ax.get_tightbbox(renderer)
        if bb is not None and outside(bb):
            problems.append(f"{name} reaches beyond the canvas")
        if _is_colorbar(ax):
            if not (ax.get_ylabel() or ax.get_xlabel()):
                problems.append(f"colour bar {i} has no label")
            labels += [(f"colour bar {i} label", a.label) for a in (ax.xaxis, ax.yaxis) if a.label.get_text()]
            continue
        for axis_name in _axis_names(ax):
            axis = getattr(ax, f"{axis_name}axis")
            shown = axis.get_visible() and any(t.get_visible() and t.get_text() for t in axis.get_ticklabels())
            if shown and not axis.label.get_text():
                problems.append(f"{name}: the {axis_name} axis has tick labels but no label")
            if axis.label.get_text():
                labels.append((f"{name} {axis_name} label", axis.label))
        for t in (ax.title, ax._left_title, ax._right_title):
            if t.get_text():
                labels.append((f"{name} title", t))
    texts = list(fig.texts)
    texts += [t for t in (fig._suptitle, fig._supxlabel, fig._supylabel) if t is not None and t not in texts]
    for t in texts:
        if t.get_visible() and t.get_text():
            labels.append(("figure text", t))
    for leg in fig.legends:
        if outside(leg.get_window_extent(renderer)):
            problems.append("a figure legend reaches beyond the canvas")
    boxes = []
    for what, t in labels:
        if not t.get_visible():
            continue
        text = t.get_text()
        if text.rstrip().endswith(("...", "\u2026")):
            problems.append(f"{what} is cut short: {text!r}")
        bb = t.get_window_extent(renderer)
        if outside(bb):
            problems.append(f"{what} {text!r} reaches beyond the canvas")
        boxes.append((what, text, bb))
    for a in range(len(boxes)):
        for b in range(a + 1, len(boxes)):
            if boxes[a][2].overlaps(boxes[b][2]):
                problems.append(f"{boxes[a][0]} {boxes[a][1]!r} overlaps {boxes[b][0]} {boxes[b][1]!r}")
    return problems


# --- stick drawings from a Pinocchio model -------------------------------------------------------

def stick_segments(model: pin.Model, data: pin.Data, q) -> np.ndarray:
    """Line segments (n, 2, 3) [m, world frame] of a model at ``q``: parent joint -> child joint for
    every joint below the root, and each leaf joint -> its farthest frame (the foot / tip)."""
    pin.framesForwardKinematics(model, data, np.asarray(q, dtype=float))
    segs = []
    has_child = set()
    for j in range(2, model.njoints):
        parent = model.parents[j]
        has_child.add(parent)
        segs.append((data.oMi[parent].translation, data.oMi[j].translation))
    for j in range(2, model.njoints):
        if j in has_child:
            continue
        origin = data.oMi[j].translation
        tips = [data.oMf[f].translation for f in range(model.nframes) if model.frames[f].parentJoint == j]
        if tips:
            tip = max(tips, key=lambda p: float(np.linalg.norm(p - origin)))
            if np.linalg.norm(tip - origin) > 1e-9:
                segs.append((origin, tip))
    return np.array([[a.copy(), b.copy()] for a, b in segs]) if segs else np.zeros((0, 2, 3))


def _draw_sticks(ax, segs: np.ndarray, color: str, lw: float = 2.0) -> None:
    for a, b in segs:
        ax.plot(*np.stack([a, b]).T, color=color, lw=lw, solid_capstyle="round")
    ends = segs.reshape(-1, 3)
    ax.scatter(*ends.T, s=8, color="k", depthshade=False)


def _equal_axes(ax, points: np.ndarray, pad: float = 0.1) -> None:
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre, half = (lo + hi) / 2, max(float(np.max(hi - lo)) / 2, 1e-3) + pad
    for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre):
        setter(c - half, c + half)
    ax.set_box_aspect((1, 1, 1), zoom=0.86)  # the z label stays inside the panel


# --- errata ----------------------------------------------------------------------------------------

def errata_figure(records_by_paper: Mapping[str, Sequence], path: str | Path) -> Path:
    """Bar chart of ``max_abs_error`` per published entry (log scale), one panel per paper, side by side.

    Bars are coloured by status (ok green, wrong red, missing grey); an error below
    :data:`ERROR_FLOOR` is drawn at the floor. An entry without a number (a statement, a count, a
    reference that cannot be measured) gets no bar — a bar would read as a tiny error — but a
    hollow diamond in its status colour and the words "no number".

    Args:
        records_by_paper: paper name -> list of :class:`stridyn.errata.ErrataRecord`.
        path: PNG to write.

    Returns:
        The path written.
    """
    plt = _pyplot()
    papers = [(name, list(recs)) for name, recs in records_by_paper.items() if recs]
    if not papers:
        raise InputError("errata_figure needs at least one non-empty list of records", records_by_paper)
    height = max(3.0, 0.13 * max(len(recs) for _, recs in papers) + 1.6)
    fig, axes = plt.subplots(1, len(papers), figsize=(6.4 * len(papers), height), squeeze=False,
                             layout="constrained")
    for ax, (name, recs) in zip(axes[0], papers):
        recs = [r.reported() if hasattr(r, "reported") else r for r in recs]  # rounding noise drawn as none
        errs = np.array([r.max_abs_error if isinstance(r.max_abs_error, (int, float))
                         and math.isfinite(r.max_abs_error) else np.nan for r in recs], dtype=float)
        numbered = ~np.isnan(errs)
        shown = np.maximum(np.where(numbered, errs, ERROR_FLOOR), ERROR_FLOOR)
        y = np.arange(len(recs))[::-1]
        colors = np.array([_STATUS_COLOR.get(r.status, "k") for r in recs], dtype=object)
        ax.barh(y[numbered], shown[numbered], left=0, color=list(colors[numbered]), height=0.75)
        if (~numbered).any():
            ax.scatter(np.full((~numbered).sum(), ERROR_FLOOR * 2), y[~numbered], marker="D", s=14,
                       facecolors="none", edgecolors=list(colors[~numbered]), linewidths=1.0)
            for yi in y[~numbered]:
                ax.text(ERROR_FLOOR * 5, yi, "no number", va="center", fontsize=6)
        ax.set_xscale("log")
        ax.set_xlim(ERROR_FLOOR / 3, max(10.0, float(np.max(shown)) * 3))
        ax.set_yticks(y, [r.entry for r in recs], fontsize=6)
        ax.set_ylim(-0.8, len(recs) - 0.2)
        ax.set_ylabel("published entry", fontsize=8)
        n_wrong = sum(r.status == "wrong" for r in recs)
        n_missing = sum(r.status == "missing" for r in recs)
        ax.set_title(f"{name}: {len(recs)} entries, {n_wrong} wrong, {n_missing} missing", fontsize=9)
        ax.set_xlabel("max |published - reference| over the samples\n(units of the entry)", fontsize=8)
        ax.grid(axis="x", which="major", alpha=0.3)
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in _STATUS_COLOR.values()]
    handles.append(plt.Line2D([], [], marker="D", ls="none", markerfacecolor="none", markeredgecolor="k",
                              markersize=5))
    fig.legend(handles, [*_STATUS_COLOR, "no number (not measurable)"], loc="outside upper center",
               ncols=len(handles), fontsize=8, frameon=False)
    return _save(plt, fig, path, dpi=110)


# --- STriDER postures -----------------------------------------------------------------------------

def strider_postures_figure(robot, solutions: Sequence, feet, path: str | Path, *,
                            titles: Sequence[str] | None = None, columns: int = 3) -> Path:
    """A grid of 3D line drawings of STriDER postures (like the paper's Figs 14-19).

    Each panel shows the legs (Pinocchio joint placements), the footholds and the support triangle,
    and the centre of mass with its vertical projection; green for stable, red for unstable.

    Args:
        robot: the :class:`stridyn.strider.Strider`.
        solutions: objects with ``pose``, ``angles`` (3, 3) [rad] and ``stable`` (``Solution``\\ s).
        feet: (3, 3) footholds in the ground frame [m].
        path: PNG to write.
        titles: one title per panel (default "solution k: stable/unstable").
        columns: panels per row.

    Returns:
        The path written.
    """
    plt = _pyplot()
    solutions = list(solutions)
    if not solutions:
        raise InputError("strider_postures_figure needs at least one solution", solutions)
    feet = np.asarray(feet, dtype=float)
    rows = math.ceil(len(solutions) / columns)
    fig = plt.figure(figsize=(4.4 * columns, 4.6 * rows + 0.5), layout="constrained")
    data = robot.model.createData()
    for k, sol in enumerate(solutions):
        ax = fig.add_subplot(rows, columns, k + 1, projection="3d")
        q = robot.q_from(sol.pose, sol.angles)
        segs = stick_segments(robot.model, data, q)
        color = "#2e8b3d" if sol.stable else "#c8372d"
        _draw_sticks(ax, segs, color)
        tri = np.vstack([feet, feet[:1]])
        ax.plot(*tri.T, color="#d9a400", lw=1.2)
        ax.add_collection3d(_poly3d([feet], "#f5c542"))
        ax.scatter(*feet.T, s=25, color="k", depthshade=False)
        com = robot.center_of_mass(q)
        ax.scatter(*com, s=30, color="#1f5fd6", depthshade=False)
        ax.plot([com[0], com[0]], [com[1], com[1]], [com[2], feet[:, 2].mean()], color="#1f5fd6", lw=0.8, ls="--")
        _equal_axes(ax, np.vstack([segs.reshape(-1, 3), feet, com[None]]))
        ax.view_init(elev=18, azim=-60)
        ax.set_xlabel("x [m]", fontsize=7)
        ax.set_ylabel("y [m]", fontsize=7)
        ax.set_zlabel("z [m]", fontsize=7)
        ax.tick_params(labelsize=6)
        title = titles[k] if titles else f"solution {k + 1}: {'stable' if sol.stable else 'unstable'}"
        ax.set_title(title, fontsize=9, color=color)
    key = [plt.Line2D([], [], color="#2e8b3d", lw=2, label="legs, stable posture"),
           plt.Line2D([], [], color="#c8372d", lw=2, label="legs, unstable posture"),
           plt.Line2D([], [], marker="o", ls="none", color="k", markersize=3, label="joint"),
           plt.Line2D([], [], marker="o", ls="none", color="k", markersize=6, label="foothold"),
           plt.Rectangle((0, 0), 1, 1, facecolor="#f5c542", alpha=0.5, edgecolor="#d9a400",
                         label="support triangle"),
           plt.Line2D([], [], marker="o", ls="--", lw=0.8, color="#1f5fd6", markersize=6,
                      label="centre of mass and its vertical")]
    fig.legend(handles=key, loc="outside lower center", ncols=3, fontsize=8, frameon=False)
    return _save(plt, fig, path, dpi=100)


def _poly3d(polys, color: str):
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    return Poly3DCollection(polys, facecolor=color, alpha=0.35, edgecolor="none")


#: Decimals [deg] the roots figure rounds its roots to before drawing (a pixel there is ~0.5 deg).
ROOTS_DECIMALS_DEG = 6


def degree16_roots_figure(roots_deg, path: str | Path, *, printed_deg=None,
                          names: Sequence[str] = ("Θ21", "Θ32", "Θ43"), real_tol: float = 1e-6) -> Path:
    """All roots of the 2-2-2 degree-16 polynomial in the complex plane, one panel per unsensed angle.

    Real roots (imaginary part below ``real_tol`` [deg] in every angle) are filled, complex ones hollow
    (they come in conjugate pairs); the printed Table 6 values, if given, are crosses on the real axis.
    The roots are drawn rounded to :data:`ROOTS_DECIMALS_DEG` decimals (far below a pixel), so that the PNG does
    not depend on their last bits, which differ between CPUs (numpy's vectorised sin/cos and the
    eigenvalue kernels take other paths on other vector units).

    Args:
        roots_deg: (n, 3) complex unsensed angles of every root [deg].
        path: PNG to write.
        printed_deg: (m, 3) printed real solutions [deg] (Table 6), optional.
        names: the three unsensed angles.
        real_tol: imaginary-part threshold for "real" [deg].

    Returns:
        The path written.
    """
    plt = _pyplot()
    roots = np.asarray(roots_deg, dtype=complex)
    if roots.ndim != 2 or roots.shape[1] != 3:
        raise InputError(f"roots_deg must have shape (n, 3), got {roots.shape}", roots_deg)
    roots = np.round(roots, ROOTS_DECIMALS_DEG)
    real = np.all(np.abs(roots.imag) < real_tol, axis=1)
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.4), layout="constrained")
    for c, ax in enumerate(axes):
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.scatter(roots[~real, c].real, roots[~real, c].imag, s=40, facecolors="none", edgecolors="#1f5fd6",
                   label=f"complex ({int((~real).sum())})")
        ax.scatter(roots[real, c].real, roots[real, c].imag, s=40, color="#c8372d", label=f"real ({int(real.sum())})")
        if printed_deg is not None:
            printed = (np.asarray(printed_deg, dtype=float)[:, c] + 180.0) % 360.0 - 180.0
            ax.scatter(printed, np.zeros_like(printed), marker="x", s=60, color="k", label="printed (Table 6)")
        ax.set_xlim(-185, 185)
        ax.set_xlabel(f"Re {names[c]} [deg]")
        ax.set_ylabel(f"Im {names[c]} [deg]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, loc="upper left")
    fig.suptitle(f"2-2-2 forward displacement: the {len(roots)} roots of the degree-16 polynomial "
                 f"({int(real.sum())} real)", fontsize=10)
    return _save(plt, fig, path, dpi=100)


# --- Wright leg -----------------------------------------------------------------------------------

def wright_ik_branches_figure(params, path: str | Path, *, target=None, foot_angle: float = 0.0) -> Path:
    """The Wright leg's inverse kinematics branches for one foot target, each drawn from Pinocchio.

    Args:
        params: the leg (:class:`stridyn.wright.LegParameters`), ``None`` for the example.
        path: PNG to write.
        target: foot point relative to the shoulder, body components e0 [m]; default a bent-knee
            stance ``(0.05, 0.12, 0.8)``.
        foot_angle: foot angle phi [rad].

    Returns:
        The path written.
    """
    from stridyn.viz.scenes import wright_description, wright_q
    from stridyn.wright import LegParameters
    from stridyn.wright.kinematics import inverse_kinematics_all

    plt = _pyplot()
    params = LegParameters.example() if params is None else params
    target = np.array([0.05, 0.12, 0.8] if target is None else target, dtype=float)
    sols = inverse_kinematics_all(params, target, foot_angle)
    robot = wright_description(params)
    data = robot.model.createData()
    n = len(sols.branches)
    fig = plt.figure(figsize=(3.8 * n, 4.4), layout="constrained")
    foot_id = robot.model.getFrameId("foot_point")
    drawn = []
    for k in range(n):
        ax = fig.add_subplot(1, n, k + 1, projection="3d")
        q = wright_q(robot.model, sols.q[k])
        segs = stick_segments(robot.model, data, q)
        # q1 + pi with q2..q4 negated puts every joint at the same point (the leg plane flipped over):
        # say so rather than let two identical drawings look like two postures
        twin = next((sols.branches[j] for j, other in enumerate(drawn) if np.allclose(other, segs, atol=1e-9)), None)
        drawn.append(segs)
        ok = bool(sols.reached[k])
        _draw_sticks(ax, segs, "#2e6fd6" if ok else "#999999")
        foot = data.oMf[foot_id].translation
        ax.scatter(*foot, s=40, marker="x", color="#c8372d")
        _equal_axes(ax, segs.reshape(-1, 3))
        ax.view_init(elev=12, azim=-35)
        ax.tick_params(labelsize=6)
        for setter, a in ((ax.set_xlabel, "x"), (ax.set_ylabel, "y"), (ax.set_zlabel, "z")):
            setter(f"{a} [m]", fontsize=7, labelpad=-4 if a != "z" else 0)
        deg = np.degrees(sols.q[k])
        ax.set_title(f"{sols.branches[k]}{'' if ok else ' (misses)'}\nq = " +
                     ", ".join(f"{d:.1f}" for d in deg) + " deg" +
                     (f"\nsame joint positions as {twin}" if twin else ""), fontsize=8)
    key = [plt.Line2D([], [], color="#2e6fd6", lw=2, label="leg (Pinocchio joint placements), target reached"),
           plt.Line2D([], [], color="#999999", lw=2, label="leg, target missed"),
           plt.Line2D([], [], marker="x", ls="none", color="#c8372d", label="foot point")]
    fig.legend(handles=key, loc="outside lower center", ncols=3, fontsize=8, frameon=False)
    fig.suptitle(f"Wright leg IK (eq 43, corrected): foot target {np.round(target, 3).tolist()} m in e0, "
                 f"foot angle {math.degrees(foot_angle):.0f} deg; drawn in the body frame [m]", fontsize=9)
    return _save(plt, fig, path, dpi=100)


__all__ = ["ERROR_FLOOR", "degree16_roots_figure", "errata_figure", "layout_problems", "stick_segments",
           "strider_postures_figure", "wright_ik_branches_figure"]
