"""Forward displacement results: one :class:`Solution` per body pose, all of them in a :class:`ForwardResult`.

Every solver (closed form, analytic, numeric, the tracker) returns these types, and every entry point
picks and orders its solutions with :func:`representatives`, so that the per-pose, batch and tracked
paths give the same solutions in the same order. A solution carries the Pinocchio constraint Jacobian
at its configuration, from which :meth:`Solution.covariance` gives the first-order pose covariance for
a given encoder noise.
"""

from __future__ import annotations

import operator
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from stridyn.strider.forward.select_jit import select_candidates
from stridyn.strider.model.pose import BodyPose
from stridyn.strider.forward.sensing import SensingPattern
from stridyn.strider.forward.sensitivity import pose_covariance

#: A polished candidate is a solution when every foot is within this of its foothold [m] (the spec's
#: 1e-10 m; Pinocchio's Gauss-Newton brings exact solutions to ~1e-15 m).
RESIDUAL_TOL = 1e-10
#: A solution whose min_singular_value is below this is flagged ``near_singular`` (Jacobian units,
#: [m] and [m/rad]; generic stances have 0.05-0.5).
SINGULAR_TOL = 1e-3
#: Two solutions are the same pose when :meth:`BodyPose.distance` is below this ([m] + [rad]).
DUPLICATE_TOL = 1e-7



@dataclass(frozen=True, eq=False)
class Solution:
    """One forward displacement solution.

    Attributes:
        angles: (3, 3) all joint angles [rad] in (-pi, pi], rows legs 1-3, columns Θ2, Θ3, Θ4.
        pose: body frame in the ground frame.
        residual: largest foot-to-foothold distance from the Pinocchio tripod constraints [m].
        min_singular_value: smallest singular value of the constraint Jacobian restricted to the
            unknowns (free flyer + unsensed joints); near 0 = near a singular configuration.
        stable: all stability criteria hold (:mod:`stridyn.strider.model.stability`).
        reasons: the failed stability criteria, one sentence each.
        q: the Pinocchio configuration (nq,).
        margins: stability margins [m]: ``body_height``, ``body_margin``, ``com_margin``.
        twins: other (3, 3) joint-angle sets [rad] that give the same pose (e.g. elbow up and down of a
            leg whose parallel J3, J4 are both unsensed); ``angles`` is the least folded of them
            (smallest sum of |angle|).
        jacobian: (9, 15) Pinocchio tripod constraint Jacobian at ``q``, rows feet x/y/z of legs 1-3
            (ground frame), columns the body twist (linear [m], angular [rad], body frame, Pinocchio's
            free-flyer velocity) then Θ2..Θ4 of legs 1-3 [rad]; ``None`` if not computed.
        sensed_mask: (3, 3) bool, the sensed joints (rows legs, columns Θ2, Θ3, Θ4).
        misfit: least-squares mode (redundant sensing): how inconsistent the readings are, the largest
            foot-to-foothold distance [m] left by the best fit of the pose and the unsensed angles with
            the sensed angles locked as measured (Gauss-Newton on the Pinocchio tripod from this
            candidate); 0 for exact data and outside least-squares mode.
        correction: (3, 3) ``angles`` minus the measured angles [rad] (0 where unsensed; non-zero
            only for a least-squares pose of noisy redundant sensing), or ``None``.
        multiplicity: how many solutions this one counts for: 2 where two solutions merge (a double
            root at a mode boundary, kept once; ``near_singular`` there), else 1. Solution counts
            (:attr:`ForwardBatch.n_real`, workspace maps) add it up, so that they stay even.
    """

    angles: np.ndarray
    pose: BodyPose
    residual: float
    min_singular_value: float
    stable: bool
    reasons: list[str]
    q: np.ndarray
    margins: dict = field(default_factory=dict)
    twins: list = field(default_factory=list)
    jacobian: np.ndarray | None = None
    sensed_mask: np.ndarray | None = None
    misfit: float = 0.0
    correction: np.ndarray | None = None
    multiplicity: int = 1

    @property
    def near_singular(self) -> bool:
        """True when ``min_singular_value < SINGULAR_TOL``: the sensed joints barely determine this pose
        (a nearby solution may merge with it; sensor noise moves it a lot)."""
        return self.min_singular_value < SINGULAR_TOL

    def covariance(self, sigma: float) -> np.ndarray:
        """First-order covariance (6, 6) of the body pose for independent encoder noise of standard
        deviation ``sigma`` [rad] on every sensed joint.

        Rows and columns are the body twist (linear [m], angular [rad], in the body frame: the
        Pinocchio free-flyer tangent, so ``pin.difference(model, q_true, q)[:6]`` is the error it
        describes); units [m^2], [m rad], [rad^2]. Infinite when the sensed joints do not determine
        the pose locally. See :func:`stridyn.strider.forward.sensitivity.pose_covariance`.

        Raises:
            InputError: ``sigma`` not >= 0, or the solution has no Jacobian.
        """
        if self.jacobian is None or self.sensed_mask is None:
            from stridyn.errors import InputError
            raise InputError("this solution carries no constraint Jacobian (built without one)", None)
        return pose_covariance(self.jacobian, self.sensed_mask, sigma)


@dataclass(frozen=True)
class ForwardResult:
    """All forward displacement solutions of one sensing pattern.

    Attributes:
        case: the pattern's case, e.g. ``"2-2-2"``.
        subcase: ``"sphere"``, ``"torus"``, ``"plane"`` for 3-3-1 / 3-2-1, else ``None``.
        solutions: the verified real solutions, deterministically ordered.
        n_total: number of complex solutions (real included) where the method counts them, else ``None``.
        method: the method that produced them.
        pattern: the :class:`SensingPattern`.
        reason: why there are no solutions (``None`` when there are): footholds out of reach, the
            sensed angles inconsistent by some metres, or the residual of the best rejected candidate.
    """

    case: str
    subcase: str | None
    solutions: list[Solution]
    n_total: int | None
    method: str
    pattern: SensingPattern
    reason: str | None = None


class ForwardBatch(Sequence):
    """The results of :func:`~stridyn.strider.forward.analytic.batch.forward_displacement_batch` for N poses.

    A sequence of N :class:`ForwardResult` (``batch[i]``, slices, iteration, ``len``) that also holds
    every solution of every pose as arrays, stance by stance, each pose's in solution order: a state
    estimator or a workspace map reads the arrays, and a :class:`Solution` object is only built when a
    pose's result is read.

    Attributes:
        offsets: (N + 1,) pose i's solutions are rows ``offsets[i]:offsets[i + 1]`` of the arrays.
        counts: (N,) number of solutions of each pose (``Solution`` objects).
        n_real: (N,) number of real solutions of each pose counted with multiplicity (a double root at
            a mode boundary twice).
        multiplicity: (K,) as :attr:`Solution.multiplicity`.
        stance: (K,) pose index of each solution row.
        angles: (K, 3, 3) joint angles [rad] (rows legs, columns Θ2, Θ3, Θ4).
        rotations: (K, 3, 3) body orientations in the ground frame; translations: (K, 3) body centres
            in the ground frame [m].
        residual: (K,) largest foot-to-foothold distance [m].
        min_singular_value: (K,) as :attr:`Solution.min_singular_value`.
        stable: (K,) bool; body_height, body_margin, com_margin: (K,) stability margins [m].
        n_total: (N,) complex solution counts (-1 where not counted).
    """

    _FIELDS = ("angles", "rotations", "translations", "residual", "min_singular_value", "stable", "body_height",
               "body_margin", "com_margin", "multiplicity")

    def __init__(self, n: int, build, *, offsets: np.ndarray | None = None, arrays: dict | None = None,
                 n_total=None, results: list | None = None):
        self._n = int(n)
        self._build = build                          # i -> ForwardResult
        self._items: dict = {} if results is None else dict(enumerate(results))
        self._offsets = offsets
        self._arrays = arrays
        self._n_total = n_total
        self._parts: list | None = None              # a concatenation: fields are read from these

    @classmethod
    def from_results(cls, results: list) -> ForwardBatch:
        """A batch of already built results (its arrays are stacked from them when first read)."""
        return cls(len(results), None, results=list(results))

    @classmethod
    def concatenate(cls, parts: Sequence[ForwardBatch]) -> ForwardBatch:
        """One batch of the poses of ``parts``, in order (a long batch solved in chunks).

        Nothing is copied: a pose's result is its part's, and a field (``angles``, ...) is
        concatenated from the parts when it is first read (then cached). Copying every field at once
        would double the peak memory of a long batch (the parts' freed arrays stay in the heap).
        """
        parts = list(parts)
        sizes = np.array([len(b) for b in parts], dtype=np.int64)
        starts = np.concatenate([[0], np.cumsum(sizes)])
        counts = [b.counts for b in parts]
        offsets = np.concatenate([[0], np.cumsum(np.concatenate(counts) if counts else [])]).astype(np.int64)
        n_total = np.concatenate([b.n_total for b in parts]) if parts else np.zeros(0, dtype=np.int64)

        def build(i: int) -> ForwardResult:
            k = int(np.searchsorted(starts, i, side="right")) - 1
            return parts[k][i - int(starts[k])]

        out = cls(int(starts[-1]), build, offsets=offsets, arrays={}, n_total=n_total)
        out._parts = parts
        return out

    def __len__(self) -> int:
        return self._n

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[k] for k in range(*i.indices(self._n))]
        k = operator.index(i)
        if k < 0:
            k += self._n
        if not 0 <= k < self._n:
            raise IndexError(f"pose index {i} out of range for a batch of {self._n}")
        item = self._items.get(k)
        if item is None:
            item = self._items[k] = self._build(k)
        return item

    def _stacked(self) -> dict:
        if self._arrays is None:                     # built results: stack their solutions once
            sols = [s for k in range(self._n) for s in self[k].solutions]
            counts = [len(self[k].solutions) for k in range(self._n)]
            self._offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
            self._arrays = {
                "angles": np.array([s.angles for s in sols]).reshape(-1, 3, 3),
                "rotations": np.array([s.pose.rotation for s in sols]).reshape(-1, 3, 3),
                "translations": np.array([s.pose.translation for s in sols]).reshape(-1, 3),
                "residual": np.array([s.residual for s in sols], dtype=float),
                "min_singular_value": np.array([s.min_singular_value for s in sols], dtype=float),
                "stable": np.array([s.stable for s in sols], dtype=bool),
                "multiplicity": np.array([s.multiplicity for s in sols], dtype=np.int64),
                **{m: np.array([s.margins[m] for s in sols], dtype=float)
                   for m in ("body_height", "body_margin", "com_margin")}}
        return self._arrays

    @property
    def offsets(self) -> np.ndarray:
        self._stacked()
        return self._offsets

    @property
    def counts(self) -> np.ndarray:
        return np.diff(self.offsets)

    @property
    def stance(self) -> np.ndarray:
        return np.repeat(np.arange(self._n), self.counts)

    @property
    def n_real(self) -> np.ndarray:
        return np.bincount(self.stance, weights=self.multiplicity, minlength=self._n).astype(np.int64)

    @property
    def n_total(self) -> np.ndarray:
        if self._n_total is None:
            self._n_total = np.array([-1 if self[k].n_total is None else self[k].n_total for k in range(self._n)])
        return np.asarray(self._n_total)

    def __getattr__(self, name):
        if name in ForwardBatch._FIELDS:
            arrays = self._stacked()
            if name not in arrays and self.__dict__.get("_parts") is not None:
                parts = [b._stacked()[name] for b in self._parts]
                whole = np.concatenate(parts) if parts else np.zeros(0)
                whole.flags.writeable = False
                arrays[name] = whole
            return arrays[name]
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    def __repr__(self) -> str:
        return f"ForwardBatch({self._n} poses)"


def representatives(angles: np.ndarray, R: np.ndarray, p: np.ndarray, idx: np.ndarray,
                    tol: float = DUPLICATE_TOL) -> list[tuple[int, list[np.ndarray]]]:
    """One verified solution per distinct pose among the candidates ``idx``, in the order of
    :func:`finalize`; shared by every entry point so that they return the same solutions
    (:func:`select` for the candidates of one stance).

    Joint-space twins (one pose, several unsensed-angle sets) are grouped (poses closer than ``tol``,
    :meth:`BodyPose.distance`); the representative is the least folded set (smallest sum of |angles|,
    then the angles: independent of how the legs are numbered), the others are its twins. The
    representatives are ordered by angles, then position (rounded to 1e-9).

    Args:
        angles: (m, 3, 3) joint angles [rad] of all candidates.
        R, p: (m, 3, 3) rotations and (m, 3) positions [m] of their body poses in the ground frame.
        idx: indices of the candidates to consider (e.g. the verified ones of one stance).
        tol: pose distance [m] + [rad] under which two candidates are one pose.

    Returns:
        ``[(index of the representative, [twin angles (3, 3) [rad], ...]), ...]`` in solution order.
    """
    idx = np.asarray(idx, dtype=int)
    reps, _, twins = select(angles, R, p, np.zeros(len(angles), dtype=int), idx, 1, tol)
    return [(int(k), twins.get(int(k), [])) for k in reps]


def select(angles: np.ndarray, R: np.ndarray, p: np.ndarray, owner: np.ndarray, idx: np.ndarray, n_stances: int,
           tol: float = DUPLICATE_TOL) -> tuple[np.ndarray, np.ndarray, dict]:
    """:func:`representatives` for the candidates of many stances at once.

    Args:
        angles, R, p: as :func:`representatives` (all candidates).
        owner: (m,) stance of each candidate, in [0, n_stances).
        idx: the candidates to consider (ascending indices).
        n_stances: the number of stances.
        tol: as :func:`representatives`.

    Returns:
        ``(reps, offsets, twins)``: the representatives' indices, stance by stance, each stance's in
        solution order; ``offsets`` (n_stances + 1,) so that stance i's are ``reps[offsets[i]:offsets[i + 1]]``;
        ``twins`` ``{representative: [twin angles (3, 3) [rad], ...]}`` for those that have twins.
    """
    idx = np.asarray(idx, dtype=np.int64)
    if idx.size == 0:
        return idx, np.zeros(n_stances + 1, dtype=np.int64), {}
    angles, R, p = (np.ascontiguousarray(a, dtype=float) for a in (angles, R, p))
    reps, offsets, rep_of = select_candidates(angles, R, p, np.asarray(owner, dtype=np.int64), idx.astype(np.int64),
                                              int(n_stances), float(tol))
    twins = twins_of(angles, idx, reps, rep_of)
    return reps, offsets, twins


def twins_of(angles: np.ndarray, idx: np.ndarray, reps: np.ndarray, rep_of: np.ndarray) -> dict:
    """``{representative: [twin angles (3, 3) [rad], ...]}`` of the pose groups with several angle sets,
    from :func:`~stridyn.strider.forward.select_jit.select_candidates`' ``rep_of`` (the representative of
    each candidate of ``idx``)."""
    twins: dict = {}
    if reps.size < idx.size:                          # some poses have several angle sets: their twins
        by_rep = np.argsort(rep_of, kind="stable")     # each group contiguous, in idx order
        sorted_rep = rep_of[by_rep]
        starts = np.flatnonzero(np.r_[True, sorted_rep[1:] != sorted_rep[:-1]])
        ends = np.r_[starts[1:], len(sorted_rep)]
        for a, b in zip(starts[ends - starts > 1], ends[ends - starts > 1]):
            r = int(sorted_rep[a])
            twins[r] = _distinct_angles(angles[r], [angles[k] for k in idx[by_rep[a:b]] if k != r])
    return twins


def _distinct_angles(first: np.ndarray, others: list[np.ndarray], tol: float = 1e-6) -> list[np.ndarray]:
    """``others`` without the angle sets (3, 3) [rad] that repeat ``first`` or an earlier one (mod 2 pi)."""
    kept: list[np.ndarray] = []
    for a in others:
        if all(np.abs(np.mod(a - b + np.pi, 2 * np.pi) - np.pi).max() > tol for b in [first, *kept]):
            kept.append(a.copy())
    return kept
