"""Leg chains of a free-flyer model: the joints between the floating base and each foot frame.

A foot frame hangs off a chain of joints that starts at a child of the free-flyer root joint; that
chain is the foot's leg. The chains are read from the Pinocchio model (``parents``,
``jointPlacements``, joint types), so any URDF whose legs are made of 1-DoF joints (revolute,
continuous or prismatic) works. A foot frame attached to the base itself, or one whose chain shares
joints with another foot's, is not a leg and is refused by name.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from stridyn.errors import DescriptionError, InputError

#: Revolute joint types: name -> fixed axis in the joint frame (``None``: read from the joint model).
REVOLUTE = {"JointModelRX": (1.0, 0.0, 0.0), "JointModelRY": (0.0, 1.0, 0.0), "JointModelRZ": (0.0, 0.0, 1.0),
            "JointModelRUBX": (1.0, 0.0, 0.0), "JointModelRUBY": (0.0, 1.0, 0.0),
            "JointModelRUBZ": (0.0, 0.0, 1.0), "JointModelRevoluteUnaligned": None,
            "JointModelRevoluteUnboundedUnaligned": None}
#: Prismatic joint types, as :data:`REVOLUTE`.
PRISMATIC = {"JointModelPX": (1.0, 0.0, 0.0), "JointModelPY": (0.0, 1.0, 0.0), "JointModelPZ": (0.0, 0.0, 1.0),
             "JointModelPrismaticUnaligned": None}
#: Joint types whose configuration is (cos, sin) of the angle instead of the angle (URDF "continuous").
UNBOUNDED = ("JointModelRUBX", "JointModelRUBY", "JointModelRUBZ", "JointModelRevoluteUnboundedUnaligned")
#: Start range of a prismatic joint without finite limits [m].
PRISMATIC_RANGE = (-0.5, 0.5)


@dataclass(frozen=True)
class Leg:
    """One stance leg: the chain of joints from the base to a foot frame.

    Attributes:
        foot: foot frame name.
        frame_id: its Pinocchio frame id.
        joint_ids: Pinocchio joint ids, base to foot.
        joints: their names.
        idx_q, idx_v: their first configuration / velocity index.
        revolute: per joint, True for a revolute (angle [rad]) joint, False for a prismatic one ([m]).
        unbounded: per joint, True when ``q`` holds (cos, sin) of the angle (URDF continuous joint).
        lower, upper: start range of each joint ([rad] or [m]): the URDF limits where they are finite
            and narrower than a turn, else one turn (-pi, pi] for revolute joints.
        periodic: per joint, True when its limits allow a full turn (angles are wrapped to (-pi, pi]).
    """

    foot: str
    frame_id: int
    joint_ids: tuple[int, ...]
    joints: tuple[str, ...]
    idx_q: np.ndarray
    idx_v: np.ndarray
    revolute: np.ndarray
    unbounded: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    periodic: np.ndarray

    @property
    def dof(self) -> int:
        """Number of joints of the chain."""
        return len(self.joint_ids)


def _axis(joint: pin.JointModel, kind: str, table: dict) -> np.ndarray:
    fixed = table[kind]
    a = np.asarray(fixed if fixed is not None else joint.extract().axis, dtype=float)
    return a / np.linalg.norm(a)


def joint_axis(model: pin.Model, jid: int) -> tuple[np.ndarray, bool]:
    """Unit axis (3,) of 1-DoF joint ``jid`` in its own frame and whether it is revolute.

    Raises:
        DescriptionError: the joint is not a revolute, continuous or prismatic joint.
    """
    joint = model.joints[jid]
    kind = joint.shortname()
    if kind in REVOLUTE:
        return _axis(joint, kind, REVOLUTE), True
    if kind in PRISMATIC:
        return _axis(joint, kind, PRISMATIC), False
    raise DescriptionError(f"joint {model.names[jid]!r} is a {kind}: stance legs must be chains of revolute, "
                           f"continuous or prismatic joints", model.names[jid])


def leg_of(model: pin.Model, foot: str, *, robot: str | None = None) -> Leg:
    """The leg chain of foot frame ``foot``.

    Args:
        model: a Pinocchio model whose joint 1 is the free-flyer root.
        foot: name of a frame of ``model``.
        robot: the robot's name as the user gave it (for messages; default the model's own name,
            which is the URDF's: ``solo`` for example-robot-data's ``solo12``).

    Returns:
        The :class:`Leg`.

    Raises:
        InputError: ``foot`` is not a frame of the model, or it is attached to the base (no leg joint
            between the base and it).
        DescriptionError: a chain joint is not a 1-DoF joint.
    """
    if not isinstance(foot, str) or not model.existFrame(foot):
        # the frames a foot can be: links and fixed frames on a leg (not joint frames, not the base's)
        names = [f.name for f in model.frames if f.parentJoint > 1 and f.type != pin.FrameType.JOINT]
        raise InputError(f"unknown foot frame {foot!r}; frames of {robot or model.name!r} on a leg: "
                         f"{', '.join(names)}", foot)
    fid = model.getFrameId(foot)
    chain = []
    jid = model.frames[fid].parentJoint
    while jid > 1:
        chain.append(jid)
        jid = model.parents[jid]
    if jid != 1 or not chain:
        raise InputError(f"foot frame {foot!r} is not on a leg chain: it is attached to "
                         f"{'the base (joint ' + repr(model.names[1]) + ')' if jid == 1 else 'the world'}, "
                         f"with no leg joint between the base and it", foot)
    chain.reverse()
    revolute, unbounded, lower, upper, periodic = [], [], [], [], []
    for j in chain:
        _, rev = joint_axis(model, j)
        joint = model.joints[j]
        unb = joint.shortname() in UNBOUNDED
        lo = -np.inf if unb else float(model.lowerPositionLimit[joint.idx_q])
        hi = np.inf if unb else float(model.upperPositionLimit[joint.idx_q])
        full = rev and (hi - lo >= 2 * np.pi - 1e-9 or not (np.isfinite(lo) and np.isfinite(hi)))
        if rev and full:
            lo, hi = -np.pi, np.pi
        elif not rev and not (np.isfinite(lo) and np.isfinite(hi) and hi > lo):
            lo, hi = PRISMATIC_RANGE
        revolute.append(rev)
        unbounded.append(unb)
        lower.append(lo)
        upper.append(hi)
        periodic.append(full)
    return Leg(foot, fid, tuple(chain), tuple(model.names[j] for j in chain),
               np.array([model.joints[j].idx_q for j in chain]), np.array([model.joints[j].idx_v for j in chain]),
               np.array(revolute), np.array(unbounded), np.array(lower), np.array(upper), np.array(periodic))


def legs_of(model: pin.Model, feet, *, robot: str | None = None) -> list[Leg]:
    """The legs of several foot frames, checking that no two share a joint (``robot``: as :func:`leg_of`).

    Raises:
        InputError: see :func:`leg_of`; or two feet whose chains share joints (the message names both
            frames and the shared joints).
        DescriptionError: the model's root is not a free flyer.
    """
    if model.njoints < 2 or model.joints[1].shortname() != "JointModelFreeFlyer":
        raise DescriptionError(f"a stance needs a free-flyer root joint; {model.name!r} has "
                               f"{model.joints[1].shortname() if model.njoints > 1 else 'no joint'}", model.name)
    legs = [leg_of(model, foot, robot=robot) for foot in feet]
    owner: dict[int, str] = {}
    for leg in legs:
        shared = [model.names[j] for j in leg.joint_ids if j in owner]
        if shared:
            other = owner[model.getJointId(shared[0])]
            raise InputError(f"foot frame {leg.foot!r} is not on a leg chain of its own: its chain shares the "
                             f"joints {', '.join(shared)} with foot frame {other!r}", leg.foot)
        owner.update({j: leg.foot for j in leg.joint_ids})
    return legs


def wrap(values: np.ndarray, periodic: np.ndarray) -> np.ndarray:
    """Joint values (..., n) with the periodic (full-turn) ones wrapped into (-pi, pi] [rad]."""
    v = np.asarray(values, dtype=float)
    w = np.mod(v + np.pi, 2 * np.pi) - np.pi
    w = np.where(w <= -np.pi, w + 2 * np.pi, w)
    return np.where(periodic, w, v)


def within_limits(values: np.ndarray, leg: Leg, tol: float = 1e-9) -> np.ndarray:
    """Whether joint values (..., leg.dof) lie in the leg's limits (periodic joints always do)."""
    v = np.asarray(values, dtype=float)
    return np.all(leg.periodic | ((v >= leg.lower - tol) & (v <= leg.upper + tol)), axis=-1)


def set_joints(q: np.ndarray, legs_values) -> None:
    """Write joint values into configurations ``q`` (..., nq) in place.

    Args:
        q: configurations to modify.
        legs_values: iterable of ``(leg, values (..., leg.dof))``; continuous joints get (cos, sin).
    """
    for leg, values in legs_values:
        values = np.asarray(values, dtype=float)
        for k in range(leg.dof):
            i = leg.idx_q[k]
            if leg.unbounded[k]:
                q[..., i], q[..., i + 1] = np.cos(values[..., k]), np.sin(values[..., k])
            else:
                q[..., i] = values[..., k]


def get_joints(q: np.ndarray, leg: Leg) -> np.ndarray:
    """The joint values (..., leg.dof) of ``leg`` in configurations ``q`` (..., nq) ([rad] or [m])."""
    q = np.asarray(q, dtype=float)
    out = np.empty(q.shape[:-1] + (leg.dof,))
    for k in range(leg.dof):
        i = leg.idx_q[k]
        out[..., k] = np.arctan2(q[..., i + 1], q[..., i]) if leg.unbounded[k] else q[..., i]
    return out
