"""Reproduce both papers in one run: model summaries, Table 5 and Table 6 side by side with the
paper, the errata of both papers, the figures and a static HTML scene of the Table 6 solutions.

Everything is computed on the spot from the bundled Xacro robots and Pinocchio; the printed values
come from :mod:`stridyn.strider.model.paper_data`. :func:`reproduce` returns a JSON-ready dict (what
``stridyn reproduce --json`` writes) whose ``summary`` says, per item, how many printed values or
published entries agree with the computation and which do not.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import asdict, is_dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

#: Foot frames reported in the model summaries.
FOOT_FRAMES = {"wright": ("foot_point",), "strider": ("leg1_foot", "leg2_foot", "leg3_foot")}
#: Random samples per errata entry: full run and ``quick``.
ERRATA_SAMPLES = {"full": 200, "quick": 20}
#: Figure files written (inside the figures folder).
FIGURES = {"errata": "errata_magnitude.png", "table6": "table6_postures.png",
           "roots": "table6_degree16_roots.png", "wright_ik": "wright_ik_branches.png"}
#: HTML scenes written (inside the output folder).
SCENES = {"table6": "table6_solutions.html", "table5": "strider_table5.html", "wright_ik": "wright_ik_path.html"}
#: What the papers' results are for, each a step after the reproduction: name -> "module:function".
#: The function is ``demo(out_dir: Path, figures_dir: Path, *, quick: bool) -> (dict, str)``: a
#: JSON-ready report and the text printed for it.
DEMO_STEPS = {
    "equation generator": "stridyn.studies.symbolic_demo:demo",
    "tracked posture change": "stridyn.studies.strider_tracker_demo:demo",
    "wright control and design": "stridyn.studies.wright:demo",
    "strider workspace": "stridyn.studies.strider_workspace_demo:demo",
}


def jsonable(value: Any) -> Any:
    """``value`` as plain JSON types: numpy arrays -> lists, dataclasses -> dicts, complex -> [re, im],
    non-finite floats -> strings."""
    if is_dataclass(value) and not isinstance(value, type):
        if hasattr(value, "rotation") and hasattr(value, "translation"):  # BodyPose
            return {"rotation": jsonable(value.rotation), "translation": jsonable(value.translation)}
        return {k: jsonable(v) for k, v in asdict(value).items()}
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, (np.integer, int)):
        return int(value)
    if isinstance(value, (complex, np.complexfloating)):
        return [jsonable(float(value.real)), jsonable(float(value.imag))]
    if isinstance(value, (np.floating, float)):
        x = float(value)
        return x if math.isfinite(x) else str(x)
    if isinstance(value, Path):
        return str(value)
    return value


# --- the steps -------------------------------------------------------------------------------------

def model_summary(description, foot_frames) -> dict:
    """Joints, total mass [kg] and foot positions [m, world frame] at the neutral configuration,
    all read from the Pinocchio model."""
    model = description.model
    data = model.createData()
    q0 = pin.neutral(model)
    pin.framesForwardKinematics(model, data, q0)
    joints = [{"name": model.names[j], "type": model.joints[j].shortname(), "parent": model.names[model.parents[j]],
               "nq": model.joints[j].nq} for j in range(1, model.njoints)]
    return {"name": description.name, "nq": model.nq, "nv": model.nv, "n_joints": model.njoints - 1,
            "joints": joints, "total_mass_kg": float(pin.computeTotalMass(model)),
            "feet_at_neutral_m": {f: data.oMf[model.getFrameId(f)].translation.tolist() for f in foot_frames}}


def table5(robot) -> dict:
    """Table 5 (inverse displacement, elbow down) computed vs printed, to the printed decimals."""
    from stridyn.strider import inverse_displacement
    from stridyn.strider.model.paper_data import PAPER_FEET, PAPER_POSE, TABLE5, TABLE5_DECIMALS

    angles = inverse_displacement(robot, PAPER_POSE, PAPER_FEET, elbow="down")
    deg = np.degrees(angles)
    rounded = np.array([[round(float(v), int(d)) for v, d in zip(rv, rd)] for rv, rd in zip(deg, TABLE5_DECIMALS)])
    match = np.abs(rounded - TABLE5) < 1e-9
    feet = robot.feet_world(robot.q_from(PAPER_POSE, angles))
    return {"printed_deg": TABLE5, "computed_deg": deg, "computed_rounded_deg": rounded, "decimals": TABLE5_DECIMALS,
            "match": match, "matched": int(match.sum()), "total": int(match.size),
            "foot_residual_m": float(np.linalg.norm(feet - PAPER_FEET, axis=1).max()), "angles_rad": angles}


def table6(robot) -> tuple[dict, list, list]:
    """Table 6 (2-2-2 forward displacement) computed vs printed.

    Returns:
        ``(report, solutions, rows)``: the JSON-ready comparison, the ``Solution``\\ s in the paper's
        row order (solutions the paper does not print last), and each one's printed row (or None).
    """
    from stridyn.strider import forward_displacement, sensed_from_angles
    from stridyn.strider.model.paper_data import PAPER_FEET, TABLE6_UNSENSED
    from stridyn.strider.paper.table6 import format_table6, paper_order, reproduce_table6, sensed_angles

    res = reproduce_table6(robot)
    result = forward_displacement(robot, sensed_from_angles(sensed_angles(robot), TABLE6_UNSENSED), PAPER_FEET)
    solutions, rows = paper_order(result, robot, table=res)
    values = np.array([r.match for r in res.rows])
    stability = np.array([r.stable == r.paper_stable for r in res.rows])
    out = {"n_total": res.n_total, "n_real": res.n_real, "paper_n_total": 16, "paper_n_real": len(res.rows),
           "rows": [jsonable(r) | {"ok": r.ok} for r in res.rows],
           "values_matched": int(values.sum()), "values_total": int(values.size),
           "stability_matched": int(stability.sum()), "stability_total": int(stability.size),
           "unmatched_solutions_deg": res.unmatched, "sensed_from": res.sensed_from,
           "max_loop_residual_m": float(np.max(res.loop_residuals)), "text": format_table6(res),
           "roots_deg": res.roots_deg,
           "solutions": [{"paper_row": row, "angles_deg": np.degrees(sol.angles), "pose": sol.pose,
                          "residual_m": sol.residual, "min_singular_value": sol.min_singular_value,
                          "stable": sol.stable, "reasons": sol.reasons}
                         for sol, row in zip(solutions, rows)]}
    return out, solutions, rows


def errata_summary(paper: str, n_samples: int, seed: int = 0) -> tuple[dict, list]:
    """Errata of one paper (``"wright"`` or ``"strider"``): counts, worst error, every record."""
    import importlib
    import importlib.util

    from stridyn.cli.errata import PAPERS
    from stridyn.errata import summary

    records = importlib.import_module(PAPERS[paper]).errata(n_samples=n_samples, seed=seed)
    return {"summary": summary(records), "n_samples": n_samples, "seed": seed,
            "records": [r.to_dict() for r in records]}, records


# --- text output ------------------------------------------------------------------------------------

def format_models(models: dict) -> str:
    lines = ["Models (Pinocchio, from the bundled Xacro; neutral configuration)"]
    for m in models.values():
        lines.append(f"  {m['name']}: {m['n_joints']} joints (nq={m['nq']}, nv={m['nv']}), "
                     f"total mass {m['total_mass_kg']:.4g} kg")
        lines.append("    joints: " + ", ".join(f"{j['name']} ({j['type'].replace('JointModel', '')})"
                                                 for j in m["joints"]))
        for frame, p in m["feet_at_neutral_m"].items():
            lines.append(f"    {frame} at ({p[0]:+.4f}, {p[1]:+.4f}, {p[2]:+.4f}) m")
    return "\n".join(lines)


def format_table5(t5: dict) -> str:
    lines = ["Table 5 (inverse displacement, elbow down) [deg]: printed | computed | match",
             f"  {'leg':>3}  {'printed Θ2, Θ3, Θ4':^28}  {'computed Θ2, Θ3, Θ4':^34}  match"]
    for i in range(3):
        pr = " ".join(f"{v:9.3f}" for v in t5["printed_deg"][i])
        co = " ".join(f"{v:11.5f}" for v in t5["computed_deg"][i])
        mk = "".join("=" if m else "x" for m in t5["match"][i])
        lines.append(f"  {i + 1:>3}  {pr}  {co}  {mk}")
    lines.append(f"  {t5['matched']}/{t5['total']} printed values reproduced to the printed decimals; "
                 f"feet on Table 4 footholds to {t5['foot_residual_m']:.1e} m (Pinocchio FK)")
    return "\n".join(lines)


def format_errata(paper: str, e: dict) -> str:
    s = e["summary"]
    worst = f"; worst {s['worst_entry']} (max abs error {s['worst_error']:.3g})" if s["wrong"] else ""
    return (f"Errata {paper}: {s['entries']} published entries checked ({e['n_samples']} samples each): "
            f"{s['ok']} ok, {s['wrong']} wrong, {s['missing']} missing{worst}")


def summary_items(report: dict) -> list[dict]:
    """One item per reproduced result: how many values/entries agree (``matched``) of ``total``."""
    items = []
    t5 = report["table5"]
    items.append({"item": "Table 5 values", "matched": t5["matched"], "total": t5["total"],
                  "unmatched": [f"leg {i + 1} Θ{j + 2}" for i in range(3) for j in range(3) if not t5["match"][i][j]]})
    t6 = report["table6"]
    counts = [(key, t6[key] == t6[f"paper_{key}"]) for key in ("n_total", "n_real")]
    items.append({"item": "Table 6 solution counts (16 total, 6 real)", "matched": sum(ok for _, ok in counts),
                  "total": len(counts), "unmatched": [key for key, ok in counts if not ok]})
    items.append({"item": "Table 6 values", "matched": t6["values_matched"], "total": t6["values_total"],
                  "unmatched": [f"row {r['number']} col {c + 1}" for r in t6["rows"]
                                for c, m in enumerate(r["match"]) if not m]})
    items.append({"item": "Table 6 stability", "matched": t6["stability_matched"], "total": t6["stability_total"],
                  "unmatched": [f"row {r['number']}" for r in t6["rows"] if r["stable"] != r["paper_stable"]]})
    for paper, e in report["errata"].items():
        s = e["summary"]
        items.append({"item": f"{paper} errata (published entries that agree with the reference)", "matched": s["ok"],
                      "total": s["entries"],
                      "unmatched": [r["entry"] for r in e["records"] if r["status"] != "ok"]})
    return items


def format_summary(items: list[dict]) -> str:
    w = max(len(i["item"]) for i in items)
    lines = ["Summary: what matched the papers and what did not"]
    for i in items:
        mark = "all match" if i["matched"] == i["total"] else f"{i['total'] - i['matched']} differ"
        extra = ""
        if i["unmatched"]:
            shown = ", ".join(i["unmatched"][:6]) + (", ..." if len(i["unmatched"]) > 6 else "")
            extra = f"  [{shown}]"
        lines.append(f"  {i['item']:<{w}}  {i['matched']:>4}/{i['total']:<4} {mark}{extra}")
    matched, total = sum(i["matched"] for i in items), sum(i["total"] for i in items)
    lines.append(f"  {'overall':<{w}}  {matched:>4}/{total:<4} ({total - matched} differ)")
    return "\n".join(lines)


# --- the run ------------------------------------------------------------------------------------------

def _demo_steps() -> dict[str, Callable]:
    """The :data:`DEMO_STEPS` functions, imported (a missing one is an error, not a skipped step)."""
    import importlib

    out = {}
    for name, target in DEMO_STEPS.items():
        modname, _, func = target.partition(":")
        out[name] = getattr(importlib.import_module(modname), func)
    return out


def written_since(start: float, *folders: Path) -> list[Path]:
    """Every file under ``folders`` modified at or after ``start`` (``time.time()`` [s]), each once,
    sorted: what a run wrote, whichever step wrote it (the demos write their own files)."""
    seen: dict[Path, None] = {}
    for folder in folders:
        for f in sorted(Path(folder).rglob("*")):
            # 1 s slack: some file systems keep modification times to the second
            if f.is_file() and f.stat().st_mtime >= start - 1.0:
                seen.setdefault(f, None)
    return sorted(seen, key=str)


def reproduce(out_dir: str | Path = "stridyn-out", figures_dir: str | Path = "stridyn-out/figures", *,
              quick: bool = False, progress: bool = True, echo: Callable[[str], None] | None = print) -> dict:
    """Run every step; print each result as it comes (through ``echo``); return the report.

    Args:
        out_dir: folder for the HTML scenes (created); ``stridyn-out`` by default, the command line's
            default output folder (``make demo`` keeps it).
        figures_dir: folder for the PNG figures (created); ``make demo`` passes ``docs/figures``.
        quick: fewer errata samples (:data:`ERRATA_SAMPLES`), same checks.
        progress: show a tqdm progress bar on stderr.
        echo: where the text goes (``None``: silent).

    Returns:
        The JSON-ready report: ``models``, ``table5``, ``table6``, ``errata``, ``figures``, ``scenes``,
        ``summary`` (items, matched, total), ``timings_s``.
    """
    from tqdm import tqdm

    from stridyn import __version__
    from stridyn.strider import Strider
    from stridyn.strider.model.paper_data import PAPER_FEET, PAPER_POSE, TABLE6_PRINTED
    from stridyn.viz import Scene, figures, scenes

    say = echo or (lambda _text: None)
    out_dir, figures_dir = Path(out_dir), Path(figures_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    figures_dir.mkdir(parents=True, exist_ok=True)
    n_samples = ERRATA_SAMPLES["quick" if quick else "full"]
    report: dict[str, Any] = {"stridyn_version": __version__, "quick": quick, "errata_samples": n_samples,
                              "timings_s": {}}
    demos = _demo_steps()
    steps = ["models", "table5", "table6", "errata wright", "errata strider", "figures", "scenes", *demos]
    say(f"reproduce: {len(steps)} steps ({', '.join(steps)}), errata on {n_samples} samples per entry; "
        f"figures -> {figures_dir}/, scenes and the demos' files -> {out_dir}/\n")
    bar = tqdm(total=len(steps), desc="reproduce", unit="step", disable=not progress, leave=False)
    t_all, wall_start = time.perf_counter(), time.time()

    def step(name: str):
        bar.set_postfix_str(name)
        return time.perf_counter()

    def done(name: str, t0: float, text: str | None = None):
        report["timings_s"][name] = time.perf_counter() - t0
        bar.update(1)
        if text:
            bar.clear()
            say(text + "\n")

    t0 = step("models")
    strider = Strider()
    wright = scenes.wright_description()
    report["models"] = {"wright": model_summary(wright, FOOT_FRAMES["wright"]),
                        "strider": model_summary(strider.description, FOOT_FRAMES["strider"])}
    done("models", t0, format_models(report["models"]))

    t0 = step("table5")
    report["table5"] = table5(strider)
    done("table5", t0, format_table5(report["table5"]))

    t0 = step("table6")
    report["table6"], solutions, rows = table6(strider)
    done("table6", t0, report["table6"]["text"])

    report["errata"] = {}
    records = {}
    for paper in ("wright", "strider"):
        t0 = step(f"errata {paper}")
        report["errata"][paper], records[paper] = errata_summary(paper, n_samples)
        done(f"errata {paper}", t0, format_errata(paper, report["errata"][paper]))

    t0 = step("figures")
    titles = [scenes.solution_title(k, row, sol, paper=True) for k, (row, sol) in enumerate(zip(rows, solutions), 1)]
    report["figures"] = {
        "errata": figures.errata_figure(records, figures_dir / FIGURES["errata"]),
        "table6": figures.strider_postures_figure(strider, solutions, PAPER_FEET,
                                                  figures_dir / FIGURES["table6"], titles=titles),
        "roots": figures.degree16_roots_figure(report["table6"]["roots_deg"], figures_dir / FIGURES["roots"],
                                               printed_deg=TABLE6_PRINTED),
        "wright_ik": figures.wright_ik_branches_figure(None, figures_dir / FIGURES["wright_ik"]),
    }
    done("figures", t0, "Figures: " + ", ".join(str(p) for p in report["figures"].values()))

    t0 = step("scenes")
    html = {}
    scene = Scene()
    labels = [scenes.solution_title(k, row, sol, paper=True, reason=False)
              for k, (row, sol) in enumerate(zip(rows, solutions), 1)]
    scenes.show_solutions(scene, strider, solutions, PAPER_FEET, labels=labels)
    scene.set_title("STriDER, Table 6: the 2-2-2 forward displacement solutions",
                    "numbered as the paper's rows; green stable, red unstable; see-through ground")
    html["table6"] = scene.save_html(out_dir / SCENES["table6"])
    scene = Scene()
    scenes.show_strider(scene, strider, PAPER_POSE, report["table5"]["angles_rad"], PAPER_FEET)
    scene.set_title("STriDER at the paper's pose (Table 3) on the footholds of Table 4",
                    "joint angles of Table 5 (inverse displacement, elbow down)")
    html["table5"] = scene.save_html(out_dir / SCENES["table5"])
    scene = Scene()
    scenes.animate_wright_ik(scene)
    scene.set_title("Wright's leg following an IK stepping path", "corrected eq 43, LegParameters.example()")
    html["wright_ik"] = scene.save_html(out_dir / SCENES["wright_ik"])
    report["scenes"] = html
    done("scenes", t0, "HTML scenes (open offline in a browser): " + ", ".join(str(p) for p in html.values()))

    report["demos"] = {}
    for name, fn in demos.items():
        t0 = step(name)
        report["demos"][name], text = fn(out_dir, figures_dir, quick=quick)
        done(name, t0, text)
    bar.close()

    items = summary_items(jsonable(report))
    report["summary"] = {"items": items, "matched": sum(i["matched"] for i in items),
                         "total": sum(i["total"] for i in items)}
    report["timings_s"]["total"] = time.perf_counter() - t_all
    report["files"] = [str(f) for f in written_since(wall_start, out_dir, figures_dir)]
    say(format_summary(items))
    say(f"Files written ({len(report['files'])}):\n" + "\n".join(f"  {f}" for f in report["files"]))
    say(f"(done in {report['timings_s']['total']:.1f} s)")
    return jsonable(report)
