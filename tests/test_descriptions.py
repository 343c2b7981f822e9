"""Loading descriptions: example-robot-data robots and the bundled Xacro robots.

Joint counts are checked against yourdfpy's independent parse of the same URDF text; the CLI's
expanded URDF must rebuild the very same Pinocchio model.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from stridyn import descriptions
from stridyn.cli import main
from stridyn.errors import DescriptionError

EXAMPLES = ["solo12", "anymal", "go2"]


@pytest.mark.parametrize("name", EXAMPLES)
def test_example_robot_joint_counts_match_yourdfpy(name):
    robot = descriptions.load_example_robot(name)
    urdf = robot.yourdfpy()
    actuated = [j for j in urdf.robot.joints if j.type in ("revolute", "continuous", "prismatic")]
    # free flyer: 7 configuration and 6 velocity coordinates, then one per 1-dof joint
    assert robot.model.nq == 7 + len(actuated)
    assert robot.model.nv == 6 + len(actuated)
    assert robot.model.names[1] == "root_joint"
    assert sorted(robot.model.names[2:]) == sorted(j.name for j in actuated)
    assert robot.model.nq == 19  # all three are 12-joint quadrupeds


@pytest.mark.parametrize("name", EXAMPLES)
def test_example_robot_frames_match_yourdfpy(name):
    """Pinocchio and yourdfpy place every link identically (base fixed at the origin)."""
    robot = descriptions.load_example_robot(name)
    urdf = robot.yourdfpy()
    model, data = robot.model, robot.data()
    rng = np.random.default_rng(1)
    for _ in range(20):
        q = pin.neutral(model)
        cfg = {}
        for jid in range(2, model.njoints):
            j = model.joints[jid]
            lo, hi = model.lowerPositionLimit[j.idx_q], model.upperPositionLimit[j.idx_q]
            lo, hi = (max(lo, -np.pi), min(hi, np.pi)) if np.isfinite([lo, hi]).all() and hi > lo else (-np.pi, np.pi)
            q[j.idx_q] = cfg[model.names[jid]] = rng.uniform(lo, hi)
        urdf.update_cfg(cfg)
        pin.framesForwardKinematics(model, data, q)
        root = urdf.base_link
        for link in urdf.robot.links:
            if not model.existFrame(link.name):
                continue
            T = urdf.get_transform(link.name, root)
            oMf = data.oMf[model.getFrameId(link.name)]
            assert np.allclose(oMf.homogeneous, T, atol=1e-12), link.name


def test_bundled_robot_names():
    assert set(descriptions.bundled_robots()) == {"wright", "strider"}
    for name in descriptions.bundled_robots():
        assert descriptions.xacro_arguments(name), name


@pytest.mark.parametrize("name", ["wright", "strider"])
def test_cli_urdf_rebuilds_same_model(name, tmp_path):
    out = tmp_path / f"{name}.urdf"
    assert main(["urdf", name, "-o", str(out)]) == 0
    direct = descriptions.load(name)
    again = descriptions.load(str(out))
    assert again.model.nq == direct.model.nq and again.model.nv == direct.model.nv
    assert list(again.model.names) == list(direct.model.names)
    q = pin.randomConfiguration(direct.model, -np.ones(direct.model.nq), np.ones(direct.model.nq))
    q[3:7] = q[3:7] / np.linalg.norm(q[3:7])
    d1, d2 = direct.data(), again.data()
    assert np.allclose(pin.crba(direct.model, d1, q), pin.crba(again.model, d2, q), atol=1e-14)


@pytest.mark.parametrize("name", ["wright", "strider"])
def test_cli_urdf_override_changes_text(name, capsys):
    args = descriptions.xacro_arguments(name)
    key = next(k for k, v in args.items() if v is not None and k.startswith("L") and float(v) > 0)
    assert main(["urdf", name, "--set", f"{key}={float(args[key]) * 2}"]) == 0
    doubled = capsys.readouterr().out
    assert main(["urdf", name]) == 0
    assert doubled != capsys.readouterr().out


@pytest.mark.parametrize("name", ["talos", "ur5", "panda", "bolt"])
def test_load_accepts_any_example_robot_data_name(name):
    """stridyn.load takes every robot example-robot-data ships, not an allow-list; the joint count is
    yourdfpy's independent parse of the same file."""
    robot = descriptions.load(name)
    moving = [j for j in robot.yourdfpy().robot.joints if j.type in ("revolute", "continuous", "prismatic")]
    assert robot.model.nq == 7 + len(moving)
    assert name in descriptions.example_robots() and name in descriptions.robot_names()


def test_example_catalogue_covers_every_shipped_urdf():
    """Each URDF file under example-robot-data's robots/ folder is reachable by at least one name."""
    robots = descriptions.example_robot_data_share() / "example-robot-data" / "robots"
    reachable = {descriptions._example_catalogue()[n].resolve() for n in descriptions.example_robots()}
    shipped = {p.resolve() for p in robots.glob("*/*/*.urdf")}
    assert shipped and shipped <= reachable


def test_load_passes_a_loaded_description_through():
    robot = descriptions.load("wright")
    assert descriptions.load(robot) is robot


def _same_model(a, b) -> None:
    """Two Pinocchio models are the same kinematic and inertial description: joints, placements,
    bodies, frames and limits."""
    assert (a.nq, a.nv, a.njoints, a.nframes) == (b.nq, b.nv, b.njoints, b.nframes)
    assert list(a.names) == list(b.names) and list(a.parents) == list(b.parents)
    for i in range(a.njoints):
        assert a.joints[i].shortname() == b.joints[i].shortname()
        np.testing.assert_array_equal(a.jointPlacements[i].homogeneous, b.jointPlacements[i].homogeneous)
        np.testing.assert_array_equal(a.inertias[i].toDynamicParameters(), b.inertias[i].toDynamicParameters())
    for fa, fb in zip(a.frames, b.frames):
        assert (fa.name, fa.type, fa.parentJoint) == (fb.name, fb.type, fb.parentJoint)
        np.testing.assert_array_equal(fa.placement.homogeneous, fb.placement.homogeneous)
    np.testing.assert_array_equal(a.lowerPositionLimit, b.lowerPositionLimit)
    np.testing.assert_array_equal(a.upperPositionLimit, b.upperPositionLimit)


@pytest.mark.parametrize("name", ["solo12", "talos", "wright"])
def test_meshes_false_gives_the_same_model_and_no_geometry(name):
    with_meshes = descriptions.load(name)
    without = descriptions.load(name, meshes=False)
    _same_model(without.model, with_meshes.model)
    assert without.visual_model.ngeoms == 0 and without.collision_model.ngeoms == 0
    assert with_meshes.visual_model.ngeoms > 0  # the reference really has geometry


def test_geometry_on_first_access_equals_the_eager_build():
    """The geometry built lazily is the one :func:`build_models` builds at once: same objects on the same
    joints and frames at the same placements."""
    robot = descriptions.load("solo12")
    _, visual, collision = descriptions.build_models(robot.urdf, package_dirs=robot.package_dirs, name="solo12")
    for lazy, eager in ((robot.visual_model, visual), (robot.collision_model, collision)):
        assert lazy.ngeoms == eager.ngeoms > 0
        for ga, gb in zip(lazy.geometryObjects, eager.geometryObjects):
            assert (ga.name, ga.parentJoint, ga.parentFrame, ga.meshPath) == (gb.name, gb.parentJoint, gb.parentFrame,
                                                                             gb.meshPath)
            np.testing.assert_array_equal(ga.placement.homogeneous, gb.placement.homogeneous)
    assert robot.visual_model is robot.visual_model  # built once


@pytest.fixture
def no_mesh_reading(monkeypatch):
    """Pinocchio's geometry builder replaced by one that fails: whatever runs under it never reads meshes."""
    import pinocchio as pin

    def refuse(*args, **kwargs):
        raise RuntimeError("a mesh was read")

    monkeypatch.setattr(pin, "buildGeomFromUrdfString", refuse)


def test_geometry_errors_surface_on_first_access(no_mesh_reading):
    robot = descriptions.load("solo12")  # loads: the geometry is not built yet
    assert robot.model.nq == 19
    with pytest.raises(DescriptionError, match="visual geometry of 'solo12'.*a mesh was read"):
        robot.visual_model
    assert descriptions.load("solo12", meshes=False).visual_model.ngeoms == 0


def test_non_visual_paths_never_read_meshes(no_mesh_reading):
    """Equation generation's chain, a stance, the STriDER and Wright models load without geometry."""
    from stridyn.stance import Stance
    from stridyn.strider.model.robot import Strider
    from stridyn.symbolic import load_chain
    from stridyn.wright.model import wright_model
    from stridyn.wright.params import LegParameters

    assert load_chain("go1", "FL_foot").names == ("FL_hip_joint", "FL_thigh_joint", "FL_calf_joint")
    feet = ("FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT")
    stance = Stance("solo12", {f: [0.2 * (-1) ** (i // 2), 0.15 * (-1) ** i, 0.0] for i, f in enumerate(feet)})
    assert len(stance.joints) == 12
    assert Strider().model.nq == 16
    assert wright_model(LegParameters.example()).model.nq > 7
