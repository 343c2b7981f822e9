"""Numbers printed in the STriDER paper (Ren, Morazzani, Hong, DETC2007-34606), exactly as printed.

Tables 2-6 and the §4.1 lengths, transcribed once here so tests and errata compare computed values
against the printed ones. Nothing here is corrected; the interpretation of each table (units, row and
column order, the rotation order of Table 3) is stated next to it.
"""

from __future__ import annotations

import math

import numpy as np

from stridyn.strider.model.pose import BodyPose

#: Table 2, as printed: (link, a_ji, alpha_ji, d_ji, Θ_ji) with the text of each cell.
TABLE2 = (
    ("1", "L1i=0", "90°", "0", "Θ1i+90°"),
    ("2", "0", "0", "L2i", "Θ2i-90°"),
    ("3", "L3i", "0", "0", "Θ3i"),
    ("4", "L4i", "0", "0", "Θ4i"),
)

#: §4.1 link lengths [m] and the printed base-triangle side d_i(i+1) [m].
LENGTHS = {"L0": 0.0935, "L1": 0.0, "L2": 0.0935, "L3": 0.5, "L4": 1.3}
BASE_SIDE = 1.24

#: Table 3: body position and orientation relative to the ground ("global") frame.
TABLE3 = {"rotation_deg": (10.0, 5.0, 0.0), "translation": (0.0, 0.0, 1.6)}

#: Table 4: global foot positions [m], rows P1, P2, P3, columns X, Y, Z.
PAPER_FEET = np.array([[0.716, 0.0, 0.0], [-0.358, 0.620, 0.0], [-0.358, -0.620, 0.0]])
PAPER_FEET.flags.writeable = False

#: Table 5: inverse displacement results, elbow down [deg]; rows legs 1-3, columns Θ2i, Θ3i, Θ4i.
TABLE5 = np.array([[-10.0, 59.628, -49.243], [0.802, 34.781, -38.275], [9.817, 61.252, -49.877]])
TABLE5.flags.writeable = False
#: Decimals printed in Table 5 (per entry; "-10°" is printed without decimals).
TABLE5_DECIMALS = np.array([[0, 3, 3], [3, 3, 3], [3, 3, 3]])

#: Table 6: the six real 2-2-2 forward displacement solutions [deg], columns as printed.
TABLE6_HEADER_PRINTED = ("Θ21", "Θ32", "θ33")
#: The header as meant: the text (§4.2) says Θ21, Θ32 and Θ43 are the unsensed joints, and row 5 equals
#: Table 5's Θ21, Θ32, Θ43; "θ33" is a typo for Θ43.
TABLE6_HEADER = ("Θ21", "Θ32", "Θ43")
#: The unsensed (leg, joint) of Table 6, in column order.
TABLE6_UNSENSED = ((1, 2), (2, 3), (3, 4))
TABLE6_PRINTED = np.array([
    [174.937, 100.922, 138.802],
    [170.639, 190.845, 172.999],
    [-11.224, 34.111, -132.854],
    [-6.965, 36.389, -51.980],
    [-10.0, 34.781, -49.877],
    [-10.416, -38.078, -49.597],
])
TABLE6_PRINTED.flags.writeable = False
#: Solutions the paper calls stable (1-based rows of Table 6); the others have the body "below the
#: ground or projected out of the range of base triangle".
TABLE6_STABLE = (4, 5)

#: Table 3 as a pose: rotations about the fixed ground axes X (10°) then Y (5°) then Z (0°),
#: ``R = Rz Ry Rx`` (see :meth:`BodyPose.from_rotations`); translation (0, 0, 1.6) m.
PAPER_POSE = BodyPose.from_rotations(*(math.radians(a) for a in TABLE3["rotation_deg"]), TABLE3["translation"])
