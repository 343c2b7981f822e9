"""Workspace, singularity and assembly-mode maps of STriDER standing on three footholds.

For every body pose of a set (a grid of position and roll-pitch-yaw, or any list of poses), with the
feet held on given footholds: can every leg reach (inverse displacement, eqs 1-8), how far is each leg
from its own singularity, how far is the tripod from a forward singularity of a sensing pattern
(smallest singular value of the constraint Jacobian over that pattern's unknowns), how many real
forward-displacement solutions the sensed angles of that pose have (its assembly modes), how many of
them are stable, and is the pose itself stable. Each quantity comes from the library's batched path;
big maps run on Dask through :mod:`stridyn.sweep`. :func:`singular_curves` and
:func:`crossings` read the singular loci of a 2-D slice and what happens to the assembly modes there.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

from stridyn._validation import as_float_array, as_positive, check_option
from stridyn.errors import InputError, SingularityError
from stridyn.strider.inverse import inverse_displacement_all
from stridyn.strider.model.paper_data import TABLE3
from stridyn.strider.model.pose import BodyPose, check_rotation, rotation_angle
from stridyn.strider.forward.sensing import sensed_from_angles
from stridyn.strider.workspace.singularity import check_unsensed, leg_margins, self_motion, tripod_jacobian
from stridyn.strider.model.stability import reports

#: Grid axes of a pose: body centre x, y, z [m] in the ground frame, and roll, pitch, yaw [rad] about
#: the fixed ground axes X, Y, Z (``R = Rz(yaw) Ry(pitch) Rx(roll)``, the convention of Table 3).
AXES = ("x", "y", "z", "roll", "pitch", "yaw")
#: Values of the axes a grid leaves out: Table 3's pose.
DEFAULTS = {"x": TABLE3["translation"][0], "y": TABLE3["translation"][1], "z": TABLE3["translation"][2],
            "roll": float(np.radians(TABLE3["rotation_deg"][0])), "pitch": float(np.radians(TABLE3["rotation_deg"][1])),
            "yaw": float(np.radians(TABLE3["rotation_deg"][2]))}
#: The paper's Table 6 sensing: Θ21, Θ32, Θ43 unsensed (2-2-2).
PAPER_UNSENSED = ((1, 2), (2, 3), (3, 4))
#: Poses per forward-displacement call inside a chunk. The batched 2-2-2 solver's time per pose grows
#: with the batch (0.77 ms at 100 poses, 1.4 ms at 2000, 1.8 ms at 4000: its per-pose bookkeeping scans
#: the whole batch), so calls are kept small.
FORWARD_BATCH = 200
#: Two poses are the same assembly mode when :meth:`BodyPose.distance` is below this ([m] + [rad]).
SAME_POSE_TOL = 1e-6
#: A pose the forward solver lost with σ_min below this is checked for a continuum of solutions.
CONTINUUM_SIGMA = 1e-6
#: ``n_real`` (and ``n_stable``) of a pose whose sensed angles have infinitely many solutions.
INFINITE = -2
_ROT_COLS = tuple(f"r{i}{j}" for i in range(3) for j in range(3))


def rpy_matrices(roll, pitch, yaw) -> np.ndarray:
    """``Rz(yaw) Ry(pitch) Rx(roll)`` for arrays of angles [rad] (broadcast), -> (..., 3, 3)."""
    r, p, y = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (roll, pitch, yaw)))
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    R = np.empty(r.shape + (3, 3))
    R[..., 0, 0], R[..., 0, 1], R[..., 0, 2] = cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr
    R[..., 1, 0], R[..., 1, 1], R[..., 1, 2] = sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr
    R[..., 2, 0], R[..., 2, 1], R[..., 2, 2] = -sp, cp * sr, cp * cr
    return R


def grid(**axes):
    """A lazy grid of body poses: the Cartesian product of the given axes (last axis fastest).

    Args:
        **axes: any of :data:`AXES` = 1-D values (x, y, z [m] of the body centre in the ground frame;
            roll, pitch, yaw [rad] about the ground X, Y, Z) or a scalar. Axes left out take Table 3's
            pose (:data:`DEFAULTS`: x = y = 0, z = 1.6 m, roll 10°, pitch 5°, yaw 0).

    Returns:
        A :class:`stridyn.sweep.Grid` with the six axes in :data:`AXES` order.

    Raises:
        InputError: an unknown axis name, or an axis that is empty, not 1-D or not finite.
    """
    from stridyn import sweep

    unknown = sorted(set(axes) - set(AXES))
    if unknown:
        raise InputError(f"unknown pose grid axes {unknown}; the axes are {', '.join(AXES)}", unknown)
    values = {}
    for name in AXES:
        v = axes.get(name, DEFAULTS[name])
        arr = as_float_array(np.atleast_1d(v) if np.ndim(v) == 0 else v, f"grid axis {name!r}", (None,))
        if arr.size == 0:
            raise InputError(f"grid axis {name!r} is empty", v)
        values[name] = arr
    return sweep.grid(**values)


def _is_points(poses) -> bool:
    return hasattr(poses, "columns") and hasattr(poses, "names")


def pose_arrays(poses) -> tuple[np.ndarray, np.ndarray]:
    """(R (N, 3, 3), p (N, 3) [m]) of a pose set: BodyPoses, (N, 4, 4) transforms or a :func:`grid`.

    Raises:
        InputError: a transform whose last row is not (0, 0, 0, 1) or whose rotation is
            not one, a grid without the :data:`AXES`.
    """
    if isinstance(poses, BodyPose):
        poses = [poses]
    if _is_points(poses):
        names = set(poses.names)
        if names == set(AXES):
            c = poses.columns()
            return rpy_matrices(c["roll"], c["pitch"], c["yaw"]), np.stack([c["x"], c["y"], c["z"]], axis=-1)
        if names == set(_ROT_COLS) | {"x", "y", "z"}:
            c = poses.columns()
            return (np.stack([c[k] for k in _ROT_COLS], axis=-1).reshape(-1, 3, 3),
                    np.stack([c["x"], c["y"], c["z"]], axis=-1))
        raise InputError(f"a pose grid needs the axes {', '.join(AXES)} (use workspace.grid), got {sorted(names)}",
                         sorted(names))
    if isinstance(poses, Sequence) and not isinstance(poses, (str, bytes)) and len(poses) > 0 \
            and all(isinstance(x, BodyPose) for x in poses):
        return np.stack([x.rotation for x in poses]), np.stack([x.translation for x in poses])
    if isinstance(poses, Sequence) and len(poses) == 0:
        return np.zeros((0, 3, 3)), np.zeros((0, 3))             # an empty batch: an empty map
    H = as_float_array(poses, "poses", (4, 4), batch=True).reshape(-1, 4, 4)
    bottom = np.abs(H[:, 3] - [0.0, 0.0, 0.0, 1.0]).max(axis=-1)
    if np.any(bottom > 1e-12):
        k = int(np.argmax(bottom))
        raise InputError(f"poses[{k}] is not a homogeneous transform: last row {H[k, 3].tolist()} (need [0, 0, 0, 1])",
                         H[k])
    return check_rotation(H[:, :3, :3], "poses rotation").copy(), H[:, :3, 3].copy()


@functools.lru_cache(maxsize=4)
def _robot_from(overrides: tuple) -> object:
    from stridyn.strider.model.robot import Strider

    return Strider(**dict(overrides))


@dataclass(frozen=True, eq=False)
class MapChunk:
    """The per-chunk computation of :func:`pose_map` (a picklable callable for :func:`stridyn.sweep.run`
    with ``batch=True``).

    Called with pose columns (``x, y, z, roll, pitch, yaw`` or ``r00 .. r22, x, y, z``), it returns
    the map's fields as arrays with no NaN (unreachable poses get 0 / -1 / False; :func:`pose_map`
    masks them), so that the sweep does not count an unreachable pose as a failed point.

    Attributes:
        overrides: the robot's xacro overrides (each worker builds its robot once from them).
        feet: (3, 3) footholds in the ground frame [m].
        unsensed: unsensed ``(leg, joint)`` pairs of the sensing pattern.
        elbow: ``"down"`` or ``"up"``.
    """

    overrides: tuple
    feet: np.ndarray = field(repr=False)
    unsensed: tuple
    elbow: str

    def __call__(self, columns: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        R, p = pose_arrays(_Columns(columns))
        return map_arrays(_robot_from(self.overrides), self.feet, R, p, unsensed=self.unsensed, elbow=self.elbow)


class _Columns:
    """Adapter: a dict of columns seen as a points object by :func:`pose_arrays`."""

    def __init__(self, columns):
        self._c = columns
        self.names = tuple(columns)

    def columns(self):
        return self._c


def map_arrays(robot, feet, R: np.ndarray, p: np.ndarray, *, unsensed=PAPER_UNSENSED, elbow: str = "down") -> dict:
    """The map's fields for poses (R (n, 3, 3), p (n, 3) [m]), without NaN (see :class:`MapChunk`)."""
    unsensed = check_unsensed(unsensed)
    feet = as_float_array(feet, "feet", (3, 3))
    n = len(R)
    inv = inverse_displacement_all(robot, (R, p), feet, elbow=elbow)
    reach = inv.reachable
    angles = np.where(np.isnan(inv.angles), 0.0, inv.angles)
    out = {"reachable": reach, "reached": inv.reached, "gap": inv.gap, "angles": angles,
           "leg_margins": np.where(reach[:, None], leg_margins(robot, inv), 0.0),
           "min_singular_value": np.zeros(n), "det_sign": np.zeros(n, dtype=np.int8),
           "n_real": np.full(n, -1, dtype=np.int64), "n_stable": np.full(n, -1, dtype=np.int64),
           "stable": np.zeros(n, dtype=bool), "com_margin": np.zeros(n), "body_margin": np.zeros(n),
           "body_height": np.zeros(n), "truth_found": np.zeros(n, dtype=bool),
           "infinite": np.zeros(n, dtype=bool)}
    idx = np.flatnonzero(reach)
    if idx.size == 0:
        return out
    th = angles[idx]
    J = tripod_jacobian(robot, th, unsensed)
    out["min_singular_value"][idx] = np.linalg.svd(J, compute_uv=False)[:, -1]
    if J.shape[-1] == J.shape[-2]:
        out["det_sign"][idx] = np.sign(np.linalg.det(J)).astype(np.int8)
    # the pose itself: stability of the true posture (Pinocchio centre of mass)
    model, data = robot.model, robot.model.createData()
    com = np.empty((idx.size, 3))
    q = np.zeros(model.nq)
    for k, i in enumerate(idx):
        q[:3] = p[i]
        q[3:7] = pin.Quaternion(R[i]).coeffs()
        q[robot.idx_q] = th[k]
        com[k] = pin.centerOfMass(model, data, q)
    for k, rep in zip(idx, reports(p[idx], com, feet)):
        out["stable"][k], out["com_margin"][k] = rep.stable, rep.com_margin
        out["body_margin"][k], out["body_height"][k] = rep.body_margin, rep.body_height
    # its assembly modes: all forward solutions of the sensed angles
    from stridyn.strider.forward.analytic import forward_displacement_batch

    keep = [(leg, j) for leg in (1, 2, 3) for j in (2, 3, 4) if (leg, j) not in unsensed]

    def solve(part):
        sensed = {k: angles[part, k[0] - 1, k[1] - 2] for k in keep}
        try:
            results = forward_displacement_batch(robot, sensed, feet)
        except SingularityError:
            # the solver found infinitely many solutions for some pose (a foot on an unsensed axis, a
            # circle on a locus surface): isolate it by halving, so only that pose is marked
            if part.size == 1:
                out["infinite"][part[0]] = True
                out["n_real"][part[0]] = out["n_stable"][part[0]] = INFINITE
                return
            solve(part[:part.size // 2])
            solve(part[part.size // 2:])
            return
        # read from the batch's arrays (no Solution objects): counts, stable ones, the true pose among them
        stance = results.stance
        out["n_real"][part] = results.n_real                 # with multiplicity: a double root counts twice
        out["n_stable"][part] = np.bincount(stance, weights=results.stable * results.multiplicity,
                                            minlength=part.size).astype(int)
        dist = (np.linalg.norm(results.translations - p[part][stance], axis=-1)
                + rotation_angle(R[part][stance], results.rotations))
        out["truth_found"][part] = np.bincount(stance[dist < SAME_POSE_TOL], minlength=part.size) > 0

    for s in range(0, idx.size, FORWARD_BATCH):
        solve(idx[s:s + FORWARD_BATCH])
    # a singular pose the solver lost: on a continuum of solutions the count is infinite, not n_real
    # (the solver may return none there: a circle lying on a locus surface is not always caught)
    lost = idx[~out["truth_found"][idx] & ~out["infinite"][idx] & (out["min_singular_value"][idx] < CONTINUUM_SIGMA)]
    for i in lost:
        if self_motion(robot, feet, BodyPose._trusted(R[i], p[i]), angles[i], unsensed).continuum:
            out["infinite"][i] = True
            out["n_real"][i] = out["n_stable"][i] = INFINITE
    return out


@dataclass(frozen=True)
class PoseMap:
    """Per-pose workspace, singularity and assembly-mode data (arrays of length N, input order).

    Attributes:
        rotations: (N, 3, 3) body orientations in the ground frame.
        translations: (N, 3) body centres in the ground frame [m].
        feet: (3, 3) footholds in the ground frame [m].
        unsensed: the sensing pattern's unsensed ``(leg, joint)`` pairs.
        elbow: the inverse displacement branch.
        reachable: (N,) bool: every leg reaches its foothold with that elbow (eqs 1-8).
        reached: (N, 3) bool per leg; gap: (N, 3) distance [m] a foothold lies outside its leg's reach.
        angles: (N, 3, 3) joint angles [rad] (rows legs, columns Θ2, Θ3, Θ4); NaN if unreachable.
        leg_margins: (N, 3) per leg, distance [m] of the foot from the nearest leg singularity
            (:func:`stridyn.strider.workspace.singularity.leg_margins`: knee stretched / folded, measured on the
            J3-foot distance, or foot on the rotator axis, measured from that axis); NaN if unreachable.
        leg_margin: (N,) the smallest of the three [m].
        min_singular_value: (N,) smallest singular value of the tripod constraint Jacobian over the
            pattern's unknowns (body twist + unsensed joints; mixed units [-] and [m]): 0 at a forward
            singularity; NaN if unreachable.
        det_sign: (N,) sign of that Jacobian's determinant when it is square (3 unsensed joints), else 0.
        n_real: (N,) number of real forward-displacement solutions of the sensed angles (assembly
            modes, the pose itself included); -1 if unreachable, -2 if infinitely many.
        n_stable: (N,) how many of them are stable; -1 if unreachable, -2 if infinitely many.
        stable: (N,) the pose itself is stable (:mod:`stridyn.strider.model.stability`); False if unreachable.
        com_margin: (N,) signed distance [m] of the centre of mass's ground projection inside the
            support triangle; NaN if unreachable.
        body_margin: (N,) the same for the body centre [m]; body_height: (N,) height [m] of the body
            centre above the support plane; NaN if unreachable.
        truth_found: (N,) the pose itself is among the forward solutions (False only where the solver
            loses it, e.g. on a singularity).
        infinite: (N,) the sensed angles have infinitely many solutions (the paper's case of a locus
            lying on another, e.g. a foot on the axis of its unsensed joint or a foot's circle on its
            sphere): the forward solver raised :class:`~stridyn.errors.SingularityError` for that pose,
            or lost the pose at σ_min < :data:`CONTINUUM_SIGMA` and
            :func:`~stridyn.strider.workspace.singularity.self_motion` finds a continuum through it;
            ``n_real = n_stable =`` :data:`INFINITE` (-2) there.
        shape: the grid's shape (one entry per :data:`AXES` axis) when the poses were a grid, else None.
        axes: the grid's axes ``name -> values`` when the poses were a grid, else None.
    """

    rotations: np.ndarray
    translations: np.ndarray
    feet: np.ndarray
    unsensed: tuple
    elbow: str
    reachable: np.ndarray
    reached: np.ndarray
    gap: np.ndarray
    angles: np.ndarray
    leg_margins: np.ndarray
    min_singular_value: np.ndarray
    det_sign: np.ndarray
    n_real: np.ndarray
    n_stable: np.ndarray
    stable: np.ndarray
    com_margin: np.ndarray
    body_margin: np.ndarray
    body_height: np.ndarray
    truth_found: np.ndarray
    infinite: np.ndarray
    shape: tuple | None = None
    axes: dict | None = None

    def __len__(self) -> int:
        return len(self.reachable)

    @property
    def leg_margin(self) -> np.ndarray:
        """(N,) distance [m] to the nearest leg singularity, smallest over the legs (NaN if unreachable)."""
        return self.leg_margins.min(axis=1)

    @property
    def signed_min_singular_value(self) -> np.ndarray:
        """(N,) ``det_sign * min_singular_value``: changes sign across a forward-singular surface (square
        Jacobians only; NaN elsewhere)."""
        return np.where(self.det_sign != 0, self.det_sign * self.min_singular_value, np.nan)

    def field(self, name: str) -> np.ndarray:
        """A per-pose field reshaped to the grid (axes of length 1 dropped): e.g. (ny, nx) for a slice.

        Raises:
            InputError: the map was not made from a grid, or ``name`` is not a field.
        """
        if self.shape is None:
            raise InputError("field() needs a map made from a workspace.grid", name)
        value = getattr(self, name, None)
        if not isinstance(value, np.ndarray) or len(value) != len(self):
            raise InputError(f"{name!r} is not a per-pose field of the map", name)
        squeezed = tuple(s for s in self.shape if s > 1)
        return value.reshape(squeezed + value.shape[1:])

    def slice_axes(self) -> list[tuple[str, np.ndarray]]:
        """The grid axes with more than one value, in :data:`AXES` order: ``[(name, values), ...]``."""
        if self.axes is None:
            raise InputError("slice_axes() needs a map made from a workspace.grid", None)
        return [(k, v) for k, v in self.axes.items() if len(v) > 1]

    def save(self, path: str | Path) -> Path:
        """Write every array to a NumPy ``.npz`` archive at ``path``."""
        path = Path(path)
        arrays = {k: getattr(self, k) for k in ("rotations", "translations", "feet", "reachable", "reached", "gap",
                                                "angles", "leg_margins", "min_singular_value", "det_sign", "n_real",
                                                "n_stable", "stable", "com_margin", "body_margin", "body_height",
                                                "truth_found", "infinite")}
        arrays["unsensed"] = np.array(self.unsensed, dtype=int).reshape(-1, 2)
        for k, v in (self.axes or {}).items():
            arrays[f"axis_{k}"] = v
        np.savez_compressed(path, **arrays)
        return path

    def summary(self) -> dict:
        """Counts over the map: poses, reachable, stable, histogram of n_real, singular fraction."""
        r = self.reachable
        counts = {int(k): int(v) for k, v in zip(*np.unique(self.n_real[r & ~self.infinite], return_counts=True))}
        return {"poses": len(self), "reachable": int(r.sum()), "stable": int(self.stable.sum()),
                "infinite": int(self.infinite.sum()),
                "n_real": counts, "truth_found": int(self.truth_found[r].sum()),
                "min_singular_value_min": float(np.nanmin(self.min_singular_value)) if r.any() else float("nan")}

    def __repr__(self) -> str:
        s = self.summary()
        return (f"PoseMap(poses={s['poses']}, reachable={s['reachable']}, stable={s['stable']}, "
                f"n_real={s['n_real']}, unsensed={self.unsensed}, elbow={self.elbow!r})")


def pose_map(robot, feet, poses, *, unsensed=PAPER_UNSENSED, elbow: str = "down", scheduler=None,
             chunk_size: int | None = None, progress: bool = False) -> PoseMap:
    """Workspace, singularity and assembly-mode map of STriDER over a set of body poses.

    Args:
        robot: the :class:`~stridyn.strider.model.robot.Strider`.
        feet: (3, 3) footholds P_1..P_3 in the ground frame [m].
        poses: a sequence of :class:`BodyPose`, (N, 4, 4) homogeneous transforms (body -> ground, [m]),
            or a :func:`grid`.
        unsensed: the sensing pattern's unsensed ``(leg, joint)`` pairs (default the paper's 2-2-2:
            Θ21, Θ32, Θ43); the other joints are sensed.
        elbow: ``"down"`` (default, Table 5) or ``"up"``.
        scheduler: ``None`` (default): computed here, in this process, without Dask; otherwise run
            through :func:`stridyn.sweep.run`: ``"local"`` on an embedded loopback
            :class:`distributed.LocalCluster` (one worker per core), ``"serial"`` in this process, a
            ``"tcp://host:port"`` address, a :class:`distributed.Client` or a Dask cluster object.
            Every way gives the same map.
        chunk_size: poses per sweep task (default: the sweep's).
        progress: show the sweep's progress bar (ignored for ``scheduler=None``).

    Returns:
        The :class:`PoseMap`. Unreachable poses have ``reachable=False``, NaN angles and margins,
        ``n_real = n_stable = -1``; they never raise.

    Raises:
        InputError: bad feet, poses or unsensed joints; UnknownOptionError: bad ``elbow``;
        SensingError: ``unsensed`` leaves fewer than 6 sensed joints or a leg with none;
        DegenerateGeometryError: collinear footholds; SchedulerError: the scheduler cannot be used;
        ParameterError: ``robot`` is not a Strider.
    """
    from stridyn.strider.model.robot import as_strider
    from stridyn.strider.forward.sensing import classify

    as_strider(robot)                    # a Dask chunk rebuilds the robot from its overrides: check it here
    check_option(elbow, "elbow", ("down", "up"))
    check_option(progress, "progress", (False, True))
    unsensed = check_unsensed(unsensed)
    classify(sensed_from_angles(np.zeros((3, 3)), unsensed))           # a valid pattern, or SensingError
    feet = as_float_array(feet, "feet", (3, 3))
    from stridyn.strider.model.pose import triangle_frame

    triangle_frame(feet)                                                # rejects collinear footholds
    R, p = pose_arrays(poses)
    shape = axes = None
    if _is_points(poses) and set(poses.names) == set(AXES) and hasattr(poses, "shape") and len(poses) == np.prod(
            poses.shape):
        shape, axes = tuple(poses.shape), poses.axes
    if scheduler is None or len(R) == 0:                      # (a sweep needs points: an empty map needs none)
        raw = map_arrays(robot, feet, R, p, unsensed=unsensed, elbow=elbow)
    else:
        from stridyn import sweep

        overrides = tuple(sorted(dict(getattr(robot, "overrides", {})).items()))
        fn = MapChunk(overrides, feet, unsensed, elbow)
        points = poses if shape is not None else sweep.Points(
            {**{k: R.reshape(-1, 9)[:, c] for c, k in enumerate(_ROT_COLS)}, "x": p[:, 0], "y": p[:, 1], "z": p[:, 2]})
        result = sweep.run(fn, points, scheduler=None if scheduler == "local" else scheduler, batch=True,
                           chunk_size=chunk_size, progress=progress, desc="strider workspace")
        if result.failures:
            f = result.failures[0]
            raise InputError(f"{len(result.failures)} poses of the map failed; first: pose {f.index} {f.point}: "
                             f"{f.error}", f.error)
        raw = result.values
    return _assemble(raw, R, p, feet, unsensed, elbow, shape, axes)


def _assemble(raw: Mapping, R, p, feet, unsensed, elbow, shape, axes) -> PoseMap:
    reach = np.asarray(raw["reachable"], dtype=bool)
    nan = ~reach

    def masked(key):
        a = np.array(raw[key], dtype=float)
        a[nan] = np.nan
        return a

    return PoseMap(R, p, feet, unsensed, elbow, reach, np.asarray(raw["reached"], dtype=bool),
                   np.asarray(raw["gap"], dtype=float), masked("angles"), masked("leg_margins"),
                   masked("min_singular_value"), np.asarray(raw["det_sign"], dtype=np.int8),
                   np.asarray(raw["n_real"], dtype=np.int64), np.asarray(raw["n_stable"], dtype=np.int64),
                   np.asarray(raw["stable"], dtype=bool), masked("com_margin"), masked("body_margin"), masked("body_height"),
                   np.asarray(raw["truth_found"], dtype=bool), np.asarray(raw["infinite"], dtype=bool), shape, axes)


# --- singular loci on a 2-D slice ------------------------------------------------------------------

@dataclass(frozen=True)
class Curve:
    """A curve of a 2-D slice, in the slice's coordinates.

    Attributes:
        kind: ``"singular"`` (the pose's own forward singularity: signed σ_min = 0) or ``"modes"`` (a
            boundary where the number of real assembly modes changes).
        axes: the slice's two axis names (first = rows of :meth:`PoseMap.field`, second = columns).
        points: (K, 2) points on the curve, in the axes' units ([m] or [rad]).
    """

    kind: str
    axes: tuple[str, str]
    points: np.ndarray


def _slice_2d(pmap: PoseMap) -> tuple[tuple[str, str], np.ndarray, np.ndarray]:
    axes = pmap.slice_axes()
    if len(axes) != 2:
        raise InputError(f"a 2-D slice needs exactly two grid axes with more than one value, got "
                         f"{[k for k, _ in axes]}", [k for k, _ in axes])
    (a, va), (b, vb) = axes
    return (a, b), va, vb


def _contours(u: np.ndarray, v: np.ndarray, z: np.ndarray, level: float) -> list[np.ndarray]:
    import contourpy

    gen = contourpy.contour_generator(v, u, np.ma.masked_invalid(z), name="serial", corner_mask=False)
    return [np.asarray(line)[:, ::-1] for line in gen.lines(level) if len(line) >= 2]


def singular_curves(pmap: PoseMap) -> list[Curve]:
    """Curves of a 2-D slice where the pose's forward singularity is reached (σ_min = 0).

    They are the zero contours of ``det_sign * min_singular_value`` (continuous, changing sign across
    the singular surface), which needs a square Jacobian: a pattern with exactly three unsensed joints
    (2-2-2, 3-2-1). Unreachable poses are left out.

    Returns:
        The :class:`Curve` s (kind ``"singular"``).

    Raises:
        InputError: not a 2-D grid slice, or a pattern with a non-square Jacobian.
    """
    names, u, v = _slice_2d(pmap)
    if len(pmap.unsensed) != 3:
        raise InputError(f"singular curves need 3 unsensed joints (a square Jacobian whose determinant changes "
                         f"sign); this map has unsensed={pmap.unsensed}", pmap.unsensed)
    z = pmap.field("signed_min_singular_value")
    return [Curve("singular", names, pts) for pts in _contours(u, v, z, 0.0)]


def mode_curves(pmap: PoseMap) -> list[Curve]:
    """Curves of a 2-D slice across which the number of real assembly modes ``n_real`` changes.

    Contours of ``n_real`` (unreachable poses left out) at every half-way level between two counts
    present in the slice.

    Returns:
        The :class:`Curve` s (kind ``"modes"``).
    """
    names, u, v = _slice_2d(pmap)
    z = pmap.field("n_real").astype(float)
    z[~pmap.field("reachable") | pmap.field("infinite")] = np.nan
    counts = np.unique(z[np.isfinite(z)])
    out = []
    for lo, hi in zip(counts[:-1], counts[1:]):
        out += [Curve("modes", names, pts) for pts in _contours(u, v, z, 0.5 * (lo + hi))]
    return out


@dataclass(frozen=True)
class Crossing:
    """The assembly modes on both sides of a curve at one of its points.

    Attributes:
        kind: the curve's kind.
        point: (2,) the point on the curve (slice coordinates).
        normal: (2,) unit normal of the curve there (slice coordinates, scaled by the axes' steps).
        n_minus, n_plus: ``n_real`` at ``point -/+ offset * normal`` (-1 if unreachable).
        sigma_minus, sigma_plus: ``signed_min_singular_value`` there.
    """

    kind: str
    point: np.ndarray
    normal: np.ndarray
    n_minus: int
    n_plus: int
    sigma_minus: float
    sigma_plus: float

    @property
    def change(self) -> int:
        """``n_plus - n_minus`` (solutions appear or vanish in pairs: even)."""
        return self.n_plus - self.n_minus


def crossings(robot, pmap: PoseMap, curves: Sequence[Curve], *, offset: float = 0.5,
              per_curve: int = 5, scheduler=None) -> list[Crossing]:
    """Step across curves of a slice and count the assembly modes on both sides.

    At ``per_curve`` points spread along each curve, the poses ``point -/+ offset * step * normal``
    (``step`` the grid spacing of each axis, so ``offset`` is in grid steps) are mapped with the same
    feet, pattern and elbow as ``pmap``.

    Across a ``"modes"`` curve two real solutions merge and leave (the change is +-2, an even number).
    Across a ``"singular"`` curve of the pose itself, the pose and the assembly mode it merges with
    exchange sides of the fold and both stay real: the count does not change there.

    Args:
        robot: the robot of the map.
        pmap: a 2-D slice from :func:`pose_map`.
        curves: curves of that slice (:func:`singular_curves`, :func:`mode_curves`).
        offset: how far to step on each side, in grid steps (> 0; default half a step: the nodes next to a
            mode boundary, whose contour runs half-way between them).
        per_curve: points per curve (>= 1).
        scheduler: as :func:`pose_map`.

    Returns:
        One :class:`Crossing` per point.
    """
    names, u, v = _slice_2d(pmap)
    offset = as_positive(offset, "offset")
    if isinstance(per_curve, bool) or not isinstance(per_curve, (int, np.integer)) or per_curve < 1:
        raise InputError(f"per_curve must be an integer >= 1, got {per_curve!r}", per_curve)
    scale = np.array([abs(u[1] - u[0]), abs(v[1] - v[0])])
    samples = []
    for c in curves:
        pts = c.points
        for k in np.unique(np.linspace(0, len(pts) - 1, per_curve + 2).round().astype(int)[1:-1]):
            k0, k1 = max(k - 1, 0), min(k + 1, len(pts) - 1)
            t = (pts[k1] - pts[k0]) / scale
            if not np.any(t):
                continue
            nrm = np.array([-t[1], t[0]]) / np.linalg.norm(t)
            samples.append((c.kind, pts[k], nrm))
    if not samples:
        return []
    fixed = {k: float(vals[0]) for k, vals in pmap.axes.items() if k not in names}
    side = []
    for _, pt, nrm in samples:
        for s in (-1.0, 1.0):
            side.append(pt + s * offset * scale * nrm)
    side = np.array(side)
    cols = {**{k: np.full(len(side), x) for k, x in fixed.items()}, names[0]: side[:, 0], names[1]: side[:, 1]}
    R = rpy_matrices(cols["roll"], cols["pitch"], cols["yaw"])
    H = np.zeros((len(side), 4, 4))
    H[:, :3, :3], H[:, :3, 3], H[:, 3, 3] = R, np.stack([cols["x"], cols["y"], cols["z"]], axis=-1), 1.0
    m = pose_map(robot, pmap.feet, H, unsensed=pmap.unsensed, elbow=pmap.elbow, scheduler=scheduler)
    sig = m.signed_min_singular_value
    return [Crossing(kind, pt, nrm * scale / np.linalg.norm(nrm * scale), int(m.n_real[2 * i]), int(m.n_real[2 * i + 1]),
                     float(sig[2 * i]), float(sig[2 * i + 1]))
            for i, (kind, pt, nrm) in enumerate(samples)]
