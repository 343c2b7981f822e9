"""STriDER inverse displacement: Table 5 of the paper from the body pose (Table 3) and footholds (Table 4).

Run: .venv/bin/python examples/strider_inverse.py
"""

import numpy as np

from stridyn.strider import PAPER_FEET, PAPER_POSE, BodyPose, Strider, inverse_displacement
from stridyn.strider.model.paper_data import TABLE5

robot = Strider()                                   # robots/urdf/strider.urdf.xacro, free-flyer Pinocchio model

# Table 3 -> BodyPose: rotations about the fixed ground X (10 deg) then Y (5 deg), body 1.6 m up
down = inverse_displacement(robot, PAPER_POSE, PAPER_FEET, elbow="down")    # (3, 3) [rad]
up = inverse_displacement(robot, PAPER_POSE, PAPER_FEET, elbow="up")
print("Table 5 (elbow down), computed vs printed [deg]; rows legs 1-3, columns Θ2, Θ3, Θ4")
for leg in range(3):
    print(f"  leg {leg + 1}: {np.round(np.degrees(down[leg]), 3)}   paper {TABLE5[leg]}")
print("elbow up [deg]:\n", np.round(np.degrees(up), 3))

# every solution puts the feet on the footholds in Pinocchio
q = robot.q_from(PAPER_POSE, down)
print("max foot error in Pinocchio [m]:", np.abs(robot.feet_world(q) - PAPER_FEET).max())

# the equations as printed (Mathematica ArcTan argument order read as atan2) do not
published = inverse_displacement(robot, PAPER_POSE, PAPER_FEET, form="published")
print("published eqs 5-8 as read, leg 1 [deg]:", np.round(np.degrees(published[0]), 3))

# batched: many poses at once (leading axis)
yaw = np.linspace(-0.2, 0.2, 5)
R = np.stack([BodyPose.from_rotations(0.1, 0.05, y, (0, 0, 1.6)).rotation for y in yaw])
p = np.tile([0.0, 0.0, 1.6], (5, 1))
print("batched Θ2 of leg 1 for 5 yaws [deg]:", np.round(np.degrees(inverse_displacement(robot, (R, p),
                                                                                          PAPER_FEET)[:, 0, 0]), 3))
