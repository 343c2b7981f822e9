"""``stridyn stance SOURCE --foot FRAME=X,Y,Z[,ROLL,PITCH,YAW] ... [--contact point|flat] (--sensed
JOINT=RAD ... | --pose x,y,z,roll,pitch,yaw [--broken JOINT ...])``.

Prints every body pose (and unsensed joint set) of a robot standing on point or flat feet, from the joints
whose encoders work. With ``--sensed`` the readings are given; with ``--pose`` they are made up: the
inverse displacement at that pose gives every stance joint (default branch) and the ``--broken``
joints are dropped, so the printed solutions must contain the given pose. ``--html`` writes a meshcat
page with every solution side by side.
"""

from __future__ import annotations

import numpy as np

from stridyn.cli._common import XACRO_NOTE, parse_angle
from stridyn.errors import InputError


def register(sub) -> None:
    p = sub.add_parser("stance", help="body pose of a legged robot from the joint encoders that work",
                       description="Forward displacement of any legged robot with point or flat feet on the ground: every "
                                   "body pose and unsensed joint set closing all contacts, with singularity and "
                                   "static stability (centre of mass over the support polygon; optionally the "
                                   "body over it and above the ground).")
    p.add_argument("source", metavar="SOURCE",
                   help="robot: bundled name (strider), example-robot-data name (solo12, anymal, ...) or a "
                        f"URDF/Xacro path; {XACRO_NOTE}")
    p.add_argument("--foot", action="append", required=True, metavar="FRAME[=X,Y,Z[,ROLL,PITCH,YAW]]",
                   help="a stance foot frame and its foothold in the ground frame [m]; a flat foot also needs "
                        "its sole's orientation [rad] (roll-pitch-yaw about fixed x, y, z); repeat per foot. "
                        "With --pose the coordinates may be left out: the foot is then put where the reference "
                        "posture at that pose places it (no default: at least one --foot is required)")
    p.add_argument("--contact", default="point", metavar="MODEL",
                   help="contact model of every foot: point (3-D, position held) or flat (6-D, the sole held "
                        "flat: position and orientation); per foot FRAME=MODEL,... (default: point)")
    p.add_argument("--sensed", action="append", default=[], metavar="JOINT=RAD",
                   help="a working encoder's reading in rad, or in degrees with a deg suffix (KFE=-90deg); "
                        "repeat per joint (default: none)")
    p.add_argument("--pose", metavar="x,y,z,roll,pitch,yaw",
                   help="make the readings up from this body pose by inverse displacement: x, y, z in m; roll, "
                        "pitch, yaw about the fixed x, y, z axes in rad, or in degrees with a deg suffix "
                        "(0,0,0.25,0,0,10deg) (default: not used, give --sensed)")
    p.add_argument("--broken", action="append", default=[], metavar="JOINT",
                   help="with --pose: a joint whose encoder is broken (dropped from the readings); repeat "
                        "(default: none)")
    p.add_argument("--residual-tol", type=float, default=1e-10, metavar="M",
                   help="largest accepted foot-to-foothold distance [m] (default 1e-10; raise it, e.g. 1e-3, "
                        "for noisy redundant readings to get the least-squares pose)")
    p.add_argument("--starts", type=int, default=None, metavar="N",
                   help="multi-start points (default: by the number of unsensed joints, 24 for one, 96 for "
                        "two, 384 for three, 768 for four, 1536 beyond)")
    p.add_argument("--stability", default="full", metavar="CRITERIA",
                   help="comma-separated criteria of the stability verdict: com (centre of mass over the "
                        "support polygon), body (body origin over it), height (body origin above the plane "
                        "through the footholds), upright (body z axis within 90 deg of the ground normal), or "
                        "full for all four; com alone is the CoM-only test (default: full)")
    p.add_argument("--html", metavar="FILE",
                   help="also write a meshcat page of every solution side by side, its folder created if missing; "
                        "a path ending in / is a folder to write SOURCE_stance.html into (default: none)")
    p.set_defaults(func=run)


def _floats(text: str, n: int, what: str) -> np.ndarray:
    try:
        vals = [float(x) for x in text.split(",")]
    except ValueError:
        vals = []
    if len(vals) != n or not np.all(np.isfinite(vals)):
        raise InputError(f"{what} must be {n} comma-separated finite numbers, got {text!r}", text)
    return np.array(vals)


def parse_feet(items: list[str], need_coordinates: bool) -> dict:
    """``["FL_FOOT=0.2,0.1,0", "L=0,0.1,0,0,0,0.2", "FR_FOOT"]`` -> ``{frame: foothold (3,) [m], pin.SE3
    (position [m], roll-pitch-yaw [rad]) or None}``.

    Raises:
        InputError: malformed coordinates (not 3 or 6 numbers), a repeated frame, or a bare frame
            without ``--pose``.
    """
    out: dict = {}
    for item in items:
        name, sep, coords = item.partition("=")
        if not name:
            raise InputError(f"--foot expects FRAME=X,Y,Z, got {item!r}", item)
        if name in out:
            raise InputError(f"--foot {name!r} given twice", name)
        if not sep and need_coordinates:
            raise InputError(f"--foot {item!r} has no foothold: give FRAME=X,Y,Z (bare frames only with --pose)", item)
        if not sep:
            out[name] = None
        elif len(coords.split(",")) == 6:
            v = _floats(coords, 6, f"--foot {name} foothold")
            out[name] = _pose(v)
        else:
            out[name] = _floats(coords, 3, f"--foot {name} foothold (X,Y,Z or X,Y,Z,ROLL,PITCH,YAW)")
    return out


def parse_contact(text: str):
    """``"flat"`` -> ``"flat"``; ``"L=flat,R=point"`` -> ``{"L": "flat", "R": "point"}`` (the models are
    checked by :class:`stridyn.Stance`).

    Raises:
        InputError: a per-foot item not of the form FRAME=MODEL.
    """
    if "=" not in text:
        return text
    out = {}
    for item in text.split(","):
        name, sep, model = item.partition("=")
        if not sep or not name:
            raise InputError(f"--contact expects MODEL or FRAME=MODEL,..., got {item!r}", item)
        out[name] = model
    return out


def _pose(v: np.ndarray):
    import pinocchio as pin

    return pin.SE3(pin.rpy.rpyToMatrix(*v[3:]), v[:3])


def parse_sensed(items: list[str]) -> dict:
    """``["FL_KFE=-1.6", ...]`` -> ``{joint: angle [rad]}``.

    Raises:
        InputError: an item not of the form JOINT=RAD or a repeated joint.
    """
    out = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or not name:
            raise InputError(f"--sensed expects JOINT=RAD, got {item!r}", item)
        if name in out:
            raise InputError(f"--sensed {name!r} given twice", name)
        out[name] = parse_angle(value, f"--sensed {name}")
    return out


def _rpy_pose(text: str):
    parts = text.split(",")
    if len(parts) != 6:
        raise InputError(f"--pose must be 6 comma-separated values x,y,z,roll,pitch,yaw, got {text!r}", text)
    xyz = _floats(",".join(parts[:3]), 3, "--pose x,y,z")
    rpy = [parse_angle(a, f"--pose {n}") for a, n in zip(parts[3:], ("roll", "pitch", "yaw"))]
    return _pose(np.concatenate([xyz, rpy]))


def _criteria(text: str) -> tuple[str, ...] | str:
    """``"height,body,com"`` -> the criteria tuple, ``"full"`` as it is (checked by :class:`stridyn.Stance`)."""
    if text.strip() == "full":
        return "full"
    return tuple(c.strip() for c in text.split(",") if c.strip()) or (text,)


def _readings(args):
    """The stance, the readings and (with --pose) the true pose."""
    import pinocchio as pin

    from stridyn import Stance, load

    if args.pose is None and args.broken:
        raise InputError(f"--broken {args.broken[0]!r} needs --pose (with --sensed, leave the joint out)", args.broken)
    if args.pose is not None and args.sensed:
        raise InputError(f"give --sensed or --pose, not both (got --sensed {args.sensed[0]!r})", args.sensed)
    feet = parse_feet(args.foot, args.pose is None)
    contact = parse_contact(args.contact)
    if args.pose is None:
        stance = Stance(args.source, feet, contact=contact, stability=_criteria(args.stability))
        return stance, parse_sensed(args.sensed), None
    pose = _rpy_pose(args.pose)
    robot = load(args.source)
    if any(v is None for v in feet.values()):
        probe = Stance(robot, {f: np.zeros(3) if v is None else v for f, v in feet.items()})
        model, data = probe.model, probe.model.createData()
        q = probe.configuration(pose, {})
        pin.framesForwardKinematics(model, data, q)
        feet = {f: data.oMf[model.getFrameId(f)].copy() if v is None else v for f, v in feet.items()}
    stance = Stance(robot, feet, contact=contact, stability=_criteria(args.stability))
    inv = stance.inverse_displacement(pose)
    for name in args.broken:
        if name not in inv.angles:
            raise InputError(f"--broken {name!r} is not a joint of the stance legs; they are: "
                             f"{', '.join(stance.joints)}", name)
    return stance, {n: v for n, v in inv.angles.items() if n not in args.broken}, pose


def format_solution(k: int, stance, sol, unsensed, mark: str = "") -> str:
    """One solution as text: position [m], roll-pitch-yaw [rad], the solved joints, checks."""
    import pinocchio as pin

    rpy = pin.rpy.matrixToRpy(sol.pose.rotation)
    joints = ", ".join(f"{n}={sol.angles[n]:+.6f}" for n in unsensed) or "none"
    lines = [f"  {k}. position [m] {np.array2string(sol.pose.translation, precision=6, sign='+')}"
             f"  rpy [rad] {np.array2string(rpy, precision=6, sign='+')}",
             f"     unsensed [rad]: {joints}",
             f"     residual {sol.residual:.2g} m, min singular value {sol.min_singular_value:.4g}"
             f"{' (near singular)' if sol.near_singular else ''}, "
             f"{'stable' if sol.stable else 'unstable'} (CoM margin {sol.margin:+.4g} m)"
             + ("" if sol.stable else f": {sol.support.reason}")]
    lines[0] += mark
    for tw in sol.twins:
        lines.append("     twin (same pose): " + ", ".join(f"{n}={v:+.6f}" for n, v in tw.items()))
    return "\n".join(lines)


def run(args) -> int:
    from stridyn.cli._common import output_file, output_name

    html = output_file(args.html, "--html", default_name=output_name(args.source, ".html", "stance")) \
        if args.html else None  # before the solve: the one output rule
    stance, sensed, pose = _readings(args)
    res = stance.forward_displacement(sensed, residual_tol=args.residual_tol, starts=args.starts)
    print(f"{stance.description.name}: {len(stance.legs)} feet down ({', '.join(l.foot for l in stance.legs)}), "
          f"{len(res.sensed)} joints sensed, unsensed: {', '.join(res.unsensed) or 'none'}")
    print(f"{len(res.solutions)} solution{'s' if len(res.solutions) != 1 else ''} ({res.starts} starts)"
          + (f": {res.reason}" if res.reason else ":"))
    for k, sol in enumerate(res.solutions, start=1):
        mark = ""
        if pose is not None and np.linalg.norm(sol.pose.translation - pose.translation) < 1e-8 \
                and np.abs(sol.pose.rotation - pose.rotation).max() < 1e-8:
            mark = "  <- the given pose"
        print(format_solution(k, stance, sol, res.unsensed, mark))
    if html is not None and res.solutions:
        from stridyn.viz.meshcat_viewer import Scene
        from stridyn.viz.stance_view import show_stance_solutions

        scene = Scene()
        show_stance_solutions(scene, stance, res)
        print(f"wrote {scene.save_html(html)}")
    return 0
