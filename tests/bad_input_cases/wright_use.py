"""Bad inputs of the Wright leg in use: body trajectories, strides, control and design."""

import numpy as np

from bad_input_cases import Case, CliCase
from stridyn.errors import InputError, ParameterError, UnknownOptionError, UnreachableError
from stridyn.wright import BaseMotion, LegParameters
from stridyn.wright.control import track
from stridyn.wright.design import optimise, required_torques, torque_envelope
from stridyn.wright.trajectory import BodyTrajectory, Channel, Harmonic, Sampled, Stride, joint_motion

P = LegParameters.example()


def _motion():
    return joint_motion(P, Stride.nominal(P))


CASES = [
    Case("wright.trajectory.channel-inconsistent",
         lambda: Channel(np.sin, lambda t: 3 * np.cos(t), lambda t: -np.sin(t), name="pitch"), InputError, "pitch rate"),
    Case("wright.trajectory.harmonic-negative-frequency", lambda: Harmonic(0.1, -2.0), InputError, "-2.0"),
    Case("wright.trajectory.sampled-decreasing", lambda: Sampled([0, 1, 0.5, 2], [0, 1, 2, 3]), InputError, "t[1]=1.0"),
    Case("wright.trajectory.body-channel-type", lambda: BodyTrajectory(heave="up"), InputError, "'up'"),
    Case("wright.trajectory.stride-duty", lambda: Stride(center=np.zeros(3), duty=1.2), InputError, "1.2"),
    Case("wright.trajectory.stride-unreachable", lambda: joint_motion(P, Stride(center=np.array([0.0, 3.0, 3.0]))),
         UnreachableError, "t=0 s"),
    Case("wright.control.unknown-model", lambda: track(P, _motion(), None, model="pd"), UnknownOptionError, "'pd'"),
    Case("wright.control.inconsistent-body",
         lambda: track(P, _motion(), BaseMotion(omega=(0.2, 0.0, 0.0)), t_final=0.01), InputError, "omega=[0.2, 0.0, 0.0]"),
    Case("wright.control.t-final", lambda: track(P, _motion(), None, t_final=-1.0), InputError, "-1.0"),
    Case("wright.design.qdd-shape", lambda: required_torques(P, np.zeros(4), np.zeros(4), np.zeros(5)), InputError,
         "(5,)"),
    Case("wright.design.samples", lambda: torque_envelope(P, Stride.nominal(P), samples=2), InputError, "2"),
    Case("wright.design.objective", lambda: optimise(P, Stride.nominal(P), objective="mass"), UnknownOptionError,
         "'mass'"),
    # found by the API sweep (tests/test_api_bad_shapes.py)
    Case("wright.trajectory.sampled-call-nan", lambda: Sampled([0, 1, 2, 3], [0, 1, 0, 1])([0.5, np.nan]), InputError,
         "nan"),
    Case("wright.trajectory.sampled-periodic-flag", lambda: Sampled([0, 1, 2, 3], [0, 1, 1, 0], periodic="yes"),
         UnknownOptionError, "'yes'"),
    Case("wright.trajectory.harmonic-call-type", lambda: Harmonic(0.1, 1.0)("noon"), InputError, "'noon'"),
    Case("wright.trajectory.gait-sagittal-flag", lambda: BodyTrajectory.gait(sagittal="no"), UnknownOptionError,
         "'no'"),
    Case("wright.trajectory.joint-motion-stride-type", lambda: joint_motion(P, None), InputError, "NoneType"),
    Case("wright.trajectory.joint-motion-check-samples", lambda: joint_motion(P, Stride.nominal(P), check_samples=np.inf),
         InputError, "inf"),
    Case("wright.control.rtol", lambda: track(P, _motion(), None, t_final=0.01, rtol="tight"), InputError, "'tight'"),
    Case("wright.control.kp-ragged", lambda: track(P, _motion(), None, t_final=0.01, kp=[[1.0, 2.0], [3.0]]),
         InputError, "ragged"),
    Case("wright.design.envelope-stride-type", lambda: torque_envelope(P, "walk"), InputError, "'walk'"),
    Case("wright.design.min-margin-nan", lambda: optimise(P, Stride.nominal(P), min_margin=np.nan), InputError, "nan"),
    Case("wright.design.maxiter", lambda: optimise(P, Stride.nominal(P), maxiter=None), InputError, "None"),
    Case("wright.design.bounds-pair", lambda: optimise(P, Stride.nominal(P), variables=("L2",),
                                                       bounds={"L2": (0.3, 0.4, 0.5)}), InputError, "(3,)"),
    Case("wright.design.params-type", lambda: optimise(None, Stride.nominal(P)), ParameterError, "NoneType"),
]

CLI_CASES = [
    CliCase("cli.study.design-grid", ("study", "wright-design", "--grid", "L9=0:1:3", "--scheduler", "serial"),
            "'L9=0:1:3'"),
    CliCase("cli.study.design-scheduler", ("study", "wright-design", "--grid", "L2=0.4", "--scheduler", "nowhere"),
            "'nowhere'"),
    CliCase("cli.study.control-unreachable-scheduler",
            ("study", "wright-control", "--scheduler", "tcp://127.0.0.1:9", "--connect-timeout", "1", "--models",
             "corrected"),
            "tcp://127.0.0.1:9"),
]
CASES = CASES + CLI_CASES
