"""Wright's leg on a moving body in MuJoCo: the computed-torque controllers on an independent plant.

The wright-control study (:func:`stridyn.wright.control.track`) runs the partial-feedback-linearising
computed torque of each controller model (``"corrected"``, ``"published"``, ``"no-disturbance"``) on
Pinocchio's ABA with the body motion imposed. Here the same control law
(:func:`stridyn.wright.control.control_law`, the generated equations) drives the leg in MuJoCo: the
Xacro leg loaded by MuJoCo (:class:`~stridyn.studies.mujoco_plant.Plant`), the foot spring as MuJoCo's
joint stiffness, MuJoCo's integrator (RK4 at :data:`TIMESTEP`) and the torque held over each step (a
discrete-time controller at 1 / :data:`TIMESTEP`). The body motion (:meth:`BodyTrajectory.gait`) is
imposed as in the ABA plant: every step the body's pose and velocity are set from the trajectory and
the body wrench that gives its acceleration is solved from MuJoCo's own mass matrix (``mj_solveM``).
The torque held over a step is the control law evaluated at the step's middle on the predicted
state. No ground force: the wright-control study has none either (a swinging leg), so MuJoCo's contacts
play no part.

Why the plants differ: the ABA study integrates a continuous-time controller with DOP853 at 1e-9
relative tolerance, so the corrected model tracks to the integrator's precision; in MuJoCo the torque
is constant over a step (its midpoint value) and the integrator is fixed-step, so the corrected
model's error floor is set by the step (it shrinks with :data:`TIMESTEP`), while the published and no-disturbance models' errors
come from their model error and agree between the plants.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from stridyn.studies.mujoco_plant import Plant, add_sweep_arguments
from stridyn.wright.control import KD_DEFAULT, KP_DEFAULT, MODELS, control_law, track
from stridyn.wright.model import base_state, wright_model
from stridyn.wright.params import LegParameters
from stridyn.wright.trajectory import BodyTrajectory, Stride, joint_motion

#: MuJoCo step [s] (also the control period: the torque is held over a step).
TIMESTEP = 2e-4
#: Body-motion scale of :meth:`BodyTrajectory.gait` and stride frequency [Hz].
SCALE, FREQUENCY = 1.0, 1.0
FIGURE = "mujoco_wright.png"
JOINTS = ("q1", "q2", "q3", "q4")


@dataclass
class WrightRun:
    """One controller model on both plants.

    Attributes:
        model: the controller model.
        t: sample times [s].
        error_mujoco, error_aba: motor-joint tracking error q - q_ref [rad], (T, 3), on each plant.
        max_mujoco, max_aba: their largest |error| [rad].
        seconds: wall time of the MuJoCo run [s].
    """

    model: str
    t: np.ndarray
    error_mujoco: np.ndarray
    error_aba: np.ndarray
    max_mujoco: float
    max_aba: float
    seconds: float


def _mujoco_track(params: LegParameters, motion, body: BodyTrajectory, model: str, t_final: float,
                  timestep: float, samples: np.ndarray) -> np.ndarray:
    """Motor-joint errors (len(samples), 3) [rad] of computed torque ``model`` on the MuJoCo leg."""
    import mujoco

    wm = wright_model(params)
    plant = Plant(wm.description, (), timestep=timestep, gravity=np.asarray(wm.model.gravity.linear))
    m, d = plant.model, plant.data
    m.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    m.jnt_stiffness[m.joint("q4").id] = wm.k                  # the foot spring, -k q4
    kp, kd = np.full(3, KP_DEFAULT), np.full(3, KD_DEFAULT)
    qadr = [int(m.jnt_qposadr[m.joint(n).id]) for n in JOINTS]
    vadr = [int(m.jnt_dofadr[m.joint(n).id]) for n in JOINTS]
    q0, qd0, _ = motion(0.0)
    d.qpos[qadr], d.qvel[vadr] = q0, qd0
    units = np.zeros((6, m.nv))
    units[:, :6] = np.eye(6)
    cols = np.zeros((6, m.nv))                                # rows: M^-1 e_j, j = the six body dofs
    out, k = [], 0
    n_steps = int(round(t_final / timestep))
    for i in range(n_steps + 1):
        t = i * timestep
        base = body(t)
        qb, vb, ab = base_state(wm, base)
        R = pin.Quaternion(qb[6], *qb[3:6]).toRotationMatrix()
        d.qpos[:3], d.qpos[3:7] = qb[:3], [qb[6], qb[3], qb[4], qb[5]]
        d.qvel[:3], d.qvel[3:6] = R @ vb[:3], vb[3:]          # MuJoCo: linear in world, angular in body
        q, qd = d.qpos[qadr].copy(), d.qvel[vadr].copy()
        while k < len(samples) and samples[k] <= t + 0.5 * timestep:
            out.append(q[:3] - motion(float(samples[k]))[0][:3])
            k += 1
        if i == n_steps:
            break
        # the torque held over [t, t + h] is the control law at the step's middle, on the state predicted
        # there (q + h/2 qd, qd + h/2 qdd_ref): a zero-order hold of the law at t would lag it by h/2
        h2 = 0.5 * timestep
        q_r, qd_r, qdd_r = motion(t + h2)
        tau = control_law(params, model, q + h2 * qd, qd + h2 * qdd_r, q_r, qd_r, qdd_r, body(t + h2), np.zeros(3),
                          kp, kd)
        d.qfrc_applied[:] = 0.0
        d.qfrc_applied[vadr[:3]] = tau
        mujoco.mj_forward(m, d)
        # the body wrench giving the imposed body acceleration: qacc_b = qacc0_b + (M^-1)_bb w
        target = np.concatenate([R @ ab[:3], ab[3:]])
        mujoco.mj_solveM(m, d, cols, units)
        d.qfrc_applied[:6] = np.linalg.solve(cols[:, :6].T, target - d.qacc[:6])
        mujoco.mj_step(m, d)
    return np.array(out)


def run_model(model: str, *, scale: float = SCALE, frequency: float = FREQUENCY, t_final: float | None = None,
              timestep: float = TIMESTEP, samples: int = 101) -> WrightRun:
    """One controller model on the MuJoCo leg and on stridyn's ABA plant, same reference and body motion.

    Args:
        model: a controller model (:data:`stridyn.wright.control.MODELS`).
        scale, frequency: body-motion scale and stride frequency [Hz] (:meth:`BodyTrajectory.gait`,
            :meth:`Stride.nominal`).
        t_final: run length [s] (default one stride).
        timestep: MuJoCo step and control period [s].
        samples: samples of the error.
    """
    params = LegParameters.example()
    stride = Stride.nominal(params, period=1.0 / frequency)
    motion = joint_motion(params, stride)
    body = BodyTrajectory.gait(scale, frequency)
    t_final = 1.0 / frequency if t_final is None else float(t_final)
    ts = np.linspace(0.0, t_final, samples)
    t0 = time.perf_counter()
    e_mj = _mujoco_track(params, motion, body, model, t_final, timestep, ts)
    seconds = time.perf_counter() - t0
    e_aba = track(params, motion, body, model=model, t_final=t_final, samples=samples).error[:, :3]
    return WrightRun(model, ts, e_mj, e_aba, float(np.abs(e_mj).max()), float(np.abs(e_aba).max()), seconds)


def run(*, models=MODELS, **kwargs) -> list[WrightRun]:
    """:func:`run_model` for each of ``models`` in turn (``kwargs``: its options); one :class:`WrightRun`
    per model."""
    return [run_model(model, **kwargs) for model in models]


def _values(point: dict, **kwargs) -> dict:
    """:func:`run_model` of a sweep point ``{"model": ...}`` as its values (arrays and numbers)."""
    r = run_model(str(point["model"]), **kwargs)
    return {"t": r.t, "error_mujoco": r.error_mujoco, "error_aba": r.error_aba, "seconds": r.seconds}


def sweep_models(args, models=MODELS, **kwargs) -> list[WrightRun]:
    """The models as a :mod:`stridyn.sweep` on the command line's ``--scheduler`` (one run per point)."""
    import functools

    from stridyn import sweep
    from stridyn.studies.mujoco_plant import run_sweep

    res = run_sweep(functools.partial(_values, **kwargs), sweep.grid(model=list(models)), args, "mujoco-wright")
    v = res.values
    return [WrightRun(str(m), v["t"][i], v["error_mujoco"][i], v["error_aba"][i],
                      float(np.abs(v["error_mujoco"][i]).max()), float(np.abs(v["error_aba"][i]).max()),
                      float(v["seconds"][i]))
            for i, m in enumerate(res.points.columns()["model"])]


def write_figure(runs: list[WrightRun], path) -> str:
    """Largest motor-joint error over time, each model, both plants (log scale)."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(7.0, 3.6), layout="constrained")
    colors = {"corrected": "#1f5fa8", "published": "#d1432e", "no-disturbance": "#8c8c8c"}
    for r in runs:
        c = colors.get(r.model, None)
        ax.semilogy(r.t, np.abs(r.error_mujoco).max(axis=1) + 1e-16, "-", color=c, label=f"{r.model}, MuJoCo")
        ax.semilogy(r.t, np.abs(r.error_aba).max(axis=1) + 1e-16, "--", color=c, label=f"{r.model}, stridyn ABA")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("largest motor-joint error [rad]")
    ax.set_title("Wright's leg, computed torque on a moving body: MuJoCo vs stridyn's ABA plant", fontsize=10)
    ax.legend(fontsize=7, ncol=2)
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)
    return str(path)


def register(subparsers) -> None:
    """Add ``mujoco-wright`` to ``stridyn study``'s sub-commands."""
    p = subparsers.add_parser("mujoco-wright", help="Wright's computed torque on MuJoCo vs stridyn's ABA plant",
                              description=__doc__.split("\n\n")[0])
    p.add_argument("--scale", type=float, default=SCALE, help=f"body-motion scale (default {SCALE})")
    p.add_argument("--frequency", type=float, default=FREQUENCY, metavar="HZ",
                   help=f"stride frequency [Hz] (default {FREQUENCY})")
    p.add_argument("--timestep", type=float, default=TIMESTEP, metavar="S",
                   help=f"MuJoCo step and control period [s] (default {TIMESTEP})")
    p.add_argument("-o", "--output", default="figures", metavar="DIR",
                   help=f"folder for the figure {FIGURE} (default: figures)")
    add_sweep_arguments(p)
    p.set_defaults(func=_cli)


def _cli(args) -> int:
    runs = sweep_models(args, scale=args.scale, frequency=args.frequency, timestep=args.timestep)
    print(f"{'model':16s} {'max error MuJoCo [rad]':>24s} {'max error ABA [rad]':>22s} {'MuJoCo run [s]':>15s}")
    for r in runs:
        print(f"{r.model:16s} {r.max_mujoco:24.3e} {r.max_aba:22.3e} {r.seconds:15.2f}")
    by = {r.model: r for r in runs}
    if "corrected" in by and "no-disturbance" in by:
        print(f"no-disturbance / corrected: MuJoCo {by['no-disturbance'].max_mujoco / by['corrected'].max_mujoco:.3g}x, "
              f"ABA {by['no-disturbance'].max_aba / by['corrected'].max_aba:.3g}x")
    print(f"wrote {write_figure(runs, Path(args.output) / FIGURE)}")
    return 0
