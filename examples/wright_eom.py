"""Wright's leg: eq 18 in closed form (published and corrected) against Pinocchio.

Run: .venv/bin/python examples/wright_eom.py
"""

import numpy as np

from stridyn.wright import BaseMotion, LegParameters, eom, reference_eom

params = LegParameters.example()  # stridyn's documented default leg (the paper gives no numbers)
q = np.array([0.3, -0.6, 1.1, 0.02])  # joint angles [rad], eqs 13 and 15
qd = np.array([0.5, -1.0, 0.8, 2.0])  # joint rates [rad/s]
# the vehicle body pitches and rolls a little, turns and accelerates forward (components in e0)
base = BaseMotion(euler=(0.0, 0.05, -0.1), omega=(0.0, 0.0, 0.3), alpha=(0.0, 0.2, 0.0), accel=(1.0, 0.0, 0.0))

corrected = eom(params, q, qd, base)  # agrees with Pinocchio
published = eom(params, q, qd, base, form="published")  # the paper as printed
reference = reference_eom(params, q, qd, base)  # Pinocchio on robots/urdf/wright_leg.urdf.xacro

np.set_printoptions(precision=4, suppress=True)
print("H (corrected)  [kg m^2]\n", corrected.H)
for name in ("coriolis", "gravity", "d"):
    print(f"{name:>8} [N m]  published {getattr(published, name)}  corrected {getattr(corrected, name)}  "
          f"pinocchio {getattr(reference, name)}")

# eq 18 solved for the joint accelerations: swing phase (foot in the air), motors compensating gravity
tau = corrected.gravity[:3]  # [N m]
F_G = np.zeros(3)  # [N], ground force on the foot, foot-frame components (e41, e42, e43)
rhs = corrected.A @ F_G + corrected.d + np.r_[tau, 0.0] + corrected.spring - corrected.coriolis - corrected.gravity
qdd = np.linalg.solve(corrected.H, rhs)
print("qdd [rad/s^2]", qdd, " residual of eq 18:", np.abs(corrected.residual(qdd, tau, F_G)).max())

# a batch of configurations (leading axis) is one vectorised call
Q = np.random.default_rng(0).uniform(-np.pi, np.pi, (10_000, 4))
batch = eom(params, Q, np.zeros_like(Q), base)
print("batched H:", batch.H.shape, " B:", batch.B.shape, "(10 velocity products; the paper prints 7)")
