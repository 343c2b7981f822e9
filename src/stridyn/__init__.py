"""stridyn: legged-robot models checked against Pinocchio.

Sub-packages: :mod:`stridyn.wright` (Wright's four-link walking-vehicle leg), :mod:`stridyn.strider`
(the STriDER tripod as a 3-SRRR parallel manipulator); shared pieces: :mod:`stridyn.descriptions`
(Xacro/URDF loading), :mod:`stridyn.errors`, :mod:`stridyn.errata`, :mod:`stridyn.viz`,
:mod:`stridyn.cli`.

Radian inputs beyond ±2π are refused as probable degrees; ``with stridyn.multi_turn(): ...`` (or
``stridyn.angle_bound(bound)``) accepts deliberate multi-turn joints.
"""

from stridyn._validation import angle_bound, multi_turn
from stridyn.descriptions import load, load_example_robot
from stridyn.errors import StridynError

__version__ = "0.1.0"

__all__ = ["StridynError", "__version__", "angle_bound", "load", "load_example_robot", "multi_turn"]
from stridyn.stance import Stance  # noqa: E402  (issue 15: any robot, k feet down)
