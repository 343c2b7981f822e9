"""Ready-made scenes of stridyn's robots: the Wright leg (a configuration, an IK path animated) and
STriDER (a pose on its footholds with the support triangle, a set of forward displacement solutions
side by side or stepped through, coloured stable / unstable).

Every robot is drawn from its Pinocchio model (the bundled Xacro description), so what you see is
the reference model at the computed configuration, not a re-drawing of the paper's equations. The
ground frame is the scene's world frame, z up, lengths in [m].
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from stridyn._validation import as_float_array, as_positive, check_option
from stridyn.errors import InputError
from stridyn.viz.meshcat_viewer import COLORS, RobotView, Scene, _translation, grid_offsets

#: The Wright leg's joints in the Pinocchio model, in the paper's order q1..q4.
WRIGHT_JOINTS = ("q1", "q2", "q3", "q4")
#: Layouts of :func:`show_solutions`.
LAYOUTS = ("side_by_side", "stepped")


# --- Wright leg ------------------------------------------------------------------------------------

def wright_description(params=None):
    """The Wright leg's :class:`~stridyn.descriptions.RobotDescription` for ``params``
    (``LegParameters.example()`` by default), built from the bundled Xacro."""
    from stridyn.descriptions import load
    from stridyn.wright import LegParameters

    params = LegParameters.example() if params is None else params
    if not isinstance(params, LegParameters):
        raise InputError(f"params must be a LegParameters, got {type(params).__name__}", params)
    return load("wright", params.xacro_overrides())


def wright_q(model: pin.Model, q_leg) -> np.ndarray:
    """Full configuration(s) of the Wright model: body at rest at the origin, leg angles ``q_leg``.

    Args:
        model: the Wright leg's Pinocchio model (free-flyer body + joints q1..q4).
        q_leg: paper joint angles (q1, q2, q3, q4) [rad], shape (4,) or (n, 4).

    Returns:
        q of shape (nq,) or (n, nq).
    """
    q_leg = as_float_array(q_leg, "q_leg", (4,), batch=True)
    q = np.broadcast_to(pin.neutral(model), q_leg.shape[:-1] + (model.nq,)).copy()
    for k, joint in enumerate(WRIGHT_JOINTS):
        q[..., model.joints[model.getJointId(joint)].idx_q] = q_leg[..., k]
    return q


def wright_ik_path(params=None, n: int = 60, *, stride: float = 0.25, lift: float = 0.08,
                   sway: float = 0.05, offset: float = 0.2,
                   height: float = 0.85) -> tuple[np.ndarray, np.ndarray]:
    """A stepping cycle of the foot solved by the inverse kinematics (eq 43, corrected form).

    The foot point follows, in body components e0 (e03 down), a stance stroke along e02 (the leg
    plane at q1 = 0) at depth ``height`` and a swing back lifted by ``lift`` with a ``sway`` along e01
    about ``offset`` (which turns q1; the offset keeps the foot away from the q1 axis, where q1 is
    singular), the foot link kept along e03 (foot angle 0). At each sample the reached IK branch
    nearest the previous solution is taken, so the joint path is continuous.

    Args:
        params: the leg (``LegParameters.example()`` by default).
        n: samples over one cycle.
        stride: stroke length along e02 [m].
        lift: swing height [m].
        sway: amplitude along e01 [m].
        offset: mean distance of the foot from the shoulder along e01 [m].
        height: stance depth of the foot point below the shoulder along e03 [m].

    Returns:
        ``(q_leg, targets)``: joint angles (n, 4) [rad] and foot targets (n, 3) [m] (body components e0).

    Raises:
        UnreachableError: a target is out of reach for these parameters.
    """
    from stridyn.errors import UnreachableError
    from stridyn.wright import LegParameters
    from stridyn.wright.kinematics import inverse_kinematics_all

    params = LegParameters.example() if params is None else params
    n = int(n)
    if n < 2:
        raise InputError(f"n must be >= 2 samples, got {n}", n)
    t = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    targets = np.stack([offset + sway * np.sin(t), 0.5 * stride * np.cos(t),
                        height - lift * np.clip(np.sin(t), 0.0, None)], axis=1)
    sols = inverse_kinematics_all(params, targets, np.zeros(n))
    q_leg = np.empty((n, 4))
    prev = None
    for i in range(n):
        ok = np.flatnonzero(sols.reached[i])
        if ok.size == 0:
            raise UnreachableError(f"foot target {targets[i].tolist()} [m] is not reachable by any IK branch",
                                   targets[i])
        cand = sols.q[i, ok]
        ref = np.zeros(4) if prev is None else prev  # start on the branch nearest the stretched leg
        pick = int(np.argmin(np.linalg.norm(_wrap(cand - ref), axis=1)))
        q_leg[i] = prev = cand[pick]
    return q_leg, targets


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


def show_wright(scene: Scene, params=None, q_leg=(0.0, 0.35, -0.7, 0.35), *, name: str = "wright",
                frames: bool = False, ground: bool = True) -> RobotView:
    """Add the Wright leg at joint angles ``q_leg`` [rad] (body at the origin, at rest).

    Args:
        scene: the scene.
        params: the leg (``LegParameters.example()`` by default).
        q_leg: (q1, q2, q3, q4) [rad].
        name: scene path.
        frames: show the joint frames.
        ground: add a ground plane through the foot point at the stretched-leg configuration.

    Returns:
        The robot's :class:`RobotView`.
    """
    robot = wright_description(params)
    view = scene.add_robot(robot, name, q=wright_q(robot.model, q_leg))
    if frames:
        view.show_frames(True, frames=list(WRIGHT_JOINTS) + ["foot_point"], axis_length=0.08)
    if ground:
        q0 = pin.neutral(robot.model)
        data = robot.model.createData()
        pin.framesForwardKinematics(robot.model, data, q0)
        z = data.oMf[robot.model.getFrameId("foot_point")].translation[2]
        scene.add_ground(2.0, z=z - 0.02, name=f"{name}_ground")
        scene.add_grid(2.0, 0.1, z=z - 0.019, name=f"{name}_grid")
    scene.fit_camera()
    return view


def animate_wright_ik(scene: Scene, params=None, n: int = 60, *, name: str = "wright", fps: float = 30.0,
                      repetitions: int = 3) -> np.ndarray:
    """The Wright leg following :func:`wright_ik_path`, as a meshcat animation, with the foot's path
    drawn from Pinocchio's forward kinematics of the ``foot_point`` frame.

    Returns:
        The joint path (n, 4) [rad].
    """
    q_leg, _ = wright_ik_path(params, n)
    view = scene.robots.get(name) or show_wright(scene, params, q_leg[0], name=name)
    qs = wright_q(view.model, q_leg)
    fid = view.model.getFrameId("foot_point")
    data = view.model.createData()
    feet = []
    for q in qs:
        pin.framesForwardKinematics(view.model, data, q)
        feet.append(data.oMf[fid].translation.copy())
    scene.add_line(f"{name}_foot_path", np.vstack(feet), closed=True)
    scene.animate({name: qs}, fps=fps, repetitions=repetitions)
    return q_leg


def animate_wright_simulation(scene: Scene, result, *, name: str = "wright", fps: float = 30.0,
                              repetitions: int = 1) -> int:
    """Replay a :func:`stridyn.wright.simulate` result in real time as a meshcat animation.

    The joint angles are resampled at ``fps`` by linear interpolation of ``result.q`` over
    ``result.t``; the body is drawn at rest at the origin (a prescribed body motion is not shown).

    Args:
        scene: the scene (the leg is added as ``name`` if it is not there yet, with ``result.params``).
        result: a ``SimulationResult`` (``t`` (n,) [s], ``q`` (n, 4) [rad], ``params``).
        name: robot name in the scene.
        fps: playback frames per second.
        repetitions: how many times it plays.

    Returns:
        The number of animation frames.

    Raises:
        InputError: fewer than two samples, times not increasing.
    """
    t = as_float_array(result.t, "result.t", (None,))
    q = as_float_array(result.q, "result.q", (len(t), 4))
    if len(t) < 2 or np.any(np.diff(t) <= 0):
        raise InputError(f"a simulation to animate needs >= 2 increasing times, got {t.tolist()[:5]}...", t)
    fps = as_positive(fps, "fps")
    frames = np.arange(t[0], t[-1] + 0.5 / fps, 1.0 / fps)
    q_leg = np.stack([np.interp(frames, t, q[:, k]) for k in range(4)], axis=1)
    view = scene.robots.get(name) or show_wright(scene, result.params, q_leg[0], name=name)
    return scene.animate({name: wright_q(view.model, q_leg)}, fps=fps, repetitions=repetitions)


# --- STriDER ---------------------------------------------------------------------------------------

def _strider_robot(robot):
    from stridyn.strider import Strider

    return Strider() if robot is None else robot


def strider_q(robot, pose, angles) -> np.ndarray:
    """STriDER's Pinocchio configuration for a body pose and the (3, 3) leg angles [rad]
    (rows legs 1-3, columns Θ2, Θ3, Θ4), through ``Strider.q_from``."""
    angles = as_float_array(angles, "angles", (3, 3))
    return np.asarray(robot.q_from(pose, angles), dtype=float)


def show_strider(scene: Scene, robot=None, pose=None, angles=None, feet=None, *, name: str = "strider",
                 color=None, offset=(0.0, 0.0, 0.0), frames: bool = False, ground: bool = True,
                 camera: bool = True, ground_color="ground") -> RobotView:
    """STriDER standing on its footholds: the robot, the ground, the footholds, the support triangle
    and the projection of the centre of mass on the ground.

    Args:
        scene: the scene.
        robot: a :class:`stridyn.strider.Strider` (default ``Strider()``).
        pose: :class:`stridyn.strider.BodyPose`, ``pin.SE3`` or (4, 4) homogeneous matrix (default the
            paper's Table 3 pose).
        angles: (3, 3) leg angles [rad] (default: the inverse displacement at ``pose``, elbow down).
        feet: (3, 3) footholds in the ground frame [m] (default Table 4).
        name: scene path; the markers go under ``name/...``.
        color: robot colour (RGBA or a :data:`COLORS` key); ``None`` keeps the description's.
        offset: where to put the ground frame's origin in the scene [m] (to lay several side by side).
        frames: show the joint frames.
        ground: draw a ground tile under the feet.
        camera: aim the camera at this robot.
        ground_color: colour of the tile (``"ground_see_through"`` shows a body below the ground).

    Returns:
        The :class:`RobotView` (its configuration includes ``offset``).

    Raises:
        InputError: bad shapes or non-finite values (feet, angles, offset).
        UnreachableError: ``angles`` not given and a foothold is out of reach at ``pose``.
    """
    from stridyn.strider import BodyPose
    from stridyn.strider.model.paper_data import PAPER_FEET, PAPER_POSE

    from stridyn.strider.model.pose import as_pose

    robot = _strider_robot(robot)
    pose = PAPER_POSE if pose is None else as_pose(pose)
    feet = np.array(PAPER_FEET if feet is None else as_float_array(feet, "feet", (3, 3)))
    if angles is None:
        from stridyn.strider import inverse_displacement

        angles = inverse_displacement(robot, pose, feet, elbow="down")
    offset = as_float_array(offset, "offset", (3,))
    shifted = BodyPose(pose.rotation, pose.translation + offset)
    q = strider_q(robot, shifted, angles)
    view = scene.add_robot(robot.description, f"{name}/robot", color=color, q=q)
    if frames:
        view.show_frames(True, axis_length=0.12)
    placed = feet + offset
    if ground:
        z0, centre = float(np.min(placed[:, 2])), placed[:, :2].mean(axis=0)
        scene.add_ground(3.0, z=z0 - 0.002, center=centre, name=f"{name}/ground", color=ground_color)
        scene.add_grid(3.0, 0.25, z=z0 - 0.001, center=centre, name=f"{name}/grid", label=camera)
    scene.add_points(f"{name}/footholds", placed, radius=0.035)
    scene.add_polygon(f"{name}/support_triangle", placed + [0.0, 0.0, 0.003])
    com = robot.center_of_mass(q)
    scene.add_points(f"{name}/com", [[0.0, 0.0, 0.0]], radius=0.03, color="path")  # placed by its node
    scene.add_line(f"{name}/com_projection", [[0.0, 0.0, 0.0], [0.0, 0.0, float(np.mean(placed[:, 2])) - com[2]]],
                   color="path")
    for marker in ("com", "com_projection"):
        scene[f"{name}/{marker}"].set_transform(_translation(com))
    if camera:
        scene.fit_camera()
    return view


def strider_sway_path(robot=None, n: int = 60, *, radius: float = 0.15, tilt: float = 0.08, pose=None,
                      feet=None) -> tuple[list, np.ndarray]:
    """The body circling above its footholds (feet fixed), solved by the inverse displacement.

    The body centre moves on a horizontal circle of ``radius`` [m] around ``pose``'s position while
    the body tilts by ``tilt`` [rad] towards the direction of motion, as when STriDER shifts its weight.

    Args:
        robot: the :class:`stridyn.strider.Strider` (default ``Strider()``).
        n: samples over one circle.
        radius: circle radius [m].
        tilt: body tilt [rad].
        pose: centre pose, a BodyPose, ``pin.SE3`` or (4, 4) matrix (default the paper's Table 3).
        feet: (3, 3) footholds [m] (default Table 4).

    Returns:
        ``(poses, angles)``: n :class:`~stridyn.strider.BodyPose` and the joint angles (n, 3, 3)
        [rad] (elbow down).

    Raises:
        UnreachableError: a foothold is out of reach along the path.
    """
    from stridyn.strider import BodyPose, inverse_displacement
    from stridyn.strider.model.paper_data import PAPER_FEET, PAPER_POSE

    from stridyn.strider.model.pose import as_pose

    robot = _strider_robot(robot)
    pose = PAPER_POSE if pose is None else as_pose(pose)
    feet = PAPER_FEET if feet is None else as_float_array(feet, "feet", (3, 3))
    n = int(n)
    if n < 2:
        raise InputError(f"n must be >= 2 samples, got {n}", n)
    poses, angles = [], []
    for s in np.linspace(0.0, 2 * np.pi, n, endpoint=False):
        R = pin.rpy.rpyToMatrix(-tilt * np.sin(s), tilt * np.cos(s), 0.0) @ pose.rotation  # Ry(.) Rx(.)
        p = pose.translation + radius * np.array([np.cos(s), np.sin(s), 0.0])
        poses.append(BodyPose(R, p))
        angles.append(inverse_displacement(robot, poses[-1], feet, elbow="down"))
    return poses, np.array(angles)


def animate_strider_sway(scene: Scene, robot=None, n: int = 60, *, name: str = "strider", fps: float = 20.0,
                         repetitions: int = 3) -> int:
    """STriDER shifting its weight (:func:`strider_sway_path`) as a meshcat animation, feet on the
    footholds throughout; the body centre's path is drawn. Returns the number of frames."""
    robot = _strider_robot(robot)
    poses, angles = strider_sway_path(robot, n)
    view = scene.robots.get(f"{name}/robot") or show_strider(scene, robot, poses[0], angles[0], name=name)
    qs = np.array([strider_q(robot, p, a) for p, a in zip(poses, angles)])
    scene.add_line(f"{name}/body_path", np.array([p.translation for p in poses]), closed=True)
    com = np.array([robot.center_of_mass(q) for q in qs])
    # the projection line keeps its length: the centre of mass moves by millimetres in height here
    return scene.animate({view.name: qs}, fps=fps, repetitions=repetitions,
                         markers={f"{name}/com": com, f"{name}/com_projection": com})


def solution_title(k: int, row: int | None, solution, *, paper: bool = False, reason: bool = True) -> str:
    """How every view names forward displacement solution ``k``: ``"Table 6 row 4: stable"`` where the
    paper prints it (``row``, see :func:`stridyn.strider.paper.table6.paper_order`), else
    ``"solution 7: unstable"`` (``"(not in the paper)"`` added when ``paper``: the paper's example); with
    ``reason``, the first failed stability criterion on the following lines (wrapped, whole)."""
    import textwrap

    head = f"Table 6 row {row}" if row is not None else f"solution {k}" + (" (not in the paper)" if paper else "")
    head += f": {'stable' if solution.stable else 'unstable'}"
    if reason and solution.reasons:
        head += "\n" + textwrap.fill(solution.reasons[0], 46)  # wrapped, never cut: the reason is the point
    return head


def show_solutions(scene: Scene, robot, result, feet=None, *, layout: str = "side_by_side",
                   spacing: float = 3.6, seconds_per_solution: float = 1.5,
                   labels: Sequence[str] | None = None) -> list[str]:
    """Forward displacement solutions (like the paper's Figs 14-19), coloured stable (green) /
    unstable (red), on see-through grounds with a grid (a body below the ground stays visible).

    Args:
        scene: the scene.
        robot: the :class:`stridyn.strider.Strider` the solutions belong to.
        result: a :class:`stridyn.strider.ForwardResult` (or a sequence of its ``Solution``\\ s), in
            the order to number them (:func:`stridyn.strider.paper.table6.paper_order` gives the paper's).
        feet: (3, 3) footholds in the ground frame [m] (default Table 4).
        layout: ``"side_by_side"`` (a grid, ``spacing`` [m] apart, solution k under ``solutions/k``)
            or ``"stepped"`` (all at the same place, a meshcat animation showing one at a time for
            ``seconds_per_solution`` [s]; the browser's Animations panel pauses and scrubs it).
        spacing: grid spacing [m].
        seconds_per_solution: dwell time of the stepped layout [s].
        labels: one text label per solution (default :func:`solution_title` without a row).

    Returns:
        The scene paths of the solutions, in the order of ``result.solutions``.

    Raises:
        InputError: no solutions, unknown layout.
    """
    from stridyn.strider.model.paper_data import PAPER_FEET

    check_option(layout, "layout", LAYOUTS)
    spacing = as_positive(spacing, "spacing")
    solutions = list(getattr(result, "solutions", result))
    if not solutions:
        raise InputError("there are no solutions to show", result)
    if labels is not None and len(labels) != len(solutions):
        raise InputError(f"labels must have one entry per solution ({len(solutions)}), got {len(labels)}", labels)
    feet = PAPER_FEET if feet is None else feet
    offsets = grid_offsets(len(solutions), spacing) if layout == "side_by_side" else np.zeros((len(solutions), 3))
    paths = []
    for k, (sol, off) in enumerate(zip(solutions, offsets), start=1):
        path = f"solutions/{k}"
        show_strider(scene, robot, sol.pose, sol.angles, feet, name=path, offset=off,
                     color="stable" if sol.stable else "unstable", ground=layout == "side_by_side",
                     camera=False, ground_color="ground_see_through")
        label = labels[k - 1] if labels else solution_title(k, None, sol, reason=False)
        scene.add_label(f"{path}/label", label, off + [0.0, -1.25, 2.1], height=0.22,
                        color="stable" if sol.stable else "unstable")
        paths.append(path)
    if layout == "stepped":  # one ground for all: it must not blink with the solutions
        feet_arr = np.asarray(feet, dtype=float)
        z0, centre = float(feet_arr[:, 2].min()), feet_arr[:, :2].mean(axis=0)
        scene.add_ground(3.0, z=z0 - 0.002, center=centre, name="solutions_ground", color="ground_see_through")
        scene.add_grid(3.0, 0.25, z=z0 - 0.001, center=centre, name="solutions_grid")
        _step_through(scene, paths, seconds_per_solution)
    scene.fit_camera()
    return paths


def show_robot(scene: Scene, robot, q=None, *, name: str = "robot", frames: bool = False,
               grid: bool = True) -> RobotView:
    """Any robot (a :class:`~stridyn.descriptions.RobotDescription`, e.g. ``stridyn.load("solo12")``)
    at configuration ``q`` (default: Pinocchio's neutral one, a free-flyer base lifted so that the
    lowest visual point touches z = 0), on a grid whose spacing suits its size, the camera fitted.

    Returns:
        The :class:`RobotView`.

    Raises:
        InputError: ``q`` of the wrong size or with a non-unit base quaternion.
    """
    view = scene.add_robot(robot, name, q=q)
    root = view.model.joints[1] if view.model.njoints > 1 else None
    if q is None and root is not None and root.shortname() == "JointModelFreeFlyer":
        lifted = view.q.copy()
        lifted[root.idx_q + 2] -= view.bounds()[0][2]
        view.display(lifted)
    if frames:
        view.show_frames(True, axis_length=0.05)
    lo, hi = view.bounds()
    extent = float(np.max(hi[:2] - lo[:2]))
    spacing = _grid_spacing(extent)
    if grid:
        size = spacing * (2 * math.ceil(extent / spacing) + 2)
        scene.add_grid(size, spacing, z=min(0.0, float(lo[2])), center=(lo[:2] + hi[:2]) / 2, name=f"{name}_grid")
    scene.fit_camera()
    return view


def _grid_spacing(extent: float) -> float:
    """A 1-2-5 spacing [m] giving about 5 lines across ``extent`` [m]."""
    raw = max(extent, 1e-3) / 5
    power = 10.0 ** math.floor(math.log10(raw))
    return next(m * power for m in (1, 2, 5, 10) if m * power >= raw)


def _step_through(scene: Scene, paths: Sequence[str], seconds: float) -> None:
    """A meshcat animation toggling ``visible`` so that one of ``paths`` shows at a time."""
    import meshcat.animation as ma

    seconds = as_positive(seconds, "seconds_per_solution")
    fps = 10
    anim = ma.Animation(default_framerate=fps)
    dwell = max(1, int(round(seconds * fps)))
    for k in range(len(paths) + 1):  # the extra frame closes the last dwell
        frame = anim.at_frame(scene.vis, k * dwell)
        for j, path in enumerate(paths):
            frame[path].set_property("visible", "boolean", j == k % len(paths))
    for j, path in enumerate(paths):
        scene.set_visible(path, j == 0)
    scene.vis.set_animation(anim, play=True, repetitions=1000)


__all__ = ["COLORS", "LAYOUTS", "WRIGHT_JOINTS", "animate_strider_sway", "animate_wright_ik",
           "animate_wright_simulation", "show_robot", "show_solutions", "solution_title", "strider_sway_path",
           "show_strider",
           "show_wright", "strider_q", "wright_description", "wright_ik_path", "wright_q"]
