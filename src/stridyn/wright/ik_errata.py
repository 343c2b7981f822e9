"""Errata of Wright's inverse kinematics (eqs 42-43), computed line by line from random configurations.

Each line of eq 43 is an equation that the true joint angles of a reachable foot position must satisfy.
Sampling random legs and joint angles, taking the foot position and orientation from Pinocchio's
``foot`` frame (the Xacro model), and evaluating every printed line (the functions of
:mod:`stridyn.wright.kinematics` that the solvers use) on those true values shows which lines hold;
the corrected line is evaluated the same way. A last record runs the whole published
eq 43 and reports whether it recovers the configuration.
"""

from __future__ import annotations

import numpy as np

from stridyn.errata import ErrataRecord, check_sampling, reported_number
from stridyn.wright import kinematics as kin
from stridyn.wright.params import LegParameters

#: Lines of eqs 42-43 as printed (X_d = foot position relative to the shoulder in e0 components).
PUBLISHED = {
    "ik:eq42": "[A]_10^T (L1 e + [A]_21^T L2 e + [A]_21^T [A]_32^T L3 e + [A]_21^T [A]_32^T [A]_43^T L4 e)"
               " = X_d, e = (1, 0, 0)",
    "ik:tan(q1)": "tan(q1) = -(X_d1 / X_d2)",
    "ik:cos(q1+q2+q3)": "cos(q1 + q2 + q3) = n_d3",
    "ik:rho1": "rho1 = X_d3 - L1 - L4 cos(q2 + q3 + q4)",
    "ik:rho2": "rho2 = cos(q1) X_d1 - sin(q1) X_d2 - L4 sin(q2 + q3 + q4)",
    "ik:cos(q3)": "cos(q3) = (rho1^2 + rho2^2 - L2^2 - L3^2) / (2 L2 L3)",
    "ik:tan(q2)": "tan(q2) = ((L3 cos(q3) + L2) rho2 - L3 sin(q3) rho1) / ((L3 cos(q3) + L2) rho1 + L3 sin(q3) rho2)",
    "ik:round-trip": "eq 43 as a whole: X_d, n_d3 -> q1..q4",
}

#: The corrected lines (same conventions: X_d in e0 components, n_d3 = e41 . e03 = cos(phi)).
CORRECTED = {
    "ik:tan(q1)": "q1 = atan2(-X_d1, X_d2) or that + pi (tan(q1) = -(X_d1 / X_d2) holds; atan2 picks the side)",
    "ik:cos(q1+q2+q3)": "cos(q2 + q3 + q4) = n_d3 = e41 . e03; stridyn takes phi = q2 + q3 + q4 itself",
    "ik:rho2": "rho2 = cos(q1) X_d2 - sin(q1) X_d1 - L4 sin(q2 + q3 + q4)",
    "ik:tan(q2)": "q2 = atan2(numerator, denominator) of the printed ratio (tan(q2) = ... holds)",
    "ik:round-trip": "corrected eq 43 (stridyn.wright.inverse_kinematics) recovers q on one of its 4 branches",
}


def _angle_mod_pi(a: np.ndarray) -> np.ndarray:
    """|a| reduced modulo pi to [0, pi/2] [rad]: the error of an angle that only a tan fixes."""
    r = np.remainder(a, np.pi)
    return np.minimum(r, np.pi - r)


def pinocchio_foot(params: LegParameters, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Foot point relative to the shoulder and foot-frame orientation from Pinocchio (the Xacro model).

    Args:
        params: the leg (drives the Xacro arguments).
        q: joint angles [rad], shape (n, 4).

    Returns:
        ``(X, R)``: X (n, 3) [m] in body components e0; R (n, 3, 3), columns e41, e42, e43 in e0.
    """
    import pinocchio as pin

    from stridyn.descriptions import load

    desc = load("wright", params.xacro_overrides(), free_flyer=False)
    model = desc.model
    data = model.createData()
    foot, e0, shoulder = model.getFrameId("foot"), model.getFrameId("e0"), model.getJointId("q1")
    q = np.atleast_2d(q)
    X, R = np.empty((len(q), 3)), np.empty((len(q), 3, 3))
    for i, qi in enumerate(q):
        pin.framesForwardKinematics(model, data, qi)
        R0 = data.oMf[e0].rotation
        X[i] = R0.T @ (data.oMf[foot].translation - data.oMi[shoulder].translation)
        R[i] = R0.T @ data.oMf[foot].rotation
    return X, R


def _samples(n_samples: int, seed: int, params: LegParameters | None = None):
    """Random legs (a few, each loaded once into Pinocchio; or ``params`` every time) x random joint
    angles."""
    rng = np.random.default_rng(seed)
    n_sets = max(1, min(10, n_samples))
    per = -(-n_samples // n_sets)
    out = []
    for _ in range(n_sets):
        drawn = LegParameters.random(rng)  # drawn either way: the angles follow the same stream
        p = drawn if params is None else params
        q = rng.uniform(-np.pi, np.pi, (per, 4))
        X, R = pinocchio_foot(p, q)
        out.append((p, q, X, R))
    return out


def _record(entry: str, errors: np.ndarray, unit: str, tol: float, n: int, *, corrected_errors=None,
            note: str = "", corrected: str | None = None) -> ErrataRecord:
    err = float(np.max(errors))
    wrong = err > tol
    ev = {"samples": n, "unit": unit, "tolerance": tol}
    if corrected_errors is not None:
        ev["corrected_max_abs_error"] = float(np.max(corrected_errors))
    if note:
        ev["note"] = note
    fixed = CORRECTED.get(entry) if corrected is None else corrected
    return ErrataRecord(entry=entry, published=PUBLISHED[entry], status="wrong" if wrong else "ok",
                        corrected=fixed if (fixed and (wrong or entry in CORRECTED)) else PUBLISHED[entry],
                        max_abs_error=err, evidence=ev)


def ik_errata_records(n_samples: int = 200, seed: int = 0, *,
                      params: LegParameters | None = None) -> list[ErrataRecord]:
    """One errata record per line of eqs 42-43, plus one for the published eq 43 as a whole.

    Each printed line is evaluated on the true values (random legs ``LegParameters.random`` and joint
    angles uniform in (-pi, pi], foot position and orientation from Pinocchio's ``foot`` frame): its
    ``max_abs_error`` is how far the printed equation is from holding (in [m] for positions and
    rho, [rad] for angles fixed by a tan (modulo pi), dimensionless for cosines). The round-trip record
    feeds each sample's foot position and foot angle to the published eq 43 (all 8 candidates) and
    reports the best candidate's foot-position miss [m].

    Args:
        n_samples: number of (leg, configuration) samples (spread over up to 10 random legs).
        seed: random seed.
        params: evaluate every sample on this leg instead of random ones (the joint angles stay
            random); see :func:`stridyn.wright.errata.errata`.

    Returns:
        Records with entries ``ik:eq42``, ``ik:tan(q1)``, ``ik:cos(q1+q2+q3)``, ``ik:rho1``,
        ``ik:rho2``, ``ik:cos(q3)``, ``ik:tan(q2)``, ``ik:round-trip``.

    Raises:
        InputError: ``n_samples`` < 1 or ``seed`` < 0 (or not integers).
        ParameterError: ``params`` is not a :class:`LegParameters`.
    """
    n_samples, seed = check_sampling(n_samples, seed)
    errs: dict[str, list[np.ndarray]] = {k: [] for k in PUBLISHED}
    fixed: dict[str, list[np.ndarray]] = {k: [] for k in PUBLISHED}
    recovered, corrected_miss = [], []
    if params is not None and not isinstance(params, LegParameters):
        from stridyn.errors import ParameterError

        raise ParameterError(f"params must be a LegParameters or None, got {type(params).__name__}: {params!r}",
                             params)
    for p, q, X, R in _samples(n_samples, seed, params):
        L = p.L
        q1, q2, q3, q4 = q.T
        X1, X2, X3 = X.T
        n_d3 = R[:, 2, 0]  # e41 . e03, the third body component of the foot axis
        phi = kin.foot_angle(p, q)
        errs["ik:eq42"].append(np.linalg.norm(kin.foot_position(p, q) - X, axis=-1))
        errs["ik:tan(q1)"].append(_angle_mod_pi(q1 - np.arctan(kin.tan_q1_published(X1, X2))))
        fixed["ik:tan(q1)"].append(_angle_mod_pi(q1 - kin.q1_corrected(X1, X2)))  # exact up to the +pi branch
        errs["ik:cos(q1+q2+q3)"].append(np.abs(kin.nd3_published(q1, q2, q3) - n_d3))
        fixed["ik:cos(q1+q2+q3)"].append(np.abs(kin.nd3_corrected(q2, q3, q4) - n_d3))
        # lines 5-6 need rho1 = L2 c2 + L3 c23 and rho2 = L2 s2 + L3 s23 (links 2-3 in frame 1)
        rho1_true = L[1] * np.cos(q2) + L[2] * np.cos(q2 + q3)
        rho2_true = L[1] * np.sin(q2) + L[2] * np.sin(q2 + q3)
        errs["ik:rho1"].append(np.abs(kin.rho1_line(L, X3, phi) - rho1_true))
        errs["ik:rho2"].append(np.abs(kin.rho2_published(L, q1, X1, X2, phi) - rho2_true))
        fixed["ik:rho2"].append(np.abs(kin.rho2_corrected(L, q1, X1, X2, phi) - rho2_true))
        errs["ik:cos(q3)"].append(np.abs(np.cos(q3) - kin.cos_q3_line(L, rho1_true, rho2_true)))
        num, den = kin.tan_q2_terms(L, q3, rho1_true, rho2_true)
        with np.errstate(divide="ignore", invalid="ignore"):
            errs["ik:tan(q2)"].append(_angle_mod_pi(q2 - np.arctan(num / den)))
        fixed["ik:tan(q2)"].append(np.abs(kin._wrap(q2 - np.arctan2(num, den))))
        pub = kin.inverse_kinematics_all(p, X, phi, form="published")
        errs["ik:round-trip"].append(pub.position_error.min(axis=-1))
        recovered.append(pub.reached.any(axis=-1))
        cor = kin.inverse_kinematics_all(p, X, phi)
        corrected_miss.append(np.min(np.where(cor.reached, cor.position_error, np.inf), axis=-1))
        fixed["ik:round-trip"].append(np.abs(kin._wrap(cor.q - q[:, None, :])).max(-1).min(-1))
    cat = {k: np.concatenate(v) for k, v in errs.items()}
    fix = {k: np.concatenate(v) for k, v in fixed.items() if v}
    n = len(cat["ik:eq42"])
    notes = {
        "ik:eq42": "eq 42 agrees with the frames of eqs 13/15 and with Pinocchio's foot frame.",
        "ik:tan(q1)": "tan leaves q1 open by pi: q1 = atan2(-X_d1, X_d2) puts the foot on the +e12 side "
                      "(L2 s2 + L3 s23 + L4 s234 >= 0), +pi the other side; both are branches.",
        "ik:cos(q1+q2+q3)": "q1 turns about e11 while q2, q3 turn about e13, so q1 + q2 + q3 is no rotation "
                            "angle; lines 3-4 need q2 + q3 + q4, whose cosine is n_d3 = e41 . e03 (typo: "
                            "indices shifted by one). Printed, no line determines q4.",
        "ik:rho1": "rho1 is the e11 component of links 2-3, L2 cos q2 + L3 cos(q2 + q3).",
        "ik:rho2": "rho2 must be the e12 component of links 2-3, L2 sin q2 + L3 sin(q2 + q3); printed it "
                   "equals -sin(2 q1) (L2 s2 + L3 s23 + L4 s234) - L4 s234 (X_d1 and X_d2 swapped).",
        "ik:cos(q3)": "law of cosines; holds given the true rho1, rho2.",
        "ik:tan(q2)": "holds given the true rho1, rho2, q3; tan fixes q2 only modulo pi, atan2 of the "
                      "printed numerator and denominator fixes it.",
    }
    tol_m, tol_rad, tol_1 = 1e-9, 1e-9, 1e-9
    out = [
        _record("ik:eq42", cat["ik:eq42"], "m", tol_m, n, note=notes["ik:eq42"]),
        _record("ik:tan(q1)", cat["ik:tan(q1)"], "rad (mod pi)", tol_rad, n, corrected_errors=fix["ik:tan(q1)"],
                note=notes["ik:tan(q1)"]),
        _record("ik:cos(q1+q2+q3)", cat["ik:cos(q1+q2+q3)"], "1", tol_1, n,
                corrected_errors=fix["ik:cos(q1+q2+q3)"], note=notes["ik:cos(q1+q2+q3)"]),
        _record("ik:rho1", cat["ik:rho1"], "m", tol_m, n, note=notes["ik:rho1"]),
        _record("ik:rho2", cat["ik:rho2"], "m", tol_m, n, corrected_errors=fix["ik:rho2"], note=notes["ik:rho2"]),
        _record("ik:cos(q3)", cat["ik:cos(q3)"], "1", tol_1, n, note=notes["ik:cos(q3)"]),
        _record("ik:tan(q2)", cat["ik:tan(q2)"], "rad (mod pi)", tol_rad, n, corrected_errors=fix["ik:tan(q2)"],
                note=notes["ik:tan(q2)"]),
    ]
    rec = np.concatenate(recovered)
    cmiss = np.concatenate(corrected_miss)
    rt = _record("ik:round-trip", cat["ik:round-trip"], "m", tol_m, n, corrected_errors=cmiss,
                 note=(f"published eq 43 (lines 1, 3-6; lines 3-4 fed phi since line 2 cannot give q4) reaches the "
                       f"foot position on {rec.sum()} of {n} samples with its best of 8 candidates "
                       f"(median miss {np.median(cat['ik:round-trip']):.3g} m); the corrected form reaches "
                       f"all {n} (worst miss {reported_number(cmiss.max()):.3g} m) and recovers the sampled q on "
                       f"one of its branches to {reported_number(fix['ik:round-trip'].max()):.3g} rad."))
    rt.evidence["recovered_fraction"] = float(rec.mean())
    rt.evidence["corrected_q_recovery_rad"] = float(fix["ik:round-trip"].max())
    out.append(rt)
    return out
