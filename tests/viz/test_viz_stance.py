"""Stance solutions side by side: each robot instance is drawn at its solution's configuration shifted
by its grid offset (checked against Pinocchio's geometry placements), and the offsets are wider than
the robot, so no two solutions overlap."""

import numpy as np
import pinocchio as pin

import stridyn
from stridyn.strider import Strider, sensed_from_angles
from stridyn.strider.workspace.sampling import random_stance
from stridyn.viz import Scene
from stridyn.viz.stance_view import show_stance_solutions, solution_extent
from test_viz_scene import recorded_transform


def test_solutions_side_by_side_do_not_overlap():
    robot = Strider()
    pose, feet, angles = random_stance(robot, np.random.default_rng(4))
    stance = stridyn.Stance(robot.description, {f"leg{i}_foot": feet[i - 1] for i in (1, 2, 3)})
    res = stance.forward_displacement({f"leg{l}_J{j}": v for (l, j), v in
                                       sensed_from_angles(angles, ((1, 2), (2, 3), (3, 4))).items()})
    assert len(res.solutions) >= 2
    scene = Scene()
    paths = show_stance_solutions(scene, stance, res)
    assert len(paths) == len(res.solutions)
    model, data = stance.model, stance.model.createData()
    vm = stance.description.visual_model
    gdata = vm.createData()
    width, _ = solution_extent(stance, res.solutions)
    bases = []
    for path, sol in zip(paths, res.solutions):
        T = recorded_transform(scene, f"/meshcat/{path}/robot/visuals/{vm.geometryObjects[0].name}")
        pin.forwardKinematics(model, data, sol.q)
        pin.updateGeometryPlacements(model, data, vm, gdata)
        offset = T[:3, 3] - gdata.oMg[0].translation
        assert abs(offset[2]) < 1e-9                              # shifted in the ground plane only
        bases.append(offset)
    bases = np.array(bases)
    gaps = np.linalg.norm(bases[:, None, :2] - bases[None, :, :2], axis=-1) + np.eye(len(bases)) * 1e9
    assert gaps.min() > width                                    # wider than any solution's extent
