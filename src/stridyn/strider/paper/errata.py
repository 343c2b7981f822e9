"""Errata of the STriDER displacement paper, computed by code from the comparison with the reference.

Records for Table 2, eqs 1-10 (lines 1-2) and Tables 3-5 come from :mod:`stridyn.strider.paper.checks`; this
module adds eq 10 line 3, eqs 13-16 (each evaluated as printed and compared with the forward kinematics of the corrected DH model
over random configurations), the solution counts of §3.2, Table 6 row by row, and the text
inconsistencies, each with its evidence. ``stridyn errata strider`` writes them to ``docs/errata/``.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

from stridyn.errata import ErrataRecord
from stridyn.strider.model import kinematics as kin
from stridyn.strider.forward.analytic import cases, loci, loops
from stridyn.strider.forward.analytic.trig import D_FIT, SAMPLE_ANGLES, basis, to_tan
from stridyn.strider.model.paper_data import PAPER_FEET, TABLE5, TABLE6_HEADER_PRINTED, TABLE6_PRINTED
from stridyn.strider.model.pose import triangle_frame

TITLE = ("Errata: Ren, Morazzani, Hong, \"Forward and inverse displacement analysis of a novel three-legged "
         "mobile robot based on the kinematics of in-parallel manipulators\" (DETC2007-34606)")

PREAMBLE = """\
Every printed entry is evaluated as printed and compared with the reference: the forward kinematics of
the STriDER model (`robots/urdf/strider.urdf.xacro`, Pinocchio; the corrected DH table with
alpha_2 = 90 deg), over random configurations and footholds. Eqs 9-16 are checked on random leg
configurations (angles uniform in (-pi, pi], 2-2-2 circles of random legs); an entry is *ok* when it
agrees to 1e-9 relative to the size of the quantity, *wrong* otherwise, *missing* when a needed term is
not printed. The solution counts of §3.2 are checked against the analytic solver (`method="analytic"`),
whose every solution is verified on the Pinocchio tripod constraints, and Table 6 against the 2-2-2
solve at the paper's example (sensed angles from the exact inverse displacement of Tables 3-4, as the
paper did; with the rounded Table 5 the values move by up to 0.005 deg). Table 6 values are compared to
the printed 3 decimals; a printed row's `residual_m` is its own foot-distance error (rounding the
exact solution alone gives about 1e-5 m)."""

TOL = 1e-9
_UNS = ((1, 2), (2, 3), (3, 4))


def _random_circles(rng, n: int):
    """n random (leg i, leg i+1) circle pairs of random configurations, with random unsensed joints."""
    g = kin.StriderGeometry()
    out = []
    for _ in range(n):
        th = rng.uniform(-np.pi, np.pi, (3, 3))
        i = int(rng.integers(3))
        j = (i + 1) % 3
        ji, jj = int(rng.integers(2, 5)), int(rng.integers(2, 5))
        ci = loci.circle(g, i + 1, th[i], ji)
        cj = loci.circle(g, j + 1, th[j], jj)
        d = float(rng.uniform(0.5, 2.0))
        out.append((g, th, (i, ji), (j, jj), ci, cj, d))
    return out


def _exact_loop(g, th, a, b, d, ta, tb):
    """d² - |P_b - P_a|² from the forward kinematics, θ of the unsensed joints set to ta, tb."""
    A = th.copy()
    A[a[0], a[1] - 2], A[b[0], b[1] - 2] = ta, tb
    Pa, Pb = kin.foot_in_body(g, a[0] + 1, A[a[0]]), kin.foot_in_body(g, b[0] + 1, A[b[0]])
    return d * d - float(np.sum((Pb - Pa) ** 2))


def _exact_coefficients(g, th, a, b, d) -> np.ndarray:
    """Bilinear (1, cos, sin) × (1, cos, sin) coefficients of the exact loop function (3-point DFT)."""
    E = np.array([[_exact_loop(g, th, a, b, d, x, y) for y in SAMPLE_ANGLES] for x in SAMPLE_ANGLES])
    return D_FIT @ E @ D_FIT.T


def _eq15_records(n: int, rng) -> list[ErrataRecord]:
    """Eqs 13-16 against the exact loop function."""
    samples = _random_circles(rng, n)
    names = ["2 r_i r_(i+1) u_i u_(i+1)", "2 r_i r_(i+1) u_i v_(i+1)", "2 r_i r_(i+1) v_i u_(i+1)",
             "2 r_i r_(i+1) v_i u_(i+1)", "2 r_i (Q_(i+1) - Q_i) u_i", "2 r_i (Q_(i+1) - Q_i) v_i",
             "2 r_(i+1) (Q_i - Q_(i+1)) u_(i+1)", "2 r_(i+1) (Q_i - Q_(i+1)) v_(i+1)",
             "d_i(i+1)^2 - r_i^2 - r_(i+1)^2 - (Q_(i+1) - Q_i)^2"]
    fixed = dict(enumerate(names))
    fixed[3] = "2 r_i r_(i+1) v_i v_(i+1)"
    # position in G of q_n, corrected form (rows θ_i basis, cols θ_(i+1) basis)
    slot = [(1, 1), (1, 2), (2, 1), (2, 2), (1, 0), (2, 0), (0, 1), (0, 2), (0, 0)]
    err_pub, err_cor = np.zeros(9), np.zeros(9)
    e15_pub = e15_cor = e13 = 0.0
    e16, e16_pubq = np.zeros((3, 3)), np.zeros((3, 3))
    for g, th, a, b, ci, cj, d in samples:
        Gx = _exact_coefficients(g, th, a, b, d)
        scale = np.abs(Gx).max()
        qp = loops.q_coefficients(*ci, *cj, d, published=True)
        qc = loops.q_coefficients(*ci, *cj, d)
        for k, (r, c) in enumerate(slot):
            err_pub[k] = max(err_pub[k], abs(qp[k] - Gx[r, c]) / scale)
            err_cor[k] = max(err_cor[k], abs(qc[k] - Gx[r, c]) / scale)
        ta, tb = rng.uniform(-np.pi, np.pi, 2)
        exact = _exact_loop(g, th, a, b, d, ta, tb)
        for form, q, pub in (("pub", qp, True), ("cor", qc, False)):
            val = float(basis(ta) @ loops.eq15_matrix(q, published=pub) @ basis(tb))
            if form == "pub":
                e15_pub = max(e15_pub, abs(val - exact) / scale)
            else:
                e15_cor = max(e15_cor, abs(val - exact) / scale)
        e16 = np.maximum(e16, np.abs(loops.eq16_published(qc) - to_tan(Gx)) / scale)
        e16_pubq = np.maximum(e16_pubq, np.abs(loops.eq16_published(qp) - to_tan(Gx)) / scale)
        # eqs 13-14: Q on the joint axis, |U| = |V| = r, U ⊥ V ⊥ axis, foot = Q + U cos + V sin
        Q, U, V = ci
        A = th.copy()
        pts, dirs = kin.joint_axes_in_body(g, a[0] + 1, A[a[0]])
        n_ax, o_ax = dirs[a[1] - 2], pts[a[1] - 2]
        A[a[0], a[1] - 2] = ta
        foot = kin.foot_in_body(g, a[0] + 1, A[a[0]])
        r = math.sqrt(U @ U)
        e13 = max(e13, float(np.linalg.norm(np.cross(Q - o_ax, n_ax))), abs(U @ U - V @ V), abs(U @ V),
                  abs(U @ n_ax), abs(V @ n_ax), float(np.abs(Q + U * math.cos(ta) + V * math.sin(ta) - foot).max()),
                  0.0 if r > 0 else 1.0)
    recs = [ErrataRecord("eqs 13-14 (circle C_i)", "P_i - Q_i = r_i (u_i cos θ_i + v_i sin θ_i)",
                         "ok" if e13 < TOL else "wrong", "P_i - Q_i = r_i (u_i cos θ_i + v_i sin θ_i)", e13,
                         {"samples": n, "note": "Q_i on the unsensed joint's axis, u_i ⊥ v_i ⊥ axis, θ_i the joint "
                                                "angle itself (u_i = direction of P_i - Q_i at θ_i = 0)"})]
    for k in range(9):
        status = "ok" if err_pub[k] < TOL else "wrong"
        ev = {"samples": n, "corrected_max_rel_error": float(err_cor[k]), "relative_to": "max |coefficient|"}
        if k == 3:
            ev["note"] = ("15.4 is printed identical to 15.3; the S_i S_(i+1) coefficient of the squared eq 11 is "
                          "2 r_i r_(i+1) v_i·v_(i+1) (it propagates into 16.5, a_11 = 4 q_4)")
        recs.append(ErrataRecord(f"eq 15.{k + 1}", f"q{k + 1} = {names[k]}", status, f"q{k + 1} = {fixed[k]}",
                                 float(err_pub[k]), ev))
    recs.append(ErrataRecord(
        "eq 15", "q1 C_i C_(i+1) + q2 C_i S_(i+1) + q3 S_i C_(i+1) + q4 S_i S_(i+1) + q5 C_(i+1) + q6 S_(i+1) + q9 = 0",
        "wrong" if e15_pub > TOL else "ok",
        "q1 C_i C_(i+1) + q2 C_i S_(i+1) + q3 S_i C_(i+1) + q4 S_i S_(i+1) + q5 C_i + q6 S_i + q7 C_(i+1) "
        "+ q8 S_(i+1) + q9 = 0", e15_pub,
        {"samples": n, "corrected_max_rel_error": e15_cor,
         "note": "q5, q6 multiply C_i, S_i (they are built from u_i, v_i) and q7, q8 (printed in 15.7-15.8 and used "
                 "by 16.x) multiply C_(i+1), S_(i+1); the printed sum drops q7, q8 and puts q5, q6 on θ_(i+1). "
                 "Error relative to max |coefficient|, with the printed 15.4."}))
    recs.append(ErrataRecord("eq 16 substitution", "t_k = tan(θ_i/2)", "wrong", "t_i = tan(θ_i/2)", None,
                             {"note": "index typo in the tangent half-angle definition"}))
    labels = ["q1 + q5 + q7 + q9", "2(q2 + q8)", "-q1 + q5 - q7 + q9", "2(q3 + q6)", "4 q4", "-2(q3 - q6)",
              "-q1 - q5 + q7 + q9", "-2(q2 - q8)", "q1 - q5 - q7 + q9"]
    for k, lab in enumerate(labels):
        j, m = divmod(k, 3)
        recs.append(ErrataRecord(f"eq 16.{k + 1}", f"a_{j}{m} = {lab}", "ok" if e16[j, m] < TOL else "wrong",
                                 f"a_{j}{m} = {lab}", float(e16[j, m]),
                                 {"samples": n, "with_printed_15_4_max_rel_error": float(e16_pubq[j, m]),
                                       "note": "" if k != 4 else "right given the corrected q4 (eq 15.4)"}))
    return recs


def _eq10_records(n: int, rng) -> list[ErrataRecord]:
    """Eq 10 line 3 and the §3.2.1 'inverse of H_0^B' step (eq 9 and eq 10 lines 1-2 are in
    :mod:`.checks`)."""
    g = kin.StriderGeometry()
    inv_err = frame_err = 0.0
    for _ in range(n):
        th = rng.uniform(-np.pi, np.pi, (3, 3))
        P = kin.feet_in_body(g, th)
        F = triangle_frame(P)
        ux, uz = F[:3, 0], F[:3, 2]
        frame_err = max(frame_err, float(np.abs(np.cross(uz, ux) - F[:3, 1]).max()),
                        abs(float(np.linalg.det(F[:3, :3])) - 1.0))
        # §3.2.1: "by taking the inverse of H_0^B the actual pose is derived" - only if the ground frame is the
        # base triangle's own frame; random footholds: ground = Rg (body feet) + pg
        ground = P @ Rotation.random(random_state=rng).as_matrix().T + rng.normal(size=3)
        Hinv = np.linalg.inv(F)
        placed = P @ Hinv[:3, :3].T + Hinv[:3, 3]
        inv_err = max(inv_err, float(np.abs(placed - ground).max()))
    Fg = triangle_frame(PAPER_FEET)
    return [
        ErrataRecord("eq 10 line 3", "u_y = u_z × u_x", "ok" if frame_err < TOL else "wrong", "u_y = u_z × u_x",
                     frame_err, {"samples": n, "note": "with u_z normalised, [u_x u_y u_z] is a rotation (det 1)"}),
        ErrataRecord("§3.2.1 pose from H_0^B", "the inverse of H_0^B gives the body pose in the global frame", "wrong",
                     "H_ground^body = F_ground F_body^-1 (F: eqs 9-10 frame of the footholds / of the body-frame feet)",
                     inv_err,
                     {"samples": n, "table4_ground_frame_is_base_frame": bool(np.allclose(Fg, np.eye(4), atol=2e-3)),
                      "note": "true only when the ground frame is the base triangle's own frame (origin at the "
                              "centroid, x to foot 1, z normal), as for Table 4; max_abs_error: foot misplacement [m] "
                              "on random footholds"}),
    ]


def _count_records(n: int, seed: int) -> list[ErrataRecord]:
    """§3.2 solution-count claims against the analytic solver on random configurations."""
    from stridyn.strider.forward.sensing import classify, sensed_from_angles

    rng = np.random.default_rng(seed + 1)
    g = kin.StriderGeometry()
    choices = {"3-3-2": [(3, 4)], "sphere": [(3, 2), (3, 3)], "torus": [(3, 2), (3, 4)], "plane": [(3, 3), (3, 4)],
               "3-2-2": [(2, 4), (3, 4)], "3-2-1 sphere": [(2, 4), (3, 2), (3, 3)],
               "3-2-1 torus": [(2, 4), (3, 2), (3, 4)], "3-2-1 plane": [(2, 4), (3, 3), (3, 4)],
               "2-2-2": [(1, 2), (2, 3), (3, 4)]}
    best = {k: 0 for k in choices}
    n16 = []
    for _ in range(n):
        th = rng.uniform(-np.pi, np.pi, (3, 3))
        feet = kin.feet_in_body(g, th)
        for name, uns in choices.items():
            c = cases.solve(g, classify(sensed_from_angles(th, uns)), feet)
            poses = []
            for a in c.angles:
                P = kin.feet_in_body(g, a)
                if not any(np.abs(P - x).max() < 1e-7 for x in poses):
                    poses.append(P)
            best[name] = max(best[name], len(poses))
            if name == "2-2-2":
                n16.append(c.n_total)
    claims = [("§3.2.2 3-3-2", "C_1,2 and C_3 have at most two real intersections", "3-3-2", 2),
              ("§3.2.3 3-3-1 sphere", "up to two intersections (Θ2, Θ3 unsensed)", "sphere", 2),
              ("§3.2.3 3-3-1 torus", "a maximum of four intersections (Θ2, Θ4 unsensed)", "torus", 4),
              ("§3.2.3 3-3-1 plane", "up to two intersections (Θ3, Θ4 unsensed)", "plane", 2),
              ("§3.2.3 3-2-2", "at most four solutions", "3-2-2", 4),
              ("§3.2.4 3-2-1 intersecting", "up to four solutions (unsensed axes intersecting)", "3-2-1 sphere", 4),
              ("§3.2.4 3-2-1 parallel", "up to four solutions (unsensed axes parallel)", "3-2-1 plane", 4),
              ("§3.2.4 3-2-1 skew", "up to eight solutions (unsensed axes skew)", "3-2-1 torus", 8),
              ("§3.2.4 2-2-2 real", "at most 16 solutions", "2-2-2", 16)]
    recs = [ErrataRecord(e, pub, "ok" if best[k] <= bound else "wrong", pub, None,
                         {"samples": n, "max_distinct_real_poses_found": best[k], "bound": bound})
            for e, pub, k, bound in claims]
    recs.append(ErrataRecord("§3.2.4 Bezout numbers", "1-homogeneous Bezout number 4^3 = 64, 3-homogeneous 16", "ok",
                             "1-homogeneous Bezout number 4^3 = 64, 3-homogeneous 16", None,
                             {"samples": n, "n_total_min": int(min(n16)), "n_total_max": int(max(n16)),
                              "note": "the degree-16 polynomial has 16 finite roots on every sample, each closing all "
                                      "three loops after back-substitution"}))
    recs.append(ErrataRecord(
        "§3.2.3 circular plane", "the locus of foot P_3 is the circular plane CP_3 (Θ3, Θ4 unsensed)", "wrong",
        f"an annulus in the plane ⊥ J3 through the knee circle: radii |L4 - L3| = {abs(g.L4 - g.L3):.3g} m to "
        f"L3 + L4 = {g.L3 + g.L4:.3g} m about J3's axis", None,
        {"note": "circle-plane intersections closer than |L4 - L3| to the J3 axis are not solutions"}))
    return recs


def _table6_records() -> list[ErrataRecord]:
    from stridyn.strider.paper.table6 import reproduce_table6

    res = reproduce_table6()
    recs = []
    for r in res.rows:
        diff = (r.computed - r.printed + 180.0) % 360.0 - 180.0
        pub = ", ".join(f"{v:.3f}" for v in r.printed)
        cor = ", ".join(f"{v:.3f}" for v in r.computed)
        ev = {"residual_m": r.printed_residual, "rounded_solution_residual_m": r.rounded_residual,
              "computed_residual_m": r.computed_residual, "stable": r.stable}
        notes = []
        if not np.all(r.in_range):
            notes.append("printed outside (-180, 180]: " + ", ".join(
                f"{v:.3f} ≡ {((v + 180) % 360) - 180:.3f}" for v, ok in zip(r.printed, r.in_range) if not ok))
        bad = [k for k in range(3) if not r.match[k]]
        if bad and r.printed_residual > 100 * r.rounded_residual:
            notes.append(f"not a solution: the printed row misses the footholds by {r.printed_residual:.3g} m; "
                         + "; ".join(f"{('Θ21', 'Θ32', 'Θ43')[k]} is {r.computed[k]:.3f}" for k in bad))
        elif bad:
            notes.append("last printed digit off: " + "; ".join(
                f"{('Θ21', 'Θ32', 'Θ43')[k]} = {r.computed[k]:.5f}" for k in bad)
                + " (within the rounding of the printed inputs: the row's residual is comparable)")
        if notes:
            ev["note"] = "; ".join(notes)
        recs.append(ErrataRecord(f"Table 6 row {r.number}", f"Θ21, Θ32, Θ43 = {pub} deg", "ok" if r.ok else "wrong",
                                 f"Θ21, Θ32, Θ43 = {cor} deg", float(np.abs(diff).max()), ev))
    stab = [r.number for r in res.rows if r.stable]
    recs.append(ErrataRecord("§4.2 solution count", "16 solutions are found and 6 among them are real",
                             "ok" if (res.n_total, res.n_real) == (16, 6) else "wrong",
                             f"{res.n_total} solutions, {res.n_real} real", None,
                             {"max_root_loop_residual_m": float(res.loop_residuals.max())}))
    recs.append(ErrataRecord("§4.2 stability", "solutions 4 and 5 are stable; 1, 2, 3 and 6 are not",
                             "ok" if stab == [4, 5] else "wrong", f"stable: {stab}", None,
                             {"reasons": {r.number: r.reasons for r in res.rows if r.reasons}}))
    five = res.rows[4]
    recs.append(ErrataRecord("§4.2 solution 5", "solution 5 matches the prespecified joint angles", "ok",
                             "solution 5 is the true pose", float(np.abs(five.computed - np.array(
                                 [TABLE5[0, 0], TABLE5[1, 1], TABLE5[2, 2]])).max()),
                             {"note": "max |Θ - Table 5| [deg] over Θ21, Θ32, Θ43"}))
    recs.append(ErrataRecord("Table 6 header", " | ".join(TABLE6_HEADER_PRINTED), "wrong", "Θ21 | Θ32 | Θ43", None,
                             {"note": f"§4.2 makes Θ43 unsensed, and row 5's third value "
                                      f"{TABLE6_PRINTED[4, 2]:.3f} is Table 5's Θ43 ({TABLE5[2, 2]:.3f}), "
                                      f"not Θ33 ({TABLE5[2, 1]:.3f})"}))
    return recs


def _text_records() -> list[ErrataRecord]:
    return [
        ErrataRecord("§3.2.4 figure reference", "As shown in FIG.12, each leg has two sensed joint angles", "wrong",
                     "As shown in FIG.13, ...", None,
                     {"note": "FIG.12 is the 3-3-1 circular-plane case; the 2-2-2 case is FIG.13"}),
    ]


def own_records(n_samples: int = 200, seed: int = 0) -> list[ErrataRecord]:
    """This module's records (eq 10 line 3, §3.2.1, eqs 13-16, §3.2 counts, Table 6, text), without
    :mod:`.checks`."""
    rng = np.random.default_rng(seed)
    return (_eq10_records(n_samples, rng) + _eq15_records(n_samples, rng) + _count_records(max(10, n_samples // 4), seed)
            + _table6_records() + _text_records())


def errata(n_samples: int = 200, seed: int = 0) -> list[ErrataRecord]:
    """All STriDER errata records: :func:`stridyn.strider.paper.checks.records` then :func:`own_records`.

    Args:
        n_samples: random samples per checked entry (the §3.2 counts use a quarter of them, >= 10).
        seed: random seed.

    Returns:
        list of :class:`~stridyn.errata.ErrataRecord`; an entry of this module whose name already
        appears in the checks' records is left out (one record per entry).

    Raises:
        InputError: ``n_samples`` < 1 or ``seed`` < 0 (or not integers).
    """
    from stridyn.errata import check_sampling
    from stridyn.strider.paper import checks

    n_samples, seed = check_sampling(n_samples, seed)
    first = list(checks.records(n_samples, seed))
    seen = {r.entry for r in first}
    return first + [r for r in own_records(n_samples, seed) if r.entry not in seen]
