"""Flat feet (6-D contacts): talos and bolt on two soles with broken encoders.

Every solution is checked on Pinocchio's own ``RigidConstraintModel(CONTACT_6D)`` (not the
``FrameAnchorConstraintModel`` the solver uses), mobility against a numpy SVD rank of frame Jacobians
(``computeFrameJacobian``, not the constraint Jacobian), the support polygon against the sole corners
placed by the footholds, and the CLI against the API."""

import numpy as np
import pinocchio as pin
import pytest

import stridyn
from stridyn.cli import main
from stridyn.errors import InputError, UnknownOptionError
from stridyn.stance.sampling import random_stance
from stance_robots import TELE_FEET, description, tele_urdf

TALOS = ("left_sole_link", "right_sole_link")
BOLT = ("FL_FOOT", "FR_FOOT")
#: centauro, the one example-robot-data quadruped whose legs have ankles (hip yaw, hip pitch, knee,
#: ankle pitch, ankle yaw, wheel): each braked wheel's frame held as a 6-D contact
CENTAURO = tuple(f"wheel_{i}" for i in range(1, 5))


def rigid_6d_error(model, q, foot, foothold: pin.SE3) -> float:
    """Largest |linear| [m] / |angular| [rad] part of Pinocchio's CONTACT_6D placement error, log6(c1Mc2)."""
    frame = model.frames[model.getFrameId(foot)]
    cm = pin.RigidConstraintModel(pin.ContactType.CONTACT_6D, model, frame.parentJoint, frame.placement, 0,
                                  foothold, pin.ReferenceFrame.LOCAL)
    data, cd = model.createData(), cm.createData()
    pin.forwardKinematics(model, data, q)
    cm.calc(model, data, cd)
    e = np.asarray(pin.log6(cd.c1Mc2).vector)   # calc fills c1Mc2, not the error
    return float(max(np.linalg.norm(e[:3]), np.linalg.norm(e[3:])))


def values_of(model, q, names):
    return {n: float(q[model.joints[model.getJointId(n)].idx_q]) for n in names}


def independent_rank(stance, q, unknown_names) -> int:
    """Rank (numpy SVD) of the feet's frame Jacobians over the free flyer and the unknown joints: 6 rows
    (LOCAL) per flat foot, 3 (linear, world-aligned) per point foot."""
    model = stance.model
    data = model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    rows = []
    for leg, flat in zip(stance.legs, stance.flat):
        if flat:
            rows.append(pin.getFrameJacobian(model, data, leg.frame_id, pin.LOCAL))
        else:
            rows.append(pin.getFrameJacobian(model, data, leg.frame_id, pin.LOCAL_WORLD_ALIGNED)[:3])
    cols = list(range(6)) + [model.joints[model.getJointId(n)].idx_v for n in unknown_names]
    s = np.linalg.svd(np.vstack(rows)[:, cols], compute_uv=False)
    return int((s > 1e-8 * s.max()).sum())


@pytest.mark.parametrize("robot, feet, n_broken, seed", [("talos", TALOS, 1, 12), ("talos", TALOS, 2, 3),
                                                         ("talos", TALOS, 3, 13), ("talos", TALOS, 4, 4),
                                                         ("bolt", BOLT, 1, 5), ("bolt", BOLT, 3, 6),
                                                         ("bolt", BOLT, 4, 14), ("centauro", CENTAURO, 2, 17),
                                                         ("centauro", CENTAURO, 4, 18)])
def test_true_pose_recovered_and_every_solution_closes_the_6d_contacts(robot, feet, n_broken, seed):
    d = description(robot)
    rng = np.random.default_rng(seed)
    for _ in range(2):
        q, footholds = random_stance(d, feet, rng, poses=True, clip=True)
        stance = stridyn.Stance(d, footholds, contact="flat", sole=(0.05, 0.05) if robot == "centauro" else None)
        broken = list(rng.choice(stance.joints, n_broken, replace=False))
        res = stance.forward_displacement({n: v for n, v in values_of(d.model, q, stance.joints).items()
                                           if n not in broken})
        assert res.reason is None and res.solutions
        errs = [np.linalg.norm(pin.difference(d.model, q, s.q)[:6]) for s in res.solutions]
        assert min(errs) < 1e-8
        for s in res.solutions:
            assert max(rigid_6d_error(d.model, s.q, f, footholds[f]) for f in feet) <= 1e-10
            assert np.allclose(s.q[:3], s.pose.translation)


def test_bolt_on_two_flat_soles_is_a_rigid_structure():
    """bolt's legs have 3 joints (no ankle): two 6-D contacts (12 rows) against 6 + 6 velocity columns.
    The independent SVD rank is 12, full column rank: with both soles held nothing can move (zero
    mobility, so any sensing, even none, determines the pose), and a body pose 1 cm off the stance's is
    out of reach of a 3-joint leg (6 constraints on its foot). talos (6-joint legs) keeps 18 - 12 = 6:
    its body moves on its soles."""
    from stridyn.errors import UnreachableError

    d = description("bolt")
    q, footholds = random_stance(d, BOLT, np.random.default_rng(15), poses=True, clip=True)
    stance = stridyn.Stance(d, footholds, contact="flat")
    every = list(stance.joints)
    assert len(every) == 6 and independent_rank(stance, q, every) == 6 + len(every)
    mob = stance.mobility([])
    assert (mob.n_unknowns, mob.rank, mob.missing) == (12, 12, 0) and mob.determined
    pose = pin.SE3(pin.Quaternion(q[3:7]).toRotationMatrix(), q[:3])
    stance.inverse_displacement(pose)                        # the stance's own pose: reachable
    with pytest.raises(UnreachableError, match="FL_FOOT|FR_FOOT"):
        stance.inverse_displacement(pose * pin.SE3(np.eye(3), np.array([0.01, 0.0, 0.0])))
    # on two points the same legs leave the body 6 free coordinates with every encoder broken
    point = stridyn.Stance(d, {f: p.translation for f, p in footholds.items()})
    assert independent_rank(point, q, every) == 6 == 12 - point.mobility([]).missing
    dt = description("talos")
    qt, ft = random_stance(dt, TALOS, np.random.default_rng(16), poses=True, clip=True)
    talos = stridyn.Stance(dt, ft, contact="flat")
    assert 6 + len(talos.joints) - independent_rank(talos, qt, list(talos.joints)) == 6


def test_inverse_displacement_puts_both_soles_on_their_footholds():
    d = description("talos")
    q, footholds = random_stance(d, TALOS, np.random.default_rng(7), poses=True, clip=True)
    stance = stridyn.Stance(d, footholds, contact="flat")
    inv = stance.inverse_displacement(pin.SE3(pin.Quaternion(q[3:7]).toRotationMatrix(), q[:3]))
    assert max(rigid_6d_error(d.model, inv.q, f, footholds[f]) for f in TALOS) <= 1e-10
    truth = values_of(d.model, q, stance.joints)
    for foot in TALOS:   # the true joints are one of each leg's branches
        b = inv.legs[foot]
        assert np.abs(b.branches - [truth[j] for j in b.joints]).max(axis=1).min() < 1e-7


@pytest.mark.parametrize("contact, broken", [("flat", ("leg_left_4_joint",)),
                                             ("flat", ("leg_left_1_joint", "leg_left_2_joint", "leg_left_3_joint",
                                                       "leg_left_4_joint", "leg_left_5_joint",
                                                       "leg_left_6_joint", "leg_right_1_joint")),
                                             ({"left_sole_link": "flat"}, ("leg_left_2_joint", "leg_right_3_joint")),
                                             ({"left_sole_link": "flat"}, ("leg_left_2_joint", "leg_right_3_joint",
                                                                           "leg_right_5_joint", "leg_left_6_joint"))])
def test_mobility_counts_match_an_independent_rank(contact, broken):
    d = description("talos")
    q, poses = random_stance(d, TALOS, np.random.default_rng(8), poses=True, clip=True)
    stance = stridyn.Stance(d, poses, contact=contact)
    mob = stance.mobility([j for j in stance.joints if j not in broken])
    rank = independent_rank(stance, q, broken)
    assert (mob.n_unknowns, mob.rank, mob.missing) == (6 + len(broken), rank, 6 + len(broken) - rank)
    assert stance.contacts.dim == 6 * int(stance.flat.sum()) + 3 * int((~stance.flat).sum())


def test_centauro_on_four_braked_wheels_counts_like_an_independent_rank():
    """Four 6-D contacts (24 rows) over 6 + 24 columns: the body keeps 6 coordinates with every encoder
    broken, and any 6 broken encoders whose columns keep full rank are still determined."""
    d = description("centauro")
    q, poses = random_stance(d, CENTAURO, np.random.default_rng(19), poses=True, clip=True)
    stance = stridyn.Stance(d, poses, contact="flat", sole=(0.05, 0.05))
    every = list(stance.joints)
    assert len(every) == 24
    for broken in (every, every[:6], ["hip_pitch_1", "knee_pitch_2", "ankle_yaw_3", "j_wheel_4"]):
        mob = stance.mobility([j for j in every if j not in broken])
        rank = independent_rank(stance, q, broken)
        assert (mob.n_unknowns, mob.rank, mob.missing) == (6 + len(broken), rank, 6 + len(broken) - rank)
    assert stance.mobility([]).missing == 6 and stance.mobility(every[6:]).determined


def test_point_feet_talos_is_undetermined_and_flat_feet_determine_it():
    d = description("talos")
    q, poses = random_stance(d, TALOS, np.random.default_rng(9), poses=True, clip=True)
    point = stridyn.Stance(d, {f: p.translation for f, p in poses.items()})
    flat = stridyn.Stance(d, poses, contact="flat")
    every = list(flat.joints)
    assert not point.mobility(every).determined and flat.mobility(every).determined
    assert independent_rank(point, q, []) == 6 - point.mobility(every).missing


def test_support_polygon_is_the_hull_of_the_soles():
    d = description("talos")
    q, poses = random_stance(d, TALOS, np.random.default_rng(10), poses=True, clip=True, tilt=0.0, shift=0.0)
    stance = stridyn.Stance(d, poses, contact="flat", sole=(0.2, 0.1))
    corners = np.array([[-0.1, -0.05, 0], [0.1, -0.05, 0], [0.1, 0.05, 0], [-0.1, 0.05, 0]])
    expected = np.vstack([[poses[f].act(c) for c in corners] for f in TALOS])
    assert np.allclose(stance.support_points, expected)
    sup = stance.support(q)
    assert len(sup.support) >= 4 and sup.stable == (sup.margin > 0)
    # the polygon holds every sole corner: each one's margin is >= 0 (on or inside the boundary)
    from stridyn.stance.support import margin
    assert (margin(expected[:, :2], sup.support) > -1e-12).all()
    # two point feet support only a segment: never strictly stable
    assert not stridyn.Stance(d, {f: p.translation for f, p in poses.items()}).support(q).stable


def test_sole_read_from_the_collision_mesh_lies_under_the_foot():
    d = description("talos")
    stance = stridyn.Stance(d, {f: pin.SE3.Identity() for f in TALOS}, contact="flat")
    for foot in TALOS:
        sole = stance.soles[foot]
        frame = d.model.frames[d.model.getFrameId(foot)]
        # every collision vertex of the ankle link is above the sole plane and inside its x-y bounds
        g = next(g for g in d.collision_model.geometryObjects if g.parentJoint == frame.parentJoint)
        M = frame.placement.inverse() * g.placement
        V = np.asarray(g.geometry.vertices()) @ M.rotation.T + M.translation
        assert V[:, 2].min() >= sole[0, 2] - 1e-12
        low = V[V[:, 2] < sole[0, 2] + 1e-3]
        assert (low[:, :2] >= sole[:, :2].min(axis=0) - 1e-12).all()
        assert (low[:, :2] <= sole[:, :2].max(axis=0) + 1e-12).all()
        assert np.ptp(sole[:, 0]) > 0.1 and np.ptp(sole[:, 1]) > 0.05   # a humanoid's sole, not a point


def test_bad_flat_feet_input_names_the_value(tmp_path):
    d = description("talos")
    with pytest.raises(InputError, match="left_sole_link"):
        stridyn.Stance(d, {"left_sole_link": [0, 0.1, 0], "right_sole_link": pin.SE3.Identity()}, contact="flat")
    with pytest.raises(UnknownOptionError, match="round"):
        stridyn.Stance(d, {f: pin.SE3.Identity() for f in TALOS}, contact="round")
    with pytest.raises(InputError, match="left_foot"):
        stridyn.Stance(d, {f: pin.SE3.Identity() for f in TALOS}, contact={"left_foot": "flat"})
    with pytest.raises(InputError, match="-0.1"):
        stridyn.Stance(d, {f: pin.SE3.Identity() for f in TALOS}, contact="flat", sole=(0.2, -0.1))
    path = tmp_path / "tele.urdf"
    path.write_text(tele_urdf())
    tele = stridyn.load(str(path))
    with pytest.raises(InputError, match="collision geometry"):
        stridyn.Stance(tele, {f: pin.SE3.Identity() for f in TELE_FEET}, contact="flat")


def test_cli_contact_flat_finds_the_given_pose(capsys):
    argv = ["stance", "talos", "--contact", "flat", "--pose", "0.02,0,1.0,0.03,-0.02,0.2",
            "--foot", "left_sole_link", "--foot", "right_sole_link",
            "--broken", "leg_left_4_joint", "--broken", "leg_right_2_joint"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert out.count("<- the given pose") == 1 and "unsensed: leg_left_4_joint, leg_right_2_joint" in out


def test_cli_flat_footholds_given_as_poses(capsys):
    d = description("talos")
    q, poses = random_stance(d, TALOS, np.random.default_rng(11), poses=True, clip=True)
    stance = stridyn.Stance(d, poses, contact="flat")
    sensed = {n: v for n, v in values_of(d.model, q, stance.joints).items() if n != "leg_right_3_joint"}
    feet = [f"--foot={f}={','.join(repr(float(x)) for x in [*p.translation, *pin.rpy.matrixToRpy(p.rotation)])}"
            for f, p in poses.items()]
    assert main(["stance", "talos", "--contact", "flat", *feet, *[f"--sensed={k}={v!r}" for k, v in sensed.items()]]) == 0
    out = capsys.readouterr().out
    n = len(stance.forward_displacement(sensed).solutions)
    assert f"{n} solution" in out and f"leg_right_3_joint={values_of(d.model, q, ['leg_right_3_joint'])['leg_right_3_joint']:+.6f}" in out


def test_the_6d_check_sees_a_sole_off_its_foothold():
    """The reference check itself: a sole 2 mm and 0.01 rad off its foothold is reported as such."""
    d = description("talos")
    q = pin.neutral(d.model)
    data = d.model.createData()
    pin.framesForwardKinematics(d.model, data, q)
    at = data.oMf[d.model.getFrameId("left_sole_link")]
    off = at * pin.SE3(pin.exp3(np.array([0.01, 0.0, 0.0])), np.array([0.002, 0.0, 0.0]))
    assert rigid_6d_error(d.model, q, "left_sole_link", at) < 1e-12
    assert rigid_6d_error(d.model, q, "left_sole_link", off) == pytest.approx(0.01, rel=1e-3)
