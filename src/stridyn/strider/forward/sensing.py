"""Sensing patterns of STriDER's forward displacement problem (paper §3.2).

A pattern says which of the nine joint angles (Θ2, Θ3, Θ4 of legs 1-3) are measured. The paper names
it by the per-leg counts ``n1-n2-n3`` sorted descending ("3-3-2", "2-2-2", ...); at least six joints
and at least one per leg are needed. For 3-3-1 and 3-2-1 the leg with one sensed joint has two
unsensed ones, and their axes decide the locus of its foot: Θ2 & Θ3 unsensed intersect (sphere),
Θ2 & Θ4 skew (torus), Θ3 & Θ4 parallel (plane, the paper's "circular plane").
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from stridyn._validation import check_angles, current_angle_bound
from stridyn.errors import InputError, SensingError

LEGS = (1, 2, 3)
JOINTS = (2, 3, 4)

#: Locus of a foot whose leg has exactly these two joints unsensed (paper §3.2.3).
SUBCASES = {(2, 3): "sphere", (2, 4): "torus", (3, 4): "plane"}

#: Upper bounds on the number of real solutions per case (paper §3.2); 3-2-1 depends on the subcase.
MAX_SOLUTIONS = {"3-3-3": 1, "3-3-2": 2, ("3-3-1", "sphere"): 2, ("3-3-1", "torus"): 4, ("3-3-1", "plane"): 2,
                 "3-2-2": 4, ("3-2-1", "sphere"): 4, ("3-2-1", "torus"): 8, ("3-2-1", "plane"): 4, "2-2-2": 16}


@dataclass(frozen=True)
class SensingPattern:
    """A validated sensing pattern.

    Attributes:
        case: per-leg sensed counts sorted descending, joined by "-" (e.g. ``"3-3-2"``).
        counts: sensed joints per leg, ``(n1, n2, n3)`` for legs 1, 2, 3.
        sensed: ``{(leg, joint): angle [rad]}`` in leg-then-joint order.
        unsensed: ``{leg: tuple of unsensed joint indices}`` (every leg present, maybe empty).
        subcase: ``"sphere"``, ``"torus"`` or ``"plane"`` for 3-3-1 / 3-2-1 (by the leg with one sensed
            joint), else ``None``.
    """

    case: str
    counts: tuple[int, int, int]
    sensed: dict
    unsensed: dict
    subcase: str | None

    @property
    def max_solutions(self) -> int:
        """The paper's bound on the number of real solutions of this pattern."""
        return MAX_SOLUTIONS.get(self.case, MAX_SOLUTIONS.get((self.case, self.subcase)))

    @property
    def n_sensed(self) -> int:
        """Number of sensed joints (6..9)."""
        return len(self.sensed)

    def is_sensed(self, leg: int, joint: int) -> bool:
        """Whether joint ``joint`` (2, 3, 4) of leg ``leg`` (1, 2, 3) is sensed."""
        return (leg, joint) in self.sensed


def _check_key(key) -> tuple[int, int]:
    if not isinstance(key, tuple) or len(key) != 2:
        raise SensingError(f"sensed key must be a (leg, joint) pair, got {key!r}", key)
    leg, joint = key
    for name, val, allowed in (("leg", leg, LEGS), ("joint", joint, JOINTS)):
        if isinstance(val, bool) or not isinstance(val, int) and not hasattr(val, "__index__"):
            raise SensingError(f"sensed key {key!r}: {name} must be an integer in {allowed}, got {val!r}", key)
        if int(val) not in allowed:
            raise SensingError(f"sensed key {key!r}: {name} must be one of {allowed}, got {val!r}", key)
    return int(leg), int(joint)


_VALID_KEYS = frozenset((leg, joint) for leg in LEGS for joint in JOINTS)


@functools.lru_cache(maxsize=512)
def _shape(keys: frozenset) -> tuple:
    """What a set of sensed joints determines: (sorted keys, counts per leg, unsensed joints per leg,
    case, subcase); raises for fewer than six joints or a leg without any."""
    counts = tuple(sum((leg, j) in keys for j in JOINTS) for leg in LEGS)
    if len(keys) < 6:
        raise SensingError(f"at least 6 sensed joints are needed for the 6-dof body, got {len(keys)}: "
                           f"{sorted(keys)}", sorted(keys))
    for leg, n in zip(LEGS, counts):
        if n == 0:
            raise SensingError(f"leg {leg} has no sensed joint (each leg needs at least one); sensed: "
                               f"{sorted(keys)}", leg)
    unsensed = {leg: tuple(j for j in JOINTS if (leg, j) not in keys) for leg in LEGS}
    case = "-".join(str(n) for n in sorted(counts, reverse=True))
    subcase = None
    if case in ("3-3-1", "3-2-1"):
        leg1 = next(leg for leg, n in zip(LEGS, counts) if n == 1)
        subcase = SUBCASES[unsensed[leg1]]
    return tuple(sorted(keys)), counts, unsensed, case, subcase


def classify(sensed: Mapping) -> SensingPattern:
    """Validate a sensing map and name its case.

    Args:
        sensed: ``{(leg, joint): angle}`` with leg in {1, 2, 3}, joint in {2, 3, 4}, angle [rad] a finite
            real number within ±2π (``stridyn.multi_turn()`` lifts the bound).

    Returns:
        The :class:`SensingPattern`.

    Raises:
        SensingError: not a mapping, bad keys, angles that are not finite real numbers (``'0.5'``,
            ``True``) or beyond ±2π (probably degrees), fewer than 6 sensed joints, or a leg
            with no sensed joint (the message names the offending key, value or leg).
    """
    if not isinstance(sensed, Mapping):
        raise SensingError(f"sensed must be a mapping {{(leg, joint): angle}}, got {type(sensed).__name__}: "
                           f"{sensed!r}", sensed)
    norm = {}
    bound = current_angle_bound()
    for key, value in sensed.items():
        if type(key) is tuple and key in _VALID_KEYS and type(key[0]) is int and type(key[1]) is int:
            leg, joint = key                                   # the common case, checked cheaply
        else:
            leg, joint = _check_key(key)
        if type(value) is float and math.isfinite(value) and abs(value) <= bound:
            angle = value
        else:
            if isinstance(value, (str, bytes, bool, np.bool_)) or np.ndim(value) != 0:
                raise SensingError(f"sensed angle for {key!r} must be a real number [rad], got "
                                   f"{type(value).__name__} {value!r}", value)
            try:
                angle = float(value)
            except (TypeError, ValueError):
                raise SensingError(f"sensed angle for {key!r} must be a number [rad], got {value!r}", value) from None
            if not math.isfinite(angle):
                raise SensingError(f"sensed angle for {key!r} must be a finite number [rad], got {value!r}", value)
            try:
                check_angles(np.float64(angle), f"sensed angle for {key!r}", value)
            except InputError as exc:
                raise SensingError(str(exc), value) from None
        if (leg, joint) in norm:
            raise SensingError(f"sensed key {key!r} given twice", key)
        norm[(leg, joint)] = angle
    shape = _shape(frozenset(norm))
    ordered = {k: norm[k] for k in shape[0]}
    counts, unsensed, case, subcase = shape[1:]
    unsensed = dict(unsensed)                               # the pattern's own (the cache's stays intact)
    return SensingPattern(case, counts, ordered, unsensed, subcase)


def unsensed_pairs(unsensed) -> list[tuple[int, int]]:
    """``unsensed`` as validated ``(leg, joint)`` pairs of integers (leg 1-3, joint 2-4), in order.

    Raises:
        SensingError: not an iterable of pairs, a non-integer entry (``(1.7, 2.2)`` is refused, not
            truncated), or a leg / joint out of range.
    """
    from stridyn._validation import as_joint_pairs

    if isinstance(unsensed, Mapping):
        raise SensingError(f"unsensed must be an iterable of (leg, joint) pairs, got {unsensed!r}", unsensed)
    return [_check_key(pair) for pair in as_joint_pairs(unsensed, "unsensed")]


def sensed_from_angles(angles, unsensed) -> dict:
    """Build a sensing map from a full (3, 3) angle array [rad] by leaving out ``unsensed``.

    Args:
        angles: (3, 3) rows legs 1-3, columns Θ2, Θ3, Θ4 [rad], finite, within ±2π.
        unsensed: iterable of ``(leg, joint)`` pairs to leave out (leg 1-3, joint 2-4).

    Returns:
        ``{(leg, joint): angle}`` of the remaining joints.

    Raises:
        InputError: ``angles`` is not a finite real (3, 3) array, or holds an angle beyond ±2π (a batch: build the map per stance or
            pass (N,) arrays to :func:`stridyn.strider.forward_displacement_batch`).
        SensingError: ``unsensed`` is not an iterable of (leg, joint) pairs, or names a joint twice
            or one outside legs 1-3 / joints 2-4.
    """
    from stridyn._validation import as_angles

    angles = as_angles(angles, "angles", (3, 3))
    drop = set()
    for key in unsensed_pairs(unsensed):
        if key in drop:
            raise SensingError(f"unsensed joint {key} given twice in {unsensed!r}", key)
        drop.add(key)
    return {(leg, j): float(angles[leg - 1, j - 2]) for leg in LEGS for j in JOINTS if (leg, j) not in drop}
