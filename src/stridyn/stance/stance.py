"""A legged robot standing on k feet: inverse and forward displacement on its closed chains.

Each foot is a point foot (its position held on a foothold: 3 constraints) or a flat foot (its sole
held flat: position and orientation, 6 constraints, as a humanoid's or a quadruped's with ankles).
With k feet planted, the robot is a parallel mechanism: the ground, the body and k legs. The
inverse displacement gives each leg's joints from a body pose (every branch of every leg); the
forward displacement gives every body pose (and the unsensed joints) from whichever joint encoders
still work, as long as the sensed joints determine it (checked first, :mod:`~stridyn.stance.mobility`).

Forward displacement recall strategy: the unknowns are the body pose and the unsensed joints. Starts
are a scrambled Sobol sequence (fixed seed, so deterministic) over the unsensed joints' ranges (the
URDF limits where they are narrower than a turn, else (-pi, pi]), :data:`STARTS` of them by the number
of unsensed joints, plus the reference posture; each start's pose is the least-squares fit of its
body-frame feet onto the footholds (a flat foot counts as its origin and three points
:data:`SOLE_SCALE` along its axes). A flat foot's orientation enters the numpy solver as the three
columns of its rotation matrix, each a unit vector that turns with the foot like a point without
translation, so its error and derivatives are those of a point foot's. Levenberg-Marquardt moves all starts at once
(:mod:`~stridyn.stance.newton`, numpy kinematics of the model's own chains); converged ends within
1e-6 (pose [m] + [rad], wrapped angles) are one candidate. Each candidate is polished and verified by
Gauss-Newton on the Pinocchio point contacts (residual <= 1e-10 m). Joint-space twins (one pose,
several unsensed sets, e.g. a leg with two broken joints reaching its foot two ways) are searched
explicitly per leg and merged: a solution is a distinct pose; its ``angles`` are the set closest to the
reference posture, the others its ``twins``.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping

import numpy as np
import pinocchio as pin

from stridyn._validation import as_angle, as_float_array, as_positive, check_option
from stridyn.descriptions import load
from stridyn.errors import InputError, SensingError, SolverError, UnreachableError
from stridyn.stance import newton
from stridyn.stance.chains import Chain, rigid_fit, rotation_exp
from stridyn.stance.contacts import Contacts
from stridyn.stance.legs import get_joints, legs_of, set_joints, within_limits, wrap
from stridyn.stance.mobility import Mobility, analyse
from stridyn.stance.reference import reference_posture
from stridyn.stance.results import ForwardResult, InverseResult, LegBranches, Solution
from stridyn.stance.sensitivity import sensitivity
from stridyn.stance.soles import sole_of
from stridyn.stance.support import SupportReport, check_criteria, ground_plane, report

CONTACTS = ("point", "flat")
#: A solution is accepted when every foot is within this of its foothold on the Pinocchio contacts [m]
#: (and every flat foot's sole within this of its foothold orientation [rad]).
RESIDUAL_TOL = 1e-10
#: Lever [m] of the three axis points of a flat foot in the rigid fit of a start's pose.
SOLE_SCALE = 0.1
#: Forward multi-start points by number of unsensed joints (more: :data:`MAX_STARTS`).
STARTS = {0: 1, 1: 24, 2: 96, 3: 384, 4: 768}
MAX_STARTS = 1536
#: Inverse displacement / twin search starts per leg, by the number of joints solved for.
LEG_STARTS = {1: 8, 2: 32, 3: 64}
#: Two candidates are one when pose ([m] + [rad]) and wrapped joints differ by less than this.
CLUSTER_TOL = 1e-6
#: Two solutions are one pose when position [m] + rotation angle [rad] differ by less than this.
DUPLICATE_TOL = 1e-7
#: Leg joint-set agreement [rad] under which two branches are one.
BRANCH_TOL = 1e-6
#: Explaining an empty result: starts of the all-joints-free reachability test, ends of the sensed
#: multi-start refined to least squares, and Levenberg-Marquardt iterations of both.
REACH_STARTS = 32
LS_ENDS = 8
LS_ITER = 200


def as_pose(pose) -> tuple[np.ndarray, np.ndarray]:
    """``(R (3, 3), p (3,) [m])`` of a body pose given as ``pin.SE3``, a 4x4 homogeneous matrix or a
    ``(rotation, translation)`` pair (anything with ``rotation`` / ``translation`` attributes too).

    Raises:
        InputError: bad shapes, non-finite values, or a rotation that is not orthonormal with det +1.
    """
    if isinstance(pose, pin.SE3) or (hasattr(pose, "rotation") and hasattr(pose, "translation")):
        R, p = np.asarray(pose.rotation, dtype=float), np.asarray(pose.translation, dtype=float)
    elif isinstance(pose, (tuple, list)) and len(pose) == 2:
        R, p = pose
    else:
        H = as_float_array(pose, "pose", (4, 4))
        if not np.allclose(H[3], [0, 0, 0, 1]):
            raise InputError(f"pose: last row of a homogeneous matrix must be [0, 0, 0, 1], got {H[3].tolist()}", pose)
        R, p = H[:3, :3], H[:3, 3]
    R = as_float_array(R, "pose rotation", (3, 3))
    p = as_float_array(p, "pose translation", (3,))
    if np.abs(R @ R.T - np.eye(3)).max() > 1e-9 or np.linalg.det(R) < 0:
        raise InputError(f"pose rotation must be orthonormal with det +1, got {R.tolist()}", R)
    return R, p


def _flat_feet(contact, names: list) -> np.ndarray:
    """(k,) True for the flat feet of ``contact`` (one model for every foot, or ``{frame: model}``).

    Raises:
        UnknownOptionError: a model not in :data:`CONTACTS`.
        InputError: a mapping naming a frame that is not one of the feet.
    """
    if isinstance(contact, Mapping):
        for frame, kind in contact.items():
            if frame not in names:
                raise InputError(f"contact names {frame!r}, which is not a foot; feet: {', '.join(map(str, names))}",
                                 frame)
            check_option(kind, f"contact of {frame!r}", CONTACTS)
        return np.array([contact.get(n, "point") == "flat" for n in names])
    check_option(contact, "contact", CONTACTS)
    return np.full(len(names), contact == "flat")


def _footholds(feet: Mapping, names: list, flat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Foothold positions (k, 3) [m] and orientations (k, 3, 3) (identity for point feet) from ``feet``.

    Raises:
        InputError: a malformed foothold, or a flat foot given a position only (its name in the message).
    """
    pos, rot = [], []
    for n, fl in zip(names, flat):
        v = feet[n]
        posed = isinstance(v, pin.SE3) or hasattr(v, "rotation") or (isinstance(v, (tuple, list)) and len(v) == 2) \
            or np.shape(v) == (4, 4)
        if fl and not posed:
            raise InputError(f"flat foot {n!r} needs the pose of its sole on the ground (pin.SE3, a 4x4 matrix or "
                             f"(R, p [m])), got {v!r}", v)
        if posed:
            try:
                R, p = as_pose(v)
            except InputError as err:
                raise InputError(f"foothold of {n!r}: {err}", v) from None
        else:
            R, p = np.eye(3), as_float_array(v, f"foothold of {n!r}", (3,))
        pos.append(p)
        rot.append(R if fl else np.eye(3))
    return np.array(pos, dtype=float), np.array(rot, dtype=float)


def _soles(model: pin.Model, description, legs, flat: np.ndarray, sole) -> dict:
    """``{flat foot: (4, 3) sole corners in the foot frame [m]}`` (:func:`~stridyn.stance.soles.sole_of`);
    the collision geometry (meshes) is read only when a flat foot needs it.

    Raises:
        InputError: a ``sole`` mapping naming a frame that is not a flat foot, or see ``sole_of``.
    """
    feet = [leg.foot for leg, fl in zip(legs, flat) if fl]
    if isinstance(sole, Mapping):
        for frame in sole:
            if frame not in feet:
                raise InputError(f"sole names {frame!r}, which is not a flat foot; flat feet: "
                                 f"{', '.join(feet) or 'none'}", frame)
        sizes = dict(sole)
    else:
        sizes = {f: sole for f in feet}
    return {leg.foot: sole_of(model, description.collision_model, leg.frame_id, sizes.get(leg.foot))
            for leg, fl in zip(legs, flat) if fl}


def _sobol(n: int, lower: np.ndarray, upper: np.ndarray, seed: int = 0) -> np.ndarray:
    """``n`` scrambled Sobol points (n, d) in the box [lower, upper] (deterministic for a seed)."""
    import scipy.stats.qmc  # a heavy import: only when a solver runs

    d = len(lower)
    if d == 0:
        return np.zeros((n, 0))
    m = int(np.ceil(np.log2(max(n, 2))))
    pts = scipy.stats.qmc.Sobol(d, scramble=True, seed=seed).random_base2(m)[:n]
    return lower + pts * (upper - lower)


def _angle_distance(a: np.ndarray, b: np.ndarray, periodic: np.ndarray) -> np.ndarray:
    """Largest per-joint difference (..., ) of joint sets (..., n), periodic ones modulo 2 pi."""
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    d = np.where(periodic, np.abs(np.mod(d + np.pi, 2 * np.pi) - np.pi), np.abs(d))
    return d.max(axis=-1, initial=0.0)


def _cluster(keys: np.ndarray, periodic: np.ndarray, tol: float) -> list[int]:
    """Greedy clustering: indices of one representative per group of rows of ``keys`` (n, m) closer
    than ``tol`` (max norm, periodic columns modulo 2 pi), in row order."""
    left = np.ones(len(keys), dtype=bool)
    reps = []
    while left.any():
        i = int(np.argmax(left))
        reps.append(i)
        left &= _angle_distance(keys, keys[i], periodic) >= tol
    return reps


def _rotation_angle(Ra: np.ndarray, Rb: np.ndarray) -> np.ndarray:
    c = (np.einsum("...ij,...ij->...", Ra, Rb) - 1.0) / 2.0
    return np.arccos(np.clip(c, -1.0, 1.0))


class Stance:
    """A robot with its feet on the ground: point or flat contacts of named foot frames on footholds.

    Args:
        source: a bundled robot name, an example-robot-data name (``"solo12"``, ``"anymal"``), a
            :class:`~stridyn.descriptions.RobotDescription`, or a URDF/Xacro path (via :func:`stridyn.load`).
        feet: ``{foot frame name: foothold}`` in the ground frame; each frame must end its own leg chain
            (the joints between the free-flyer base and it). A point foot's foothold is its position (3,)
            [m] (a pose's translation is taken); a flat foot's is the pose of its foot frame on the
            ground (``pin.SE3``, a 4x4 matrix or ``(R, p [m])``).
        contact: ``"point"`` (a 3-D point contact, Pinocchio ``PointAnchorConstraintModel``) or
            ``"flat"`` (a 6-D sole contact, ``FrameAnchorConstraintModel``, Pinocchio's ``CONTACT_6D``),
            for every foot, or ``{foot frame: "point" | "flat"}`` per foot (feet left out are point feet).
        sole: the sole of flat feet (:mod:`~stridyn.stance.soles`): ``(length, width)`` [m] centred on the
            foot frame, for every flat foot or ``{foot frame: (length, width)}``; default (and feet left
            out) read from the collision geometry of the foot's link. Ignored for point feet.
        reference: the reference posture, where the default branches are chosen and the joints off the
            stance legs sit: ``{joint name: value}`` over the reference, or a configuration (nq,);
            default :func:`~stridyn.stance.reference.reference_posture` (the SRDF ``standing`` state of
            example-robot-data robots, else Pinocchio's neutral configuration).
        stability: the criteria of each solution's stability verdict (:mod:`~stridyn.stance.support`):
            ``"com"`` centre of mass projected inside the support polygon, ``"body"`` body origin
            projected inside it, ``"height"`` body origin above the ground, ``"upright"`` body z axis
            within 90° of the ground normal. Default ``"full"``: all four; ``"com"`` for the CoM-only
            test. STriDER's paper uses ``("height", "body", "com")``.
        ground_height: the ground for ``"height"``: a horizontal plane at this z [m] in the ground frame;
            default the plane through the footholds (least squares for more than three, normal toward +Z).

    Attributes:
        description, model: the robot and its Pinocchio model (free-flyer root).
        legs: the :class:`~stridyn.stance.legs.Leg` of each foot, in the order of ``feet``.
        footholds: (k, 3) footholds in the ground frame [m].
        flat: (k,) True for a flat foot.
        foothold_rotations: (k, 3, 3) orientation of each flat foot's frame in the ground frame
            (identity for point feet).
        soles: ``{flat foot frame: (4, 3) sole corners in the foot frame [m]}``.
        support_points: (n, 3) the points the robot stands on, in the ground frame [m]: point footholds
            and the sole corners of flat feet (the support polygon is their convex hull).
        contacts: the Pinocchio :class:`~stridyn.stance.contacts.Contacts`.
        joints: every stance-leg joint name, leg by leg, base to foot.
        reference: the reference configuration (nq,).
        stability: the verdict's criteria.
        ground: ``(point (3,) [m], unit normal (3,))`` of the ground plane in the ground frame.

    Raises:
        InputError: ``feet`` empty or malformed, an unknown frame, a frame not on a leg chain (named), an
            unknown stability criterion, a non-finite ``ground_height``.
        UnreachableError: two footholds farther apart than their legs can span (both named).
        UnknownOptionError: a ``contact`` not ``"point"`` or ``"flat"``.
        InputError: also a flat foot given a position only, a ``contact`` or ``sole`` mapping naming a
            frame that is not a foot, a sole size not two positive lengths, a flat foot without sole size
            or collision geometry.
        DescriptionError, UnknownRobotError: as :func:`stridyn.load`, or a leg joint that is not 1-DoF.
    """

    def __init__(self, source, feet: Mapping, *, contact="point", reference=None, stability="full",
                 ground_height: float | None = None, sole=None):
        self.stability = check_criteria(stability)
        if ground_height is not None:
            ground_height = float(as_float_array(ground_height, "ground_height", ()))
        if not isinstance(feet, Mapping) or not feet:
            raise InputError(f"feet must be a non-empty mapping {{foot frame: foothold (3,) [m]}}, got {feet!r}", feet)
        names = list(feet)
        self.contact = contact
        self.flat = _flat_feet(contact, names)
        self.description = load(source)
        self.model: pin.Model = self.description.model
        self.footholds, self.foothold_rotations = _footholds(feet, names, self.flat)
        self.legs = legs_of(self.model, names, robot=self.description.name)
        self.chains = [Chain(self.model, leg) for leg in self.legs]
        self.contacts = Contacts(self.model, [leg.frame_id for leg in self.legs], self.footholds,
                                 self.foothold_rotations, self.flat)
        self.soles = _soles(self.model, self.description, self.legs, self.flat, sole)
        self.support_points = np.vstack([self.soles[leg.foot] @ self.foothold_rotations[l].T + self.footholds[l]
                                         if self.flat[l] else self.footholds[l][None]
                                         for l, leg in enumerate(self.legs)])
        # rows of the numpy solver: a foot's position, then a flat foot's three rotation columns
        self._nrows = np.where(self.flat, 4, 1)
        ends = np.cumsum(self._nrows)
        self._row_slices = [slice(int(e - n), int(e)) for e, n in zip(ends, self._nrows)]
        self._is_position = np.zeros(int(ends[-1]), dtype=bool)
        self._is_position[ends - self._nrows] = True
        self._targets = np.vstack([np.vstack([F[None], Rf.T]) if fl else F[None]
                                   for F, Rf, fl in zip(self.footholds, self.foothold_rotations, self.flat)])
        self.joints = tuple(n for leg in self.legs for n in leg.joints)
        self._slices = []
        start = 0
        for leg in self.legs:
            self._slices.append(slice(start, start + leg.dof))
            start += leg.dof
        self._periodic = np.concatenate([leg.periodic for leg in self.legs])
        self.reference = self._reference(reference)
        self.ground = ground_plane(self.footholds, ground_height)
        self._check_spans()

    # -- set-up ----------------------------------------------------------------------------------
    @property
    def feet(self) -> dict:
        """``{foot frame: foothold}`` in the ground frame: (3,) [m] for a point foot, ``pin.SE3`` for a
        flat one."""
        return {leg.foot: pin.SE3(self.foothold_rotations[i], self.footholds[i]) if self.flat[i]
                else self.footholds[i].copy() for i, leg in enumerate(self.legs)}

    def _contact_words(self) -> str:
        n_flat = int(self.flat.sum())
        if n_flat == 0:
            return f"{len(self.legs)} point contact(s)"
        if n_flat == len(self.legs):
            return f"{n_flat} flat-foot contact(s)"
        return f"{len(self.legs) - n_flat} point and {n_flat} flat-foot contact(s)"

    def _reference(self, reference) -> np.ndarray:
        model = self.model
        if reference is None:
            return reference_posture(model)
        if isinstance(reference, Mapping):
            q = reference_posture(model)
            for name, value in reference.items():
                jid = self._joint_id(name, "reference")
                self._set_joint(q, jid, self._joint_value(jid, value, f"reference value of {name!r}"))
            return q
        q = as_float_array(reference, "reference", (model.nq,)).copy()
        q[3:7] /= np.linalg.norm(q[3:7])
        return q

    def _joint_id(self, name, what: str) -> int:
        model = self.model
        ok = isinstance(name, str) and model.existJointName(name) and model.getJointId(name) > 1
        if not ok or model.joints[model.getJointId(name)].nv != 1:
            known = [model.names[j] for j in range(2, model.njoints) if model.joints[j].nv == 1]
            raise InputError(f"unknown joint {name!r} in {what}; 1-DoF joints of {model.name!r}: "
                             f"{', '.join(known)}", name)
        return model.getJointId(name)

    def _joint_value(self, jid: int, value, what: str, error=InputError) -> float:
        """One joint value checked by the shared rules: a finite real number (not str, not bool), within
        ±2π [rad] for a revolute joint (:func:`stridyn.multi_turn` lifts that); [m] for a prismatic one."""
        try:
            if self.model.joints[jid].shortname().startswith("JointModelR"):
                return as_angle(value, what)
            return float(as_float_array(value, what, ()))
        except InputError as exc:
            if isinstance(exc, error):
                raise
            raise error(str(exc), value) from None

    def _set_joint(self, q: np.ndarray, jid: int, value: float) -> None:
        """Write 1-DoF joint ``jid``'s value ([rad] or [m]) into ``q``; a continuous joint gets (cos, sin)."""
        j = self.model.joints[jid]
        if j.nq == 2:
            q[j.idx_q], q[j.idx_q + 1] = np.cos(value), np.sin(value)
        else:
            q[j.idx_q] = value

    def _check_spans(self) -> None:
        """Two footholds farther apart than hip distance + both legs' reach cannot both be stood on."""
        reach = [c.reach() for c in self.chains]
        hips = [c.hip() for c in self.chains]
        for i, j in itertools.combinations(range(len(self.legs)), 2):
            gap = float(np.linalg.norm(self.footholds[i] - self.footholds[j]))
            span = float(np.linalg.norm(hips[i] - hips[j])) + reach[i] + reach[j]
            if gap > span:
                a, b = self.legs[i].foot, self.legs[j].foot
                raise UnreachableError(f"footholds of {a!r} and {b!r} are {gap:.4g} m apart; no pose lets both "
                                       f"legs reach them (at most {span:.4g} m, short by {gap - span:.4g} m)",
                                       (a, b))

    def _values(self, q: np.ndarray) -> np.ndarray:
        """Stance-leg joint values (..., n) of configurations (..., nq), in :attr:`joints` order."""
        return np.concatenate([get_joints(q, leg) for leg in self.legs], axis=-1)

    def _q(self, R: np.ndarray, p: np.ndarray, values: np.ndarray, base: np.ndarray | None = None) -> np.ndarray:
        q = np.array(self.reference if base is None else base, dtype=float)
        q[:3] = p
        q[3:7] = pin.Quaternion(R).coeffs()
        set_joints(q, [(leg, values[sl]) for leg, sl in zip(self.legs, self._slices)])
        return q

    # -- one leg ---------------------------------------------------------------------------------
    def _leg_rows(self, l: int, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Solver rows of leg ``l`` in the body frame for joint values (S, dof): ``(rows (S, r, 3),
        d rows / d values (S, dof, r, 3))``; row 0 the foot [m], a flat foot's rows 1-3 its rotation's
        columns (d column / d value_k = omega_k x column)."""
        foot, Rf, dfoot, omega = self.chains[l].frame_kinematics(values)
        if not self.flat[l]:
            return foot[:, None], dfoot[:, :, None]
        cols = np.swapaxes(Rf, 1, 2)
        dcols = np.cross(omega[:, :, None, :], cols[:, None, :, :])
        return np.concatenate([foot[:, None], cols], axis=1), np.concatenate([dfoot[:, :, None], dcols], axis=2)

    def _leg_target(self, l: int, R: np.ndarray, p: np.ndarray) -> np.ndarray:
        """Leg ``l``'s target rows (r, 3) in the body frame of pose ``(R, p [m])`` (:meth:`_leg_rows`)."""
        position = R.T @ (self.footholds[l] - p)
        if not self.flat[l]:
            return position[None]
        return np.vstack([position[None], (R.T @ self.foothold_rotations[l]).T])

    def _leg_solve(self, l: int, values: np.ndarray, cols: list[int], targets: np.ndarray):
        """Levenberg-Marquardt on one leg: joints ``cols`` of (m, dof) ``values`` move until the foot is on
        the body-frame ``targets`` (m, r, 3) (:meth:`_leg_target`). Returns ``(values, error (m,))``
        ([m]; a flat foot's rotation columns count as [rad])."""
        cols = list(cols)

        def fun(state):
            v, t = state
            rows, drows = self._leg_rows(l, v)
            J = np.moveaxis(drows[:, cols], 1, -1)
            return rows - t, J.reshape(len(v), -1, len(cols))

        def retract(state, dx):
            v, t = state
            v = v.copy()
            v[:, cols] += dx
            return v, t

        (v, _), err = newton.solve(fun, retract, (values, targets), tol=1e-13, max_iter=60)
        return v, err

    def _leg_branches(self, l: int, target: np.ndarray, fixed: np.ndarray, cols: list[int]) -> np.ndarray:
        """Every distinct joint set (m, dof) of leg ``l`` with joints ``cols`` free (others as in
        ``fixed``) putting its foot on the body-frame ``target``: multi-start, merged, within limits."""
        leg = self.legs[l]
        n = LEG_STARTS.get(len(cols), 128)
        starts = np.tile(fixed, (n + 1, 1))
        starts[1:, cols] = _sobol(n, leg.lower[cols], leg.upper[cols], seed=l + 1)
        v, err = self._leg_solve(l, starts, cols, np.tile(target, (n + 1, 1, 1)))
        ok = err < 1e-10
        if not ok.any():
            return np.zeros((0, leg.dof))
        v = wrap(v[ok], leg.periodic)
        v = v[within_limits(v, leg)]
        if len(v) == 0:
            return v.reshape(0, leg.dof)
        return v[_cluster(v, leg.periodic, BRANCH_TOL)]

    # -- inverse displacement ------------------------------------------------------------------------
    def inverse_displacement(self, pose) -> InverseResult:
        """Joint values of every stance leg that put its foot on its foothold, for a body pose.

        Each leg is solved on its own (numeric, multi-start over its joint ranges, distinct solutions
        merged). The default branch of a leg is the one closest (largest wrapped joint difference) to the
        reference posture; a redundant leg (more joints than its contact's 3 constraints) gives only
        the solution reached from the reference posture.

        Args:
            pose: the body frame in the ground frame: ``pin.SE3``, a 4x4 homogeneous matrix, or
                ``(rotation (3, 3), translation (3,) [m])``.

        Returns:
            The :class:`~stridyn.stance.results.InverseResult` (every branch of every leg, the default
            joint set, its configuration ``q`` verified on the Pinocchio contacts).

        Raises:
            InputError: a malformed pose.
            UnreachableError: a foothold that its leg cannot reach from this pose (named, with the miss [m]).
        """
        R, p = as_pose(pose)
        ref = self._values(self.reference)
        legs, default = {}, np.empty(len(self.joints))
        for l, leg in enumerate(self.legs):
            target = self._leg_target(l, R, p)
            fixed = ref[self._slices[l]]
            redundant = leg.dof > self.contacts.dims[l]
            if redundant:
                v, err = self._leg_solve(l, fixed[None].copy(), list(range(leg.dof)), target[None])
                branches = wrap(v, leg.periodic)[err < 1e-10]
            else:
                branches = self._leg_branches(l, target, fixed, list(range(leg.dof)))
            if len(branches) == 0:
                miss = float(np.linalg.norm(target[0] - self.chains[l].hip())) - self.chains[l].reach()
                raise UnreachableError(f"leg of {leg.foot!r} cannot reach its foothold {self.footholds[l].tolist()} "
                                       f"from this pose" + (f" (beyond its reach by {miss:.4g} m)" if miss > 0 else
                                                            " within its joint limits"), leg.foot)
            order = np.lexsort((np.round(branches, 9).T[::-1].tolist()
                                + [np.round(_angle_distance(branches, fixed, leg.periodic), 9)]))
            branches = branches[order]
            legs[leg.foot] = LegBranches(leg.foot, leg.joints, branches, redundant)
            default[self._slices[l]] = branches[0]
        q = self._q(R, p, default)
        residual = self.contacts.residual(q)
        if residual > RESIDUAL_TOL:
            raise SolverError(f"inverse displacement: Pinocchio contact residual {residual:.3g} m > {RESIDUAL_TOL} m",
                              residual)
        return InverseResult(pin.SE3(R, p), legs, dict(zip(self.joints, default.tolist())), q, residual)

    # -- forward displacement ------------------------------------------------------------------------
    def _sensing(self, sensed) -> tuple[dict, list[int]]:
        """Validated sensed values and the indices (into :attr:`joints`) of the unsensed stance joints."""
        if not isinstance(sensed, Mapping):
            raise SensingError(f"sensed must be a mapping {{joint name: angle [rad]}}, got "
                               f"{type(sensed).__name__}: {sensed!r}", sensed)
        out = {}
        for name, value in sensed.items():
            jid = self._joint_id(name, "sensed")
            out[name] = self._joint_value(jid, value, f"sensed value of {name!r}", SensingError)
        unknown = [i for i, n in enumerate(self.joints) if n not in out]
        return out, unknown

    def _unknown_v(self, unknown: list[int]) -> np.ndarray:
        idx_v = np.concatenate([leg.idx_v for leg in self.legs])
        return np.concatenate([np.arange(6), idx_v[unknown]]).astype(int)

    def mobility(self, sensed) -> Mobility:
        """Rank analysis of a sensing: can the sensed joints determine the pose?

        Args:
            sensed: ``{joint name: value}`` (only the names matter) or an iterable of names.

        Returns:
            The :class:`~stridyn.stance.mobility.Mobility` at three generic configurations near the
            reference posture (deterministic).

        Raises:
            InputError: an unknown joint name.
        """
        names = sensed if isinstance(sensed, Mapping) else {n: 0.0 for n in sensed}
        _, unknown = self._sensing(names)
        unknown_v = self._unknown_v(unknown)
        rng = np.random.default_rng(12345)
        jacs = []
        for _ in range(3):  # the Jacobian does not depend on the anchors: any configuration is closed
            q = self.reference.copy()
            values = self._values(q) + rng.uniform(-0.3, 0.3, len(self.joints))
            set_joints(q, [(leg, values[sl]) for leg, sl in zip(self.legs, self._slices)])
            q[3:7] = pin.Quaternion(rotation_exp(rng.uniform(-0.2, 0.2, 3))).coeffs()
            jacs.append(self.contacts.errors_and_jacobian(q)[1])
        return analyse(jacs, unknown_v, {self.joints[i]: int(unknown_v[6 + k]) for k, i in enumerate(unknown)})

    def forward_displacement(self, sensed: Mapping, *, residual_tol: float = RESIDUAL_TOL,
                             starts: int | None = None) -> ForwardResult:
        """Every body pose and unsensed joint set that closes all contacts, from the sensed joints.

        Args:
            sensed: ``{joint name: value}`` ([rad]; [m] for prismatic joints). Stance-leg joints left out
                are solved for; a sensed joint off the stance legs only sets the configuration (centre of
                mass).
            residual_tol: largest accepted foot-to-foothold distance [m] (default 1e-10 m). Raise it (e.g.
                1e-3 m) for noisy redundant sensing: no pose then fits every reading exactly and the
                least-squares poses (sum of squared foot errors, Gauss-Newton) within it are returned.
            starts: multi-start points (default :data:`STARTS` by the number of unsensed joints).

        Returns:
            The :class:`~stridyn.stance.results.ForwardResult` (solutions ordered by position, then angles).
            Without solutions its ``reason`` says why: candidates outside the joint limits, the best
            rejected candidate's residual [m], footholds out of reach (the foot named), or the sensed
            angles inconsistent by X m (:meth:`_empty_reason`); ``None`` when there are solutions.

        Raises:
            SensingError: an under-determined sensing (the message says how many more joints to sense
                and which would do), malformed values.
            InputError: an unknown joint name, ``residual_tol`` not > 0, ``starts`` not an integer >= 1.
        """
        residual_tol = as_positive(residual_tol, "residual_tol")
        if starts is not None and (isinstance(starts, bool) or not isinstance(starts, (int, np.integer)) or starts < 1):
            raise InputError(f"starts must be an integer >= 1, got {starts!r}", starts)
        sensed, unknown = self._sensing(sensed)
        mob = self.mobility(sensed)
        if not mob.determined:
            raise SensingError(self._underdetermined(mob, unknown), tuple(self.joints[i] for i in unknown))
        base = self.reference.copy()
        for name, x in sensed.items():
            jid = self.model.getJointId(name)
            self._set_joint(base, jid, x)
        values0 = self._values(base)
        lower = np.concatenate([leg.lower for leg in self.legs])[unknown]
        upper = np.concatenate([leg.upper for leg in self.legs])[unknown]
        n_start = starts or STARTS.get(len(unknown), MAX_STARTS)
        U = np.vstack([values0[unknown][None], _sobol(n_start, lower, upper)]) if unknown else values0[None, []]
        exact = residual_tol <= 1e-9
        cands, ends = self._multistart(values0, unknown, U, exact, residual_tol)
        sols, rejected = self._verify(cands, base, unknown, residual_tol)
        reason = None if sols else self._empty_reason(values0, unknown, ends, rejected, residual_tol, mob)
        return ForwardResult(sols, sensed, tuple(self.joints[i] for i in unknown), len(U), mob, reason)

    def _underdetermined(self, mob: Mobility, unknown: list[int]) -> str:
        head = (f"under-determined sensing: {mob.n_unknowns} unknowns (6 body + {len(unknown)} unsensed joints: "
                f"{', '.join(self.joints[i] for i in unknown) or 'none'}) but the {self.contacts.dim} contact "
                f"constraints fix only {mob.rank}")
        if not mob.suggestion:
            return (head + f"; no choice of sensed joints determines the pose with {self._contact_words()} "
                    "(the body can move with every joint locked)")
        return (head + f"; sense {mob.missing} more joint{'s' if mob.missing > 1 else ''}, e.g. "
                f"{', '.join(mob.suggestion)} (joints that help: {', '.join(mob.helpful)})")

    def _empty_reason(self, values0: np.ndarray, unknown: list[int], ends: np.ndarray, rejected: dict,
                      residual_tol: float, mob: Mobility) -> str:
        """Why no pose closes the contacts, in one sentence (:attr:`ForwardResult.reason`).

        A refused candidate says it first: outside the joint limits, else its residual. With no
        candidate at all, the footholds are tested with every stance joint free (joint limits
        ignored): if no configuration reaches them they are out of reach (the foot missing most at the
        best least-squares configuration named); if some does, the sensed angles are inconsistent with
        them, by the largest foot miss of the least-squares pose for the sensed angles.
        """
        if "limits" in rejected:
            excess, name, value, lo, hi = rejected["limits"]
            return (f"every pose found that closes the contacts puts a joint outside its limits: the nearest has "
                    f"{name} = {value:.4g} outside [{lo:.4g}, {hi:.4g}] (by {excess:.3g})")
        if "residual" in rejected:
            return (f"no solution within residual_tol = {residual_tol:.3g} m: the best rejected candidate misses "
                    f"the footholds by {rejected['residual']:.3g} m on the Pinocchio contacts")
        every = list(range(len(self.joints)))
        lower = np.concatenate([leg.lower for leg in self.legs])
        upper = np.concatenate([leg.upper for leg in self.legs])
        ref = self._values(self.reference)
        U = np.vstack([ref[None], _sobol(REACH_STARTS, lower, upper, seed=1)])
        u, R, p, err = self._lm(ref, every, U, tol=1e-13, stall=False, max_iter=LS_ITER)
        if err.min() > 1e-9:
            b = int(np.argmin(err))
            miss = self._foot_misses(ref, every, u[b:b + 1], R[b:b + 1], p[b:b + 1])[0]
            l = int(np.argmax(miss))
            return (f"footholds out of reach: no configuration of the legs puts every foot on its foothold (joint "
                    f"limits ignored); at best foot {self.legs[l].foot!r} stays {miss[l]:.4g} m from its foothold "
                    f"{np.round(self.footholds[l], 4).tolist()}")
        start = ends[:LS_ENDS]
        u, R, p, err = self._lm(values0, unknown, start, tol=0.0, stall=False, max_iter=LS_ITER)
        b = int(np.argmin(err))
        miss = self._foot_misses(values0, unknown, u[b:b + 1], R[b:b + 1], p[b:b + 1])[0]
        l = int(np.argmax(miss))
        if miss[l] <= 1e-9:   # the multi-start dropped a start that longer iterations bring home
            return (f"no solution from the {len(ends)} starts, though refining the best of them closes the contacts "
                    f"to {miss[l]:.2g} m: more starts (starts=...) should find it")
        hint = ""
        if mob.n_unknowns < self.contacts.dim:
            # twice the miss, one significant digit: above it whichever way it rounds
            hint = (f"; the sensing is redundant ({mob.n_unknowns} unknowns, {self.contacts.dim} constraints): "
                    f"residual_tol={2 * miss[l]:.1g} returns this least-squares pose")
        return (f"the sensed angles are inconsistent by {miss[l]:.3g} m: the footholds are reachable, but the "
                f"least-squares pose for these sensed angles leaves foot {self.legs[l].foot!r} that far from its "
                f"foothold{hint}")

    def _feet_body(self, values: np.ndarray) -> tuple[np.ndarray, list]:
        """Body-frame solver rows of every leg (S, r, 3) (:meth:`_leg_rows`: positions [m], flat feet's
        rotation columns) and per-leg derivatives (S, dof, r_l, 3) for joint values (S, n)."""
        rows, derivs = [], []
        for l, sl in enumerate(self._slices):
            f, d = self._leg_rows(l, values[:, sl])
            rows.append(f)
            derivs.append(d)
        return np.concatenate(rows, axis=1), derivs

    def _fit_points(self, rows: np.ndarray) -> np.ndarray:
        """Points (..., n, 3) of solver rows (..., r, 3) for a rigid fit: each position, and a flat foot's
        three rotation columns as points :data:`SOLE_SCALE` from its position."""
        pos = np.repeat(rows[..., self._is_position, :], self._nrows, axis=-2)
        return np.where(self._is_position[:, None], rows, pos + SOLE_SCALE * rows)

    def _lm(self, values0: np.ndarray, unknown: list[int], U: np.ndarray, *, tol: float, stall: bool,
            max_iter: int = 80) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Levenberg-Marquardt on every foot error from the starts ``U`` (S, len(unknown)) of the unknown
        joints (the others as in ``values0``), each start's pose the rigid fit of its body-frame feet.

        Returns:
            ``(u (S, n), R (S, 3, 3), p (S, 3) [m], error (S,) [m])``: the end states and each one's
            largest foot error.
        """
        r = len(self._is_position)
        nu = len(unknown)
        where = []   # per unknown: (leg index, column inside the leg)
        for i in unknown:
            l = next(l for l, sl in enumerate(self._slices) if sl.start <= i < sl.stop)
            where.append((l, i - self._slices[l].start))
        values = np.tile(values0, (len(U), 1))
        values[:, unknown] = U
        body, _ = self._feet_body(values)
        R, p = rigid_fit(self._fit_points(body), np.broadcast_to(self._fit_points(self._targets), body.shape))
        F, pos = self._targets, self._is_position

        def fun(state):
            u, R, p = state
            v = np.tile(values0, (len(u), 1))
            v[:, unknown] = u
            body, derivs = self._feet_body(v)
            w = np.einsum("sij,skj->ski", R, body)                          # R b_k (S, r, 3)
            e = w + pos[:, None] * p[:, None] - F                           # rotation columns: no p
            J = np.zeros((len(u), r, 3, 6 + nu))
            J[:, pos, :, :3] = np.eye(3)
            J[:, :, 0, 4], J[:, :, 0, 5] = w[..., 2], -w[..., 1]            # -[w]x: d(w)/d(omega)
            J[:, :, 1, 3], J[:, :, 1, 5] = -w[..., 2], w[..., 0]
            J[:, :, 2, 3], J[:, :, 2, 4] = w[..., 1], -w[..., 0]
            for c, (l, j) in enumerate(where):
                J[:, self._row_slices[l], :, 6 + c] = np.einsum("sij,skj->ski", R, derivs[l][:, j])
            return e, J.reshape(len(u), 3 * r, 6 + nu)

        def retract(state, dx):
            u, R, p = state
            return u + dx[:, 6:], rotation_exp(dx[:, 3:6]) @ R, p + dx[:, :3]

        (u, R, p), err = newton.solve(fun, retract, (U, R, p), tol=tol, max_iter=max_iter, stall=stall)
        return u, R, p, err

    def _foot_misses(self, values0: np.ndarray, unknown: list[int], u: np.ndarray, R: np.ndarray,
                     p: np.ndarray) -> np.ndarray:
        """(S, k) distance [m] of each foot from its foothold for end states of :meth:`_lm` (a flat foot's:
        the largest of that and its rotation columns' misses, ~[rad])."""
        v = np.tile(values0, (len(u), 1))
        v[:, unknown] = u
        body, _ = self._feet_body(v)
        w = np.einsum("sij,skj->ski", R, body) + self._is_position[:, None] * p[:, None]
        miss = np.linalg.norm(w - self._targets, axis=-1)
        return np.stack([miss[:, sl].max(axis=1) for sl in self._row_slices], axis=1)

    def _multistart(self, values0: np.ndarray, unknown: list[int], U: np.ndarray, exact: bool,
                    residual_tol: float) -> tuple[list[tuple[np.ndarray, np.ndarray, np.ndarray]], np.ndarray]:
        """Levenberg-Marquardt from every start: the distinct converged ``(R, p, values)``, and the
        unknowns' end values (S, n) ordered by their largest foot error (for :meth:`_empty_reason`)."""
        u, R, p, err = self._lm(values0, unknown, U, tol=1e-13 if exact else 0.0, stall=exact)
        ends = u[np.argsort(err, kind="stable")]
        ok = err <= (1e-9 if exact else residual_tol)
        if not ok.any():
            return [], ends
        u, R, p = u[ok], R[ok], p[ok]
        periodic = self._periodic[unknown]
        u = wrap(u, periodic)
        keys = np.concatenate([p, R.reshape(-1, 9), u], axis=1)
        reps = _cluster(keys, np.concatenate([np.zeros(12, dtype=bool), periodic]),
                        CLUSTER_TOL if exact else 1e-4)
        out = []
        for r in reps:
            v = values0.copy()
            v[unknown] = u[r]
            out.append((R[r], p[r], v))
        return out, ends

    def _verify(self, cands, base: np.ndarray, unknown: list[int],
                residual_tol: float) -> tuple[list[Solution], dict]:
        """Polish on the Pinocchio contacts, add joint-space twins, merge by pose, evaluate each pose.

        Returns:
            ``(solutions, rejected)``; ``rejected`` holds the best refused candidates for
            :meth:`_empty_reason`: ``"residual"`` (smallest Pinocchio residual above ``residual_tol``
            [m]) and ``"limits"`` ``(excess, joint, value, lower, upper)`` (the candidate closing the
            contacts nearest to its joint limits, the joint marked solved for or sensed).
        """
        unknown_v = self._unknown_v(unknown)
        sensed = tuple(n for i, n in enumerate(self.joints) if i not in unknown)
        idx_v = np.concatenate([leg.idx_v for leg in self.legs])
        sensed_v = np.array([idx_v[i] for i in range(len(self.joints)) if i not in unknown], dtype=int)
        lower = np.concatenate([leg.lower for leg in self.legs])
        upper = np.concatenate([leg.upper for leg in self.legs])
        found = []   # (R, p, values, residual)
        rejected: dict = {}
        for R, p, v in cands:
            q, res = self.contacts.solve(self._q(R, p, v, base), unknown_v)
            if res > residual_tol:
                rejected["residual"] = min(res, rejected.get("residual", np.inf))
                continue
            quat = q[3:7] / np.linalg.norm(q[3:7])
            q[3:7] = quat
            vals = self._values(q)
            vals[unknown] = wrap(vals[unknown], self._periodic[unknown])
            if not all(within_limits(vals[sl], leg) for leg, sl in zip(self.legs, self._slices)):
                excess = np.where(self._periodic, 0.0, np.maximum(lower - vals, vals - upper))
                i = int(np.argmax(excess))
                worst = (float(excess[i]), self.joints[i] + (" (solved for)" if i in unknown else " (sensed)"),
                         float(vals[i]), float(lower[i]), float(upper[i]))
                rejected["limits"] = min(worst, rejected.get("limits", worst))
                continue
            found.append((pin.Quaternion(quat[3], *quat[:3]).toRotationMatrix(), q[:3].copy(), vals, res))
        groups: list[list] = []
        for f in found:
            for g in groups:
                d = np.linalg.norm(f[1] - g[0][1]) + _rotation_angle(f[0], g[0][0])
                if d < max(DUPLICATE_TOL, 10 * residual_tol):
                    g.append(f)
                    break
            else:
                groups.append([f])
        ref = self._values(self.reference)
        sols = []
        for g in groups:
            R, p, _, res = g[0]
            sets = [f[2] for f in g] + self._twins(R, p, g[0][2], unknown)
            distinct = [sets[i] for i in _cluster(np.array(sets), self._periodic, BRANCH_TOL)]
            dist = [float(_angle_distance(s, ref, self._periodic)) for s in distinct]
            order = sorted(range(len(distinct)), key=lambda i: (round(dist[i], 9), tuple(np.round(distinct[i], 9))))
            best = distinct[order[0]]
            q = self._q(R, p, best, base)
            e, J = self.contacts.errors_and_jacobian(q)
            residual = float(np.linalg.norm(e.reshape(-1, 3), axis=1).max())
            smin = float(np.linalg.svd(J[:, unknown_v], compute_uv=False).min())
            support = self.support(q)
            twins = tuple({self.joints[i]: float(distinct[j][i]) for i in unknown} for j in order[1:])
            sols.append(Solution(pin.SE3(R, p), dict(zip(self.joints, best.tolist())), q, residual, smin, support,
                                 twins, sensitivity(J, unknown_v, sensed_v), sensed))
        sols.sort(key=lambda s: tuple(np.round(s.pose.translation, 9)) + tuple(np.round(s.q[7:], 9)))
        return sols, rejected

    def _twins(self, R: np.ndarray, p: np.ndarray, values: np.ndarray, unknown: list[int]) -> list[np.ndarray]:
        """Other joint sets with the same pose: legs with two or more unsensed joints re-solved from a
        grid of starts; the combinations over those legs."""
        per_leg = []
        for l, sl in enumerate(self._slices):
            cols = [i - sl.start for i in unknown if sl.start <= i < sl.stop]
            if len(cols) < 2:
                continue
            alts = self._leg_branches(l, self._leg_target(l, R, p), values[sl], cols)
            if len(alts) > 1:
                per_leg.append((sl, alts))
        if not per_leg:
            return []
        out = []
        for combo in itertools.product(*[alts for _, alts in per_leg]):
            v = values.copy()
            for (sl, _), a in zip(per_leg, combo):
                v[sl] = a
            out.append(v)
        return out

    # -- evaluation --------------------------------------------------------------------------------------
    def support(self, q) -> SupportReport:
        """Static stability of configuration ``q`` (nq,) on the footholds: centre of mass (Pinocchio
        ``centerOfMass``) projected along gravity (-Z) on the support polygon (hull of
        :attr:`support_points`: point footholds and flat feet's sole corners), with its margin [m], and
        the body origin's margin and height above :attr:`ground`; the verdict checks :attr:`stability`."""
        q = as_float_array(q, "q", (self.model.nq,))
        body_z = pin.Quaternion(q[3:7] / np.linalg.norm(q[3:7])).toRotationMatrix()[:, 2]
        return report(self.contacts.center_of_mass(q), self.support_points, body=q[:3], ground=self.ground,
                      criteria=self.stability, body_z=body_z)

    def residual(self, q) -> float:
        """Largest foot-to-foothold distance [m] at configuration ``q`` (Pinocchio contacts)."""
        return self.contacts.residual(as_float_array(q, "q", (self.model.nq,)))

    def configuration(self, pose, angles: Mapping) -> np.ndarray:
        """Configuration (nq,) from a body pose and ``{joint: value}`` (others from the reference posture).

        Raises:
            InputError: malformed pose, unknown joint.
        """
        R, p = as_pose(pose)
        q = self._q(R, p, self._values(self.reference))
        for name, value in angles.items():
            jid = self._joint_id(name, "angles")
            self._set_joint(q, jid, self._joint_value(jid, value, f"angle of {name!r}"))
        return q

    def __repr__(self) -> str:
        feet = {k: (np.round(v.homogeneous, 6).tolist() if isinstance(v, pin.SE3) else v.tolist())
                for k, v in self.feet.items()}
        return (f"Stance({self.description.name!r}, feet={feet}, contact={self.contact!r}, "
                f"stability={self.stability!r})")
