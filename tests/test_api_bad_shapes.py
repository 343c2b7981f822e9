"""Nothing but a StridynError leaves the public API of ``stridyn.wright`` and ``stridyn.strider`` on
bad input: every public function is called with one argument of a good call replaced by what a
generator makes of it (wrong lengths, wrong batch shapes, mismatched batch sizes between arguments,
non-finite values, wrong types).

A call may still succeed where the mutation is legal (a batch axis on a batched function); it must
then return finite numbers. NaN / inf inputs must raise. The bad-input table
(``tests/bad_input_cases``) holds the hand-written rows with their messages; this is the sweep that
keeps new functions and new shapes honest.
"""

from __future__ import annotations

import copy
import functools
import math
import warnings
from collections.abc import Callable, Mapping

import numpy as np
import pytest

from stridyn import strider, wright
from stridyn.errors import StridynError

# --- good calls ----------------------------------------------------------------------------------


@functools.lru_cache(maxsize=1)
def _strider():
    return strider.Strider()


@functools.lru_cache(maxsize=1)
def _angles():
    return strider.inverse_displacement(_strider(), strider.PAPER_POSE, strider.PAPER_FEET)


def _sensed():
    return strider.sensed_from_angles(_angles(), [(1, 2), (2, 3), (3, 4)])


def _batch_sensed():
    return {k: np.array([v, v]) for k, v in _sensed().items()}


P = wright.LegParameters.example()
Q = np.array([0.1, 0.4, -0.8, 0.3])
QD = np.array([0.5, -0.2, 0.3, 0.1])
FOOT = wright.foot_position(P, Q)
PHI = float(wright.foot_angle(P, Q))
GEOM = strider.StriderGeometry()
UNSENSED = ((1, 2), (2, 3), (3, 4))
#: Two body poses (4, 4) near Table 3's, both reachable on the paper's footholds (body -> ground, [m]).
POSES = np.stack([strider.PAPER_POSE.homogeneous, strider.PAPER_POSE.homogeneous])
POSES[1, :3, 3] += [0.05, 0.0, 0.0]


@functools.lru_cache(maxsize=1)
def _stride():
    return wright.Stride.nominal(P, period=0.8)


@functools.lru_cache(maxsize=1)
def _motion():
    return wright.joint_motion(P, _stride(), check_samples=16)


@functools.lru_cache(maxsize=1)
def _held_motion():
    """The foot held still for a 20 ms period (the body moves): a run of one period, what track does with
    t_final=None, takes ~0.1 s instead of the nominal stride's seconds."""
    return wright.joint_motion(P, wright.Stride.nominal(P, period=0.02, length=0.0, lift=0.0), check_samples=4)


@functools.lru_cache(maxsize=1)
def _body():
    return wright.BodyTrajectory.gait(1.0, 1.25)


@functools.lru_cache(maxsize=1)
def _started_tracker():
    tracker = strider.PoseTracker(_strider(), np.asarray(strider.PAPER_FEET), UNSENSED, initial=strider.PAPER_POSE)
    tracker.update(_sensed())
    return tracker


def _tracker_update(sensed):
    """The warm-started path of PoseTracker.update: a copy of a tracker already on its branch (the copy shares
    no state that update changes in place) takes the next readings."""
    return copy.copy(_started_tracker()).update(sensed)

#: public name -> () -> (callable, args, kwargs) of a call that succeeds.
GOOD: dict[str, Callable[[], tuple]] = {
    "wright.LegParameters": lambda: (wright.LegParameters, (P.L, P.xc, P.m, P.inertia), {"k": 40.0, "X0": P.X0}),
    "wright.BaseMotion": lambda: (wright.BaseMotion, (np.zeros(3), np.ones(3), np.ones(3), np.ones(3)), {}),
    "wright.eom": lambda: (wright.eom, (P, Q, QD), {}),
    "wright.eom.published": lambda: (wright.eom, (P, Q, QD), {"form": "published"}),
    "wright.reference_eom": lambda: (wright.reference_eom, (P, Q, QD), {}),
    "wright.total_energy": lambda: (wright.total_energy, (P, Q, QD), {}),
    "wright.foot_position": lambda: (wright.foot_position, (P, Q), {}),
    "wright.foot_orientation": lambda: (wright.foot_orientation, (P, Q), {}),
    "wright.foot_jacobian": lambda: (wright.foot_jacobian, (P, Q), {}),
    "wright.foot_angle": lambda: (wright.foot_angle, (P, Q), {}),
    "wright.inverse_kinematics": lambda: (wright.inverse_kinematics, (P, FOOT, PHI), {"q_ref": Q}),
    "wright.inverse_kinematics.per_item": lambda: (wright.inverse_kinematics, (P, FOOT, PHI), {"strict": False}),
    "wright.inverse_kinematics_all": lambda: (wright.inverse_kinematics_all, (P, FOOT, PHI), {}),
    "wright.simulate": lambda: (wright.simulate, (P, Q, QD, (0.0, 0.01)), {}),
    "wright.wright_model": lambda: (wright.wright_model, (P,), {}),
    "strider.BodyPose": lambda: (strider.BodyPose, (np.eye(3), np.array([0.0, 0.0, 1.6])), {}),
    "strider.BodyPose.homogeneous": lambda: (strider.BodyPose, (np.eye(4),), {}),
    "strider.StriderGeometry": lambda: (strider.StriderGeometry, (), {"L3": 0.5, "L4": 1.3}),
    "strider.classify": lambda: (strider.classify, (_sensed(),), {}),
    "strider.sensed_from_angles": lambda: (strider.sensed_from_angles, (_angles(), [(1, 2), (2, 3), (3, 4)]), {}),
    "strider.feet_in_body": lambda: (strider.feet_in_body, (GEOM, _angles()), {}),
    "strider.foot_in_body": lambda: (strider.foot_in_body, (GEOM, 1, _angles()[0]), {}),
    "strider.joint_axes_in_body": lambda: (strider.joint_axes_in_body, (GEOM, 1, _angles()[0]), {}),
    "strider.pose_from_feet": lambda: (strider.pose_from_feet, (strider.feet_in_body(GEOM, _angles()),
                                                                 np.asarray(strider.PAPER_FEET)), {}),
    "strider.inverse_displacement": lambda: (strider.inverse_displacement,
                                             (_strider(), strider.PAPER_POSE, np.asarray(strider.PAPER_FEET)), {}),
    "strider.forward_displacement": lambda: (strider.forward_displacement,
                                             (_strider(), _sensed(), np.asarray(strider.PAPER_FEET)), {}),
    "strider.forward_displacement_batch": lambda: (strider.forward_displacement_batch,
                                                   (_strider(), _batch_sensed(),
                                                    np.stack([strider.PAPER_FEET] * 2)), {}),
    "strider.Strider.q_from": lambda: (_strider().q_from, (strider.PAPER_POSE, _angles()), {}),
    "strider.Strider.pose_from": lambda: (_strider().pose_from, (_strider().q_from(strider.PAPER_POSE, _angles()),),
                                          {}),
    "strider.Strider.feet_world": lambda: (_strider().feet_world,
                                           (_strider().q_from(strider.PAPER_POSE, _angles()),), {}),
    "strider.Tripod": lambda: (strider.Tripod, (_strider(), np.asarray(strider.PAPER_FEET)), {}),
    # trajectories, control and design of the Wright leg
    "wright.Harmonic": lambda: (wright.Harmonic, (0.02, 2.5), {"phase": 0.3, "offset": 0.01}),
    "wright.Harmonic.call": lambda: (wright.Harmonic(0.02, 2.5), (np.array([0.0, 0.1]),), {}),
    "wright.Sampled": lambda: (wright.Sampled, (np.linspace(0.0, 1.0, 5), np.array([0.0, 0.1, 0.0, -0.1, 0.0])),
                               {"periodic": True}),
    "wright.Sampled.call": lambda: (wright.Sampled(np.linspace(0.0, 1.0, 5), np.array([0.0, 0.1, 0.0, -0.1, 0.2])),
                                    (np.array([0.2, 0.7]),), {}),
    "wright.BodyTrajectory": lambda: (wright.BodyTrajectory, (), {"heave": wright.Harmonic(0.02, 2.5), "pitch": 0.05,
                                                                  "roll": [wright.Harmonic(0.04, 1.25)]}),
    "wright.BodyTrajectory.gait": lambda: (wright.BodyTrajectory.gait, (1.0, 1.25), {"sagittal": True}),
    "wright.BodyTrajectory.sample": lambda: (_body().sample, (np.array([0.0, 0.1, 0.2]),),
                                             {"scale": 1.0, "time_scale": 2.0}),
    "wright.BodyTrajectory.call": lambda: (_body(), (0.1,), {}),
    "wright.Stride": lambda: (wright.Stride, (_stride().center,), {"period": 0.8, "duty": 0.6, "length": 0.1,
                                                                  "lift": 0.03, "foot_angle": -0.3, "foot_swing": 0.1,
                                                                  "direction": np.array([1.0, 0.2, 0.0])}),
    "wright.Stride.nominal": lambda: (wright.Stride.nominal, (P,), {"period": 0.8}),
    "wright.Stride.foot": lambda: (_stride().foot, (np.array([0.0, 0.3, 0.6]),), {}),
    "wright.joint_motion": lambda: (wright.joint_motion, (P, _stride()), {"branch": _motion().branch,
                                                                          "check_samples": 16}),
    "wright.joint_motion.sample": lambda: (_motion().sample, (np.array([0.0, 0.3, 0.6]),), {}),
    "wright.joint_motion.call": lambda: (_motion(), (0.3,), {}),
    "wright.track": lambda: (wright.track, (P, _held_motion(), _body()),
                             {"model": "corrected", "kp": np.full(3, 900.0), "kd": 60.0, "t_final": 0.002,
                              "ground_force": np.array([0.0, 0.0, -5.0]), "samples": 3, "rtol": 1e-6, "atol": 1e-8}),
    "wright.required_torques": lambda: (wright.required_torques, (P, Q, QD, 0.5 * QD),
                                        {"base": wright.BaseMotion(np.zeros(3), np.ones(3), np.ones(3), np.ones(3)),
                                         "ground_force": np.array([0.0, 0.0, -5.0])}),
    "wright.required_torques.samples": lambda: (wright.required_torques, (P, *_motion().sample(np.array([0.0, 0.3]))),
                                                {"base": _body().sample(np.array([0.0, 0.3]))}),
    "wright.torque_envelope": lambda: (wright.torque_envelope, (P, _stride(), _body()),
                                       {"samples": 8, "ground_force": np.array([0.0, 0.0, -5.0])}),
    "wright.optimise": lambda: (wright.optimise, (P, _stride(), None),
                                {"variables": ("L2",), "bounds": None, "objective": "peak", "samples": 8,
                                 "min_margin": 0.02, "maxiter": 3}),
    # STriDER's per-item inverse displacement, workspace maps, posture changes and tracking
    "strider.inverse_displacement_all": lambda: (strider.inverse_displacement_all,
                                                 (_strider(), strider.PAPER_POSE, np.asarray(strider.PAPER_FEET)),
                                                 {"elbow": "down", "form": "corrected"}),
    "strider.inverse_displacement_all.pairs": lambda: (strider.inverse_displacement_all,
                                                       (_strider(), (POSES[:, :3, :3], POSES[:, :3, 3]),
                                                        np.asarray(strider.PAPER_FEET)), {}),
    "strider.pose_map": lambda: (strider.pose_map, (_strider(), np.asarray(strider.PAPER_FEET), POSES),
                                 {"unsensed": UNSENSED, "elbow": "down", "scheduler": "serial", "chunk_size": 1,
                                  "progress": False}),
    "strider.pose_map.in_process": lambda: (strider.pose_map, (_strider(), np.asarray(strider.PAPER_FEET), POSES), {}),
    "strider.posture_path": lambda: (strider.posture_path, (_strider(), np.asarray(strider.PAPER_FEET),
                                                            POSES[0], POSES[1]),
                                     {"steps": 1, "elbow": "down", "sensing": UNSENSED, "sigma_threshold": 1e-3}),
    "strider.PoseTracker": lambda: (strider.PoseTracker, (_strider(), np.asarray(strider.PAPER_FEET), UNSENSED),
                                    {"initial": strider.PAPER_POSE, "residual_tol": 1e-6, "noise_tol": 1e-3}),
    "strider.PoseTracker.update": lambda: (_tracker_update, (_sensed(),), {}),
    "strider.PoseTracker.first_update": lambda: (strider.PoseTracker(_strider(), np.asarray(strider.PAPER_FEET),
                                                                     UNSENSED).update, (_sensed(),), {}),
}

# Every public callable of both packages has a good call above (or is a result type, built by the API).
RESULT_TYPES = {"LegEquations", "IKSolutions", "IKResult", "SingularityWarning", "SimulationResult", "ik_errata_records",
                "ForwardResult", "SensingPattern", "Solution", "StabilityReport", "Table6Result", "LegChains",
                "Strider", "dh_corrected", "dh_published", "finalize", "finalize_batch", "format_table6",
                "reproduce_table6", "TrackingResult", "InverseDisplacement", "PoseMap", "PosturePath"}


def test_every_public_function_is_swept():
    names = {f"{mod.__name__.rsplit('.', 1)[1]}.{n}" for mod in (wright, strider) for n in mod.__all__
             if callable(getattr(mod, n)) and n not in RESULT_TYPES}
    covered = {k.split(".")[0] + "." + k.split(".")[1] for k in GOOD}
    assert names <= covered, f"public functions without a good call in GOOD: {sorted(names - covered)}"


# --- the generators --------------------------------------------------------------------------------

def _arrays_of(value):
    """``value`` as an ndarray if it is array-like numbers, else None."""
    if isinstance(value, (bool, str, Mapping)) or value is None:
        return None
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return None
    return arr


def mutations(value) -> list[tuple[str, object, bool]]:
    """(name, bad value, must_raise) for one argument."""
    out: list[tuple[str, object, bool]] = [("None", None, False), ("a string", "x", True)]
    if isinstance(value, Mapping):
        items = list(value.items())
        out += [("mapping minus one key", dict(items[1:]), False), ("empty mapping", {}, True),
                ("mapping with a bad key", {**value, (7, 7): 0.1}, True),
                ("mapping with a nan value", {**value, items[0][0]: math.nan}, True),
                ("mapping of 2-vectors", {k: np.array([v, v]) if np.ndim(v) == 0 else np.stack([v, v])
                                          for k, v in items}, False),
                ("mapping with ragged batches", {k: (np.zeros(2) if i else np.zeros(3)) for i, k in
                                                 enumerate(value)}, True)]
        return out
    arr = _arrays_of(value)
    if arr is None:
        return out + [("a number", 1.5, False)]
    out += [("nan", np.full(arr.shape, np.nan) if arr.ndim else math.nan, True),
            ("inf", np.full(arr.shape, np.inf) if arr.ndim else math.inf, True),
            ("nested ragged list", [[1.0, 2.0], [3.0]], True)]
    if arr.ndim == 0:
        return out + [("a vector", np.array([arr, arr, arr]), False)]
    n = arr.shape[-1]
    out += [("last axis one shorter", arr[..., :-1], False), ("last axis one longer",
                                                                np.concatenate([arr, arr[..., :1]], axis=-1), False),
            ("a leading batch axis of 2", np.stack([arr, arr]), False), ("a leading batch of 0", arr[None][:0], False),
            ("scalar", float(arr.ravel()[0]), False), ("transposed", np.swapaxes(arr, -1, -2) if arr.ndim > 1
                                                       else arr[:, None], False)]
    if n > 1:
        out.append(("flattened", arr.ravel(), False))
    return out


#: Bad inputs known to escape as a non-stridyn error: (function, argument slot[, mutation]) -> why. Each is a
#: strict xfail, so the change that fixes one must remove its entry. Empty: nothing escapes.
KNOWN_ESCAPES: dict = {}


def _known(name, slot, what):
    reason = KNOWN_ESCAPES.get((name, slot, what)) or KNOWN_ESCAPES.get((name, slot))
    if reason is None or what in ("nan", "inf", "nested ragged list", "empty mapping"):
        return ()
    return (pytest.mark.xfail(reason=reason, strict=True),)


def _calls():
    for name, make in GOOD.items():
        fn, args, kwargs = make()
        slots = [(i, a) for i, a in enumerate(args)] + list(kwargs.items())
        for slot, value in slots:
            for what, bad, must_raise in mutations(value):
                yield pytest.param(name, slot, what, bad, must_raise, id=f"{name}[{slot}]:{what}",
                                   marks=_known(name, slot, what))
        arrays = [(slot, _arrays_of(v)) for slot, v in slots if _arrays_of(v) is not None and _arrays_of(v).ndim]
        if len(arrays) >= 2:  # mismatched batch sizes: first array in a batch of 2, second of 3
            (s1, a1), (s2, a2) = arrays[:2]
            yield pytest.param(name, (s1, s2), "batches of 2 and 3", (np.stack([a1] * 2), np.stack([a2] * 3)), True,
                               id=f"{name}[{s1},{s2}]:batches of 2 and 3")


#: Fields documented NaN exactly where the result's own reach mask (its ``reachable`` or else ``reached`` field)
#: is False (InverseDisplacement, PoseMap): they must be finite wherever it is True.
NAN_WHERE_UNREACHED = ("angles", "leg_margins", "min_singular_value", "com_margin", "body_margin", "body_height")


def _finite(result) -> bool:
    if isinstance(result, np.ndarray) and result.dtype.kind in "fc":
        return bool(np.all(np.isfinite(result)))
    if isinstance(result, (list, tuple)):
        return all(_finite(r) for r in result)
    if hasattr(result, "__dataclass_fields__"):
        fields = result.__dataclass_fields__
        mask = next((np.asarray(getattr(result, m)) for m in ("reachable", "reached") if m in fields), None)
        for f in fields:
            if f in ("gap", "position_error", "angle_error", "q"):  # IKSolutions: NaN marks unreached
                continue
            value = getattr(result, f)
            if f in NAN_WHERE_UNREACHED and mask is not None and mask.dtype == bool:
                value = np.asarray(value)[mask]
            if not _finite(value):
                return False
        return True
    return True


@pytest.mark.parametrize("name", list(GOOD))
def test_good_calls_succeed_with_finite_results(name):
    fn, args, kwargs = GOOD[name]()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = fn(*args, **kwargs)
    assert _finite(result), f"the good call of {name} returned non-finite numbers"


@pytest.mark.parametrize("name, slot, what, bad, must_raise", list(_calls()))
def test_bad_shapes_raise_only_stridyn_errors(name, slot, what, bad, must_raise):
    fn, args, kwargs = GOOD[name]()
    args = list(args)
    for s, b in ((slot, bad),) if not isinstance(slot, tuple) else zip(slot, bad):
        if isinstance(s, int):
            args[s] = b
        else:
            kwargs = {**kwargs, s: b}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            result = fn(*args, **kwargs)
        except StridynError:
            return
        except Exception as exc:  # noqa: BLE001 - the point of the test
            pytest.fail(f"{name} with {what} for argument {slot!r} raised {type(exc).__name__}: {exc}")
    assert not must_raise, f"{name} accepted {what} for argument {slot!r} (returned {type(result).__name__})"
    assert _finite(result), f"{name} with {what} for argument {slot!r} returned non-finite numbers silently"
