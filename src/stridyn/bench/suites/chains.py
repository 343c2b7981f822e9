"""Chains: the generated equations against chain length, 3 to 10 joints (issue 20, item 5).

For real chains of example-robot-data (solo12's FL leg, 3 joints; ur5, 6; xarm7, 7) and chains with
generic (not axis-aligned) joint frames built here (3, 6, 7 and 10 joints, random origins, axes and
inertias), each chain is timed six ways: Pinocchio's bare calls (``crba``, three ``rnea``, one frame
Jacobian) on a model holding **only the chain's joints** (``pin.buildReducedModel``, every other joint
locked at neutral), the generated code's default call (no B, which Pinocchio's calls do not compute
either) as one scalar call into reused outputs, one scalar call with fresh arrays, and one batched call
over N = 10⁴, and the scalar and batched calls with B (``with_B=True``); and once cold, in a fresh
process with an empty cache: the derivation, the compile (C extension), the first call, and the code size. :func:`plot` draws these
against n (``benchmarks/bench_chains.py`` writes the figure beside the JSON).
"""

from __future__ import annotations

import functools
import json
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path

import numpy as np

from stridyn.bench.harness import Case, Ratio, Target, Verdict
from stridyn.bench.suite import Suite, Table
from stridyn.bench.suites.peers import _POOL, TARGET_N, _call, generated_states

#: chain id -> (source, tip, joints); "generic<n>" sources are built by generic_chain_urdf
CHAINS = {"solo12_fl": ("solo12", "FL_FOOT", 3), "generic3": ("generic3", "tip", 3), "ur5": ("ur5", "tool0", 6),
          "generic6": ("generic6", "tip", 6), "xarm7": ("xarm7", "link7", 7), "generic7": ("generic7", "tip", 7),
          "generic10": ("generic10", "tip", 10)}
SCALAR_TARGET, BATCH_TARGET, GROWTH_TARGET, ARM_S = 0.5, 0.2, 8.0, 60.0


def generic_chain_urdf(n: int, seed: int = 0) -> str:
    """A serial chain of ``n`` revolute joints (every fourth prismatic) whose joint origins, frames,
    axes, centres of mass and inertias are all random (none axis-aligned): the generator's worst case."""
    rng = np.random.default_rng(seed)

    def vec(scale):
        return " ".join(f"{x:.6f}" for x in rng.uniform(-scale, scale, 3))

    def inertial():
        d = rng.uniform(0.01, 0.02, 3)  # principal moments within a factor 2: the triangle inequality holds
        off = rng.uniform(-0.0005, 0.0005, 3)
        return (f'<inertial><origin xyz="{vec(0.05)}" rpy="{vec(1.0)}"/><mass value="{rng.uniform(0.5, 3):.4f}"/>'
                f'<inertia ixx="{d[0]:.6f}" ixy="{off[0]:.6f}" ixz="{off[1]:.6f}" iyy="{d[1]:.6f}" iyz="{off[2]:.6f}" '
                f'izz="{d[2]:.6f}"/></inertial>')

    links = [f'<link name="base">{inertial()}</link>']
    joints = []
    for k in range(1, n + 1):
        links.append(f'<link name="l{k}">{inertial()}</link>')
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        kind = "prismatic" if k % 4 == 0 else "revolute"
        joints.append(f'<joint name="j{k}" type="{kind}"><parent link="{"base" if k == 1 else f"l{k - 1}"}"/>'
                      f'<child link="l{k}"/><origin xyz="{vec(0.2)}" rpy="{vec(1.5)}"/>'
                      f'<axis xyz="{axis[0]:.6f} {axis[1]:.6f} {axis[2]:.6f}"/>'
                      f'<limit lower="-3" upper="3" effort="10" velocity="10"/></joint>')
    links.append('<link name="tip"/>')
    joints.append(f'<joint name="tip_fixed" type="fixed"><parent link="l{n}"/><child link="tip"/>'
                  f'<origin xyz="{vec(0.1)}" rpy="{vec(1.0)}"/></joint>')
    return f'<?xml version="1.0"?>\n<robot name="generic{n}">\n' + "\n".join(links + joints) + "\n</robot>\n"


def source_of(chain_id: str, folder: Path) -> str:
    """The chain's source for :func:`stridyn.load`: a robot name, or a generic chain's URDF written to ``folder``."""
    source = CHAINS[chain_id][0]
    if source.startswith("generic"):
        path = Path(folder) / f"{source}.urdf"
        if not path.exists():
            path.write_text(generic_chain_urdf(int(source[len("generic"):])))
        return str(path)
    return source


@functools.lru_cache(maxsize=None)
def _folder() -> Path:
    return Path(tempfile.mkdtemp(prefix="stridyn-chains-"))


@functools.lru_cache(maxsize=None)
def _chain(chain_id: str):
    return generated_states(source_of(chain_id, _folder()), CHAINS[chain_id][1])


def _generated_setup(chain_id: str, mode: str, with_B: bool = False):
    """mode "reuse": one state into reused outputs; "fresh": one state, new arrays; "batch": N states;
    ``with_B``: B too (the default call leaves it out)."""
    def setup():
        f, chain, q, qd, base, one = _chain(chain_id)
        out = None if mode == "fresh" else f.allocate(TARGET_N if mode == "batch" else None, with_B=with_B)
        call = (lambda i: f(q, qd, base, out=out)) if mode == "batch" else (lambda i: f(q[i], qd[i], one[i], out=out))
        return {"f": call, "i": 0, "id": chain_id}
    return setup


def _agreement(state) -> dict:
    from stridyn.symbolic import BaseState
    from stridyn.symbolic.reference import reference, relative_errors

    f, chain, q, qd, base, _ = _chain(state["id"])
    b = BaseState(base.rotation[:8], base.omega[:8], base.alpha[:8], base.accel[:8])
    err = relative_errors(f(q[:8], qd[:8], b, with_B=True), reference(chain, q[:8], qd[:8], b, with_B=True),
                          ("H", "coriolis", "gravity", "A", "d", "B", "G"))
    return {"max_rel_error_vs_pinocchio": max(err.values()), "n": f.n}


def reduced_model(chain):
    """Pinocchio's model of only the chain's joints: every other joint (free flyer included) locked at neutral."""
    import pinocchio as pin

    model = chain.description.model
    keep = {j.pin_id for j in chain.joints}
    lock = [j for j in range(1, model.njoints) if j not in keep]
    return pin.buildReducedModel(model, lock, pin.neutral(model)) if lock else model


def _pinocchio_setup(chain_id: str):
    def setup():
        import pinocchio as pin

        f, chain, q, qd, base, one = _chain(chain_id)
        model = reduced_model(chain)
        data = model.createData()
        fid = model.getFrameId(chain.tip)
        qs = []
        for i in range(_POOL):
            qf = pin.neutral(model)
            for k, jt in enumerate(chain.joints):
                jm = model.joints[model.getJointId(jt.name)]
                if jm.nq == 2:
                    qf[jm.idx_q:jm.idx_q + 2] = np.cos(q[i, k]), np.sin(q[i, k])
                else:
                    qf[jm.idx_q] = q[i, k]
            qs.append(qf)
        v = [qd[i].copy() for i in range(_POOL)]
        a = [np.random.default_rng(i).normal(size=model.nv) for i in range(_POOL)]
        z = np.zeros(model.nv)

        def run(i):
            pin.crba(model, data, qs[i])  # H
            pin.rnea(model, data, qs[i], z, z)  # gravity
            pin.rnea(model, data, qs[i], v[i], z)  # + coriolis
            pin.rnea(model, data, qs[i], v[i], a[i])  # a third pass, as the body-motion term costs the full robot
            pin.computeFrameJacobian(model, data, qs[i], fid, pin.LOCAL)  # A
        return {"f": run, "i": 0}
    return setup


_COLD = textwrap.dedent("""
    import json, sys, time
    t0 = time.perf_counter()
    import numpy as np
    from stridyn.symbolic import derive
    from stridyn.symbolic import emit
    source, tip = sys.argv[1:3]
    t1 = time.perf_counter()
    der = derive(source, tip)
    t2 = time.perf_counter()
    f = der.compile()
    t3 = time.perf_counter()
    q = np.zeros(f.n)
    f(q, q)
    t4 = time.perf_counter()
    lines, outs = emit.body(der)
    print(json.dumps({"import_s": t1 - t0, "derive_s": t2 - t1, "compile_s": t3 - t2, "first_call_s": t4 - t3,
                      "temporaries": len(lines), "so_bytes": f.path.with_suffix(".so").stat().st_size,
                      "python_bytes": f.path.stat().st_size, "n": der.n}))
""")


def _cold_setup(chain_id: str):
    def setup():
        return {"id": chain_id, "source": source_of(chain_id, _folder()), "tip": CHAINS[chain_id][1]}
    return setup


def _cold_run(state):
    import os

    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "STRIDYN_CACHE_DIR": tmp}
        proc = subprocess.run([sys.executable, "-c", _COLD, state["source"], state["tip"]], capture_output=True,
                              text=True, env=env, timeout=3000)
    if proc.returncode != 0:
        raise RuntimeError(proc.stderr.strip().splitlines()[-1] if proc.stderr.strip() else "cold start failed")
    state["cold"] = json.loads(proc.stdout)


def _collect_cold(state):
    return state["cold"]


def cases() -> list[Case]:
    """Per chain: Pinocchio (reduced model), generated scalar (reused, fresh) and batched; cold start."""
    out = []
    for cid, (_, _, n) in CHAINS.items():
        p = {"chain": cid, "joints": n}
        out += [
            Case(f"chains.{cid}.pinocchio.single", f"Pinocchio crba + 3 rnea + frame Jacobian, {cid} only",
                 _pinocchio_setup(cid), _call, unit="config", params=p),
            Case(f"chains.{cid}.generated.single", f"generated, one state into reused outputs, {cid}",
                 _generated_setup(cid, "reuse"), _call, unit="config", params=p, collect=_agreement),
            Case(f"chains.{cid}.generated.single_fresh", f"generated, one state, fresh arrays, {cid}",
                 _generated_setup(cid, "fresh"), _call, unit="config", params=p),
            Case(f"chains.{cid}.generated.n{TARGET_N}", f"generated, batched N={TARGET_N}, {cid}",
                 _generated_setup(cid, "batch"), _call, units=TARGET_N, unit="config", params={**p, "N": TARGET_N},
                 repeats=5, repeats_quick=3),
            Case(f"chains.{cid}.generated.single_with_B", f"generated with B, one state into reused outputs, {cid}",
                 _generated_setup(cid, "reuse", True), _call, unit="config", params=p),
            Case(f"chains.{cid}.generated.n{TARGET_N}_with_B", f"generated with B, batched N={TARGET_N}, {cid}",
                 _generated_setup(cid, "batch", True), _call, units=TARGET_N, unit="config",
                 params={**p, "N": TARGET_N}, repeats=5, repeats_quick=3),
            Case(f"chains.{cid}.cold", f"fresh process, empty cache: derive + compile + first call, {cid}",
                 _cold_setup(cid), _cold_run, unit="run", params=p, calls_per_sample=1, repeats=1,
                 collect=_collect_cold),
        ]
    return out


def ratios() -> list[Ratio]:
    """Generated (reused, fresh, batched per config) vs Pinocchio's bare calls on the reduced model."""
    out = []
    for cid in CHAINS:
        base = f"chains.{cid}.pinocchio.single"
        for case, what in (("generated.single", "scalar, reused outputs"), ("generated.single_fresh", "scalar, fresh"),
                           (f"generated.n{TARGET_N}", f"batched N={TARGET_N} per config"),
                           ("generated.single_with_B", "scalar with B, reused outputs"),
                           (f"generated.n{TARGET_N}_with_B", f"batched N={TARGET_N} with B per config")):
            out.append(Ratio(f"chains.{cid}.{case.replace('generated.', 'generated_vs_pinocchio.')}",
                             f"chains.{cid}.{case}", base, f"generated {what} vs Pinocchio bare calls, {cid}"))
    return out


def _every_chain(case: str, limit: float):
    def judge(results) -> Verdict:
        worst, text = 0.0, []
        for cid in CHAINS:
            a, b = results.get(f"chains.{cid}.{case}"), results.get(f"chains.{cid}.pinocchio.single")
            if a is None or b is None or not (a.ok and b.ok):
                continue
            r = a.per_unit.median / b.per_unit.median
            worst = max(worst, r)
            text.append(f"{cid} {r:.2f}x")
        return Verdict("met" if text and worst <= limit else "not met", f"{'; '.join(text)} (need <= {limit:g}x)")
    return judge


def _cold_total(results, cid):
    r = results.get(f"chains.{cid}.cold")
    return None if r is None or not r.ok else r.extra["derive_s"] + r.extra["compile_s"]


def _judge_growth(results) -> Verdict:
    a, b = _cold_total(results, "generic7"), _cold_total(results, "generic3")
    if a is None or b is None:
        return Verdict("not met", "generic3 / generic7 cold runs missing")
    return Verdict("met" if a / b <= GROWTH_TARGET else "not met",
                   f"{a / b:.2f}x ({a:.1f} vs {b:.1f} s derive + compile; need <= {GROWTH_TARGET:g}x)")


def _judge_arm(results) -> Verdict:
    t = _cold_total(results, "xarm7")
    if t is None:
        return Verdict("not met", "xarm7 cold run missing")
    return Verdict("met" if t <= ARM_S else "not met", f"{t:.1f} s derive + compile, xarm7 (need <= {ARM_S:g} s)")


def targets() -> list[Target]:
    """Issue 20: scalar <= 0.5x (reused and fresh) and batched <= 0.2x at every length; generic 7-joint
    derive + compile <= 8x the 3-joint one; a 7-joint arm <= 60 s."""
    cold = tuple(f"chains.{c}.cold" for c in CHAINS)
    return [Target("chains.scalar_half", f"scalar (reused outputs) <= {SCALAR_TARGET}x at every length", cold,
                   _every_chain("generated.single", SCALAR_TARGET)),
            Target("chains.scalar_fresh_half", f"scalar (fresh arrays) <= {SCALAR_TARGET}x at every length", cold,
                   _every_chain("generated.single_fresh", SCALAR_TARGET)),
            Target("chains.batched_fifth", f"batched N={TARGET_N} <= {BATCH_TARGET}x per config at every length", cold,
                   _every_chain(f"generated.n{TARGET_N}", BATCH_TARGET)),
            Target("chains.generic_growth", "generic frames: 7-joint derive + compile <= 8x the 3-joint one",
                   ("chains.generic7.cold", "chains.generic3.cold"), _judge_growth),
            Target("chains.arm_60s", "a 7-joint arm (xarm7) derive + compile <= 60 s", ("chains.xarm7.cold",),
                   _judge_arm)]


def rows(results) -> list[dict]:
    """One record per chain that ran: n, cold-start times and sizes, per-call ratios."""
    out = []
    for cid, (_, _, n) in CHAINS.items():
        rec = {"chain": cid, "n": n}
        cold = results.get(f"chains.{cid}.cold")
        if cold is not None and cold.ok:
            rec.update({k: cold.extra[k] for k in ("derive_s", "compile_s", "first_call_s", "temporaries",
                                                     "so_bytes", "python_bytes")})
        base = results.get(f"chains.{cid}.pinocchio.single")
        for key, case in (("scalar", "generated.single"), ("fresh", "generated.single_fresh"),
                          ("batched", f"generated.n{TARGET_N}"), ("scalar_B", "generated.single_with_B"),
                          ("batched_B", f"generated.n{TARGET_N}_with_B")):
            r = results.get(f"chains.{cid}.{case}")
            if r is not None and r.ok and base is not None and base.ok:
                rec[key] = r.per_unit.median / base.per_unit.median
        out.append(rec)
    return out


def tables(results) -> list[Table]:
    """Per chain: n, derive / compile / first call [s], temporaries, C size, ratios to Pinocchio."""
    rs = rows(results)

    def fmt(x, d=3):
        return "" if x is None else round(x, d)

    body = tuple((r["chain"], r["n"], fmt(r.get("derive_s"), 2), fmt(r.get("compile_s"), 2),
                  fmt(r.get("first_call_s"), 4), r.get("temporaries", ""), r.get("python_bytes", ""),
                  fmt(r.get("scalar")), fmt(r.get("fresh")), fmt(r.get("batched")), fmt(r.get("scalar_B")),
                  fmt(r.get("batched_B"))) for r in rs)
    cols = ("chain", "n", "derive s", "compile s", "first call s", "temporaries", "module bytes", "scalar x", "fresh x",
            "batched x", "scalar B x", "batched B x")
    return [Table("chains: cost against chain length", cols, body,
                  "ratios: generated per config / Pinocchio bare calls on the chain-only model, same run; "
                  "B x: the call with B (with_B=True)")]


def plot(report_json: str | Path, path: str | Path) -> Path | None:
    """Figure of a bench JSON's chains results against n: cold-start seconds and code size (left), per-call
    ratios to Pinocchio (right). None when the JSON has no chains table."""
    data = json.loads(Path(report_json).read_text())
    tables_ = [t for t in data.get("tables", []) if t.get("title") == "chains: cost against chain length"]
    if not tables_:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cols = tables_[0]["columns"]
    recs = [dict(zip(cols, r)) for r in tables_[0]["rows"]]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for kind, marker in (("generic", "o-"), ("real", "s--")):
        sel = sorted((r for r in recs if r["chain"].startswith("generic") == (kind == "generic")), key=lambda r: r["n"])
        ns = [r["n"] for r in sel]
        for key, label in (("derive s", "derive"), ("compile s", "compile (C)")):
            if all(r[key] != "" for r in sel) and sel:
                axes[0].plot(ns, [r[key] for r in sel], marker, label=f"{label}, {kind}")
        for key, label in (("scalar x", "scalar"), ("fresh x", "scalar, fresh"), ("batched x", "batched"),
                           ("scalar B x", "scalar with B"), ("batched B x", "batched with B")):
            if all(r.get(key, "") != "" for r in sel) and sel:  # the B columns: absent in older reports
                axes[1].plot(ns, [r[key] for r in sel], marker, label=f"{label}, {kind}")
    axes[0].set(xlabel="joints n", ylabel="seconds (fresh process)", title="Derivation and compile")
    axes[1].axhline(0.5, color="grey", lw=0.8)
    axes[1].axhline(0.2, color="grey", lw=0.8, ls=":")
    axes[1].set(xlabel="joints n", ylabel="time / Pinocchio bare calls", title="Per call vs Pinocchio (chain only)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)
    return path


SUITE = Suite("chains", "generated equations against chain length (3-10 joints), vs Pinocchio on the chain only",
              cases, ratios, targets, tables)
