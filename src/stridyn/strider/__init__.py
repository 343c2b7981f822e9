"""STriDER, the three-legged robot, as a 3-SRRR in-parallel manipulator: inverse and forward
displacement, Pinocchio tripod constraints, stability.

Start with :class:`Strider` (the Xacro model in Pinocchio), :data:`PAPER_POSE` / :data:`PAPER_FEET`
(paper Tables 3-4), :func:`inverse_displacement` (eqs 1-8) and :func:`forward_displacement` (§3.2).
"""

from stridyn.strider.model.chains import LegChains
from stridyn.strider.forward.displacement import forward_displacement
from stridyn.strider.inverse import inverse_displacement
from stridyn.strider.model.kinematics import StriderGeometry, dh_corrected, dh_published, feet_in_body, foot_in_body, \
    joint_axes_in_body
from stridyn.strider.model.paper_data import PAPER_FEET, PAPER_POSE
from stridyn.strider.model.pose import BodyPose, pose_from_feet
from stridyn.strider.model.robot import Strider
from stridyn.strider.forward.sensing import SensingPattern, classify, sensed_from_angles
from stridyn.strider.forward.solution import ForwardResult, Solution
from stridyn.strider.model.stability import StabilityReport
from stridyn.strider.model.tripod import Tripod
from stridyn.strider.forward.verify import finalize, finalize_batch

__all__ = [
    "BodyPose", "ForwardResult", "LegChains", "PAPER_FEET", "PAPER_POSE", "SensingPattern", "Solution",
    "StabilityReport", "Strider", "StriderGeometry", "Tripod", "classify", "dh_corrected", "dh_published",
    "feet_in_body", "finalize", "finalize_batch",
    "foot_in_body", "forward_displacement", "inverse_displacement", "joint_axes_in_body", "pose_from_feet",
    "sensed_from_angles",
]

# analytic forward displacement, batch entry point and Table 6 (issue 5)
from stridyn.strider.forward.analytic import forward_displacement_batch  # noqa: E402
from stridyn.strider.paper.table6 import Table6Result, format_table6, reproduce_table6  # noqa: E402

__all__ += ["Table6Result", "format_table6", "forward_displacement_batch", "reproduce_table6"]

# noise-aware forward displacement and tracking across control cycles (issue 12)
from stridyn.strider.forward.tracker import PoseTracker  # noqa: E402

__all__ += ["PoseTracker"]
# per-item inverse displacement, workspace maps and posture changes (issue 14)
from stridyn.strider.inverse import InverseDisplacement, inverse_displacement_all  # noqa: E402
from stridyn.strider.workspace.posture import PosturePath, posture_path  # noqa: E402
from stridyn.strider.workspace.maps import PoseMap, pose_map  # noqa: E402

__all__ += ["InverseDisplacement", "PoseMap", "PosturePath", "inverse_displacement_all", "pose_map", "posture_path"]
