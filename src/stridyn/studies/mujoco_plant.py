"""MuJoCo as the plant: a robot nobody here wrote the dynamics of, moving under real contact physics.

The estimators of :mod:`stridyn.strider` and :mod:`stridyn.stance` are checked against MuJoCo, an
independent physics engine: its integrator, its soft contacts with friction (feet that roll, slip and
sink a little), joint damping and dry friction, and encoders read from its state with Gaussian noise
and quantisation. A :class:`Plant` is the robot's URDF (the one Pinocchio reads) loaded by MuJoCo with
``<compiler inertiafromgeom="false" discardvisual="true"/>`` (else a massless link gets a mass from
its collision shape) and every geometry removed (:func:`mujoco_urdf`), plus what a URDF cannot say: a
free joint on the root link, a sphere on each foot, a ground plane. Joint torques are written to
``qfrc_applied``. The body pose MuJoCo reports is the truth the estimates are compared with.

Frames: MuJoCo's world is the ground frame, its root body is Pinocchio's free-flyer (URDF root link)
frame; quaternions are (w, x, y, z) in MuJoCo, (x, y, z, w) in Pinocchio.
"""

from __future__ import annotations

import functools
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from stridyn._validation import as_float_array, as_positive
from stridyn.errors import InputError

#: MuJoCo's compiler settings for these URDFs: inertias from the file, not from the collision shapes; no
#: visuals; fixed links kept as bodies (the foot frames stay bodies); inertias taken as given.
COMPILER = ('<compiler inertiafromgeom="false" discardvisual="true" fusestatic="false" '
            'balanceinertia="false"/>')


def mujoco_urdf(urdf: str) -> str:
    """The URDF as MuJoCo should load it: :data:`COMPILER` injected and every geometry removed (meshes
    are not needed for dynamics; the contacts are added where they belong, :func:`build_plant`)."""
    text = re.sub(r"<visual\b.*?</visual>|<collision\b.*?</collision>", "", urdf, flags=re.S)
    text = re.sub(r"<\?xml.*?\?>", "", text)
    return re.sub(r"(<robot\b[^>]*>)", r"\1<mujoco>" + COMPILER + "</mujoco>", text, count=1)


@dataclass(frozen=True)
class Contact:
    """The ground contact of the plant's feet.

    Attributes:
        pivot: hold each foot frame's origin on the ground point where it starts by a MuJoCo ``connect``
            equality (a ball joint on the ground, soft like every MuJoCo constraint), instead of the
            sphere's frictional contact (which lets the sphere roll and creep).
        radius: foot sphere radius [m] (centred on the foot frame).
        friction: sliding, torsional [m] and rolling [m] friction coefficients (MuJoCo ``condim=6``).
        timeconst: contact stiffness as MuJoCo's ``solref`` time constant [s] (smaller: stiffer).
        dampratio: ``solref`` damping ratio.
        noslip_iterations: MuJoCo's no-slip solver iterations (0: its soft friction lets a loaded foot creep).
    """

    pivot: bool = False
    radius: float = 0.02
    friction: tuple = (1.0, 0.01, 0.001)
    timeconst: float = 0.004
    dampratio: float = 1.0
    noslip_iterations: int = 0


class Plant:
    """A free-flying robot standing on the MuJoCo ground, driven by joint torques.

    Args:
        description: the robot (:class:`~stridyn.descriptions.RobotDescription`, its ``urdf`` and Pinocchio
            ``model``).
        feet: foot frame names (URDF links) that get a contact sphere.
        contact: the feet's :class:`Contact`.
        ground_height: z of the ground plane [m] in the ground frame.
        timestep: integration step [s].
        damping: viscous damping of every joint [N m s/rad].
        frictionloss: dry friction of every joint [N m].
        gravity: (3,) [m/s^2].

    Attributes:
        model, data: MuJoCo's ``MjModel`` / ``MjData``.
        body_id: MuJoCo id of the root body (Pinocchio's free-flyer frame).
    """

    def __init__(self, description, feet: Sequence[str], *, contact: Contact = Contact(), ground_height: float = 0.0,
                 timestep: float = 5e-4, damping: float = 0.0, frictionloss: float = 0.0,
                 gravity=(0.0, 0.0, -9.81)):
        import mujoco

        self.description = description
        self.pin_model: pin.Model = description.model
        self.contact = contact
        spec = mujoco.MjSpec.from_string(mujoco_urdf(description.urdf))
        root = spec.worldbody.first_body()
        root.add_freejoint()
        spec.option.timestep = as_positive(timestep, "timestep")
        spec.option.gravity = np.asarray(gravity, dtype=float)
        spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
        spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        spec.option.noslip_iterations = int(contact.noslip_iterations)
        spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 1], pos=[0, 0, float(ground_height)],
                                condim=6, friction=list(contact.friction))
        names = {b.name for b in spec.bodies}
        for foot in feet:
            if foot not in names:
                raise InputError(f"foot {foot!r} is not a link of {description.name!r} in MuJoCo", foot)
            spec.body(foot).add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[contact.radius, 0, 0], condim=6,
                                     friction=list(contact.friction), solref=[contact.timeconst, contact.dampratio],
                                     mass=0.0)
        if contact.pivot:
            for foot in feet:
                eq = spec.add_equality()
                eq.type = mujoco.mjtEq.mjEQ_CONNECT
                eq.objtype = mujoco.mjtObj.mjOBJ_BODY
                eq.name1, eq.name2 = foot, "world"
                eq.data = np.zeros(len(eq.data))     # anchor at the foot frame's origin (default (0, 1, 0))
                eq.solref = [contact.timeconst, contact.dampratio]
        for j in spec.joints:
            if j.type != mujoco.mjtJoint.mjJNT_FREE:
                try:
                    j.damping = damping                   # MuJoCo 3: a number
                except TypeError:
                    j.damping = [damping, 0.0, 0.0]       # MuJoCo 4: (linear, higher-order terms)
                j.frictionloss = frictionloss
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self._mujoco = mujoco
        self.body_id = self.model.body(root.name).id
        self.feet = tuple(feet)
        self.foot_ids = np.array([self.model.body(f).id for f in feet])
        model = self.pin_model
        self.joints = tuple(model.names[j] for j in range(2, model.njoints) if model.joints[j].nv == 1)
        self._qadr = {n: int(self.model.jnt_qposadr[self.model.joint(n).id]) for n in self.joints}
        self._vadr = {n: int(self.model.jnt_dofadr[self.model.joint(n).id]) for n in self.joints}

    # -- state -----------------------------------------------------------------------------------
    def set_configuration(self, q) -> None:
        """Put the plant at Pinocchio configuration ``q`` (nq,), at rest (base position [m], quaternion
        (x, y, z, w), joints)."""
        q = as_float_array(q, "q", (self.pin_model.nq,))
        d = self.data
        d.qpos[:3] = q[:3]
        d.qpos[3:7] = [q[6], q[3], q[4], q[5]]
        for n in self.joints:
            d.qpos[self._qadr[n]] = q[self.pin_model.joints[self.pin_model.getJointId(n)].idx_q]
        d.qvel[:] = 0.0
        d.qfrc_applied[:] = 0.0
        self._mujoco.mj_forward(self.model, self.data)
        if self.contact.pivot:   # the ball joints' ground points: where the feet are now
            for e, i in enumerate(self.foot_ids):
                self.model.eq_data[e, 3:6] = self.data.xpos[i]
            self._mujoco.mj_forward(self.model, self.data)

    def body_pose(self) -> pin.SE3:
        """MuJoCo's true pose of the root body in the ground frame (position [m])."""
        return pin.SE3(self.data.xmat[self.body_id].reshape(3, 3).copy(), self.data.xpos[self.body_id].copy())

    def configuration(self) -> np.ndarray:
        """The plant's state as a Pinocchio configuration (nq,)."""
        d = self.data
        q = pin.neutral(self.pin_model)
        q[:3] = d.qpos[:3]
        w, x, y, z = d.qpos[3:7]
        q[3:7] = np.array([x, y, z, w]) / math.sqrt(w * w + x * x + y * y + z * z)
        for n in self.joints:
            q[self.pin_model.joints[self.pin_model.getJointId(n)].idx_q] = d.qpos[self._qadr[n]]
        return q

    def joint_positions(self, names: Sequence[str]) -> np.ndarray:
        """True joint positions [rad] of ``names``."""
        return np.array([self.data.qpos[self._qadr[n]] for n in names])

    def joint_velocities(self, names: Sequence[str]) -> np.ndarray:
        """True joint velocities [rad/s] of ``names``."""
        return np.array([self.data.qvel[self._vadr[n]] for n in names])

    def foot_positions(self) -> np.ndarray:
        """(k, 3) foot frame origins (sphere centres) in the ground frame [m]."""
        return self.data.xpos[self.foot_ids].copy()

    def apply_torques(self, torques: Mapping) -> None:
        """Joint torques ``{joint: [N m]}`` for the next steps (other joints: none)."""
        self.data.qfrc_applied[:] = 0.0
        for n, tau in torques.items():
            self.data.qfrc_applied[self._vadr[n]] = tau

    def push_foot(self, foot: str, force) -> None:
        """An external force (3,) [N] in the ground frame on foot ``foot`` (until set again; zeros to stop)."""
        i = self.model.body(foot).id
        self.data.xfrc_applied[i, :3] = as_float_array(force, "force", (3,))

    def step(self, n: int = 1) -> None:
        """Integrate ``n`` steps of :attr:`model.opt.timestep`."""
        for _ in range(int(n)):
            self._mujoco.mj_step(self.model, self.data)

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return float(self.data.time)


class Encoders:
    """Joint encoders: the true angle plus Gaussian noise, then quantised to the encoder's counts.

    Args:
        sigma: noise standard deviation [rad].
        counts: counts per turn (a 2^16-count encoder: 65536); quantisation step 2 pi / counts [rad].
        seed: random seed.
    """

    def __init__(self, sigma: float, counts: int = 2 ** 16, seed: int = 0):
        self.sigma = as_positive(sigma, "sigma", allow_zero=True)
        if isinstance(counts, bool) or not isinstance(counts, (int, np.integer)) or counts < 1:
            raise InputError(f"counts must be an integer >= 1 (counts per turn), got {counts!r}", counts)
        self.step = 2 * math.pi / int(counts)
        self.rng = np.random.default_rng(seed)

    def read(self, angles) -> np.ndarray:
        """Readings [rad] of true angles [rad]."""
        a = np.asarray(angles, dtype=float)
        return self.step * np.round((a + self.rng.normal(0.0, self.sigma, a.shape)) / self.step)

    @property
    def effective_sigma(self) -> float:
        """Standard deviation [rad] of a reading's error: noise and quantisation (uniform, step / sqrt 12)."""
        return math.sqrt(self.sigma ** 2 + self.step ** 2 / 12.0)


def static_torques(model: pin.Model, J: np.ndarray, q: np.ndarray, actuated_v) -> tuple[np.ndarray, np.ndarray]:
    """Joint torques [N m] holding configuration ``q`` still on point feet, and the foot forces (k, 3) [N].

    The statics ``g(q) = S^T tau + J^T f`` (Pinocchio generalized gravity ``g``; ``J`` (3k, nv) the point
    contacts' Jacobian, :meth:`~stridyn.stance.contacts.Contacts.errors_and_jacobian`; ``S`` selects the
    actuated velocity columns) have more unknowns than equations on a redundant stance; of the solutions
    the one with the smallest horizontal foot forces is taken (the feet then need the least friction).

    Args:
        model: the Pinocchio model.
        J: (3k, nv) contact Jacobian at ``q``, rows foot x/y/z in the ground frame.
        q: configuration (nq,).
        actuated_v: velocity indices of the actuated joints.

    Returns:
        ``(tau (len(actuated_v),) [N m], f (k, 3) [N] ground on foot, ground frame)``.
    """
    import scipy.linalg

    actuated_v = np.asarray(actuated_v, dtype=int)
    na, nf = len(actuated_v), J.shape[0]
    g = pin.computeGeneralizedGravity(model, model.createData(), np.asarray(q, dtype=float))
    S = np.zeros((model.nv, na))
    S[actuated_v, np.arange(na)] = 1.0
    A = np.hstack([S, J.T])
    x0 = np.linalg.lstsq(A, g, rcond=None)[0]
    N = scipy.linalg.null_space(A)
    tangential = np.zeros((2 * nf // 3, na + nf))
    for i in range(nf // 3):
        tangential[2 * i, na + 3 * i], tangential[2 * i + 1, na + 3 * i + 1] = 1.0, 1.0
    if N.shape[1]:
        x0 = x0 + N @ np.linalg.lstsq(tangential @ N, -tangential @ x0, rcond=None)[0]
    # at rest M a + b = tau + J^T f reduces to g = tau + J^T f: f is the ground's force on the feet
    return x0[:na], x0[na:].reshape(-1, 3)


def pose_error(model: pin.Model, true: pin.SE3, estimate: pin.SE3) -> np.ndarray:
    """(6,) error of an estimated body pose: ``log6(true^-1 estimate)``, linear [m] then angular [rad],
    in the body frame (the tangent of :meth:`Solution.covariance`)."""
    return np.asarray(pin.log6(true.inverse() * estimate).vector)


def sigma_bounds(cov: np.ndarray) -> tuple[float, float]:
    """``(position σ [m], rotation σ [rad])``: square roots of the traces of a (6, 6) pose covariance's
    blocks (the deviation of the error's norm, to first order)."""
    return math.sqrt(max(float(np.trace(cov[:3, :3])), 0.0)), math.sqrt(max(float(np.trace(cov[3:, 3:])), 0.0))


def figure(path, t, series, *, title: str) -> str:
    """An errors figure: one panel per ``(label, unit, error (n,), 3σ band (n,) or None)`` in ``series``,
    against time ``t`` [s]; constrained layout. Returns the path written."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt
    from pathlib import Path

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig, axes = plt.subplots(len(series), 1, figsize=(7.0, 2.3 * len(series)), sharex=True, layout="constrained")
    axes = np.atleast_1d(axes)
    for ax, (label, unit, err, band) in zip(axes, series):
        ax.plot(t, err, lw=1.0, color="#1f5fa8", label=label)
        if band is not None:
            ax.fill_between(t, 0.0, band, color="#8c8c8c", alpha=0.3, lw=0, label="predicted 3σ")
        ax.set_ylabel(f"{label} [{unit}]")
        ax.legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(title, fontsize=10)
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)
    return str(path)


# --- the studies' command line: a MuJoCo run is one long simulation, the sweep runs several -----------
def add_sweep_arguments(parser) -> None:
    """``--scheduler``/``--connect-timeout`` and ``--progress/--no-progress``, as every study takes them
    (:mod:`stridyn.cli._common`): here they say where the runs of a study's sweep (seeds, models) go."""
    from stridyn.cli._common import add_progress_argument, add_scheduler_argument

    add_scheduler_argument(parser)
    add_progress_argument(parser)


def add_seed_arguments(parser) -> None:
    """``--seed S`` (the figure's run) and ``--seeds N``: N noise seeds S, S+1, ... each a full run."""
    parser.add_argument("--seed", type=int, default=0, help="noise seed of the run drawn in the figure (default 0)")
    parser.add_argument("--seeds", type=int, default=1, metavar="N",
                        help="number of runs, noise seeds SEED, SEED+1, ... (default 1); the runs after the "
                             "first (the figure's, in this process) are swept on --scheduler, one point each")


def run_sweep(fn, points, args, desc: str):
    """:func:`stridyn.sweep.run` of ``fn`` over ``points`` on the command line's ``--scheduler``, with its
    ``--progress`` and ``--connect-timeout``; a failed run is an error naming the point and the cause."""
    from stridyn import sweep
    from stridyn.cli._common import connected_scheduler, progress_on, sweep_scheduler
    from stridyn.errors import SolverError

    with connected_scheduler(args) as scheduler:
        res = sweep.run(fn, points, scheduler=sweep_scheduler(scheduler), progress=progress_on(args), desc=desc,
                        connect_timeout=args.connect_timeout)
    if res.failures:
        f = res.failures[0]
        raise SolverError(f"{desc}: {len(res.failures)} run(s) failed, first {f.point}: {f.error}", f.point)
    return res


def _seed_point(run_summary, point: dict) -> dict:
    """A sweep point ``{"seed": s}`` as ``run_summary(s)``."""
    return run_summary(int(point["seed"]))


def seeded_study(args, study: str, run, summary, write_figure, figure_name: str, **options) -> int:
    """The command body of a seeded MuJoCo study (``stridyn study mujoco-strider``, ``mujoco-solo``): one run
    at ``--seed`` (its summary as JSON, its figure written into ``--output``), then one JSON line per further
    seed (:func:`further_seeds`, swept on ``--scheduler``).

    Args:
        args: the parsed command line.
        study: the study's name (progress and errors).
        run: ``run(seed=..., **options)`` -> a run with ``summary() -> dict``.
        summary: ``summary(seed, **options) -> dict`` of numbers (a sweep point: picklable).
        write_figure: ``write_figure(result, path) -> path``.
        figure_name: the figure's file name inside ``--output``.
        options: the study's own options, the same for every seed.

    Returns:
        The exit status, 0.
    """
    import json
    from pathlib import Path

    seeds = further_seeds(args)  # checked before the first run
    res = run(seed=args.seed, **options)
    fig = write_figure(res, Path(args.output) / figure_name)
    print(json.dumps(res.summary(), indent=1))
    for row in seed_summaries(functools.partial(summary, **options), seeds, args, study):
        print(json.dumps(row))
    print(f"wrote {fig}")
    return 0


def further_seeds(args) -> list[int]:
    """The seeds after ``--seed`` up to ``--seeds`` runs in all (``[]`` for one run); checked before any run.

    Raises:
        InputError: ``--seeds`` below 1, with its value.
    """
    if args.seeds < 1:
        raise InputError(f"--seeds must be at least 1, got {args.seeds!r}", args.seeds)
    return list(range(args.seed + 1, args.seed + args.seeds))


def seed_summaries(run_summary, seeds: Sequence[int], args, desc: str) -> list[dict]:
    """Summaries (``run_summary(seed) -> dict of numbers``) of ``seeds`` (:func:`further_seeds`), swept
    on ``--scheduler``, one row ``{"seed": s, ...}`` per seed in order; ``[]`` for no seed."""
    if not seeds:
        return []
    from stridyn import sweep

    res = run_sweep(functools.partial(_seed_point, run_summary), sweep.grid(seed=list(seeds)), args, desc)
    return [{"seed": int(s), **{k: v[i].item() for k, v in res.values.items()}}
            for i, s in enumerate(res.points.columns()["seed"])]
