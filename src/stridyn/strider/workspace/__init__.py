"""STriDER on given footholds over a set of body poses: the workspace, singularity and assembly-mode
maps (:mod:`.maps`), the leg and tripod singularities (:mod:`.singularity`), posture changes
(:mod:`.posture`) and random feasible stances (:mod:`.sampling`).

The maps' functions are re-exported here (``stridyn.strider.workspace.grid``, ``.pose_map``, ...).
"""

from stridyn.strider.workspace.maps import (AXES, DEFAULTS, INFINITE, PAPER_UNSENSED, Crossing, Curve, PoseMap,
                                            crossings, grid, mode_curves, pose_arrays, pose_map, rpy_matrices,
                                            singular_curves)

__all__ = ["AXES", "DEFAULTS", "INFINITE", "PAPER_UNSENSED", "Crossing", "Curve", "PoseMap", "crossings", "grid",
           "mode_curves", "pose_arrays", "pose_map", "rpy_matrices", "singular_curves"]
