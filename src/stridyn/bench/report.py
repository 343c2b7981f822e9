"""Text tables, the JSON file and the scaling plot of a benchmark :class:`~stridyn.bench.runner.Report`."""

from __future__ import annotations

import json
import math
from pathlib import Path

from stridyn.errors import StridynError


def format_time(seconds: float) -> str:
    """``1.23 us``-style text for a duration [s] (ns, us, ms or s, three significant digits)."""
    if not math.isfinite(seconds):
        return str(seconds)
    for scale, unit in ((1.0, "s"), (1e-3, "ms"), (1e-6, "us"), (1e-9, "ns")):
        if abs(seconds) >= scale or unit == "ns":
            return f"{seconds / scale:.3g} {unit}"
    return f"{seconds:.3g} s"  # pragma: no cover


def format_rate(per_s: float) -> str:
    """``1.2M/s``-style text for a rate [1/s]."""
    for scale, suffix in ((1e9, "G"), (1e6, "M"), (1e3, "k")):
        if per_s >= scale:
            return f"{per_s / scale:.3g}{suffix}/s"
    return f"{per_s:.3g}/s"


def _grid(header: list[str], rows: list[list[str]], right: set[int]) -> list[str]:
    widths = [max(len(header[i]), *(len(r[i]) for r in rows)) if rows else len(header[i]) for i in range(len(header))]

    def line(cells):
        return "  ".join(c.rjust(w) if i in right else c.ljust(w) for i, (c, w) in enumerate(zip(cells, widths))).rstrip()
    return [line(header), line(["-" * w for w in widths]), *(line(r) for r in rows)]


def machine_lines(machine: dict) -> list[str]:
    """Three header lines: CPU and cores, library versions, BLAS and the OpenBLAS environment."""
    v = machine["versions"]
    blas = ", ".join(f"{b.get('internal_api')} {b.get('version')}" for b in machine.get("blas", [])[:1]) or "unknown"
    env = " ".join(f"{k}={val}" for k, val in machine.get("env", {}).items()) or "none"
    return [f"machine: {machine['cpu']}, {machine['cores']} cores ({machine['cores_usable']} usable), "
            f"{machine['platform']}",
            f"python {machine['python']}, numpy {v['numpy']}, scipy {v['scipy']}, pinocchio {v['pinocchio']}, "
            f"example-robot-data {v['example-robot-data']}, stridyn {v['stridyn']}",
            f"BLAS: {blas}; OpenBLAS/OMP environment: {env}"]


def format_report(report) -> str:
    """The whole report as text: machine, cases, ratios, targets, extra tables, scaling."""
    out = [f"stridyn bench ({report.mode} run, {report.started}, {report.duration_s:.0f} s)", *machine_lines(report.machine),
           ""]
    rows = []
    for r in report.results:
        c = r.case
        if r.ok:
            pc, pu = r.per_call, r.per_unit
            rows.append([c.name, format_time(pc.median), f"{100 * pc.relative_iqr:.0f}%",
                         f"{format_time(pu.median)}/{c.unit}" if c.units != 1 or c.unit != "call" else "",
                         format_rate(c.units / pc.median) if c.unit != "call" else format_rate(1 / pc.median),
                         str(pc.n), f"x{r.calls_per_sample}"])
        else:
            rows.append([c.name, r.status.upper(), "", "", "", "", r.reason[:90]])
    out += _grid(["case", "median/call", "IQR", "per unit", "throughput", "n", "loops / note"], rows, {1, 2, 3, 4, 5})
    if report.ratios or report.missing_ratios:
        out += ["", "Ratios (baseline time per unit / case time per unit; > 1 = case faster; range from quartiles)"]
        rrows = [[x["name"], f"{x['value']:.3g}x", f"{x['low']:.3g}..{x['high']:.3g}", x["description"]]
                 for x in report.ratios]
        rrows += [[x["name"], "n/a", "", f"unavailable: {x['reason']}"] for x in report.missing_ratios]
        out += _grid(["ratio", "value", "range", "meaning"], rrows, {1})
    if report.verdicts:
        out += ["", "Targets"]
        width = max(11, *(len(v.status) for _, v in report.verdicts))
        out += [f"  [{v.status.upper():^{width}}] {t.description}: {v.detail}" for t, v in report.verdicts]
    for table in report.tables:
        out += ["", table.title]
        out += _grid(list(table.columns), [[_cell(x) for x in row] for row in table.rows],
                     set(range(1, len(table.columns))))
        if table.note:
            out.append(table.note)
    curves = report.scaling()
    if curves:
        out += ["", "Scaling (median time per call, and per unit, vs batch size N)"]
        srows = [[path, str(p["N"]), format_time(p["per_call_s"]), format_time(p["per_unit_s"])]
                 for path, pts in curves.items() for p in pts]
        out += _grid(["batched path", "N", "per call", "per unit"], srows, {1, 2, 3})
    return "\n".join(out)


def _cell(x) -> str:
    if isinstance(x, float):
        return f"{x:.3g}"
    return str(x)


def _finite(obj):
    """JSON has no NaN/inf: a non-finite number (e.g. a recall over no solution) becomes ``null``."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    if hasattr(obj, "tolist") and hasattr(obj, "dtype"):  # numpy array or scalar
        return _finite(obj.tolist())
    return obj


def write_json(report, path: str | Path) -> Path:
    """Write the report as JSON (schema ``stridyn-bench/1``); non-finite numbers are written as ``null``.

    Raises:
        StridynError: the file cannot be written (the path is named).
    """
    path = Path(path)
    try:
        path.write_text(json.dumps(_finite(report.to_dict()), indent=1, allow_nan=False) + "\n")
    except OSError as exc:
        raise StridynError(f"cannot write benchmark results to {str(path)!r}: {exc.strerror}", str(path)) from None
    return path


def plot_scaling(report, path: str | Path) -> Path | None:
    """Log-log plot of time per unit against batch size for each batched path; ``None`` if no curve.

    Raises:
        StridynError: the file cannot be written.
    """
    curves = report.scaling()
    if not curves:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for name, pts in curves.items():
        n = [p["N"] for p in pts]
        axes[0].loglog(n, [p["per_call_s"] for p in pts], "o-", label=name)
        axes[1].loglog(n, [p["per_unit_s"] for p in pts], "o-", label=name)
    axes[0].set(xlabel="batch size N", ylabel="median time per call [s]", title="Cost of one batched call")
    axes[1].set(xlabel="batch size N", ylabel="median time per item [s]", title="Cost per item (amortised)")
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
    axes[1].legend(fontsize=7)
    fig.suptitle(f"stridyn bench scaling ({report.mode} run, {report.machine['cpu']}, {report.started})", fontsize=9)
    fig.tight_layout()
    path = Path(path)
    try:
        fig.savefig(path, dpi=110, metadata={"Software": None})
    except OSError as exc:
        raise StridynError(f"cannot write the scaling plot to {str(path)!r}: {exc.strerror}", str(path)) from None
    finally:
        plt.close(fig)
    return path
