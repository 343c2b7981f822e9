"""A leg as a kinematic chain: the 1-DoF joints from a root frame to a tip frame, read from Pinocchio.

The chain is what the generator differentiates: for each joint, its placement in the previous
joint's frame (the root frame for the first), its axis and kind (revolute or prismatic), and the
body it carries (mass, centre of mass, inertia in its joint frame). Pinocchio has already folded
the links attached by fixed joints into these bodies; joints of other branches are not in the
chain (the root's motion is prescribed, so each leg is independent of the others).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from stridyn import descriptions
from stridyn.errors import DescriptionError, InputError

#: Pinocchio joint type -> (kind, axis in the joint frame or None when the model stores it, nq).
_JOINTS = {
    "JointModelRX": ("revolute", (1.0, 0.0, 0.0), 1), "JointModelRY": ("revolute", (0.0, 1.0, 0.0), 1),
    "JointModelRZ": ("revolute", (0.0, 0.0, 1.0), 1), "JointModelRevoluteUnaligned": ("revolute", None, 1),
    "JointModelRUBX": ("revolute", (1.0, 0.0, 0.0), 2), "JointModelRUBY": ("revolute", (0.0, 1.0, 0.0), 2),
    "JointModelRUBZ": ("revolute", (0.0, 0.0, 1.0), 2), "JointModelRevoluteUnboundedUnaligned": ("revolute", None, 2),
    "JointModelPX": ("prismatic", (1.0, 0.0, 0.0), 1), "JointModelPY": ("prismatic", (0.0, 1.0, 0.0), 1),
    "JointModelPZ": ("prismatic", (0.0, 0.0, 1.0), 1), "JointModelPrismaticUnaligned": ("prismatic", None, 1),
}


@dataclass(frozen=True)
class ChainJoint:
    """One 1-DoF joint of the chain and the body it moves.

    Attributes:
        name: joint name in the description.
        kind: ``"revolute"`` (q in [rad]) or ``"prismatic"`` (q in [m]).
        axis: unit axis (3,) in the joint's own frame.
        rotation: (3, 3) orientation of the joint frame (at q = 0) in the previous frame (the previous
            joint's frame, or the root frame for the first joint).
        translation: (3,) origin of the joint frame in the previous frame [m].
        mass: mass of the body the joint moves (fixed-joint children folded in) [kg].
        com: its centre of mass in the joint frame [m].
        inertia: (3, 3) its rotational inertia about the centre of mass, joint-frame axes [kg m^2].
        pin_id: Pinocchio joint index; ``idx_q``/``idx_v``: its slices in ``q``/``v``; ``nq`` = 2 for a
            continuous (unbounded) joint, whose configuration is (cos q, sin q).
    """

    name: str
    kind: str
    axis: np.ndarray
    rotation: np.ndarray
    translation: np.ndarray
    mass: float
    com: np.ndarray
    inertia: np.ndarray
    pin_id: int
    idx_q: int
    idx_v: int
    nq: int


@dataclass(frozen=True)
class Chain:
    """The joints from ``root`` to ``tip``, root first.

    Attributes:
        description: the loaded robot.
        root: root frame name (the body whose motion is prescribed).
        tip: tip frame name.
        joints: the 1-DoF joints, root to tip.
        tip_rotation: (3, 3) tip frame in the last joint's frame.
        tip_translation: (3,) tip frame origin in the last joint's frame [m].
        gravity: (3,) the description's gravity vector, world components [m/s^2].
        root_joint: Pinocchio index of the joint carrying the root frame (1 = the free flyer, 0 = universe).
        root_placement: the root frame in that joint's frame (``pin.SE3``).
    """

    description: descriptions.RobotDescription
    root: str
    tip: str
    joints: tuple[ChainJoint, ...]
    tip_rotation: np.ndarray
    tip_translation: np.ndarray
    gravity: np.ndarray
    root_joint: int
    root_placement: pin.SE3

    @property
    def names(self) -> tuple[str, ...]:
        """Joint names, root to tip."""
        return tuple(j.name for j in self.joints)

    def __repr__(self) -> str:
        return f"Chain({self.description.name!r}: {self.root} -> {' -> '.join(self.names)} -> {self.tip})"


def _frame(model: pin.Model, name: str, what: str) -> int:
    if not isinstance(name, str) or not model.existFrame(name):
        known = sorted({f.name for f in model.frames if f.type in (pin.FrameType.BODY, pin.FrameType.OP_FRAME)})
        raise InputError(f"unknown {what} frame {name!r}; frames of this robot: {', '.join(known)}", name)
    return model.getFrameId(name)


def _axis(model: pin.Model, jid: int, kind: str) -> np.ndarray:
    """A joint's axis from its motion subspace S = [linear; angular] (not every binding exposes ``.axis``)."""
    jm = model.joints[jid]
    jd = jm.createData()
    jm.calc(jd, pin.neutral(model))
    S = np.asarray(jd.S, dtype=float).ravel()
    return S[3:].copy() if kind == "revolute" else S[:3].copy()


def default_root(model: pin.Model) -> str:
    """The free-flyer body (the first body frame on ``root_joint``), else the world body."""
    if model.njoints > 1 and model.joints[1].shortname() == "JointModelFreeFlyer":
        for f in model.frames:
            if f.parentJoint == 1 and f.type == pin.FrameType.BODY:
                return f.name
    return model.frames[0].name


def load_chain(source: str | Path | descriptions.RobotDescription, tip: str, *, root: str | None = None) -> Chain:
    """Read the chain from ``root`` to ``tip`` out of a description.

    Args:
        source: bundled name, example-robot-data name, URDF/Xacro path or ``RobotDescription``
            (see :func:`stridyn.load`).
        tip: frame at the end of the chain (e.g. the foot).
        root: frame whose motion is prescribed; default: the free-flyer body.

    Returns:
        The :class:`Chain`.

    Raises:
        InputError: unknown ``tip`` or ``root`` frame, tip not below root, a joint in the chain that is
            not revolute, continuous or prismatic (the message names it), a chain without joints, or
            a chain joint that also carries another branch.
        DescriptionError, UnknownRobotError: as :func:`stridyn.load`.
    """
    desc = descriptions.load(source)
    model = desc.model
    root = default_root(model) if root is None else root
    fid_tip, fid_root = _frame(model, tip, "tip"), _frame(model, root, "root")
    root_joint = model.frames[fid_root].parentJoint
    ids = []
    j = model.frames[fid_tip].parentJoint
    while j != root_joint:
        if j == 0:
            raise InputError(f"tip frame {tip!r} is not below root frame {root!r} in the kinematic tree", tip)
        ids.append(j)
        j = model.parents[j]
    ids.reverse()
    if not ids:
        raise InputError(f"no joint between root {root!r} and tip {tip!r}: nothing to derive", tip)
    others = [model.names[c] for c in range(1, model.njoints) if model.parents[c] in ids and c not in ids]
    if others:
        raise InputError(f"the chain {root!r} -> {tip!r} also carries joints {others} of another branch: their "
                         f"motion would act on the chain; choose a root below the branching point", others)
    M_root = model.frames[fid_root].placement
    joints = []
    for k, jid in enumerate(ids):
        jm = model.joints[jid]
        kind = _JOINTS.get(jm.shortname())
        if kind is None:
            raise InputError(f"joint {model.names[jid]!r} ({jm.shortname()}) between {root!r} and {tip!r} is not "
                             "revolute, continuous or prismatic: the generator handles 1-DoF joints only",
                             model.names[jid])
        axis = np.array(kind[1]) if kind[1] is not None else _axis(model, jid, kind[0])
        placement = model.jointPlacements[jid]
        if k == 0:
            placement = M_root.inverse() * placement
        inertia = model.inertias[jid]
        joints.append(ChainJoint(model.names[jid], kind[0], axis / np.linalg.norm(axis), placement.rotation.copy(),
                                 placement.translation.copy(), float(inertia.mass), inertia.lever.copy(),
                                 inertia.inertia.copy(), jid, jm.idx_q, jm.idx_v, kind[2]))
    M_tip = model.frames[fid_tip].placement
    if model.frames[fid_tip].parentJoint != ids[-1]:  # pragma: no cover - guaranteed by the walk above
        raise DescriptionError(f"tip frame {tip!r} is not on joint {model.names[ids[-1]]!r}", tip)
    return Chain(desc, root, tip, tuple(joints), M_tip.rotation.copy(), M_tip.translation.copy(),
                 np.asarray(model.gravity.linear, dtype=float).copy(), root_joint, M_root.copy())
