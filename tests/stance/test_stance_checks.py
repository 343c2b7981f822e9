"""Mobility check, errors naming the offending item, the batched chain Jacobians against finite
differences and Pinocchio, and the support-polygon margin against an independent construction."""

import numpy as np
import pinocchio as pin
import pytest
from scipy.spatial import Delaunay

import stridyn
from stridyn.errors import InputError, SensingError, UnreachableError
from stridyn.stance.chains import Chain, rigid_fit, rotation_exp
from stridyn.stance.legs import leg_of
from stridyn.stance.reference import reference_posture
from stridyn.stance.sampling import random_stance
from stridyn.stance.support import convex_hull, ground_plane, margin, report
from stridyn.strider.model.stability import support_plane_height
from stance_robots import FEET, description


@pytest.fixture(scope="module")
def solo():
    rng = np.random.default_rng(5)
    q, feet = random_stance(description("solo12"), FEET["solo12"], rng)
    return q, stridyn.Stance(description("solo12"), feet)


def test_underdetermined_sensing_says_how_many_and_which(solo):
    q, stance = solo
    broken = ["FL_HAA", "FL_HFE", "FL_KFE", "FR_HAA", "FR_HFE", "FR_KFE", "HL_KFE"]  # 13 unknowns, rank 12
    sensed = {n: 0.1 for n in stance.joints if n not in broken}
    with pytest.raises(SensingError) as info:
        stance.forward_displacement(sensed)
    msg = str(info.value)
    assert "sense 1 more joint" in msg and "13 unknowns" in msg
    mob = stance.mobility(sensed)
    assert mob.missing == 1 and len(mob.suggestion) == 1 and mob.suggestion[0] in msg
    # sensing the suggested joint does determine the pose
    assert stance.mobility({**sensed, mob.suggestion[0]: 0.0}).determined
    # a joint not listed as helpful does not
    for name in broken:
        helps = stance.mobility({**sensed, name: 0.0}).determined
        assert helps == (name in mob.helpful)


def test_two_point_feet_are_never_determined():
    rng = np.random.default_rng(2)
    _, feet = random_stance(description("solo12"), FEET["solo12"][:2], rng)
    stance = stridyn.Stance(description("solo12"), feet)
    with pytest.raises(SensingError, match="no choice of sensed joints"):
        stance.forward_displacement({n: 0.0 for n in stance.joints})


def test_unknown_names_are_named(solo):
    _, stance = solo
    with pytest.raises(InputError, match="'FL_KNEE'"):
        stance.forward_displacement({"FL_KNEE": 0.0})
    with pytest.raises(InputError, match="'FL_TOE'"):
        stridyn.Stance("solo12", {"FL_TOE": [0, 0, 0]})


def test_frames_not_on_a_leg_chain_are_named():
    with pytest.raises(InputError, match="'base_link' is not on a leg chain"):
        stridyn.Stance(description("solo12"), {"base_link": [0, 0, 0], "FL_FOOT": [0.2, 0.1, -0.2]})
    # FL_FOOT's chain contains FL_LOWER_LEG's: the second foot shares joints with the first
    with pytest.raises(InputError, match="'FL_LOWER_LEG'.*shares the joints FL_HAA, FL_HFE, FL_KFE with foot frame 'FL_FOOT'"):
        stridyn.Stance(description("solo12"), {"FL_FOOT": [0.2, 0.1, -0.2], "FL_LOWER_LEG": [0.2, 0.1, -0.1]})


def test_unreachable_footholds_are_named(solo):
    q, stance = solo
    feet = stance.feet
    feet["HR_FOOT"] = feet["HR_FOOT"] + [-3.0, 0.0, 0.0]
    with pytest.raises(UnreachableError, match="'HR_FOOT'"):
        stridyn.Stance(description("solo12"), feet)
    far = pin.SE3(pin.Quaternion(q[3:7]).toRotationMatrix(), q[:3] + [0.0, 0.0, 0.6])
    with pytest.raises(UnreachableError, match="cannot reach its foothold"):
        stance.inverse_displacement(far)


def test_chain_derivatives_match_finite_differences_and_pinocchio():
    model = description("anymal").model
    data = model.createData()
    leg = leg_of(model, "RH_FOOT")
    chain = Chain(model, leg)
    rng = np.random.default_rng(0)
    v = rng.uniform(-2, 2, (4, leg.dof))
    foot, dfoot = chain.kinematics(v)
    h = 1e-6
    for k in range(leg.dof):
        dv = np.zeros(leg.dof)
        dv[k] = h
        fd = (chain.feet(v + dv) - chain.feet(v - dv)) / (2 * h)
        assert np.abs(fd - dfoot[:, k]).max() < 1e-8
    for s in range(len(v)):   # base at the origin: Pinocchio's world frame is the body frame
        q = pin.neutral(model)
        q[leg.idx_q] = v[s]
        pin.computeJointJacobians(model, data, q)
        pin.framesForwardKinematics(model, data, q)
        J = pin.getFrameJacobian(model, data, leg.frame_id, pin.LOCAL_WORLD_ALIGNED)[:3, leg.idx_v]
        assert np.abs(data.oMf[leg.frame_id].translation - foot[s]).max() < 1e-12
        assert np.abs(J - dfoot[s].T).max() < 1e-12


def test_rigid_fit_recovers_a_rigid_motion_and_minimises_the_squared_misfit():
    rng = np.random.default_rng(4)
    body = rng.normal(size=(30, 4, 3))
    R = rotation_exp(rng.uniform(-np.pi / 2, np.pi / 2, (30, 3)))
    p = rng.normal(size=(30, 3))
    ground = np.einsum("sij,snj->sni", R, body) + p[:, None]
    Rf, pf = rigid_fit(body, ground)
    assert np.abs(Rf - R).max() < 1e-12 and np.abs(pf - p).max() < 1e-12
    # noisy points: proper rotations, and no nearby rigid motion fits better (sum of squared distances)
    noisy = ground + rng.normal(scale=0.05, size=ground.shape)
    Rf, pf = rigid_fit(body, noisy)
    assert np.allclose(np.linalg.det(Rf), 1.0) and np.abs(Rf @ np.swapaxes(Rf, 1, 2) - np.eye(3)).max() < 1e-12
    cost = lambda R, p: ((np.einsum("sij,snj->sni", R, body) + p[:, None] - noisy) ** 2).sum(axis=(1, 2))
    best = cost(Rf, pf)
    for _ in range(20):
        dR = rotation_exp(rng.normal(scale=1e-3, size=(30, 3)))
        assert (cost(dR @ Rf, pf + rng.normal(scale=1e-3, size=(30, 3))) >= best).all()


def test_inverse_displacement_every_branch_closes_the_contact(solo):
    q, stance = solo
    model, data = stance.model, stance.model.createData()
    inv = stance.inverse_displacement(np.block([[pin.Quaternion(q[3:7]).toRotationMatrix(), q[:3, None]],
                                                [np.zeros((1, 3)), np.ones((1, 1))]]))
    assert np.abs(inv.q - q).max() < 1e-9          # the default is the branch nearest the standing posture
    for l, (foot, b) in enumerate(inv.legs.items()):
        assert len(b.branches) == 4                # knee forward / back, each with the hip flipped
        for values in b.branches:
            qq = inv.q.copy()
            qq[stance.legs[l].idx_q] = values
            pin.framesForwardKinematics(model, data, qq)
            assert np.linalg.norm(data.oMf[stance.legs[l].frame_id].translation - stance.footholds[l]) < 1e-10


def test_support_margin_against_delaunay_and_dense_boundary():
    rng = np.random.default_rng(9)
    for _ in range(20):
        pts = rng.uniform(-1, 1, (rng.integers(3, 6), 2))
        hull = convex_hull(pts)
        x = rng.uniform(-1.5, 1.5, (50, 2))
        m = margin(x, hull)
        inside = Delaunay(pts).find_simplex(x) >= 0
        assert np.array_equal(m > 0, inside)
        # distance to the boundary from a dense sampling of the edges
        t = np.linspace(0, 1, 4001)[:, None]
        edges = np.concatenate([a + t * (b - a) for a, b in zip(hull, np.roll(hull, -1, axis=0))])
        dist = np.linalg.norm(x[:, None] - edges[None], axis=-1).min(axis=1)
        assert np.abs(np.abs(m) - dist).max() < 1e-3


def test_two_feet_support_is_a_segment():
    rep = report([0.5, 0.2, 0.3], np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.1]]))
    assert not rep.stable and len(rep.support) == 2
    assert abs(rep.margin + 0.2) < 1e-12 and "segment" in rep.reason
    on = report([0.5, 0.0, 0.3], np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.1]]))
    assert not on.stable and on.margin == 0.0


def test_reference_posture_is_the_srdf_standing_state():
    q = reference_posture(description("solo12").model)
    assert np.allclose(q[7:10], [0.1, 0.8, -1.6])
    assert np.allclose(reference_posture(description("strider").model), pin.neutral(description("strider").model))


def test_ground_plane_and_the_body_criteria():
    rng = np.random.default_rng(21)
    # three footholds: the plane through them, as STriDER's own support-plane height computes it
    feet3 = rng.uniform(-1, 1, (3, 3))
    bodies = rng.uniform(-1, 1, (10, 3))
    point, normal = ground_plane(feet3)
    assert np.allclose((bodies - point) @ normal, support_plane_height(bodies, feet3), atol=1e-12)
    # four footholds on the plane z = 0.1 x - 0.2 y + 0.3: its normal, whatever their order
    xy = np.array([[0.4, 0.3], [-0.4, 0.3], [-0.4, -0.3], [0.4, -0.3]])
    feet4 = np.column_stack([xy, 0.1 * xy[:, 0] - 0.2 * xy[:, 1] + 0.3])
    point, normal = ground_plane(feet4[[2, 0, 3, 1]])
    n = np.array([-0.1, 0.2, 1.0]) / np.linalg.norm([-0.1, 0.2, 1.0])
    assert np.allclose(normal, n, atol=1e-12) and abs((point - feet4[0]) @ n) < 1e-12
    com = np.array([0.0, 0.0, 0.5])
    above, below, outside = [0.0, 0.0, 0.8], [0.0, 0.0, 0.1], [0.5, 0.0, 0.8]
    full = ("height", "body", "com")
    rep = report(com, feet4, body=above, criteria=full)
    assert rep.stable and rep.body_height == pytest.approx(0.5 * n[2]) and rep.body_margin == pytest.approx(0.3)
    rep = report(com, feet4, body=below, criteria=full)
    assert not rep.stable and rep.body_height == pytest.approx(-0.2 * n[2]) and "body below the ground" in rep.reason
    assert report(com, feet4, body=below).stable                       # the default verdict: centre of mass only
    rep = report(com, feet4, body=outside, criteria=full)
    assert not rep.stable and rep.body_margin == pytest.approx(-0.1) and rep.reason.startswith("body origin projected")
    # a horizontal ground at a given height
    level = report(com, feet4, body=above, ground=ground_plane(feet4, -0.25), criteria=full)
    assert level.body_height == pytest.approx(1.05)


def test_stance_ground_height_and_criteria(solo):
    q, stance = solo
    paper = stridyn.Stance(description("solo12"), stance.feet, stability=("height", "body", "com"), ground_height=-1.0)
    rep = paper.support(q)
    assert rep.criteria == ("height", "body", "com") and rep.body_height == pytest.approx(q[2] + 1.0)
    assert rep.margin == stance.support(q).margin
    with pytest.raises(InputError, match="'feet'"):
        stridyn.Stance(description("solo12"), stance.feet, stability=("com", "feet"))

