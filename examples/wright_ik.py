"""Inverse kinematics of Wright's leg: every branch that places the foot on a target, and what the
published eq 43 does with the same target.

Run: .venv/bin/python examples/wright_ik.py
"""

import numpy as np

from stridyn.errors import SolverError
from stridyn.wright import LegParameters, foot_angle, foot_position, inverse_kinematics, inverse_kinematics_all

params = LegParameters.example()

# A target taken from a known configuration: foot point relative to the shoulder, body axes e0 [m]
# (e03 points down), and the foot angle phi = q2 + q3 + q4 [rad].
q_true = np.array([0.4, 0.7, 1.1, -0.5])
X_d, phi = foot_position(params, q_true), foot_angle(params, q_true)
print(f"target X_d = {np.round(X_d, 4)} m, foot angle = {phi:.4f} rad (n_d3 = cos = {np.cos(phi):.4f})")

sol = inverse_kinematics_all(params, X_d, phi)
for label, q, ok, gap in zip(sol.branches, sol.q, sol.reached, sol.gap):
    status = "reaches" if ok else f"unreachable (knee short by {gap:.3f} m)"
    print(f"  {label:13s} q = {np.round(q, 4)} rad  {status}")

q = inverse_kinematics(params, X_d, phi)  # the first branch that reaches
print("inverse_kinematics ->", np.round(q, 4), "| FK error", np.linalg.norm(foot_position(params, q) - X_d), "m")

# the published eq 43 (rho2 with X_d1 and X_d2 swapped) misses the target on all 8 of its candidates
try:
    inverse_kinematics(params, X_d, phi, form="published")
except SolverError as exc:
    print("published eq 43:", exc)

# batches go along the leading axis
rng = np.random.default_rng(0)
qs = rng.uniform(-np.pi, np.pi, (10_000, 4))
q_ik = inverse_kinematics(params, foot_position(params, qs), foot_angle(params, qs))
print("10 000 random targets, worst FK error:",
      np.abs(foot_position(params, q_ik) - foot_position(params, qs)).max(), "m")
