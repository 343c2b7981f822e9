"""Stance: forward displacement of any legged robot, timed against STriDER's numeric method, with recall.

solo12 with its four feet down and two random broken encoders per stance (random configuration near
the SRDF standing posture, random body pose, footholds where it puts the feet, so the true pose is
known). The default multi-start is timed; the same stances are solved again with a 10x denser
multi-start, and recall is the share of the dense run's distinct poses the default run also found.
A harder recall study (full runs): solo12 on three feet with three broken encoders, 2-6 poses per
stance, default against dense. For scale, STriDER's 2-2-2 is solved on the same STriDER stances by the general solver (through the
URDF) and by ``stridyn.strider.forward_displacement(method="numeric")``.
Flat feet (issue 23): talos on its two soles (6-D contacts) with two random broken encoders, 200
random stances (joints inside their limits): the true pose must be among the solutions in >= 99 %,
and every solution is checked on Pinocchio's own ``RigidConstraintModel(CONTACT_6D)`` (not the
solver's constraints) to 1e-10: a solution failing it is a wrong solution.
"""

from __future__ import annotations

import functools

import numpy as np

from stridyn.bench.harness import Case, Ratio, Target, Verdict, require_api
from stridyn.bench.suite import Suite, Table

SOLO_FEET = ("FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT")
#: Stances (full run, quick run).
STANCES = (200, 4)
STRIDER_STANCES = (60, 5)
DENSE = 10          # the recall reference: DENSE x the default number of starts
RECALL_TARGET = 0.99
SAME_POSE_TOL = 1e-6  # [m] + [rad]


def _stance_api():
    return require_api("stridyn", "Stance")[0]


FEET = {"solo12": SOLO_FEET, "anymal": ("LF_FOOT", "LH_FOOT", "RF_FOOT", "RH_FOOT")}
#: Context cases (default multi-start only): (robot, broken encoders) -> stances (full, quick).
CONTEXT = {("solo12", 4): (50, 4), ("anymal", 2): (50, 4)}


#: Flat feet: robot -> soles, (stances full, quick); the target's share of stances with the true pose found.
FLAT = {"talos": ("left_sole_link", "right_sole_link")}
FLAT_STANCES = (200, 3)
FLAT_TARGET = 0.99

#: A harder recall study (full runs only): solo12 on three feet with three broken encoders, exactly as many
#: constraints as unknowns, so several poses (2-6) per stance; (stances full, quick).
THREE_FEET = SOLO_FEET[:3]
THREE_FEET_STANCES = (60, 3)


@functools.lru_cache(maxsize=4)
def _solo_stances(n: int, seed: int = 15, robot_name: str = "solo12", n_broken: int = 2, feet=None,
                  contact: str = "point"):
    """``n`` stances of ``robot_name`` with ``n_broken`` random broken encoders (redrawn while they leave
    the pose under-determined): (Stance, true q, sensed readings, broken joints). Flat feet stand on
    their soles' poses, joints kept inside their limits."""
    Stance = _stance_api()
    from stridyn import load
    from stridyn.stance.sampling import random_stance

    robot = load(robot_name)
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        flat = contact == "flat"
        q, footholds = random_stance(robot, feet or FEET[robot_name], rng, poses=flat, clip=flat)
        stance = Stance(robot, footholds, contact=contact)
        while True:
            broken = tuple(rng.choice(stance.joints, n_broken, replace=False))
            if stance.mobility([j for j in stance.joints if j not in broken]).determined:
                break
        sensed = {j: float(q[robot.model.joints[robot.model.getJointId(j)].idx_q]) for j in stance.joints
                  if j not in broken}
        out.append((stance, q, sensed, broken))
    return out


def _pose_vec(sol) -> np.ndarray:
    return np.concatenate([np.asarray(sol.pose.translation), np.asarray(sol.pose.rotation).ravel()])


def _true_vec(q) -> np.ndarray:
    import pinocchio as pin

    return np.concatenate([q[:3], pin.Quaternion(q[3:7]).toRotationMatrix().ravel()])


def _close(a, b) -> bool:
    return float(np.abs(a - b).max()) < SAME_POSE_TOL


def _solo_setup(dense: bool, robot: str = "solo12", n_broken: int = 2, n: int = max(STANCES), feet=None,
                contact: str = "point"):
    def setup():
        from stridyn.stance.stance import MAX_STARTS, STARTS

        stances = _solo_stances(n, 15, robot, n_broken, feet, contact)
        starts = DENSE * STARTS.get(n_broken, MAX_STARTS) if dense else None
        stance, _, sensed, _ = stances[-1]
        stance.forward_displacement(sensed, starts=starts)   # untimed warm-up
        return {"i": 0, "n": n, "stances": stances, "found": {},
                "f": lambda s, sensed: s.forward_displacement(sensed, starts=starts)}
    return setup


def _run(state):
    i = state["i"]
    state["i"] = (i + 1) % state["n"]
    stance, _, sensed, _ = state["stances"][i]
    state["found"][i] = state["f"](stance, sensed)


def _collect(state) -> dict:
    found = {i: [_pose_vec(s) for s in r.solutions] for i, r in state["found"].items()}
    truth = sum(any(_close(v, _true_vec(state["stances"][i][1])) for v in found[i]) for i in found)
    closed = all(s.residual <= 1e-10 for r in state["found"].values() for s in r.solutions)
    return {"stances": len(found), "true_pose_found": int(truth), "all_closed": bool(closed),
            "solutions": [len(found[i]) for i in sorted(found)], "_found": found}


def rigid_6d_residual(stance, q) -> float:
    """Largest linear [m] / angular [rad] CONTACT_6D placement error of ``q`` over the stance's flat feet,
    on Pinocchio's ``RigidConstraintModel`` (independent of the solver's ``FrameAnchorConstraintModel``)."""
    import pinocchio as pin

    model = stance.model
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    worst = 0.0
    for leg, foothold in stance.feet.items():
        frame = model.frames[model.getFrameId(leg)]
        cm = pin.RigidConstraintModel(pin.ContactType.CONTACT_6D, model, frame.parentJoint, frame.placement, 0,
                                      foothold, pin.ReferenceFrame.LOCAL)
        cd = cm.createData()
        cm.calc(model, data, cd)
        e = np.asarray(pin.log6(cd.c1Mc2).vector)   # calc fills c1Mc2, not the error
        worst = max(worst, float(np.linalg.norm(e[:3])), float(np.linalg.norm(e[3:])))
    return worst


def _collect_flat(state) -> dict:
    out = _collect(state)
    errors = [rigid_6d_residual(state["stances"][i][0], s.q) for i, r in state["found"].items() for s in r.solutions]
    out["wrong_solutions"] = int(sum(e > 1e-10 for e in errors))
    out["max_rigid_6d_residual"] = float(max(errors, default=0.0))
    return out


def recall(default: dict, dense: dict) -> dict:
    """Share of the dense run's distinct poses that the default run found, over the stances both solved.

    Args:
        default, dense: ``_found`` maps (stance index -> solution pose vectors).

    Returns:
        ``{"stances", "dense", "found", "recall"}``.
    """
    common = sorted(set(default) & set(dense))
    total = hits = 0
    for i in common:
        total += len(dense[i])
        hits += sum(any(_close(w, v) for v in default[i]) for w in dense[i])
    return {"stances": len(common), "dense": total, "found": hits, "recall": hits / total if total else float("nan")}


# --- STriDER 2-2-2: the general solver against STriDER's own numeric method ----------------------

UNSENSED_222 = ((1, 2), (2, 3), (3, 4))


@functools.lru_cache(maxsize=1)
def _strider_stances(n: int, seed: int = 16):
    Stance = _stance_api()
    Strider, sensed_from_angles = require_api("stridyn.strider", "Strider", "sensed_from_angles")
    from stridyn.strider.workspace.sampling import random_stance

    robot = Strider()
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        pose, feet, angles = random_stance(robot, rng)
        sensed = sensed_from_angles(angles, UNSENSED_222)
        stance = Stance(robot.description, {f"leg{i}_foot": feet[i - 1] for i in (1, 2, 3)})
        out.append((robot, stance, feet, sensed, {f"leg{l}_J{j}": v for (l, j), v in sensed.items()}))
    return out


def _strider_setup(general: bool):
    def setup():
        (forward_displacement,) = require_api("stridyn.strider", "forward_displacement")
        stances = _strider_stances(max(STRIDER_STANCES))
        if general:
            f = lambda st: st[1].forward_displacement(st[4])                         # noqa: E731
        else:
            f = lambda st: forward_displacement(st[0], st[3], st[2], method="numeric")  # noqa: E731
        f(stances[-1])
        return {"i": 0, "n": max(STRIDER_STANCES), "stances": stances, "f": f, "count": {}}
    return setup


def _strider_run(state):
    i = state["i"]
    state["i"] = (i + 1) % state["n"]
    state["count"][i] = [_pose_vec(sol) for sol in state["f"](state["stances"][i]).solutions]


def _strider_collect(state) -> dict:
    found = state["count"]
    return {"stances": len(found), "solutions": [len(found[i]) for i in sorted(found)], "_found": found}


def cases() -> list[Case]:
    """solo12 2 broken (default and dense multi-start); STriDER 2-2-2 general vs STriDER numeric; for
    context (full runs only) solo12 with 4 broken encoders, anymal with 2, and solo12 on three feet with 3
    broken (default and dense: several poses per stance)."""
    full, quick = STANCES
    sfull, squick = STRIDER_STANCES
    context = [Case(f"stance.{robot}.broken{nb}", f"Stance.forward_displacement, {robot} 4 feet, {nb} random broken "
                    "encoders, one stance (context)", _solo_setup(False, robot, nb, full_n), _run, unit="stance",
                    params={"robot": robot, "broken": nb}, calls_per_sample=1, repeats=full_n, repeats_quick=quick_n,
                    collect=_collect, quick=False)
               for (robot, nb), (full_n, quick_n) in CONTEXT.items()]
    n3, q3 = THREE_FEET_STANCES
    context += [Case(f"stance.solo12.3feet.broken3{'.dense' if dense else ''}",
                     f"solo12 on 3 feet, 3 random broken encoders, one stance{f', {DENSE}x the starts' if dense else ''}",
                     _solo_setup(dense, "solo12", 3, n3, THREE_FEET), _run, unit="stance",
                     params={"robot": "solo12", "feet": 3, "broken": 3, "dense": DENSE if dense else 1},
                     calls_per_sample=1, repeats=n3, repeats_quick=q3, collect=_collect, quick=False)
                for dense in (False, True)]
    ffull, fquick = FLAT_STANCES
    flat = [Case(f"stance.{robot}.flat.broken2", f"Stance.forward_displacement, {robot} on 2 flat feet (6-D), 2 random "
                 "broken encoders, one stance", _solo_setup(False, robot, 2, ffull, soles, "flat"), _run,
                 unit="stance", params={"robot": robot, "contact": "flat", "broken": 2}, calls_per_sample=1,
                 repeats=ffull, repeats_quick=fquick, collect=_collect_flat)
            for robot, soles in FLAT.items()]
    return context + flat + [
        Case("stance.solo12.broken2", "Stance.forward_displacement, solo12 4 feet, 2 random broken encoders, one stance",
             _solo_setup(False), _run, unit="stance", params={"robot": "solo12", "broken": 2},
             calls_per_sample=1, repeats=full, repeats_quick=quick, collect=_collect),
        Case("stance.solo12.broken2.dense", f"the same with {DENSE}x the starts (recall reference)",
             _solo_setup(True), _run, unit="stance", params={"robot": "solo12", "broken": 2, "dense": DENSE},
             calls_per_sample=1, repeats=full, repeats_quick=quick, collect=_collect),
        Case("stance.strider.2-2-2.general", "Stance.forward_displacement on STriDER's URDF, 2-2-2, one stance",
             _strider_setup(True), _strider_run, unit="stance", params={"robot": "strider", "case": "2-2-2"},
             calls_per_sample=1, repeats=sfull, repeats_quick=squick, collect=_strider_collect),
        Case("stance.strider.2-2-2.strider_numeric", "strider.forward_displacement(method='numeric'), 2-2-2, one stance",
             _strider_setup(False), _strider_run, unit="stance", params={"robot": "strider", "case": "2-2-2"},
             calls_per_sample=1, repeats=sfull, repeats_quick=squick, collect=_strider_collect),
    ]


def ratios() -> list[Ratio]:
    """The general solver against STriDER's numeric method, on STriDER and on solo12."""
    base = "stance.strider.2-2-2.strider_numeric"
    return [Ratio("stance.strider.general_vs_strider_numeric", "stance.strider.2-2-2.general", base,
                  "STriDER 2-2-2: general stance solver vs STriDER's numeric method, per stance"),
            Ratio("stance.solo12_vs_strider_numeric", "stance.solo12.broken2", base,
                  "solo12 2 broken (general solver) vs STriDER 2-2-2 numeric, per stance"),
            Ratio("stance.solo12.default_vs_dense", "stance.solo12.broken2", "stance.solo12.broken2.dense",
                  "solo12 2 broken: default vs 10x denser multi-start, per stance")]


def _judge(results) -> Verdict:
    a, d = results["stance.solo12.broken2"], results["stance.solo12.broken2.dense"]
    rc = recall(a.extra["_found"], d.extra["_found"])
    truth = a.extra["true_pose_found"] == a.extra["stances"]
    ok = truth and a.extra["all_closed"] and rc["recall"] >= RECALL_TARGET and rc["stances"] >= 200
    return Verdict("met" if ok else "not met",
                   f"true pose found in {a.extra['true_pose_found']}/{a.extra['stances']} stances, recall "
                   f"{rc['recall']:.4f} vs {DENSE}x denser starts over {rc['stances']} stances "
                   f"({rc['dense']} distinct poses; need >= {RECALL_TARGET} over >= 200), "
                   f"{a.per_unit.median * 1e3:.3g} ms median per stance")


def _judge_flat(results) -> Verdict:
    a = results["stance.talos.flat.broken2"]
    n, found, wrong = a.extra["stances"], a.extra["true_pose_found"], a.extra["wrong_solutions"]
    ok = n >= 200 and found >= FLAT_TARGET * n and wrong == 0
    return Verdict("met" if ok else "not met",
                   f"true pose found in {found}/{n} stances (need >= {FLAT_TARGET:.0%} of >= 200), {wrong} wrong "
                   f"solutions (largest CONTACT_6D error {a.extra['max_rigid_6d_residual']:.2g}), "
                   f"{a.per_unit.median * 1e3:.3g} ms median per stance")


def targets() -> list[Target]:
    """Issue 15: solo12, 4 feet, 2 broken: the true pose found, recall >= 0.99 over >= 200 stances. Issue 23:
    talos on 2 flat feet, 2 broken: the true pose in >= 99 % of >= 200 stances, no wrong solution."""
    return [Target("stance.talos.flat.broken2", "talos on 2 flat feet, 2 broken: true pose in >= 99 % of >= 200 "
                   "stances, no solution failing Pinocchio's CONTACT_6D check", ("stance.talos.flat.broken2",),
                   _judge_flat, quick=False, not_quick=f"needs >= 200 stances; a quick run solves {FLAT_STANCES[1]}"),
            Target("stance.solo12.broken2", "solo12 4 feet 2 broken: true pose always found, recall >= 0.99 vs a "
                   f"{DENSE}x denser multistart over >= 200 stances",
                   ("stance.solo12.broken2", "stance.solo12.broken2.dense"), _judge, quick=False,
                   not_quick=f"needs >= 200 stances; a quick run solves {STANCES[1]}")]


def tables(results) -> list[Table]:
    """Time per stance [ms], solutions, truth found, recall."""
    rows = []
    names = [f"stance.{robot}.broken{nb}" for robot, nb in CONTEXT]
    names += ["stance.solo12.3feet.broken3", "stance.solo12.3feet.broken3.dense"]
    names += [f"stance.{robot}.flat.broken2" for robot in FLAT]
    for name in ("stance.solo12.broken2", "stance.solo12.broken2.dense", *names, "stance.strider.2-2-2.general",
                 "stance.strider.2-2-2.strider_numeric"):
        r = results.get(name)
        if r is None or not r.ok:
            continue
        truth = (f"{r.extra['true_pose_found']}/{r.extra['stances']}" if "true_pose_found" in r.extra else "n/a")
        rows.append((name, r.extra["stances"], r.per_unit.median * 1e3, float(np.mean(r.extra["solutions"])), truth))
    a, d = results.get("stance.solo12.broken2"), results.get("stance.solo12.broken2.dense")
    notes = []
    if a and d and a.ok and d.ok:
        rc = recall(a.extra["_found"], d.extra["_found"])
        notes.append(f"solo12 recall vs {DENSE}x denser multistart: {rc['recall']:.4f} over {rc['stances']} stances")
    a3, d3 = results.get("stance.solo12.3feet.broken3"), results.get("stance.solo12.3feet.broken3.dense")
    if a3 and d3 and a3.ok and d3.ok:
        rc = recall(a3.extra["_found"], d3.extra["_found"])
        notes.append(f"solo12 on 3 feet, 3 broken: recall {rc['recall']:.4f} of {rc['dense']} poses over "
                     f"{rc['stances']} stances vs {DENSE}x denser")
    g, n = results.get("stance.strider.2-2-2.general"), results.get("stance.strider.2-2-2.strider_numeric")
    if g and n and g.ok and n.ok:
        from stridyn.bench.suites.strider import recall as union_recall  # each side's share of the union

        rc = union_recall(g.extra["_found"], n.extra["_found"])
        notes.append(f"STriDER 2-2-2 share of the {rc['union']} distinct poses either found: general "
                     f"{rc['recall_analytic']:.4f}, STriDER numeric {rc['recall_numeric']:.4f}")
    note = "; ".join(notes)
    if not rows:
        return []
    return [Table("Stance forward displacement: time per stance [ms] and solutions",
                  ("case", "stances", "ms", "sols/stance", "truth found"), tuple(rows), note)]


SUITE = Suite("stance", "any legged robot on point feet: forward displacement vs STriDER numeric, recall", cases,
              ratios, targets, tables)
