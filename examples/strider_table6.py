"""Reproduce Table 6 of the STriDER paper: the 2-2-2 forward displacement at the §4 example.

Θ21, Θ32 and Θ43 are unsensed; the six other angles come from the inverse displacement of Table 3's
pose on Table 4's footholds. Prints the degree-16 polynomial in t = tan(Θ21/2), its 16 roots, the real
solutions next to the printed ones with each printed row's own residual, and times the analytic and
numeric methods and the batch entry point on random stances.

Run: ``.venv/bin/python examples/strider_table6.py``
"""

import time

import numpy as np
import pinocchio as pin

from stridyn.strider import Strider, forward_displacement, forward_displacement_batch, sensed_from_angles
from stridyn.strider.inverse import inverse_displacement
from stridyn.strider.model.paper_data import PAPER_FEET, PAPER_POSE, TABLE6_UNSENSED
from stridyn.strider.model.pose import BodyPose
from stridyn.strider.paper.table6 import format_table6, reproduce_table6

robot = Strider()
res = reproduce_table6(robot)
print(format_table6(res))
print("\ndegree-16 polynomial in t = tan(Θ21/2), coefficients t^0..t^16 (normalised, real part; imaginary "
      f"parts <= {np.abs(res.coeffs_tan.imag).max():.1e}):")
print(np.array2string(res.coeffs_tan.real, precision=5, max_line_width=100))
print("\nall 16 roots (Θ21, Θ32, Θ43) [deg], and each root's largest loop residual [m]:")
for r, e in zip(res.roots_deg, res.loop_residuals):
    kind = "real   " if np.abs(r.imag).max() < 1e-9 else "complex"
    print(f"  {kind} " + "  ".join(f"{v.real:9.3f}{v.imag:+9.3f}j" for v in r) + f"   {e:.1e}")

# timing on random stances near Table 3 (one pose per call, then one batched call)
rng = np.random.default_rng(0)
sensed, feet = [], PAPER_FEET
while len(sensed) < 20:
    tilt = pin.rpy.rpyToMatrix(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), 0.0)  # Ry(.) Rx(.)
    pose = BodyPose(tilt @ PAPER_POSE.rotation,
                    PAPER_POSE.translation + rng.uniform(-0.05, 0.05, 3))
    sensed.append(sensed_from_angles(inverse_displacement(robot, pose, feet), TABLE6_UNSENSED))
for method in ("analytic", "numeric"):
    n = 20 if method == "analytic" else 3
    t = time.perf_counter()
    sols = [forward_displacement(robot, s, feet, method=method) for s in sensed[:n]]
    dt = (time.perf_counter() - t) / n
    print(f"\nforward_displacement(method={method!r}): {dt * 1e3:.1f} ms per pose, "
          f"{np.mean([len(r.solutions) for r in sols]):.1f} real solutions per pose")
batch = {k: np.array([s[k] for s in sensed]) for k in sensed[0]}
t = time.perf_counter()
out = forward_displacement_batch(robot, batch, feet)
print(f"forward_displacement_batch: {(time.perf_counter() - t) / len(sensed) * 1e3:.2f} ms per pose "
      f"({len(sensed)} poses in one call)")
