"""Simulate Wright's leg with eq 18 in closed form and with Pinocchio's ABA, on a rolling body.

Run: .venv/bin/python examples/wright_simulate.py
"""

import numpy as np

from stridyn.wright import BaseMotion, LegParameters, inverse_kinematics, simulate

params = LegParameters.example()

# start and hold a stance pose found by IK: foot 0.6 m below and 0.2 m beside the shoulder (e03 is down)
q0 = inverse_kinematics(params, [0.0, 0.2, 0.6], np.pi / 2 - 0.3)
qd0 = np.zeros(4)


def torque(t, q, qd):
    """PD hold of the three motors [N m]; joint 4 is the passive foot spring."""
    return -60.0 * (q[:3] - q0[:3]) - 2.0 * qd[:3]


def base(t):
    """The body pitches at 1 Hz (Euler angle theta of eq 11; omega_0 = theta_dot e02 by eq 12) and heaves
    5 cm along e03."""
    w = 2 * np.pi
    return BaseMotion(euler=[0.0, 0.1 * np.sin(w * t), 0.0], omega=[0.0, 0.1 * w * np.cos(w * t), 0.0],
                      alpha=[0.0, -0.1 * w**2 * np.sin(w * t), 0.0], accel=[0.0, 0.0, -0.05 * w**2 * np.sin(w * t)])


t_eval = np.linspace(0.0, 1.0, 11)
runs = {m: simulate(params, q0, qd0, (0.0, 1.0), torque=torque, base=base, method=m, rtol=1e-10, atol=1e-10,
                    t_eval=t_eval)
        for m in ("closed-form", "aba")}
cf, ab = runs["closed-form"], runs["aba"]
for t, q in zip(cf.t, cf.q):
    print(f"t = {t:.1f} s  q = {np.round(q, 4)} rad")
print("closed form vs ABA, max |q difference| =", np.abs(cf.q - ab.q).max(), "rad")

# a free swing on a body at rest: energy is conserved
free = simulate(params, q0, [1.0, 0.0, 0.0, 2.0], (0.0, 1.0), method="aba", rtol=1e-10, atol=1e-10,
                t_eval=t_eval)
E = free.energy()
print(f"free swing: energy {E[0]:.6f} J, drift {np.ptp(E):.2e} J")
