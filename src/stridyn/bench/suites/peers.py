"""Peers: the generated closed-form equations against Pinocchio and MuJoCo on the same leg and states.

For Wright's leg and solo12's FL leg, every peer computes the same quantities at the same states:
H, the coriolis and gravity torques, the tip Jacobian and (Pinocchio and generated code, body moving
and tilted) the body-motion torque d, on like-for-like models: Pinocchio and MuJoCo get the chain's
joints only (:func:`chain_model`: the other joints locked by ``pin.buildReducedModel``;
:func:`chain_urdf`: the other branches removed), as the generated leg has them; the whole-robot
Pinocchio time of solo12 is kept as context. Pinocchio makes the bare calls (``crba``, three ``rnea`` —
gravity, body still, body moving — and one frame Jacobian); the generated code is timed as one scalar
call (into reused outputs, as Pinocchio writes into its ``data``, and returning fresh arrays) and one
batched call over N = 10^4; MuJoCo (``pip install stridyn[peers]``; body fixed, so no d) loads the URDF
with ``<compiler inertiafromgeom="false" discardvisual="true" fusestatic="false"/>`` and its geometry
removed (meshes are not needed for dynamics). Each case's agreement with Pinocchio is in its extras
and in the table beside its time. Cold start: derivation time, first call with numba compiling, and a
fresh process loading the module and machine code from the on-disk cache.
"""

from __future__ import annotations

import functools
import json
import re
import subprocess
import sys
import tempfile
import textwrap

import numpy as np

from stridyn.bench.harness import Case, Ratio, Target, Unavailable, Verdict
from stridyn.bench.suite import Suite, Table
from stridyn.studies.mujoco_plant import mujoco_urdf  # the one MuJoCo loader of these URDFs

#: leg id -> (source, tip)
LEGS = {"wright": ("wright", "foot"), "solo12_fl": ("solo12", "FL_FOOT")}
TARGET_N = 10_000
_POOL = 64
SCALAR_TARGET, BATCH_TARGET, WRIGHT_EOM_US = 0.5, 0.2, 20.0
GENERATION_S = {"numeric": 30.0, "symbolic": 120.0}


def generated_states(source, tip: str):
    """The compiled equations of ``source``'s chain to ``tip``, its :class:`~stridyn.symbolic.chain.Chain`,
    :data:`TARGET_N` random states (q, qd, batched base) and :data:`_POOL` single base states."""
    from stridyn.symbolic import BaseState, generated
    from stridyn.symbolic.chain import load_chain
    from stridyn.symbolic.table_check import random_states

    f = generated(source, tip)
    chain = load_chain(source, tip)

    class _D:  # what random_states needs of a derivation
        n = len(chain.joints)

    _D.chain = chain
    q, qd, base = random_states(_D, TARGET_N, 1)
    one = [BaseState(base.rotation[i], base.omega[i], base.alpha[i], base.accel[i]) for i in range(_POOL)]
    return f, chain, q, qd, base, one


@functools.lru_cache(maxsize=None)
def _leg(leg: str):
    return generated_states(*LEGS[leg])


def _agreement(leg: str, n: int = 16, at_rest: bool = False) -> dict:
    """Largest relative error of the generated code vs Pinocchio over n of the benchmark states."""
    from stridyn.symbolic import BaseState
    from stridyn.symbolic.reference import reference, relative_errors

    f, chain, q, qd, base, _ = _leg(leg)
    b = BaseState() if at_rest else BaseState(base.rotation[:n], base.omega[:n], base.alpha[:n], base.accel[:n])
    err = relative_errors(f(q[:n], qd[:n], b), reference(chain, q[:n], qd[:n], b))
    return {"max_rel_error_vs_pinocchio": max(err.values()), "errors": err}


# --- generated code ---------------------------------------------------------------------------------

def _generated_setup(leg: str, mode: str):
    def setup():
        f, chain, q, qd, base, one = _leg(leg)
        if mode == "batch":
            out = f.allocate(TARGET_N)
            return {"f": lambda i: f(q, qd, base, out=out), "i": 0, "leg": leg}
        if mode == "reuse":
            out = f.allocate()
            return {"f": lambda i: f(q[i], qd[i], one[i], out=out), "i": 0, "leg": leg}
        return {"f": lambda i: f(q[i], qd[i], one[i]), "i": 0, "leg": leg}
    return setup


def _call(state):
    i = state["i"]
    state["i"] = (i + 1) % _POOL
    state["f"](i)


def _collect_generated(state):
    return _agreement(state["leg"])


# --- Pinocchio --------------------------------------------------------------------------------------

def chain_model(chain):
    """Pinocchio's model of the chain alone, like for like with the generated leg: the free flyer and the
    chain's joints, every other joint locked at its neutral value (``pin.buildReducedModel``; solo12's
    FL leg: nv = 9 instead of 18). Returns ``(model, q_index, v_index)``, the full model's q / v index of
    each reduced coordinate."""
    import pinocchio as pin

    full = chain.description.model
    keep = {1} | {full.getJointId(j.name) for j in chain.joints}
    lock = [jid for jid in range(1, full.njoints) if jid not in keep]
    model = pin.buildReducedModel(full, lock, pin.neutral(full)) if lock else full
    q_index, v_index = np.zeros(model.nq, dtype=int), np.zeros(model.nv, dtype=int)
    for jid in range(1, model.njoints):
        jr, jf = model.joints[jid], full.joints[full.getJointId(model.names[jid])]
        q_index[jr.idx_q:jr.idx_q + jr.nq] = np.arange(jf.idx_q, jf.idx_q + jf.nq)
        v_index[jr.idx_v:jr.idx_v + jr.nv] = np.arange(jf.idx_v, jf.idx_v + jf.nv)
    return model, q_index, v_index


def _pinocchio_setup(leg: str, whole: bool = False):
    def setup():
        import pinocchio as pin

        from stridyn.symbolic.reference import pinocchio_state

        f, chain, q, qd, base, one = _leg(leg)
        if whole:
            model = chain.description.model
            q_index, v_index = np.arange(model.nq), np.arange(model.nv)
        else:
            model, q_index, v_index = chain_model(chain)
        data = model.createData()
        fid = model.getFrameId(chain.tip)
        states = []
        for i in range(_POOL):
            qf, v, a = pinocchio_state(chain, q[i], qd[i], one[i])
            states.append((qf[q_index], v[v_index], a[v_index]))
        still = []
        for qf, v, a in states:
            vs = np.zeros(model.nv)
            vs[6:] = v[6:]
            still.append(vs)
        z = np.zeros(model.nv)

        def run(i):
            qf, v, a = states[i]
            pin.crba(model, data, qf)  # H
            pin.rnea(model, data, qf, z, z)  # gravity
            pin.rnea(model, data, qf, still[i], z)  # + coriolis
            pin.rnea(model, data, qf, v, a)  # + body motion: d
            pin.computeFrameJacobian(model, data, qf, fid, pin.LOCAL)  # A
        return {"f": run, "i": 0, "nv": model.nv}
    return setup


def _collect_pinocchio(state):
    return {"nv": state["nv"]}


# --- MuJoCo -----------------------------------------------------------------------------------------

def chain_urdf(urdf: str, joints) -> str:
    """The URDF with every movable joint not in ``joints`` removed with the links it carries (fixed
    attachments of kept links stay): MuJoCo's model of the chain alone, like for like with the generated
    leg and :func:`chain_model`."""
    import xml.etree.ElementTree as ET

    root = ET.fromstring(re.sub(r"<\?xml.*?\?>", "", urdf))
    below: dict[str, list] = {}
    for j in root.findall("joint"):
        below.setdefault(j.find("parent").get("link"), []).append(j)
    drop_joints, drop_links = [], set()

    def drop(link: str) -> None:
        drop_links.add(link)
        for j in below.get(link, []):
            drop_joints.append(j)
            drop(j.find("child").get("link"))

    for j in root.findall("joint"):
        if j.get("type") != "fixed" and j.get("name") not in joints:
            drop_joints.append(j)
            drop(j.find("child").get("link"))
    for j in {id(j): j for j in drop_joints}.values():
        root.remove(j)
    for link in root.findall("link"):
        if link.get("name") in drop_links:
            root.remove(link)
    return ET.tostring(root, encoding="unicode")


def _mujoco_setup(leg: str):
    def setup():
        try:
            import mujoco
        except ImportError:
            raise Unavailable("mujoco not installed (pip install stridyn[peers])") from None
        f, chain, q, qd, base, one = _leg(leg)
        m = mujoco.MjModel.from_xml_string(mujoco_urdf(chain_urdf(chain.description.urdf,
                                                                  {j.name for j in chain.joints})))
        d = mujoco.MjData(m)
        dof = np.array([m.jnt_dofadr[m.joint(j.name).id] for j in chain.joints])
        qadr = np.array([m.jnt_qposadr[m.joint(j.name).id] for j in chain.joints])
        body = m.body(chain.tip).id
        M, jacp, jacr = np.zeros((m.nv, m.nv)), np.zeros((3, m.nv)), np.zeros((3, m.nv))
        bias, grav = np.zeros(m.nv), np.zeros(m.nv)
        m.opt.gravity[:] = chain.gravity

        def run(i):
            d.qpos[qadr] = q[i]
            d.qvel[dof] = qd[i]
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            mujoco.mj_crb(m, d)
            mujoco.mj_fullM(m, d, M)  # H
            mujoco.mj_comVel(m, d)
            mujoco.mj_rne(m, d, 0, bias)  # coriolis + gravity
            d.qvel[dof] = 0.0
            mujoco.mj_comVel(m, d)
            mujoco.mj_rne(m, d, 0, grav)  # gravity
            mujoco.mj_jacBody(m, d, jacp, jacr, body)  # A

        def values(i):  # outside the timing: the leg's entries, in the generated code's layout
            run(i)
            return (M[np.ix_(dof, dof)], bias[dof] - grav[dof], grav[dof],
                    (d.xmat[body].reshape(3, 3).T @ jacp[:, dof]).T)

        return {"f": run, "values": values, "i": 0, "leg": leg, "nv": m.nv}
    return setup


def _collect_mujoco(state):
    """MuJoCo vs Pinocchio (body fixed at rest, level), the generated code's quantities."""
    from stridyn.symbolic.reference import reference

    f, chain, q, qd, base, one = _leg(state["leg"])
    ref = reference(chain, q[:16], qd[:16])
    err = {}
    for k, name in enumerate(("H", "coriolis", "gravity", "A")):
        got = np.array([state["values"](i)[k] for i in range(16)])
        want = getattr(ref, name)
        err[name] = float(np.abs(got - want).max() / max(np.abs(want).max(), 1e-300))
    return {"max_rel_error_vs_pinocchio": max(err.values()), "errors": err, "body": "fixed, at rest, level",
            "nv": state["nv"]}


# --- Wright's eom through the generated code -----------------------------------------------------------

def _wright_eom_setup():
    from stridyn.wright import BaseMotion, LegParameters, eom

    params = LegParameters.example()
    base = BaseMotion(euler=(0.1, -0.15, 0.05), omega=(0.3, -0.2, 0.4), alpha=(0.5, 0.2, -0.3), accel=(0.4, -0.3, 1.2))
    rng = np.random.default_rng(1)
    q, qd = rng.uniform(-1.2, 1.2, (_POOL, 4)), rng.normal(0, 1.5, (_POOL, 4))
    eom(params, q[0], qd[0], base)
    return {"f": lambda i: eom(params, q[i], qd[i], base), "i": 0}


# --- cold start ----------------------------------------------------------------------------------------

_COLD = textwrap.dedent("""
    import json, sys, time
    t0 = time.perf_counter()
    import numpy as np
    from stridyn.symbolic import derive, generated
    from stridyn.symbolic.compiled import cache_dir
    source, tip, mode = sys.argv[1:4]
    t1 = time.perf_counter()
    fresh = not any(cache_dir().glob("eom_*.py"))
    der = derive(source, tip, parameters=mode) if fresh else None
    t2 = time.perf_counter()
    f = der.compile() if fresh else generated(source, tip, parameters=mode)
    q = np.zeros(f.n)
    f(q, q)
    t3 = time.perf_counter()
    print(json.dumps({"import_s": t1 - t0, "generation_s": t2 - t1 if fresh else None, "first_call_s": t3 - t2,
                      "fresh": fresh}))
""")


def _cold_setup(leg: str, mode: str):
    def setup():
        source, tip = LEGS[leg]
        return {"leg": leg, "mode": mode, "source": source, "tip": tip, "runs": []}
    return setup


def _cold_run(state):
    import os

    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "STRIDYN_CACHE_DIR": tmp}
        runs = []
        for _ in range(2):  # 1: derive + numba compile; 2: a new process loading both from the disk cache
            proc = subprocess.run([sys.executable, "-c", _COLD, state["source"], state["tip"], state["mode"]],
                                  capture_output=True, text=True, env=env, timeout=900)
            if proc.returncode != 0:
                raise RuntimeError(proc.stderr.strip().splitlines()[-1] if proc.stderr.strip() else "cold start failed")
            runs.append(json.loads(proc.stdout))
    state["runs"] = runs


def _collect_cold(state):
    first, again = state["runs"]
    return {"parameters": state["mode"], "generation_s": first["generation_s"],
            "first_call_compile_s": first["first_call_s"], "first_call_from_disk_cache_s": again["first_call_s"],
            "import_s": again["import_s"]}


def cases() -> list[Case]:
    """Per leg: Pinocchio bare calls, generated scalar (reused and fresh outputs) and batched, MuJoCo;
    Wright's eom through the generated code; cold start (numeric and, for Wright, symbolic)."""
    out = []
    for leg in LEGS:
        out += [
            Case(f"peers.{leg}.pinocchio.single",
                 f"Pinocchio crba + 3 rnea + frame Jacobian, {leg}, body moving, the chain's joints only",
                 _pinocchio_setup(leg), _call, unit="config", params={"leg": leg}, collect=_collect_pinocchio),
            Case(f"peers.{leg}.generated.single", f"generated code, one state into reused outputs, {leg}",
                 _generated_setup(leg, "reuse"), _call, unit="config", params={"leg": leg},
                 collect=_collect_generated),
            Case(f"peers.{leg}.generated.single_fresh", f"generated code, one state, fresh output arrays, {leg}",
                 _generated_setup(leg, "fresh"), _call, unit="config", params={"leg": leg}),
            Case(f"peers.{leg}.generated.n{TARGET_N}", f"generated code, one batched call over N={TARGET_N}, {leg}",
                 _generated_setup(leg, "batch"), _call, units=TARGET_N, unit="config",
                 params={"leg": leg, "N": TARGET_N}, repeats=5, repeats_quick=3),
            Case(f"peers.{leg}.mujoco.single",
                 f"MuJoCo fullM + 2 rne + body Jacobian, {leg}, body fixed, the chain's joints only",
                 _mujoco_setup(leg), _call, unit="config", params={"leg": leg}, collect=_collect_mujoco),
            Case(f"peers.{leg}.cold_start.numeric", f"derive + compile + first call, then from the disk cache, {leg}",
                 _cold_setup(leg, "numeric"), _cold_run, unit="run", params={"leg": leg}, calls_per_sample=1,
                 repeats=1, collect=_collect_cold, quick=False),  # a cold start is not quick: full run
        ]
    out.append(Case("peers.solo12_fl.pinocchio_whole.single",
                    "Pinocchio crba + 3 rnea + frame Jacobian, solo12 whole robot (nv = 18), body moving: "
                    "context only, no ratio uses it", _pinocchio_setup("solo12_fl", whole=True), _call,
                    unit="config", params={"leg": "solo12_fl"}, collect=_collect_pinocchio))
    out.append(Case("peers.wright.cold_start.symbolic", "symbolic-parameter derivation of Wright's leg, cold start",
                    _cold_setup("wright", "symbolic"), _cold_run, unit="run", params={"leg": "wright"},
                    calls_per_sample=1, repeats=1, collect=_collect_cold, quick=False))
    out.append(Case("peers.wright.eom_corrected.single", "wright.eom(form='corrected'), one state, body moving",
                    _wright_eom_setup, _call, unit="config"))
    return out


def ratios() -> list[Ratio]:
    """Generated and MuJoCo vs Pinocchio's bare calls, per leg."""
    out = []
    for leg in LEGS:
        base = f"peers.{leg}.pinocchio.single"
        out += [Ratio(f"peers.{leg}.generated_vs_pinocchio.single", f"peers.{leg}.generated.single", base,
                      "generated scalar (reused outputs) vs Pinocchio bare calls"),
                Ratio(f"peers.{leg}.generated_fresh_vs_pinocchio.single", f"peers.{leg}.generated.single_fresh", base,
                      "generated scalar (fresh arrays) vs Pinocchio bare calls"),
                Ratio(f"peers.{leg}.generated_vs_pinocchio.n{TARGET_N}", f"peers.{leg}.generated.n{TARGET_N}", base,
                      f"generated batched (N={TARGET_N}) per config vs Pinocchio bare calls per config"),
                Ratio(f"peers.{leg}.mujoco_vs_pinocchio.single", f"peers.{leg}.mujoco.single", base,
                      "MuJoCo (body fixed) vs Pinocchio bare calls (body moving)")]
    return out


def _time_ratio(case: str, baseline: str, limit: float):
    def judge(results) -> Verdict:
        a, b = results[case].per_unit.median, results[baseline].per_unit.median
        r = a / b
        return Verdict("met" if r <= limit else "not met",
                       f"{r:.3g}x Pinocchio's time ({a * 1e6:.3g} vs {b * 1e6:.3g} us/config; need <= {limit:g}x)")
    return judge


def _judge_eom(results) -> Verdict:
    t = results["peers.wright.eom_corrected.single"].per_unit.median * 1e6
    return Verdict("met" if t <= WRIGHT_EOM_US else "not met",
                   f"{t:.3g} us per call (need <= {WRIGHT_EOM_US:g} us; absolute, so noisy on a loaded machine)")


def _judge_generation(mode: str):
    def judge(results) -> Verdict:
        s = results[f"peers.wright.cold_start.{mode}"].extra["generation_s"]
        return Verdict("met" if s <= GENERATION_S[mode] else "not met",
                       f"{s:.3g} s for Wright's leg, body moving, {mode} parameters (need <= {GENERATION_S[mode]:g} s)")
    return judge


def targets() -> list[Target]:
    """Issue 11: scalar <= 0.5x and batched <= 0.2x Pinocchio per config (Wright's leg), Wright's
    corrected eom <= 20 us, generation <= 30 s numeric and <= 2 min symbolic."""
    leg = "wright"
    base = f"peers.{leg}.pinocchio.single"
    return [
        Target("peers.generated_scalar_half", f"generated scalar call <= {SCALAR_TARGET}x Pinocchio's bare calls",
               (f"peers.{leg}.generated.single", base), _time_ratio(f"peers.{leg}.generated.single", base, SCALAR_TARGET)),
        Target("peers.generated_batched_fifth", f"generated batched (N={TARGET_N}) <= {BATCH_TARGET}x per config",
               (f"peers.{leg}.generated.n{TARGET_N}", base),
               _time_ratio(f"peers.{leg}.generated.n{TARGET_N}", base, BATCH_TARGET)),
        Target("peers.wright_eom_20us", f"wright.eom(form='corrected') scalar <= {WRIGHT_EOM_US:g} us",
               ("peers.wright.eom_corrected.single",), _judge_eom),
        Target("peers.generation_numeric_30s", "generation <= 30 s, Wright's leg, numeric parameters",
               ("peers.wright.cold_start.numeric",), _judge_generation("numeric")),
        Target("peers.generation_symbolic_2min", "generation <= 2 min, Wright's leg, symbolic parameters",
               ("peers.wright.cold_start.symbolic",), _judge_generation("symbolic")),
    ]


def tables(results) -> list[Table]:
    """Time per config next to the agreement with Pinocchio; cold start."""
    rows = []
    for leg in LEGS:
        for peer in ("pinocchio.single", "pinocchio_whole.single", "generated.single", "generated.single_fresh", f"generated.n{TARGET_N}",
                     "mujoco.single"):
            r = results.get(f"peers.{leg}.{peer}")
            if r is None or not r.ok:
                continue
            err = r.extra.get("max_rel_error_vs_pinocchio")
            if err is None and peer.startswith("generated"):
                err = results.get(f"peers.{leg}.generated.single", r).extra.get("max_rel_error_vs_pinocchio")
            rows.append((leg, peer, round(r.per_unit.median * 1e6, 3), "reference" if peer.startswith("pinocchio")
                         else (f"{err:.2e}" if err is not None else "")))
    cold = []
    for name, r in results.items():
        if name.startswith("peers.") and ".cold_start." in name and r.ok:
            e = r.extra
            cold.append((name.split(".")[1], e["parameters"], round(e["generation_s"], 2),
                         round(e["first_call_compile_s"], 2), round(e["first_call_from_disk_cache_s"], 3)))
    out = [Table("peers: time and agreement", ("leg", "peer", "us/config", "max rel error vs Pinocchio"),
                 tuple(rows), "generated and Pinocchio: body moving and tilted; MuJoCo: body fixed, at rest")]
    if cold:
        out.append(Table("peers: cold start", ("leg", "parameters", "generation s", "compile + first call s",
                                               "from disk cache, first call s"), tuple(cold),
                         "a fresh cache folder, then a new process using it"))
    return out


SUITE = Suite("peers", "generated closed-form leg equations vs Pinocchio and MuJoCo", cases, ratios, targets, tables)
