"""Wright leg: closed-form equations of motion (eq 18) and inverse kinematics (eq 43) against Pinocchio.

The corrected closed form is timed as one scalar call and batched over N configurations (leading
axis). The target's baseline is the bare Pinocchio calls of one state (CRBA, gravity, NLE, foot
Jacobian, RNEA with the body moving) in a Python loop over the configurations; ``reference_eom``
(those calls plus B column by column by polarisation, and its wrapper: ~25x the bare calls) is timed
as a context baseline beside it.
Every call is made with a moving body so that the disturbance ``d`` (eqs 25-39) is computed too.
"""

from __future__ import annotations

import numpy as np

from stridyn.bench.harness import Case, Ratio, Target, Unavailable, Verdict, require_api
from stridyn.bench.suite import Suite

#: Batch sizes of the eom cases and of the target (N = 10 000).
SIZES = (1, 100, 10_000)
TARGET_N = 10_000
TARGET_RATIO = 10.0
_POOL = 64


def api(*names: str) -> list:
    """Names of the ``stridyn.wright`` contract (issue 3)."""
    return require_api("stridyn.wright", *names)


def _inputs(n: int, seed: int = 1):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1.2, 1.2, (n, 4))
    q[:, 2] = np.sign(q[:, 2] + 1e-12) * rng.uniform(0.3, 2.5, n)  # knee away from stretched (IK branch-safe)
    qd = rng.normal(0.0, 1.5, (n, 4))
    return q, qd


def _base():
    (BaseMotion,) = api("BaseMotion")
    return BaseMotion(euler=(0.1, -0.15, 0.05), omega=(0.3, -0.2, 0.4), alpha=(0.5, 0.2, -0.3),
                      accel=(0.4, -0.3, 1.2))


def _touch(e):
    # LegEquations may compute fields lazily: ask for everything eq 18 needs.
    return e.H, e.coriolis, e.gravity, e.A, e.d


# --- closed form ---------------------------------------------------------------------------------

def _eom_setup(form: str, n: int | None):
    def setup():
        LegParameters, eom = api("LegParameters", "eom")
        params, base = LegParameters.example(), _base()
        q, qd = _inputs(n or _POOL)
        if n is None:  # scalar path, cycling through a pool of configurations
            return {"f": lambda i: eom(params, q[i], qd[i], base, form=form), "i": 0}
        return {"f": lambda i: eom(params, q, qd, base, form=form), "i": 0}
    return setup


def _eom_run(state):
    i = state["i"]
    state["i"] = (i + 1) % _POOL
    _touch(state["f"](i))


def _call_run(state):
    i = state["i"]
    state["i"] = (i + 1) % _POOL
    state["f"](i)


def eom_case(form: str, n: int | None, *, name: str | None = None, quick: bool = True) -> Case:
    """The closed-form ``eom`` case: scalar (``n=None``) or one batched call over ``n`` configurations."""
    tag = "single" if n is None else f"n{n}"
    what = "one configuration, scalar path" if n is None else f"one batched call over N={n} configurations"
    return Case(name or f"wright.eom.{form}.{tag}", f"eom(form={form!r}), {what}", _eom_setup(form, n), _eom_run,
                units=n or 1, unit="config", params={"form": form, "N": n or 1, "batched": n is not None},
                quick=quick)


# --- Pinocchio baselines ---------------------------------------------------------------------------

def _reference_setup(n: int):
    def setup():
        LegParameters, reference_eom = api("LegParameters", "reference_eom")
        params, base = LegParameters.example(), _base()
        q, qd = _inputs(max(n, _POOL))
        reference_eom(params, q[0], qd[0], base)  # build and cache the model outside the timing

        def loop(state):
            for i in range(n):
                _touch(reference_eom(params, q[i], qd[i], base))
        return {"loop": loop}
    return setup


def _raw_setup(n: int):
    """The Pinocchio calls eq 18 needs for one state, made directly per configuration: CRBA (H), gravity,
    NLE (the coriolis vector, not B's columns), the foot Jacobian (A), moving- and still-body RNEA (d)."""
    def setup():
        import pinocchio as pin

        from stridyn import descriptions

        (LegParameters,) = api("LegParameters")
        params = LegParameters.example()
        model = descriptions.load("wright", params.xacro_overrides()).model
        data = model.createData()
        if not model.existFrame("foot"):
            raise Unavailable("the Wright Xacro has no 'foot' frame")
        foot = model.getFrameId("foot")
        idx_q = [model.joints[model.getJointId(f"q{k}")].idx_q for k in range(1, 5)]
        idx_v = [model.joints[model.getJointId(f"q{k}")].idx_v for k in range(1, 5)]
        qs, qds = _inputs(max(n, _POOL))
        Q = np.tile(pin.neutral(model), (len(qs), 1))
        V = np.zeros((len(qs), model.nv))
        Q[:, idx_q], V[:, idx_v] = qs, qds
        V_moving = V.copy()
        V_moving[:, :6] = (0.1, -0.2, 0.3, 0.3, -0.2, 0.4)  # body twist, as a moving base gives it
        a_base = np.zeros(model.nv)
        a_base[:6] = (0.4, -0.3, 1.2, 0.5, 0.2, -0.3)

        def loop(state):
            for i in range(n):
                q = Q[i]
                pin.crba(model, data, q)
                pin.computeGeneralizedGravity(model, data, q)
                pin.nonLinearEffects(model, data, q, V[i])
                pin.computeJointJacobians(model, data, q)
                pin.updateFramePlacements(model, data)
                pin.getFrameJacobian(model, data, foot, pin.LOCAL)
                pin.rnea(model, data, q, V_moving[i], a_base)
                pin.nonLinearEffects(model, data, q, V[i])
        return {"loop": loop}
    return setup


def _loop_run(state):
    state["loop"](state)


def reference_case(n: int) -> Case:
    """``reference_eom`` called per configuration from Python over ``n`` configurations (the baseline)."""
    return Case(f"wright.eom.pinocchio_loop.n{n}",
                f"reference_eom (Pinocchio CRBA+RNEA+Jacobian) in a Python loop over N={n} configurations",
                _reference_setup(n), _loop_run, units=n, unit="config", params={"N": n},
                repeats=5 if n >= 1000 else None, repeats_quick=3 if n >= 1000 else None)


def raw_case(n: int) -> Case:
    """The bare Pinocchio calls of one state per configuration over ``n`` configurations."""
    return Case(f"wright.eom.pinocchio_raw.n{n}",
                f"bare Pinocchio calls for one state (CRBA, gravity, NLE, foot Jacobian, RNEA x2; no B columns), "
                f"Python loop over N={n}",
                _raw_setup(n), _loop_run, units=n, unit="config", params={"N": n})


# --- inverse kinematics ----------------------------------------------------------------------------

def _ik_setup(n: int | None):
    def setup():
        LegParameters, inverse_kinematics, foot_position, foot_angle = api(
            "LegParameters", "inverse_kinematics", "foot_position", "foot_angle")
        params = LegParameters.example()
        q, _ = _inputs(n or _POOL, seed=2)
        X, phi = foot_position(params, q), foot_angle(params, q)
        if n is None:
            return {"f": lambda i: inverse_kinematics(params, X[i], phi[i]), "i": 0}
        return {"f": lambda i: inverse_kinematics(params, X, phi), "i": 0}
    return setup


def ik_case(n: int | None, *, name: str | None = None, quick: bool = True) -> Case:
    """Inverse kinematics of one target (``n=None``) or of ``n`` targets in one batched call."""
    tag = "scalar" if n is None else f"n{n}"
    what = "one target" if n is None else f"one batched call over N={n} targets"
    return Case(name or f"wright.ik.{tag}", f"inverse_kinematics (corrected eq 43, first reaching branch), {what}",
                _ik_setup(n), _call_run, units=n or 1, unit="target", params={"N": n or 1, "batched": n is not None},
                quick=quick)


def cases() -> list[Case]:
    """eom corrected/published (scalar, N=1, 100, 10^4), the Pinocchio baselines, IK scalar and batched."""
    out = [eom_case("corrected", None)]
    out += [eom_case("corrected", n) for n in SIZES]
    out += [eom_case("published", None), eom_case("published", TARGET_N)]
    out += [reference_case(n) for n in SIZES]
    out += [raw_case(100), raw_case(TARGET_N)]
    out += [ik_case(None), ik_case(100), ik_case(TARGET_N)]
    return out


def ratios() -> list[Ratio]:
    """Closed form vs Pinocchio at each N, stricter and context baselines, batched vs scalar."""
    out = [Ratio(f"wright.eom.corrected_vs_pinocchio.n{n}", f"wright.eom.corrected.n{n}",
                 f"wright.eom.pinocchio_loop.n{n}",
                 f"batched corrected eom over N={n} vs reference_eom per configuration (throughput per config)")
           for n in SIZES]
    out += [
        Ratio("wright.eom.corrected_single_vs_pinocchio", "wright.eom.corrected.single", "wright.eom.pinocchio_loop.n1",
              "scalar corrected eom vs one reference_eom call"),
        Ratio(f"wright.eom.corrected_vs_pinocchio_raw.n{TARGET_N}", f"wright.eom.corrected.n{TARGET_N}",
              f"wright.eom.pinocchio_raw.n{TARGET_N}",
              "batched corrected eom vs the bare Pinocchio calls per configuration (no B columns, no wrapper)"),
        Ratio("wright.eom.pinocchio_raw_vs_reference.n100", "wright.eom.pinocchio_raw.n100",
              "wright.eom.pinocchio_loop.n100", "bare Pinocchio calls vs reference_eom (what B by polarisation and the wrapper cost)"),
        Ratio(f"wright.eom.corrected_vs_published.n{TARGET_N}", f"wright.eom.corrected.n{TARGET_N}",
              f"wright.eom.published.n{TARGET_N}", "corrected vs published closed form, batched (> 1: corrected faster)"),
        Ratio(f"wright.eom.batched_vs_scalar.n{TARGET_N}", f"wright.eom.corrected.n{TARGET_N}",
              "wright.eom.corrected.single", "batched vs scalar corrected eom, per configuration"),
        Ratio("wright.ik.batched_vs_scalar.n100", "wright.ik.n100", "wright.ik.scalar",
              "batched (N=100) vs scalar inverse kinematics, per target"),
        Ratio(f"wright.ik.batched_vs_scalar.n{TARGET_N}", f"wright.ik.n{TARGET_N}", "wright.ik.scalar",
              "batched vs scalar inverse kinematics, per target"),
        # context: the closed form against one call of the engine's cheapest algorithm on the same leg
        Ratio("wright.eom.corrected_single_vs_engine_crba", "wright.eom.corrected.single", "engine.wright.crba",
              "scalar corrected eom (all of eq 18) vs one pin.crba call on the Wright Xacro (H only)"),
        Ratio(f"wright.eom.corrected_vs_engine_crba.n{TARGET_N}", f"wright.eom.corrected.n{TARGET_N}",
              "engine.wright.crba", "batched corrected eom per configuration vs one pin.crba call (H only)"),
    ]
    return out


def _judge_eom(results) -> Verdict:
    a, b = results[f"wright.eom.corrected.n{TARGET_N}"], results[f"wright.eom.pinocchio_raw.n{TARGET_N}"]
    ratio = b.per_unit.median / a.per_unit.median
    status = "met" if ratio >= TARGET_RATIO else "not met"
    return Verdict(status, f"{ratio:.3g}x (closed form {a.per_unit.median * 1e6:.3g} us/config, "
                           f"bare Pinocchio calls {b.per_unit.median * 1e6:.3g} us/config; need >= {TARGET_RATIO:g}x)")


def targets() -> list[Target]:
    """Issue 7's Wright target: batched corrected eom >= 10x the Pinocchio per-configuration loop at
    N=10^4, the loop being the bare Pinocchio calls (CRBA, gravity, NLE, foot Jacobian, RNEA), not
    ``reference_eom`` (which adds B by polarisation and the wrapper, ~25x slower: issue 24)."""
    return [Target("wright.eom.batched_10x",
                   f"batched corrected Wright eom >= {TARGET_RATIO:g}x the bare Pinocchio calls per configuration "
                   f"at N={TARGET_N}",
                   (f"wright.eom.corrected.n{TARGET_N}", f"wright.eom.pinocchio_raw.n{TARGET_N}"), _judge_eom)]


def scaling_paths() -> dict:
    """Batched paths for the scaling suite: path -> ``factory(N, name)`` -> :class:`Case`."""
    return {"wright.eom.corrected": lambda n, name: eom_case("corrected", n, name=name),
            "wright.ik": lambda n, name: ik_case(n, name=name)}


SUITE = Suite("wright", "Wright leg eom and IK: closed form vs Pinocchio", cases, ratios, targets)
