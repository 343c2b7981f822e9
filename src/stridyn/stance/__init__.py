"""Any legged robot with its feet on the ground: body pose from whichever joint encoders still work.

:class:`Stance` holds a robot (any :func:`stridyn.load` source) with named foot frames on footholds, one
Pinocchio contact per foot: a 3-D point contact, or a 6-D flat-foot (sole) contact. :meth:`Stance.inverse_displacement` gives every leg's joints for a
body pose; :meth:`Stance.forward_displacement` every body pose (and unsensed joint set) from the sensed
joints, after a rank check that the sensing determines it. STriDER's tripod is the case of three feet.
"""

from stridyn.stance.mobility import Mobility
from stridyn.stance.results import ForwardResult, InverseResult, LegBranches, Solution
from stridyn.stance.stance import Stance, as_pose
from stridyn.stance.support import SupportReport

__all__ = ["ForwardResult", "InverseResult", "LegBranches", "Mobility", "Solution", "Stance", "SupportReport",
           "as_pose"]
