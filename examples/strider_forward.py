"""STriDER forward displacement: body poses from six to nine sensed joint angles, feet on the ground.

The paper's 2-2-2 example (§4.2, Table 6): Θ21, Θ32, Θ43 unsensed, the other six from the inverse
displacement of Tables 3-4. The numeric multi-start solver finds every real solution; each is verified
on the Pinocchio tripod constraints and checked for stability.

Run: .venv/bin/python examples/strider_forward.py
"""

import numpy as np

from stridyn.strider import PAPER_FEET, PAPER_POSE, Strider, forward_displacement, inverse_displacement
from stridyn.strider.forward.sensing import sensed_from_angles
from stridyn.strider.paper.table6 import paper_order

robot = Strider()
angles = inverse_displacement(robot, PAPER_POSE, PAPER_FEET)
sensed = sensed_from_angles(angles, unsensed=[(1, 2), (2, 3), (3, 4)])     # {(leg, joint): angle [rad]}

result = forward_displacement(robot, sensed, PAPER_FEET, method="numeric")
print(f"case {result.case}: {len(result.solutions)} real solutions, numbered as the rows of Table 6")
solutions, rows = paper_order(result, robot)   # the paper's numbering, as in stridyn view and the figure
for k, (s, row) in enumerate(zip(solutions, rows), 1):
    unsensed = np.degrees([s.angles[0, 0], s.angles[1, 1], s.angles[2, 2]])
    print(f"  {row or f'{k} (not in the paper)'}: Θ21, Θ32, Θ43 = {np.round(unsensed, 3)} deg  body at {np.round(s.pose.translation, 3)} m  "
          f"residual {s.residual:.1e} m  sigma_min {s.min_singular_value:.3g}  "
          f"{'stable' if s.stable else 'unstable: ' + '; '.join(s.reasons)}")
    if s.pose.distance(PAPER_POSE) < 1e-9:
        print("     ^ the pose of Table 3")

# any other pattern, e.g. 3-2-1 with leg 3's rotator and knee unsensed (the torus subcase)
res = forward_displacement(robot, sensed_from_angles(angles, [(2, 3), (3, 2), (3, 4)]), PAPER_FEET)
print(f"case {res.case} ({res.subcase}), method {res.method}: {len(res.solutions)} solutions, "
      f"n_total = {res.n_total}")
