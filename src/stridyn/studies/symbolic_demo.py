"""``make demo`` step "equation generator": Wright's leg and solo12's FL leg generated from their
descriptions, compared with Pinocchio, and a hand-derived table checked entry by entry.

For Wright's leg (a random leg of the Xacro, as the errata sample them) the paper's printed H, B and
A entries are checked by :func:`stridyn.symbolic.check`; for solo12's FL leg the generated entries
themselves, with one planted error, are — the check must flag exactly that entry.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from stridyn.errata import summary


def _leg_report(source, tip: str, *, root: str | None = None, samples: int = 10) -> tuple[dict, object]:
    from stridyn.symbolic import derive
    from stridyn.symbolic.table_check import random_states
    from stridyn.symbolic.reference import reference, relative_errors

    der = derive(source, tip, root=root)
    t0 = time.perf_counter()
    f = der.compile("numpy")  # a handful of states: the readable path, no compiler start-up
    q, qd, base = random_states(der, samples, 0)
    out = f(q, qd, base)
    first = time.perf_counter() - t0
    err = relative_errors(out, reference(der.chain, q, qd, base))
    entries = der.entries()
    return {"robot": der.chain.description.name, "root": der.chain.root, "tip": tip, "joints": list(der.joints),
            "generation_s": der.seconds, "numpy_module_and_first_call_s": first, "entries": len(entries),
            "nonzero_entries": sum(1 for v in entries.values() if v != 0),
            "max_rel_error_vs_pinocchio": max(err.values())}, der


def demo(out_dir: Path, figures_dir: Path, *, quick: bool) -> tuple[dict, str]:
    """Generate, compare and check both legs; write ``<out_dir>/solo12_fl_leg.py`` (standalone module).

    Args:
        out_dir: folder for the generated module.
        figures_dir: unused (no figure).
        quick: fewer random states.

    Returns:
        (JSON-ready report, text to print).
    """
    from stridyn import descriptions
    from stridyn.symbolic.table_check import check
    from stridyn.wright import LegParameters
    from stridyn.wright.errata import generator_table

    samples = 4 if quick else 10
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    params = LegParameters.random(np.random.default_rng(0))
    wright_leg = descriptions.load("wright", params.xacro_overrides())
    wright, wder = _leg_report(wright_leg, "foot", root="e0", samples=samples)
    table, definitions = generator_table("published", params)
    records = check(table, wright_leg, "foot", root="e0", definitions=definitions, samples=samples, derivation=wder)
    wright["published_table_check"] = summary(records)
    wright["published_wrong_or_missing"] = [r.entry for r in records if r.status != "ok"]

    solo, sder = _leg_report("solo12", "FL_FOOT", samples=samples)
    planted = {k: str(v) for k, v in sder.entries().items() if k.startswith(("H", "A"))}
    planted["H[2,3]"] += " + 0.01*sin(q3)"
    srec = check(planted, "solo12", "FL_FOOT", samples=samples, derivation=sder)
    solo["planted_error_check"] = summary(srec)
    solo["flagged"] = [r.entry for r in srec if r.status != "ok"]
    module = sder.to_python(out_dir / "solo12_fl_leg.py")
    solo["module"] = module.name

    lines = []
    for rep in (wright, solo):
        lines.append(f"  {rep['robot']} {rep['root']} -> {rep['tip']}: {len(rep['joints'])} joints, generated in "
                     f"{rep['generation_s']:.2f} s, {rep['entries']} entries ({rep['nonzero_entries']} non-zero), "
                     f"max rel. error vs Pinocchio {rep['max_rel_error_vs_pinocchio']:.1e}")
    s = wright["published_table_check"]
    lines.append(f"  Wright's printed H, B, A checked on a random leg: {s['ok']} ok, {s['wrong']} wrong, "
                 f"{s['missing']} missing ({', '.join(wright['published_wrong_or_missing'])}; B columns in the "
                 "generator's product order)")
    lines.append(f"  solo12 FL entries with one planted error: flagged {', '.join(solo['flagged'])}; "
                 f"module written to {module}")
    return {"wright": wright, "solo12_fl": solo}, "\n".join(lines)
