"""The control and design studies of Wright's leg, swept with :mod:`stridyn.sweep`.

A thin layer over the library: the control study runs :func:`stridyn.wright.control.track` for each
controller model against body-motion amplitude and frequency (the paper's claim that leaving body
motion out of the leg model is "a severe drawback", measured); the design study maps the torque
envelope of a stride over a grid of leg parameters (:func:`design_batch`, vectorised, ``batch=True``)
and optimises one leg (:func:`stridyn.wright.design.optimise`). Each writes a table, an ``.npz`` and a
figure; :func:`demo` is the small version ``stridyn reproduce`` runs. ``register_control`` and
``register_design`` add ``stridyn study wright-control`` and ``wright-design`` (see
:mod:`stridyn.cli.study`).
"""

from __future__ import annotations

import dataclasses
import functools
import time
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from stridyn import sweep
from stridyn.errors import InputError, UnreachableError
from stridyn.wright.control import MODELS, track
from stridyn.wright.design import (DESIGN_VARIABLES, envelope_of, optimise, required_torques, with_design)
from stridyn.wright.params import LegParameters
from stridyn.wright.trajectory import BodyTrajectory, Stride, joint_motion

#: Body-motion scales (of :meth:`BodyTrajectory.gait`) and stride frequencies [Hz] of the control study.
CONTROL_SCALES = (0.25, 0.5, 1.0, 2.0)
CONTROL_FREQUENCIES = (0.5, 1.0, 1.5)
#: Extra sweep axes of the design study besides :data:`DESIGN_VARIABLES`: body-motion scale, stride
#: frequency [Hz].
DESIGN_EXTRA_AXES = ("scale", "frequency")


# --------------------------------------------------------------------------------------------- control
def control_point(point: Mapping, *, params: LegParameters, t_final: float | None, samples: int = 81) -> dict:
    """One control run: ``point`` = {model, scale, frequency [Hz]} -> max/RMS motor-joint error [rad], peak
    motor torque [N m]. The stride (:meth:`Stride.nominal`) and the gait body motion share the frequency."""
    f = float(point["frequency"])
    stride = Stride.nominal(params, period=1.0 / f)
    body = BodyTrajectory.gait(float(point["scale"]), f)
    r = track(params, joint_motion(params, stride), body, model=str(point["model"]),
              t_final=t_final if t_final is not None else 1.0 / f, samples=samples)
    return {"max_error": r.max_error, "rms_error": float(np.sqrt(np.mean(r.error[:, :3] ** 2))),
            "peak_tau": np.abs(r.tau).max(axis=0)}


def control_study(params: LegParameters | None = None, *, models: Sequence[str] = MODELS,
                  scales: Sequence[float] = CONTROL_SCALES, frequencies: Sequence[float] = CONTROL_FREQUENCIES,
                  t_final: float | None = None, scheduler=None, progress: bool = True,
                  connect_timeout: float = 10.0) -> sweep.SweepResult:
    """Tracking error of each controller model against body-motion scale and frequency.

    Args:
        params: the leg (default :meth:`LegParameters.example`).
        models: controller models (:data:`stridyn.wright.control.MODELS`).
        scales: gait amplitude factors (1 = 20 mm heave, 0.05 rad pitch, ...).
        frequencies: stride (= body-motion) frequencies [Hz], > 0.
        t_final: run length [s]; default one stride period.
        scheduler, connect_timeout: as :func:`stridyn.sweep.run`.
        progress: progress bar.

    Returns:
        The sweep: points (model, scale, frequency), values ``max_error`` [rad], ``rms_error`` [rad],
        ``peak_tau`` (3,) [N m].

    Raises:
        UnknownOptionError: an unknown model. InputError: bad scales or frequencies.
    """
    params = params or LegParameters.example()
    _check_control_grid(models, frequencies)
    points = sweep.grid(model=list(models), scale=list(scales), frequency=list(frequencies))
    fn = functools.partial(control_point, params=params, t_final=t_final)
    return sweep.run(fn, points, scheduler=scheduler, progress=progress, desc="wright-control",
                     connect_timeout=connect_timeout)


def _check_control_grid(models: Sequence[str], frequencies: Sequence[float]) -> None:
    from stridyn._validation import check_option

    for m in models:
        check_option(m, "model", MODELS)
    if any(not np.isfinite(f) or f <= 0 for f in frequencies):
        raise InputError(f"frequencies must be > 0 [Hz], got {list(frequencies)}", list(frequencies))


def control_estimate(params: LegParameters | None = None, *, models: Sequence[str] = MODELS,
                     scales: Sequence[float] = CONTROL_SCALES, frequencies: Sequence[float] = CONTROL_FREQUENCIES,
                     t_final: float | None = None, probe_s: float = 0.05) -> tuple[float, float]:
    """How long :func:`control_study` will take, measured: a short run of its costliest point (highest
    frequency and scale) gives the wall time per simulated second on this machine, now.

    Args:
        params, models, scales, frequencies, t_final: as :func:`control_study`.
        probe_s: simulated time of the probe run [s].

    Returns:
        (total simulated time of the study [s], estimated wall time on one worker [s]); divide the
        second by the number of workers for a cluster.
    """
    params = params or LegParameters.example()
    _check_control_grid(models, frequencies)
    simulated = len(models) * len(scales) * sum(t_final if t_final is not None else 1.0 / f for f in frequencies)
    point = {"model": "corrected", "scale": max(scales), "frequency": max(frequencies)}
    control_point(point, params=params, t_final=probe_s / 10, samples=3)  # imports, caches
    t0 = time.perf_counter()
    control_point(point, params=params, t_final=probe_s, samples=3)
    return simulated, simulated * (time.perf_counter() - t0) / probe_s


def control_table(res: sweep.SweepResult) -> str:
    """The control study as a text table: max motor-joint error [rad] per model (columns) per body motion."""
    cols = res.points.columns()
    models = list(dict.fromkeys(cols["model"].tolist()))
    motions = list(dict.fromkeys(zip(cols["scale"].tolist(), cols["frequency"].tolist())))
    err = res.values.get("max_error", np.full(len(res), np.nan))
    lines = ["max |q - q_ref| of q1-q3 [rad] over the run (ABA plant, body moving)",
             f"{'scale':>6} {'f [Hz]':>7} " + " ".join(f"{m:>15}" for m in models)]
    for s, f in motions:
        row = []
        for m in models:
            i = np.flatnonzero((cols["model"] == m) & (cols["scale"] == s) & (cols["frequency"] == f))
            row.append(f"{err[i[0]]:15.3e}" if i.size else f"{'-':>15}")
        lines.append(f"{s:6.3g} {f:7.3g} " + " ".join(row))
    if res.failures:
        lines.append(f"{len(res.failures)} run(s) failed: " + "; ".join(f"#{f.index} {f.error}" for f in res.failures[:3]))
    return "\n".join(lines)


def control_figure(res: sweep.SweepResult, path: str | Path) -> Path:
    """Max tracking error [rad] (log scale) against body-motion scale, one panel per frequency, one line per
    model.

    Errors are drawn as reports give them (:func:`stridyn.errata.reported_number`: 6 significant digits)
    and those below :data:`stridyn.errata.ROUNDING_FLOOR` (1e-12 rad: integration round-off, whose
    digits differ from CPU to CPU) at that floor, a dashed line, so the PNG is the same on every machine.
    """
    from stridyn.errata import ROUNDING_FLOOR, reported_number
    from stridyn.viz.figures import _pyplot, _save

    plt = _pyplot()
    cols = res.points.columns()
    freqs = list(dict.fromkeys(cols["frequency"].tolist()))
    models = list(dict.fromkeys(cols["model"].tolist()))
    err = res.values["max_error"]
    fig, axes = plt.subplots(1, len(freqs), figsize=(max(6.4, 3.8 * len(freqs)), 4.0), sharey=True,
                             squeeze=False, layout="constrained")
    for ax, f in zip(axes[0], freqs):
        for m in models:
            sel = (cols["model"] == m) & (cols["frequency"] == f)
            order = np.argsort(cols["scale"][sel])
            shown = np.maximum([reported_number(e) for e in err[sel][order]], ROUNDING_FLOOR)
            ax.plot(cols["scale"][sel][order], shown, "o-", label=m)
        ax.axhline(ROUNDING_FLOOR, color="0.5", ls="--", lw=0.8, label=f"round-off (< {ROUNDING_FLOOR:g} rad)")
        ax.set_yscale("log")
        ax.set_xlabel("gait scale")
        ax.set_title(f"stride and body at {f:g} Hz", fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
    axes[0, 0].set_ylabel("max |error| of q1-q3 [rad]")
    fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="outside right center", fontsize=8,
               title="controller model", title_fontsize=8)
    fig.suptitle("Computed-torque tracking on Pinocchio's ABA plant:\ncontroller model vs body motion "
                 "(gait scale 1 = 20 mm heave, 0.05 rad pitch, 0.04 rad roll)", fontsize=9)
    return _save(plt, fig, path, dpi=110)


# --------------------------------------------------------------------------------------------- design
def design_batch(columns: Mapping[str, np.ndarray], *, params: LegParameters, stride: Stride, samples: int = 32,
                 sagittal: bool = True) -> dict[str, np.ndarray]:
    """Torque envelopes of a batch of designs (a ``batch=True`` sweep function).

    Columns: any of :data:`DESIGN_VARIABLES` ([m] or [kg]; others keep ``params``' values), ``scale``
    (gait amplitude factor, default 1) and ``frequency`` (stride and body frequency [Hz], default the
    stride's). Rows sharing a leg are evaluated together: one inverse kinematics per leg (the period-1
    stride, time-scaled per row) and one :func:`~stridyn.wright.design.required_torques` call for all
    their samples.

    Returns:
        ``peak`` (N, 4) and ``rms`` (N, 4) [N m], ``energy`` (N,) [J], ``gap`` (N,) [m]: 0 for a leg that
        reaches the stride; otherwise the gap, and NaN torques (the sweep lists those rows as failures).
    """
    n = len(next(iter(columns.values())))
    legs = [k for k in columns if k in DESIGN_VARIABLES]
    unknown = [k for k in columns if k not in DESIGN_VARIABLES and k not in DESIGN_EXTRA_AXES]
    if unknown:
        raise InputError(f"unknown design axes {unknown}; allowed: {', '.join(DESIGN_VARIABLES + DESIGN_EXTRA_AXES)}",
                         unknown)
    freq = np.asarray(columns.get("frequency", np.full(n, 1.0 / stride.period)), dtype=float)
    scale = np.asarray(columns.get("scale", np.ones(n)), dtype=float)
    peak, rms = np.full((n, 4), np.nan), np.full((n, 4), np.nan)
    energy, gap = np.full(n, np.nan), np.zeros(n)
    design = np.stack([np.asarray(columns[k], dtype=float) for k in legs], axis=1) if legs else np.zeros((n, 0))
    keys, group = np.unique(design, axis=0, return_inverse=True)
    group = group.ravel()
    phase = np.arange(samples) / samples
    # A stride of period 1/f is the period-1 stride at f times the pace: q(t) = q1(f t), so
    # q̇ = f q1', q̈ = f^2 q1'' (exactly: the foot path and the IK scale so); likewise the gait.
    unit = dataclasses.replace(stride, period=1.0)
    gait = BodyTrajectory.gait(1.0, 1.0, sagittal=sagittal)
    for g, key in enumerate(keys):
        rows = np.flatnonzero(group == g)
        p = with_design(params, **dict(zip(legs, key.tolist())))
        try:
            q1, qd1, qdd1 = joint_motion(p, unit).sample(phase)
        except UnreachableError as exc:
            gap[rows] = exc.value["gap"] if isinstance(exc.value, dict) else np.inf
            continue
        f = freq[rows, None, None]
        q, qd, qdd = np.broadcast_to(q1, (rows.size,) + q1.shape), qd1 * f, qdd1 * f**2
        base = gait.sample(phase / f[..., 0], scale=scale[rows, None], time_scale=f[..., 0])
        tau = required_torques(p, q, qd, qdd, base=base)
        env = envelope_of(base.t, tau, qd)
        peak[rows], rms[rows], energy[rows] = env.peak, env.rms, env.energy
    return {"peak": peak, "rms": rms, "energy": energy, "gap": gap}


def parse_axis(spec: str) -> tuple[str, np.ndarray]:
    """``"NAME=LO:HI:N"`` -> (NAME, N values evenly from LO to HI); ``"NAME=V"`` -> one value.

    Raises:
        InputError: not of that form, N < 1, or a name that is no design axis.
    """
    name, sep, rng = spec.partition("=")
    allowed = DESIGN_VARIABLES + DESIGN_EXTRA_AXES
    if not sep or name not in allowed:
        raise InputError(f"--grid expects NAME=LO:HI:N with NAME in {', '.join(allowed)}; got {spec!r}", spec)
    parts = rng.split(":")
    try:
        if len(parts) == 1:
            return name, np.array([float(parts[0])])
        lo, hi, num = float(parts[0]), float(parts[1]), int(parts[2])
    except (ValueError, IndexError):
        raise InputError(f"--grid expects NAME=LO:HI:N (numbers, N an integer); got {spec!r}", spec) from None
    if len(parts) != 3 or num < 1 or not (np.isfinite(lo) and np.isfinite(hi)):
        raise InputError(f"--grid expects NAME=LO:HI:N with N >= 1; got {spec!r}", spec)
    return name, np.linspace(lo, hi, num)


def design_study(axes: Mapping[str, Sequence[float]], params: LegParameters | None = None, *, stride: Stride | None = None,
                 samples: int = 32, sagittal: bool = True, scheduler=None, chunk_size: int | None = None,
                 progress: bool = True, connect_timeout: float = 10.0) -> sweep.SweepResult:
    """The torque envelope of a stride over a grid of leg designs (and body motions).

    Args:
        axes: grid axes, name -> values: :data:`DESIGN_VARIABLES` [m, kg], ``scale``, ``frequency`` [Hz].
        params: the base leg (default :meth:`LegParameters.example`).
        stride: the foot path (default :meth:`Stride.nominal` of the base leg).
        samples: samples per stride.
        sagittal: gait body motion without roll and yaw (cheaper: 5 instead of 15 eom calls).
        scheduler, chunk_size, progress, connect_timeout: as :func:`stridyn.sweep.run`.

    Returns:
        The sweep with values of :func:`design_batch`.
    """
    params = params or LegParameters.example()
    stride = stride or Stride.nominal(params)
    points = sweep.grid(**{k: list(v) for k, v in axes.items()})
    fn = functools.partial(design_batch, params=params, stride=stride, samples=samples, sagittal=sagittal)
    return sweep.run(fn, points, scheduler=scheduler, batch=True, chunk_size=chunk_size, progress=progress,
                     desc="wright-design", connect_timeout=connect_timeout)


def design_table(res: sweep.SweepResult, top: int = 5) -> str:
    """The best designs (smallest largest motor peak) and how many cannot reach the stride."""
    cols = res.points.columns()
    peak = res.values["peak"][:, :3].max(axis=1)
    order = [i for i in np.argsort(peak) if np.isfinite(peak[i])][:top]
    names = list(cols)
    lines = [f"{len(res)} designs; best by largest motor-joint peak torque (joints 1-3) over the stride",
             " ".join(f"{n:>9}" for n in names) + f" {'peak [N m]':>11} {'energy [J]':>11}"]
    for i in order:
        lines.append(" ".join(f"{cols[n][i]:9.4g}" for n in names) + f" {peak[i]:11.4g} {res.values['energy'][i]:11.4g}")
    unreachable = int((res.values["gap"] > 0).sum())
    if unreachable:
        lines.append(f"{unreachable} design(s) cannot reach the stride (largest gap {res.values['gap'].max():.3g} m)")
    return "\n".join(lines)


def design_figure(res: sweep.SweepResult, path: str | Path) -> Path:
    """Largest motor peak torque [N m] over the first two grid axes (a map; the other axes at their best),
    or against the only axis."""
    from stridyn.viz.figures import _pyplot, _save

    plt = _pyplot()
    cols = res.points.columns()
    names = [n for n in cols if len(np.unique(cols[n])) > 1] or list(cols)
    peak = res.values["peak"][:, :3].max(axis=1)
    fig, ax = plt.subplots(figsize=(5.0, 4.0))
    if len(names) >= 2:
        a, b = names[:2]
        ua, ub = np.unique(cols[a]), np.unique(cols[b])
        Z = np.full((len(ub), len(ua)), np.nan)
        for i, va in enumerate(ua):
            for j, vb in enumerate(ub):
                sel = (cols[a] == va) & (cols[b] == vb) & np.isfinite(peak)
                if sel.any():
                    Z[j, i] = peak[sel].min()
        mesh = ax.pcolormesh(ua, ub, Z, shading="nearest", cmap="viridis")
        fig.colorbar(mesh, ax=ax, label="largest motor peak torque [N m]")
        ax.set_xlabel(a)
        ax.set_ylabel(b)
    else:
        a = names[0]
        order = np.argsort(cols[a])
        ax.plot(cols[a][order], peak[order], "o-")
        ax.set_xlabel(a)
        ax.set_ylabel("largest motor peak torque [N m]")
    ax.set_title("Torque envelope of the nominal stride on a walking body", fontsize=9)
    return _save(plt, fig, path, dpi=110)


# --------------------------------------------------------------------------------------------- demo
def demo(out_dir: Path, figures_dir: Path, *, quick: bool) -> tuple[dict, str]:
    """``stridyn reproduce``'s step: a small control table and one design optimisation (in process).

    The control table runs the three controller models on a walking body (gait scale 1 for 0.2 s if
    ``quick``, scales 0.5, 1, 2 for 0.4 s otherwise); the optimisation shortens/moves links 2-3 of the example leg to lower
    the stride's peak torque and re-checks it with Pinocchio. Figures go to ``figures_dir``.
    """
    t0 = time.perf_counter()
    params = LegParameters.example()
    res = control_study(params, scales=(1.0,) if quick else (0.5, 1.0, 2.0), frequencies=(1.25,),
                        t_final=0.2 if quick else 0.4, scheduler="serial", progress=False)
    fig = control_figure(res, Path(figures_dir) / "wright_control.png")
    stride = Stride.nominal(params)
    opt = optimise(params, stride, BodyTrajectory.gait(1.0, 1.0), variables=("L2", "L3", "xc2", "xc3"),
                   samples=32, maxiter=60 if quick else 150)
    err = res.values["max_error"]
    cols = res.points.columns()
    by_model = {m: float(err[cols["model"] == m].max()) for m in MODELS}
    report = {
        "control": {"points": {k: v.tolist() for k, v in cols.items()}, "max_error_rad": err.tolist(),
                    "worst_by_model_rad": by_model, "figure": str(fig)},
        "design": {"variables": list(opt.variables), "start": opt.x0.tolist(), "optimum": opt.x.tolist(),
                   "objective": opt.objective, "peak_start_Nm": opt.f0, "peak_optimum_Nm": opt.f,
                   "peak_start_pinocchio_Nm": opt.f0_pinocchio, "peak_optimum_pinocchio_Nm": opt.f_pinocchio,
                   "reach_margin": opt.reach_margin},
        "elapsed_s": time.perf_counter() - t0,
    }
    text = (control_table(res) + "\n"
            + f"worst error: corrected {by_model['corrected']:.2e} rad, no-disturbance {by_model['no-disturbance']:.2e}"
              f" rad, published {by_model['published']:.2e} rad\n"
            + "design: " + ", ".join(f"{v} {a:.3f} -> {b:.3f}" for v, a, b in zip(opt.variables, opt.x0, opt.x))
            + f"; peak motor torque {opt.f0_pinocchio:.3f} -> {opt.f_pinocchio:.3f} N m (Pinocchio RNEA)\n"
            + f"figure: {fig}")
    return report, text


# --------------------------------------------------------------------------------------------- CLI
def _add_common(p, name: str) -> None:
    from stridyn.cli._common import add_progress_argument, add_scheduler_argument, default_output

    out = default_output("studies", f"{name}.npz")
    add_scheduler_argument(p)
    p.add_argument("-o", "--output", metavar="FILE", default=out,
                   help=f"sweep result (.npz), its folder created if missing; a path ending in / is a folder to "
                        f"write {name}.npz into (default {out})")
    p.add_argument("--figure", metavar="FILE", default=None,
                   help="figure (.png), as for -o; default the output path with .png")
    add_progress_argument(p)


def _floats(text: str, what: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise InputError(f"{what} must be comma-separated numbers, got {text!r}", text) from None


def _outputs(args, name: str) -> tuple[Path, Path]:
    """The sweep and figure files, resolved by the CLI's one output rule before the sweep runs."""
    from stridyn.cli._common import output_file

    npz = output_file(args.output, "--output", default_name=f"{name}.npz")
    png = output_file(args.figure, "--figure", default_name=f"{name}.png") if args.figure else npz.with_suffix(".png")
    return npz, png


def _write(res: sweep.SweepResult, paths: tuple[Path, Path], figure) -> str:
    saved = res.save(paths[0])
    fig = figure(res, paths[1])
    return (f"{len(res)} points in {res.elapsed:.1f} s on {res.workers} worker(s) ({res.scheduler}); "
            f"wrote {saved} and {fig}")


def _run_control(args) -> int:
    from stridyn.cli._common import connected_scheduler, progress_on, sweep_scheduler

    import os

    paths = _outputs(args, "wright-control")
    grid = dict(models=tuple(args.models.split(",")), scales=_floats(args.scales, "--scales"),
                frequencies=_floats(args.frequencies, "--frequencies"), t_final=args.t_final)
    n = len(grid["models"]) * len(grid["scales"]) * len(grid["frequencies"])
    simulated, one_worker = control_estimate(**grid)
    workers = {"serial": 1, "local": os.cpu_count() or 1}.get(args.scheduler)
    when = (f"about {one_worker / workers / 60:.1f} min on {workers} worker(s)" if workers
            else f"about {one_worker / 60:.1f} worker-minutes on the cluster")
    print(f"wright-control: {n} runs ({len(grid['models'])} models x {len(grid['scales'])} scales x "
          f"{len(grid['frequencies'])} frequencies), {simulated:.3g} s simulated in all; estimated {when} "
          f"(measured now by a short run); writes {paths[0]} and {paths[1]}", flush=True)
    with connected_scheduler(args) as scheduler:
        res = control_study(**grid, scheduler=sweep_scheduler(scheduler), progress=progress_on(args),
                            connect_timeout=args.connect_timeout)
    print(control_table(res))
    print(_write(res, paths, control_figure))
    return 0


def _run_design(args) -> int:
    axes = dict(parse_axis(s) for s in (args.grid or ["L2=0.3:0.5:9", "L3=0.3:0.5:9"]))
    paths = _outputs(args, "wright-design")
    from stridyn.cli._common import connected_scheduler, progress_on, sweep_scheduler

    n = int(np.prod([len(v) for v in axes.values()]))
    print(f"wright-design: {n} designs ({' x '.join(f'{k} {len(v)}' for k, v in axes.items())}), {args.samples} "
          f"samples per stride, vectorised in chunks on {args.scheduler}; writes {paths[0]} and {paths[1]}", flush=True)

    with connected_scheduler(args) as scheduler:
        res = design_study(axes, samples=args.samples, sagittal=not args.full_body,
                           scheduler=sweep_scheduler(scheduler), progress=progress_on(args),
                           connect_timeout=args.connect_timeout)
    print(design_table(res))
    print(_write(res, paths, design_figure))
    return 0


def register_control(subparsers) -> None:
    """Add ``wright-control`` to ``stridyn study``'s sub-commands."""
    p = subparsers.add_parser("wright-control", help="tracking error of each controller model vs body motion",
                              description="Computed-torque control of Wright's leg (q1-q3, foot passive) on "
                                          "Pinocchio's ABA plant with the body walking: max tracking error of the "
                                          "corrected, published and no-disturbance models against body-motion "
                                          "amplitude and frequency. The cost grows with the simulated time (runs x "
                                          "--t-final); it prints its own estimate first, measured by a short run.")
    p.add_argument("--models", default=",".join(MODELS), help=f"comma-separated models (default {','.join(MODELS)})")
    p.add_argument("--scales", default=",".join(map(str, CONTROL_SCALES)),
                   help=f"gait amplitude factors (default {','.join(map(str, CONTROL_SCALES))})")
    p.add_argument("--frequencies", default=",".join(map(str, CONTROL_FREQUENCIES)),
                   help=f"stride frequencies in Hz (default {','.join(map(str, CONTROL_FREQUENCIES))})")
    p.add_argument("--t-final", type=float, default=None, metavar="S",
                   help="run length in s (default one stride period)")
    _add_common(p, "wright-control")
    p.set_defaults(func=_run_control)


def register_design(subparsers) -> None:
    """Add ``wright-design`` to ``stridyn study``'s sub-commands."""
    p = subparsers.add_parser("wright-design", help="torque envelope of a stride over a grid of leg designs",
                              description="Peak and RMS joint torques and motor energy of the nominal stride on a "
                                          "walking body, over a grid of leg parameters (corrected closed form, "
                                          "vectorised), swept on Dask.")
    p.add_argument("--grid", action="append", metavar="NAME=LO:HI:N",
                   help=f"a grid axis, repeatable; NAME one of {', '.join(DESIGN_VARIABLES + DESIGN_EXTRA_AXES)} "
                        "(default L2=0.3:0.5:9 L3=0.3:0.5:9)")
    p.add_argument("--samples", type=int, default=32, metavar="T", help="samples per stride (default 32)")
    p.add_argument("--full-body", action="store_true",
                   help="body also rolls and yaws (default: sagittal gait, heave, surge and pitch)")
    _add_common(p, "wright-design")
    p.set_defaults(func=_run_design)
