"""DH kinematics of one STriDER leg (kinematics.py) against an independent rotation/translation chain
and against the paper's geometry statements."""

import math

import numpy as np
import pytest

from stridyn.errors import InputError, ParameterError
from stridyn.strider.model import kinematics as kin


def _rx(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _rz(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _foot_by_hand(g, leg, th):
    """Foot by composing elementary rotations and translations (no DH helper)."""
    R = _rz(g.leg_angles[leg - 1])
    p = R @ [g.L0, 0, 0]
    rows = [(g.L1, math.pi / 2, 0.0, g.theta1 + math.pi / 2), (0.0, math.pi / 2, g.L2, th[0] - math.pi / 2),
            (g.L3, 0.0, 0.0, th[1]), (g.L4, 0.0, 0.0, th[2])]
    for a, al, d, t in rows:
        p = p + R @ _rz(t) @ np.array([a, 0, 0]) + R @ np.array([0, 0, d])
        R = R @ _rz(t) @ _rx(al)
    return p


def test_foot_matches_hand_chain_batched():
    rng = np.random.default_rng(1)
    g = kin.StriderGeometry(L1=0.03, theta1=0.2)
    for leg in (1, 2, 3):
        th = rng.uniform(-np.pi, np.pi, (20, 3))
        got = kin.foot_in_body(g, leg, th)
        want = np.array([_foot_by_hand(g, leg, t) for t in th])
        np.testing.assert_allclose(got, want, atol=1e-14)


def test_published_table_makes_a_planar_leg():
    """With alpha_2 = 0 (as printed) the J2, J3, J4 axes are parallel; corrected J2 is perpendicular."""
    g = kin.StriderGeometry()
    th = np.array([0.3, 0.5, -0.7])
    _, dirs = kin.joint_axes_in_body(g, 1, th, kin.dh_published(g))
    assert abs(abs(dirs[0] @ dirs[1]) - 1) < 1e-12 and abs(abs(dirs[1] @ dirs[2]) - 1) < 1e-12
    _, dirs = kin.joint_axes_in_body(g, 1, th)
    assert abs(dirs[0] @ dirs[1]) < 1e-12 and abs(abs(dirs[1] @ dirs[2]) - 1) < 1e-12


def test_right_angle_between_pelvis_and_thigh_at_zero():
    """§2.2: with all Θ zero, L2 (along z_1) and L3 (O_2 -> O_3) form a right angle."""
    g = kin.StriderGeometry()
    for leg in (1, 2, 3):
        F = kin.leg_frames(g, leg, np.zeros(3))
        pelvis = F[1, :3, 3] - F[0, :3, 3]
        thigh = F[2, :3, 3] - F[1, :3, 3]
        assert abs(pelvis @ thigh) < 1e-15 and abs(np.linalg.norm(pelvis) - g.L2) < 1e-15


def test_axes_points_lie_on_axes_and_are_unit():
    g = kin.StriderGeometry()
    th = np.random.default_rng(2).uniform(-3, 3, (5, 3))
    pts, dirs = kin.joint_axes_in_body(g, 2, th)
    np.testing.assert_allclose(np.linalg.norm(dirs, axis=-1), 1, atol=1e-14)
    # J4's axis passes through the knee: at distance L3 from J3's point, foot at L4 from it
    np.testing.assert_allclose(np.linalg.norm(pts[:, 2] - pts[:, 1], axis=-1), g.L3, atol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(kin.foot_in_body(g, 2, th) - pts[:, 2], axis=-1), g.L4, atol=1e-14)


@pytest.mark.parametrize("kw", [{"L3": 0.0}, {"L4": -1.0}, {"L2": float("nan")}, {"leg_angles": (0, 1)}])
def test_geometry_rejects_bad_values(kw):
    with pytest.raises(ParameterError):
        kin.StriderGeometry(**kw)


def test_bad_leg_and_angles():
    g = kin.StriderGeometry()
    with pytest.raises(InputError, match="4"):
        kin.foot_in_body(g, 4, np.zeros(3))
    with pytest.raises(InputError, match="nan"):
        kin.foot_in_body(g, 1, [0.0, float("nan"), 0.0])
