"""On STriDER through its URDF, the general stance solver returns the same solution sets as STriDER's
analytic forward displacement, for every sensing class of §3.2 on random stances: the same poses, for
each pose the same joint sets (the representative and its joint-space twins), and with the paper's
criteria the same stability verdict."""

import numpy as np
import pytest

import stridyn
from stridyn.strider import Strider, forward_displacement, inverse_displacement, sensed_from_angles
from strider.strider_poses import PATTERNS, random_stance, relabel

TOL = 1e-7


@pytest.fixture(scope="module")
def robot():
    return Strider()


@pytest.fixture(scope="module")
def stances(robot):
    rng = np.random.default_rng(15)
    out = []
    for _ in range(2):
        pose, feet, angles = random_stance(robot, rng)
        out.append((pose, feet, angles, stridyn.Stance(robot.description, {f"leg{i}_foot": feet[i - 1] for i in (1, 2, 3)})))
    return out


@pytest.fixture(scope="module")
def paper_verdict(stances):
    """The same stances judged by the paper's criteria: body above the ground and over the triangle, and
    the centre of mass over it."""
    return [stridyn.Stance(st.description, st.feet, stability=("height", "body", "com")) for *_, st in stances]


def _names(sensed):
    return {f"leg{leg}_J{j}": v for (leg, j), v in sensed.items()}


def _angle_sets(sol_angles, twins):
    """The joint sets (9,) [rad] of one pose: leg-major J2..J4."""
    return [np.asarray(a, dtype=float).ravel() for a in [sol_angles, *twins]]


def _same_sets(A, B, tol=TOL):
    wrapd = lambda a, b: np.abs(np.mod(a - b + np.pi, 2 * np.pi) - np.pi).max()
    return (all(any(wrapd(a, b) < tol for b in B) for a in A) and all(any(wrapd(a, b) < tol for a in A) for b in B))


@pytest.mark.parametrize("name", list(PATTERNS))
def test_same_solution_sets_as_analytic(robot, stances, paper_verdict, name):
    for k, (pose, feet, angles, stance) in enumerate(stances):
        unsensed = relabel(PATTERNS[name], k)          # the second stance moves the pattern to other legs
        sensed = sensed_from_angles(angles, unsensed)
        ref = forward_displacement(robot, sensed, feet, method="3-3-3" if name == "3-3-3" else "analytic")
        mine = stance.forward_displacement(_names(sensed))
        assert len(mine.solutions) == len(ref.solutions) >= 1
        order = stance.joints
        for r in ref.solutions:
            match = [s for s in mine.solutions
                     if np.linalg.norm(s.pose.translation - r.pose.translation) < TOL
                     and np.abs(s.pose.rotation - r.pose.rotation).max() < TOL]
            assert len(match) == 1, f"{name}: analytic pose {r.pose.translation} not found once"
            s = match[0]
            full = [np.array([s.angles[n] for n in order])]
            for tw in s.twins:
                full.append(np.array([tw.get(n, s.angles[n]) for n in order]))
            assert _same_sets(_angle_sets(r.angles, r.twins), full)
            assert s.residual <= 1e-10
            # STriDER's representative configuration over the same triangle: inside, both margins are the
            # distance to the nearest edge; outside, STriDER's is the most violated edge line's, ours the
            # distance to the triangle (no smaller)
            rep = stance.support(robot.q_from(r.pose, r.angles))
            c = r.margins["com_margin"]
            assert (rep.margin > 0) == (c > 0)
            assert abs(rep.margin - c) < 1e-9 if c > 0 else rep.margin <= c + 1e-12
            # the full verdict with the paper's criteria: the same as STriDER's, criterion by criterion
            full = paper_verdict[k].support(robot.q_from(r.pose, r.angles))
            assert full.stable == r.stable and full.margin == rep.margin
            assert abs(full.body_height - r.margins["body_height"]) < 1e-9
            b = r.margins["body_margin"]
            assert abs(full.body_margin - b) < 1e-9 if b > 0 else full.body_margin <= b + 1e-12
            assert len(full.reason.split("; ")) == len(r.reasons) if r.reasons else full.reason == ""


def test_inverse_branches_contain_both_elbows(robot, stances):
    """Every STriDER leg reaches its foothold elbow up and elbow down (and with Θ2 + pi): the general
    inverse displacement lists STriDER's closed-form elbow-up and elbow-down solutions among its branches."""
    pose, feet, _, stance = stances[0]
    inv = stance.inverse_displacement((pose.rotation, pose.translation))
    for elbow in ("down", "up"):
        th = inverse_displacement(robot, pose, feet, elbow=elbow)
        for leg in (1, 2, 3):
            br = inv.legs[f"leg{leg}_foot"].branches
            d = np.abs(np.mod(br - th[leg - 1] + np.pi, 2 * np.pi) - np.pi).max(axis=1)
            assert d.min() < 1e-9
    for b in inv.legs.values():
        assert len(b.branches) == 4
