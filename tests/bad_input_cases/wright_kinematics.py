"""Bad inputs of the Wright leg's kinematics, inverse kinematics and simulation."""

import numpy as np

from bad_input_cases import Case
from stridyn.errors import InputError, ParameterError, SolverError, UnknownOptionError, UnreachableError
from stridyn.wright import LegParameters, foot_angle, foot_position, inverse_kinematics, simulate, total_energy

P = LegParameters.example()
Q = np.zeros(4)
X = foot_position(P, [0.4, 0.7, 1.1, -0.5])  # a reachable target with foot angle 1.3

CASES = [
    Case("wright.fk.q-shape", lambda: foot_position(P, np.zeros(3)), InputError, "(3,)"),
    Case("wright.fk.q-nan", lambda: foot_angle(P, [0.0, np.nan, 0.0, 0.0]), InputError, "nan"),
    Case("wright.fk.params-dict", lambda: foot_position({"L": 1}, Q), ParameterError, "dict"),
    Case("wright.ik.target-nan", lambda: inverse_kinematics(P, [0.1, np.nan, 0.5], 0.0), InputError, "nan"),
    Case("wright.ik.target-shape", lambda: inverse_kinematics(P, [0.1, 0.5], 0.0), InputError, "(2,)"),
    Case("wright.ik.angle-inf", lambda: inverse_kinematics(P, X, np.inf), InputError, "inf"),
    Case("wright.ik.angle-batch-mismatch", lambda: inverse_kinematics(P, np.tile(X, (3, 1)), np.zeros(2)),
         InputError, "(2,)"),
    # foot angle 0: links 2-3 must reach (rho1, rho2) = (-L1 - L4, +-2), |rho| - (L2 + L3) beyond their span
    Case("wright.ik.unreachable", lambda: inverse_kinematics(P, [0.0, 2.0, 0.0], 0.0), UnreachableError,
         f"{np.hypot(2.0, P.L[0] + P.L[3]) - P.L[1] - P.L[2]:.6g} m"),
    Case("wright.ik.unknown-form", lambda: inverse_kinematics(P, X, 1.3, form="paper"), UnknownOptionError,
         "paper"),
    Case("wright.ik.unknown-branch", lambda: inverse_kinematics(P, X, 1.3, branch=7), UnknownOptionError, "7"),
    Case("wright.ik.branch-text", lambda: inverse_kinematics(P, X, 1.3, branch="elbow-up"), UnknownOptionError,
         "elbow-up"),
    Case("wright.ik.q-ref-nan", lambda: inverse_kinematics(P, X, 1.3, q_ref=[0.0, np.nan, 0.0, 0.0]), InputError,
         "q_ref"),
    Case("wright.ik.published-misses", lambda: inverse_kinematics(P, X, 1.3, form="published"), SolverError,
         "published"),
    Case("wright.simulate.t-span-reversed", lambda: simulate(P, Q, Q, (1.0, 0.0), method="aba"), InputError,
         "[1.0, 0.0]"),
    Case("wright.simulate.t-span-nan", lambda: simulate(P, Q, Q, (0.0, float("nan"))), InputError, "nan"),
    Case("wright.simulate.q0-shape", lambda: simulate(P, np.zeros(5), Q, (0.0, 0.1)), InputError, "(5,)"),
    Case("wright.simulate.unknown-method", lambda: simulate(P, Q, Q, (0.0, 0.1), method="euler"),
         UnknownOptionError, "euler"),
    Case("wright.simulate.torque-shape", lambda: simulate(P, Q, Q, (0.0, 0.1), torque=[1.0, 2.0]), InputError,
         "(2,)"),
    Case("wright.simulate.tolerance", lambda: simulate(P, Q, Q, (0.0, 0.1), atol=0.0), InputError, "atol"),
    Case("wright.energy.qd-shape", lambda: total_energy(P, Q, np.zeros((2, 4))), InputError, "(2, 4)"),
    Case("wright.ik.strict-type", lambda: __import__("stridyn.wright", fromlist=["x"]).inverse_kinematics(
        P, [0.2, 0.1, 0.7], 0.0, strict="no"), InputError, "'no'"),
]

# issue 22: a foot angle in degrees, string angles
CASES += [
    Case("wright.ik.angle-degrees", lambda: inverse_kinematics(P, X, 90.0), InputError,
         "foot_angle = 90.0 rad is beyond ±2π: degrees? use np.radians"),
    Case("wright.ik.angle-string", lambda: inverse_kinematics(P, X, "0.5"), InputError, "'0.5'"),
    Case("wright.foot_position.q-degrees", lambda: foot_position(P, [0.0, 30.0, 60.0, 0.0]), InputError, "q[2] = 60.0 rad"),
]
