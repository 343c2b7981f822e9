"""A leg as a kinematic chain: the 1-DoF joints from a root frame to a tip frame, read from Pinocchio.

The chain is what the generator differentiates: for each joint, its placement in the previous
joint's frame (the root frame for the first), its axis and kind (revolute or prismatic), and the
body it carries (mass, centre of mass, inertia in its joint frame). Pinocchio has already folded
the links attached by fixed joints into these bodies. The root may be any frame above the tip (the
robot's base, or a link half way along an arm: a sub-chain); its motion is prescribed, so nothing
above it, nor any other limb hanging off it, acts on the chain. Joints on branches that hang off the
chain itself (a hand's fingers, the wrist beyond a tip on the forearm) are *held*: fixed at a given
configuration (default: the model's neutral), their bodies lumped into the chain link that carries
them (what Pinocchio's ``buildReducedModel`` does when it locks joints); the chain is then an ordinary
chain with heavier links.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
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
        root_frame, tip_frame: Pinocchio frame indices of the root and tip (unambiguous where several
            frames share a name).
        hold: the held joints (on branches off the chain) that have one degree of freedom, name -> the
            value they are held at [rad or m], in model order; their bodies are lumped into
            :attr:`joints`' bodies.
        held: every held joint's name (a held joint with several degrees of freedom sits at its neutral).
        q_hold: (nq,) configuration of ``description.model`` with the held joints at their values and every
            other joint at its neutral: the model configuration the chain's numbers are read at.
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
    root_frame: int
    tip_frame: int
    hold: dict[str, float]
    held: tuple[str, ...]
    q_hold: np.ndarray

    @property
    def names(self) -> tuple[str, ...]:
        """Joint names, root to tip."""
        return tuple(j.name for j in self.joints)

    def __repr__(self) -> str:
        held = f", hold={self.hold}" if self.hold else ""
        return f"Chain({self.description.name!r}: {self.root} -> {' -> '.join(self.names)} -> {self.tip}{held})"


def _describe(model: pin.Model, fid: int) -> str:
    f = model.frames[fid]
    return f"{f.name!r} ({f.type.name} frame on joint {model.names[f.parentJoint]!r})"


def _candidates(model: pin.Model, name: str, what: str) -> list[int]:
    """Frame indices named ``name``, the body (link) frame alone when it is one of several."""
    ids = [i for i, f in enumerate(model.frames) if isinstance(name, str) and f.name == name]
    if not ids:
        known = sorted({f.name for f in model.frames if f.type in (pin.FrameType.BODY, pin.FrameType.OP_FRAME)})
        raise InputError(f"unknown {what} frame {name!r}; frames of this robot: {', '.join(known)}", name)
    bodies = [i for i in ids if model.frames[i].type == pin.FrameType.BODY]
    return bodies if len(bodies) == 1 else ids


def _ancestors(model: pin.Model, jid: int) -> list[int]:
    """Joint ``jid`` and every joint above it, down to the universe (0)."""
    out = [jid]
    while out[-1] != 0:
        out.append(model.parents[out[-1]])
    return out


def _frames(model: pin.Model, tip: str, root: str) -> tuple[int, int]:
    """The tip and root frame indices. A name several frames share (a URDF link and joint both called
    ``gripper``) means its body (link) frame; failing that, the one frame that makes a chain with the other.

    Raises:
        InputError: unknown names, or a name still ambiguous (the message lists the candidates).
    """
    tips, roots = _candidates(model, tip, "tip"), _candidates(model, root, "root")
    if len(tips) == 1 and len(roots) == 1:
        return tips[0], roots[0]
    pairs = [(t, r) for t in tips for r in roots
             if model.frames[r].parentJoint in _ancestors(model, model.frames[t].parentJoint)]
    if len(pairs) == 1:
        return pairs[0]
    if not pairs:  # no candidate makes a chain: load_chain says the root is not above the tip
        return tips[0], roots[0]
    name, ids = (tip, tips) if len(tips) > 1 else (root, roots)
    raise InputError(f"{len(ids)} frames are named {name!r}: {', '.join(_describe(model, i) for i in ids)}; "
                     f"not one link (body) frame among them and more than one between root {root!r} and tip "
                     f"{tip!r}, so the name does not say which is meant: rename one in the description",
                     [_describe(model, i) for i in ids])


def _axis(model: pin.Model, jid: int, kind: str) -> np.ndarray:
    """A joint's axis from its motion subspace S = [linear; angular] (not every binding exposes ``.axis``)."""
    jm = model.joints[jid]
    jd = jm.createData()
    jm.calc(jd, pin.neutral(model))
    S = np.asarray(jd.S, dtype=float).ravel()
    return S[3:].copy() if kind == "revolute" else S[:3].copy()


#: A rotation entry this close to 0 or ±1 is a multiple of π/2 (URDF angles written to 11 digits).
_QUARTER = 1e-9
#: ... and this close to ±1/2, ±√2/2 or ±√3/2 a multiple of π/6 or π/4.
_SNAP = 1e-12


def exact(x: float):
    """A rotation or axis entry of a chain as the exact number the generator and the grouping both use
    (one definition, so grouped entries are the derivation's): within 1e-9 of 0 or ±1 (a multiple of
    π/2: hyq's URDF writes its angles to 11 digits), within 1e-12 of ±1/2, ±√2/2 or ±√3/2, it is
    snapped; else a sympy Float."""
    import sympy as sp

    for v, e, tol in ((0.0, sp.S.Zero, _QUARTER), (1.0, sp.S.One, _QUARTER), (0.5, sp.Rational(1, 2), _SNAP),
                      (np.sqrt(0.5), sp.sqrt(2) / 2, _SNAP), (np.sqrt(0.75), sp.sqrt(3) / 2, _SNAP)):
        if abs(x - v) < tol:
            return e
        if abs(x + v) < tol:
            return -e
    return sp.Float(float(x))


def default_root(model: pin.Model) -> str:
    """The free-flyer body (the first body frame on ``root_joint``), else the world body."""
    if model.njoints > 1 and model.joints[1].shortname() == "JointModelFreeFlyer":
        for f in model.frames:
            if f.parentJoint == 1 and f.type == pin.FrameType.BODY:
                return f.name
    return model.frames[0].name


def load_chain(source: str | Path | descriptions.RobotDescription, tip: str, *, root: str | None = None,
               hold: Mapping[str, float] | None = None) -> Chain:
    """Read the chain from ``root`` to ``tip`` out of a description.

    Args:
        source: bundled name, example-robot-data name, URDF/Xacro path or ``RobotDescription``
            (see :func:`stridyn.load`).
        tip: frame at the end of the chain (e.g. the foot, a hand), anywhere in the kinematic tree.
        root: frame whose motion is prescribed, any frame above ``tip`` (a sub-chain when it is a link
            part way along); default: the free-flyer body.
        hold: values of joints on branches off the chain (fingers beyond a hand, the wrist beyond a tip
            on the forearm), joint name -> [rad] (revolute, continuous) or [m] (prismatic); a held joint
            not named here sits at the model's neutral (0). Held bodies are lumped into the chain's.

    Returns:
        The :class:`Chain`.

    Raises:
        InputError: unknown ``tip`` or ``root`` frame, ``root`` not above ``tip`` (both named), a frame
            name several frames share that cannot be resolved (the candidates listed), a joint in the
            chain that is not revolute, continuous or prismatic (the message names it), a chain without
            joints, a ``hold`` that is not a mapping of joint names to finite numbers, names a joint that
            is not held by this chain (one of the chain's own, or one that does not move with it), a
            held joint with several degrees of freedom, or a value outside the joint's limits.
        DescriptionError, UnknownRobotError: as :func:`stridyn.load`.
    """
    desc = descriptions.load(source)
    model = desc.model
    root = default_root(model) if root is None else root
    fid_tip, fid_root = _frames(model, tip, root)
    root_joint = model.frames[fid_root].parentJoint
    path = _ancestors(model, model.frames[fid_tip].parentJoint)
    if root_joint not in path:
        raise InputError(f"root frame {_describe(model, fid_root)} is not an ancestor of tip frame "
                         f"{_describe(model, fid_tip)} in the kinematic tree: the joints above the tip are "
                         f"{', '.join(repr(model.names[j]) for j in path)}", (root, tip))
    ids = path[:path.index(root_joint)][::-1]
    if not ids:
        raise InputError(f"no joint between root {root!r} and tip {tip!r}: nothing to derive", tip)
    held = _held(model, ids)
    values, q_hold = _hold(model, held, ids, hold, root, tip)
    inertias = _lumped(model, ids, held, q_hold)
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
        inertia = inertias[jid]
        joints.append(ChainJoint(model.names[jid], kind[0], axis / np.linalg.norm(axis), placement.rotation.copy(),
                                 placement.translation.copy(), float(inertia.mass), inertia.lever.copy(),
                                 inertia.inertia.copy(), jid, jm.idx_q, jm.idx_v, kind[2]))
    M_tip = model.frames[fid_tip].placement
    q_hold.setflags(write=False)
    return Chain(desc, root, tip, tuple(joints), M_tip.rotation.copy(), M_tip.translation.copy(),
                 np.asarray(model.gravity.linear, dtype=float).copy(), root_joint, M_root.copy(), fid_root, fid_tip,
                 values, tuple(model.names[j] for j in held), q_hold)


def _held(model: pin.Model, ids: list[int]) -> list[int]:
    """Joints that move with the chain without being on it: every descendant of a chain joint that is
    not a chain joint (Pinocchio numbers a joint after its parent, so one pass finds them)."""
    moving = set(ids)
    held = []
    for j in range(1, model.njoints):
        if j not in moving and model.parents[j] in moving:
            held.append(j)
            moving.add(j)
    return held


def _lumped(model: pin.Model, ids: list[int], held: list[int], q_hold: np.ndarray) -> dict[int, pin.Inertia]:
    """Each chain joint's body with the held bodies it carries added, placed at ``q_hold``: what
    ``pin.buildReducedModel`` appends to a locked joint's parent (computed here directly because that
    function fails on a model where two frames share a name)."""
    data = model.createData()
    pin.forwardKinematics(model, data, q_hold)
    out = {j: model.inertias[j].copy() for j in ids}
    carrier = {}
    for k in held:  # parents come first
        parent = model.parents[k]
        carrier[k] = parent if parent in out else carrier[parent]
        out[carrier[k]] = out[carrier[k]] + (data.oMi[carrier[k]].inverse() * data.oMi[k]).act(model.inertias[k])
    return out


def _hold(model: pin.Model, held: list[int], ids: list[int], hold, root: str, tip: str):
    """The held joints' values (name -> [rad or m], defaults included) and the configuration (nq,) of
    ``model`` with them set, checked against the joints' kinds and limits."""
    if hold is None:
        hold = {}
    if not isinstance(hold, Mapping):
        raise InputError(f"hold must be a mapping {{joint name: value [rad or m]}}, got {hold!r}", hold)
    names = {model.names[j]: j for j in held}
    q = pin.neutral(model)
    for name, value in hold.items():
        if name not in names:
            why = ("is a joint of the chain itself" if name in [model.names[j] for j in ids] else
                   "does not move with the chain (it is above the root or on another limb)"
                   if isinstance(name, str) and model.existJointName(name) else "is not a joint of this robot")
            raise InputError(f"cannot hold {name!r}: it {why}; the joints held by the chain {root!r} -> {tip!r} "
                             f"are: {', '.join(names) or 'none'}", name)
        jm = model.joints[names[name]]
        kind = _JOINTS.get(jm.shortname())
        if kind is None:
            raise InputError(f"cannot hold {name!r} at a value: it is a {jm.shortname()} joint, not a 1-DoF one; "
                             "it is held at its neutral configuration", name)
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
                or not math.isfinite(value):
            raise InputError(f"hold value of {name!r} must be a finite number [rad or m], got {value!r}", value)
        lo, hi = model.lowerPositionLimit[jm.idx_q], model.upperPositionLimit[jm.idx_q]
        if kind[2] == 1 and np.isfinite([lo, hi]).all() and lo < hi and not lo <= value <= hi:
            unit = "rad" if kind[0] == "revolute" else "m"
            raise InputError(f"hold value {value!r} of {name!r} is outside its limits [{lo:g}, {hi:g}] {unit}", value)
        if kind[2] == 2:  # continuous: (cos, sin)
            q[jm.idx_q:jm.idx_q + 2] = math.cos(value), math.sin(value)
        else:
            q[jm.idx_q] = value
    values = {}
    for j in held:
        jm = model.joints[j]
        kind = _JOINTS.get(jm.shortname())
        if kind is not None:
            values[model.names[j]] = float(math.atan2(q[jm.idx_q + 1], q[jm.idx_q]) if kind[2] == 2 else q[jm.idx_q])
    return values, q
