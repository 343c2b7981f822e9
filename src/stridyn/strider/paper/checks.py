"""Errata records for the STriDER paper's model entries: Table 2, Table 3, eqs 1-8, eqs 9-10, Tables 4-5.

Every record is computed: each printed entry is evaluated as printed and compared with the reference
(the Xacro model in Pinocchio and the corrected forms that agree with it), and the paper's own numbers
(Tables 3-5) are reproduced from the model. :mod:`stridyn.strider.paper.errata` collects these records with
the forward-displacement ones into ``docs/errata/strider.md``.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from stridyn.errata import ErrataRecord
from stridyn.errors import UnreachableError
from stridyn.strider.model import kinematics as kin
from stridyn.strider.model import paper_data as paper
from stridyn.strider.inverse import _elbow, feet_in_rotator_frames, inverse_displacement, wrap_angle
from stridyn.strider.model.pose import BodyPose, triangle_frame


def _robot():
    from stridyn.strider.model.robot import Strider

    return Strider()


def _table5_feet_error(dh, R=None) -> float:
    """Largest distance [m] between Table 4's feet and the feet that Table 5's angles give, in the
    Table 3 pose, with DH table ``dh`` (and body rotation ``R``, default the Table 3 order found)."""
    g = kin.StriderGeometry()
    R = paper.PAPER_POSE.rotation if R is None else R
    body = kin.feet_in_body(g, np.radians(paper.TABLE5), dh)
    ground = body @ R.T + paper.PAPER_POSE.translation
    return float(np.linalg.norm(ground - paper.PAPER_FEET, axis=1).max())


def _table2(records: list[ErrataRecord]) -> None:
    g = kin.StriderGeometry()
    pub, cor = kin.dh_published(g), kin.dh_corrected(g)
    err_pub, err_cor = _table5_feet_error(pub), _table5_feet_error(cor)
    # with alpha_2 = 0 the J2, J3, J4 axes are parallel: a planar leg
    th = np.radians(paper.TABLE5[0])
    _, dirs_pub = kin.joint_axes_in_body(g, 1, th, pub)
    parallel = float(abs(abs(dirs_pub[0] @ dirs_pub[1]) - 1.0))
    names = {"a": "a", "alpha": "α", "d": "d", "theta_offset": "Θ offset"}
    printed = {(r[0], k): v for r in paper.TABLE2 for k, v in zip(("a", "alpha", "d", "theta_offset"), r[1:])}
    for link, (rp, rc) in enumerate(zip(pub, cor), start=1):
        for field in ("a", "alpha", "d", "theta_offset"):
            vp, vc = getattr(rp, field), getattr(rc, field)
            same = math.isclose(vp, vc, abs_tol=0.0)
            shown = printed[(str(link), field)]
            corrected = shown if same else f"{math.degrees(vc):g}°"
            evidence = {"table5_feet_error_published_m": err_pub, "table5_feet_error_corrected_m": err_cor}
            if not same:
                evidence["note"] = (f"as printed, J2, J3 and J4 are parallel (|cos| - 1 = {parallel:.1e}): a planar "
                                    "leg, contradicting the rotator/flexure description and eqs 5-8; with "
                                    f"{corrected} Table 5's angles put the feet on Table 4 within {err_cor:.1e} m "
                                    f"(printed: {err_pub:.3f} m off)")
            records.append(ErrataRecord(f"Table 2 link {link} {names[field]}", shown, "ok" if same else "wrong",
                                        corrected, err_cor if same else err_pub, evidence))


def _table3(records: list[ErrataRecord]) -> None:
    x, y = math.radians(10.0), math.radians(5.0)
    Rx, Ry = pin.utils.rotate("x", x), pin.utils.rotate("y", y)
    orders = {"Rz Ry Rx (fixed X, then Y, then Z)": Ry @ Rx,
              "Rx Ry Rz (fixed Z, then Y, then X)": Rx @ Ry}
    errs = {k: _table5_feet_error(kin.dh_corrected(), R) for k, R in orders.items()}
    best = min(errs, key=errs.get)
    records.append(ErrataRecord(
        "Table 3 rotation order", "X Rotation 10°, Y Rotation 5°, Z Rotation 0° (order not stated)", "missing",
        f"R = {best}", errs[best],
        {"feet_error_by_order_m": errs,
         "note": f"only {best} reproduces Table 4 from Table 5 (feet within {errs[best]:.1e} m; the other order "
                 f"misses by {max(errs.values()):.4f} m)"}))


def _eqs_1_to_8(records: list[ErrataRecord], n_samples: int, seed: int) -> None:
    """Eqs 1-8 on random reachable stances, against Pinocchio (feet placed by the corrected angles)."""
    robot = _robot()
    g = robot.geometry
    rng = np.random.default_rng(seed)
    poses, feet = [], []
    while len(poses) < n_samples:
        pose = BodyPose.from_rotations(*rng.uniform(-0.3, 0.3, 2), rng.uniform(-np.pi, np.pi),
                                       [*rng.normal(0, 0.1, 2), rng.uniform(1.0, 1.7)])
        ang = rng.uniform(-np.pi, np.pi, (3, 3))
        ang[:, 2] = -np.abs(ang[:, 2])
        f = pose.to_ground(kin.feet_in_body(g, ang))
        try:
            inverse_displacement(robot, pose, f)
        except UnreachableError:
            continue
        poses.append(pose)
        feet.append(f)
    R = np.stack([p.rotation for p in poses])
    p = np.stack([p.translation for p in poses])
    feet = np.stack(feet)
    # eqs 1-4: the foothold in the rotator frame vs Pinocchio's leg{i}_hip frame
    xyz = feet_in_rotator_frames(g, R, p, feet)
    import pinocchio as pin

    err14 = 0.0
    D_pin = np.empty((n_samples, 3))
    foot_err = {"corrected": 0.0, "published": 0.0}
    for k in range(n_samples):
        q = robot.q_from(poses[k], np.zeros((3, 3)))
        pin.framesForwardKinematics(robot.model, robot.data, q)
        for leg in (1, 2, 3):
            oMh = robot.data.oMf[robot.model.getFrameId(f"leg{leg}_hip")]
            err14 = max(err14, float(np.abs(oMh.actInv(feet[k, leg - 1]) - xyz[k, leg - 1]).max()))
        ang = inverse_displacement(robot, poses[k], feet[k])
        pin.framesForwardKinematics(robot.model, robot.data, robot.q_from(poses[k], ang))
        for leg in (1, 2, 3):   # law of cosines at the knee, from Pinocchio's J3 axis point and foot
            o3 = robot.data.oMf[robot.model.getFrameId(f"leg{leg}_thigh")].translation
            r2 = float(np.sum((robot.data.oMf[robot.foot_frame_ids[leg - 1]].translation - o3) ** 2))
            D_pin[k, leg - 1] = (r2 - g.L3**2 - g.L4**2) / (2 * g.L3 * g.L4)
        for form in foot_err:
            ang = inverse_displacement(robot, poses[k], feet[k], form=form)
            foot_err[form] = max(foot_err[form], float(np.abs(robot.feet_world(robot.q_from(poses[k], ang))
                                                           - feet[k]).max()))
    records.append(ErrataRecord("eqs 1-4 (foothold in the rotator frame 1i)",
                                "H_o^1i = H_o^B H_B^0i H_0i^1i; d_1i^Pi = R_1i^o d_o^Pi + d_1i^o", "ok",
                                "same", err14, {"samples": n_samples, "reference": "Pinocchio frame legI_hip"}))
    D, cor = _elbow(g, xyz, -1.0, "corrected")
    _, pub = _elbow(g, xyz, -1.0, "published")
    x, y, z = xyz[..., 0], xyz[..., 1], xyz[..., 2]
    s = -np.sqrt(np.clip(1 - D**2, 0, None))
    # each published equation alone, fed with the corrected values of the others
    e5 = np.abs(wrap_angle(np.arctan2(x, y) + np.pi / 2 - cor[..., 0])).max()
    e6 = np.abs(wrap_angle(np.arctan2(D, s) - cor[..., 2])).max()
    t4 = cor[..., 2]
    e8 = np.abs(wrap_angle(np.arctan2(np.hypot(x, y), z - g.L2)
                           - np.arctan2(g.L3 + g.L4 * np.cos(t4), g.L4 * np.sin(t4)) - cor[..., 1])).max()
    e7 = float(np.abs(D - D_pin).max())
    common = {"samples": n_samples, "feet_error_corrected_m": foot_err["corrected"],
              "feet_error_published_m": foot_err["published"]}
    records.append(ErrataRecord(
        "eq 5 (Θ2i)", "Θ2i = Arctan2(x_Pi, y_Pi) + π/2", "wrong", "Θ2i = atan2(y_Pi, x_Pi) + π/2", float(e5),
        {**common, "note": "Arctan2(a, b) is Mathematica's ArcTan[a, b] = atan2(b, a); read as atan2(a, b) it is "
                           "wrong (Table 5's Θ21 = -10° comes out -80°)"}))
    records.append(ErrataRecord(
        "eq 6 (Θ4i)", "Θ4i = Arctan2(D, ±sqrt(1 - D²))", "wrong", "Θ4i = atan2(∓sqrt(1 - D²), D), elbow down = minus",
        float(e6), {**common, "note": "same argument order; the printed ± does not say which sign is elbow down: "
                                      "it is the minus sign (Θ4i < 0 in Table 5)"}))
    records.append(ErrataRecord("eq 7 (D)", "D = (x² + y² + (z - L2)² - L3² - L4²) / (2 L3 L4)", "ok", "same", e7,
                                {**common, "reference": "(|P_i - O_2i|² - L3² - L4²) / (2 L3 L4) from Pinocchio frames"}))
    records.append(ErrataRecord(
        "eq 8 (Θ3i)", "Θ3i = Arctan2(sqrt(x² + y²), z - L2) - Arctan2(L3 + L4 cos Θ4i, L4 sin Θ4i)", "wrong",
        "Θ3i = atan2(z - L2, sqrt(x² + y²)) - atan2(L4 sin Θ4i, L3 + L4 cos Θ4i)", float(e8),
        {**common, "note": "same argument order as eqs 5-6"}))
    records.append(ErrataRecord(
        "§3.1 text before eq 5", "The angle at the hip flexure joint, Θ2i, is found using Equation (5)", "wrong",
        "the hip rotator joint angle Θ2i", None,
        {"note": "Table 1 and the rest of §3.1 call J2 the rotator and J3 the flexure"}))


def _eqs_9_10(records: list[ErrataRecord]) -> None:
    P = paper.PAPER_FEET
    Pc = P.mean(axis=0)
    ux = (P[0] - Pc) / np.linalg.norm(P[0] - Pc)
    uz_printed = np.cross(ux, (P[1] - Pc) / np.linalg.norm(P[1] - Pc))
    norm = float(np.linalg.norm(uz_printed))
    H = triangle_frame(P)
    records.append(ErrataRecord("eq 9 (base centroid)", "P_c = (P_1 + P_2 + P_3) / 3", "ok", "same",
                                float(np.abs(H[:3, 3] - Pc).max()), {}))
    records.append(ErrataRecord(
        "eq 10 line 1", "u_z = (P_1 - P_c) / ||P_1 - P_c||", "wrong", "u_x = (P_1 - P_c) / ||P_1 - P_c||", None,
        {"note": "the first vector is u_x (the text: 'u_x being the unit vector pointing to the tip of leg 1')"}))
    records.append(ErrataRecord(
        "eq 10 line 2", "u_z = u_x × (P_2 - P_c) / ||P_2 - P_c||", "wrong",
        "u_z = u_x × (P_2 - P_c) / ||u_x × (P_2 - P_c)||", abs(norm - 1.0),
        {"norm_of_printed_u_z_table4": norm,
         "note": f"not a unit vector: its norm is sin(angle P_1 P_c P_2) = {norm:.4f} for Table 4's base"}))


def _table4(records: list[ErrataRecord]) -> None:
    P = paper.PAPER_FEET
    sides = np.linalg.norm(P - P[[1, 2, 0]], axis=1)
    for (i, j), s in zip(((1, 2), (2, 3), (3, 1)), sides):
        ok = round(float(s), 2) == paper.BASE_SIDE
        records.append(ErrataRecord(f"Table 4 |P{i}P{j}| vs §4.1 d = {paper.BASE_SIDE} m", f"{paper.BASE_SIDE}",
                                    "ok" if ok else "wrong", f"{s:.5f}", abs(float(s) - paper.BASE_SIDE),
                                    {"side_m": float(s)}))
    c = np.abs(P.mean(axis=0)).max()
    records.append(ErrataRecord("Table 4 centroid at the global origin (§4.1)", "(0, 0, 0)",
                                "ok" if c < 5e-4 else "wrong", "(0, 0, 0)", float(c), {}))


def _table5(records: list[ErrataRecord]) -> None:
    robot = _robot()
    ang = np.degrees(inverse_displacement(robot, paper.PAPER_POSE, paper.PAPER_FEET, elbow="down"))
    for i in range(3):
        for j in range(3):
            dec = int(paper.TABLE5_DECIMALS[i, j])
            printed = paper.TABLE5[i, j]
            ok = round(float(ang[i, j]), dec) == printed
            records.append(ErrataRecord(f"Table 5 leg {i + 1} Θ{j + 2}", f"{printed:.{dec}f}°", "ok" if ok else "wrong",
                                        f"{ang[i, j]:.{max(dec, 3)}f}°", abs(float(ang[i, j]) - printed),
                                        {"computed_deg": float(ang[i, j]), "printed_decimals": dec}))
    records.append(ErrataRecord(
        "§4.1 text after eq 8", "Table 4 lists the results of these calculations for an elbow down scenario", "wrong",
        "Table 5 lists ...", None, {"note": "Table 4 holds the foot positions; the joint angles are Table 5"}))


def records(n_samples: int = 200, seed: int = 0) -> list[ErrataRecord]:
    """Errata records for Table 2, Table 3, eqs 1-10, Table 4 and Table 5 (in that order).

    Args:
        n_samples: random stances for eqs 1-8.
        seed: their random seed.

    Returns:
        The records, computed at call time.
    """
    out: list[ErrataRecord] = []
    _table2(out)
    _table3(out)
    _eqs_1_to_8(out, n_samples, seed)
    _eqs_9_10(out)
    _table4(out)
    _table5(out)
    return out
