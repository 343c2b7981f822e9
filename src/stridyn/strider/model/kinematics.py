"""STriDER leg kinematics from the Denavit-Hartenberg table (paper Table 2), in the body frame.

Each leg i hangs off the body at angle ``leg_angles[i-1]`` about z_B and distance L0 along the rotated
x axis (frame 0i), then follows four standard DH links (``A_j = Rz(theta_j) Tz(d_j) Tx(a_j) Rx(alpha_j)``,
joint j rotating about z_(j-1)). Table 2 as printed has alpha_2 = 0, which makes J2, J3 and J4 parallel
(a planar leg); alpha_2 = 90 deg is the value that reproduces Table 5, so :func:`dh_corrected` uses it and
:func:`dh_published` keeps the printed table for the errata.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from stridyn._validation import as_angles, as_float_array
from stridyn.errors import InputError, ParameterError

LEGS = (1, 2, 3)
JOINTS = (2, 3, 4)


@dataclass(frozen=True)
class StriderGeometry:
    """Link lengths and leg placement of STriDER (paper §4.1 defaults).

    Args:
        L0: body link, body centre to hip (frame 0i origin) along the leg's radial direction [m], > 0.
        L1: hip link (DH a_1) [m], >= 0 (0 on STriDER).
        L2: pelvis link (DH d_2, along the rotator axis z_1i) [m], >= 0.
        L3: thigh link (DH a_3) [m], > 0.
        L4: shank link (DH a_4) [m], > 0.
        theta1: hip abductor angle Θ1 [rad], held constant (0 in the paper).
        leg_angles: angles of legs 1, 2, 3 about z_B from x_B [rad].

    Raises:
        ParameterError: non-finite values, negative lengths, zero L0/L3/L4, wrong number of legs.
    """

    L0: float = 0.0935
    L1: float = 0.0
    L2: float = 0.0935
    L3: float = 0.5
    L4: float = 1.3
    theta1: float = 0.0
    leg_angles: tuple[float, float, float] = (0.0, 2 * math.pi / 3, 4 * math.pi / 3)

    def __post_init__(self):
        for name in ("L0", "L1", "L2", "L3", "L4", "theta1"):
            value = getattr(self, name)
            try:
                x = float(as_float_array(value, name, ()))
            except InputError as exc:
                raise ParameterError(str(exc), value) from None
            if name != "theta1" and (x < 0 or (x == 0 and name in ("L0", "L3", "L4"))):
                raise ParameterError(f"{name} must be {'>= 0' if name in ('L1', 'L2') else '> 0'} [m], got {x!r}",
                                     value)
            object.__setattr__(self, name, x)
        try:
            legs = as_angles(self.leg_angles, "leg_angles", (3,))
        except InputError as exc:
            raise ParameterError(str(exc), self.leg_angles) from None
        object.__setattr__(self, "leg_angles", tuple(float(a) for a in legs))

    def xacro_overrides(self) -> dict[str, float]:
        """The ``<xacro:arg>`` values of ``robots/urdf/strider.urdf.xacro`` for this geometry."""
        default = (0.0, 2 * math.pi / 3, 4 * math.pi / 3)
        if not np.allclose(self.leg_angles, default, atol=1e-15):
            raise ParameterError(f"the Xacro model places legs at 0, 120, 240 deg; got leg_angles={self.leg_angles}",
                                 self.leg_angles)
        return {"L0": self.L0, "L1": self.L1, "L2": self.L2, "L3": self.L3, "L4": self.L4, "theta1": self.theta1}


@dataclass(frozen=True)
class DHRow:
    """One standard DH link: ``A = Rz(Θ + theta_offset) Tz(d) Tx(a) Rx(alpha)`` (lengths [m], angles [rad]).

    ``joint`` is the angle variable (Θ1 is the constant abductor angle)."""

    joint: str
    a: float
    alpha: float
    d: float
    theta_offset: float


def dh_published(geom: StriderGeometry = StriderGeometry()) -> tuple[DHRow, ...]:
    """Table 2 exactly as printed (link 2 alpha = 0).

    Raises:
        ParameterError: ``geom`` is not a :class:`StriderGeometry`.
    """
    geom = _check_geom(geom)
    # Table 2: link | a | alpha | d | theta
    return (DHRow("Θ1", geom.L1, math.radians(90.0), 0.0, math.radians(90.0)),
            DHRow("Θ2", 0.0, 0.0, geom.L2, math.radians(-90.0)),
            DHRow("Θ3", geom.L3, 0.0, 0.0, 0.0),
            DHRow("Θ4", geom.L4, 0.0, 0.0, 0.0))


@functools.lru_cache(maxsize=64)
def dh_corrected(geom: StriderGeometry = StriderGeometry()) -> tuple[DHRow, ...]:
    """Table 2 with link 2 alpha = 90 deg: the rotator J2 (about z_1i, along the pelvis) is then
    perpendicular to the parallel flexure J3 and knee J4 axes, and Table 5 is reproduced."""
    pub = dh_published(geom)
    return (pub[0], DHRow("Θ2", 0.0, math.radians(90.0), geom.L2, math.radians(-90.0)), pub[2], pub[3])


def _check_geom(geom) -> StriderGeometry:
    if not isinstance(geom, StriderGeometry):
        raise ParameterError(f"geom must be a StriderGeometry, got {type(geom).__name__}: {geom!r}", geom)
    return geom


def _check_leg(leg) -> int:
    if isinstance(leg, bool) or not isinstance(leg, (int, np.integer)) or int(leg) not in LEGS:
        raise InputError(f"leg must be 1, 2 or 3, got {leg!r}", leg)
    return int(leg)


def dh_matrix(a: float, alpha: float, d: float, theta: np.ndarray) -> np.ndarray:
    """Standard DH transform ``Rz(theta) Tz(d) Tx(a) Rx(alpha)``, batched over ``theta`` [rad] -> (..., 4, 4)."""
    theta = np.asarray(theta, dtype=float)
    return _dh(a, math.cos(alpha), math.sin(alpha), d, np.cos(theta), np.sin(theta))


def _dh(a, ca, sa, d, ct, st) -> np.ndarray:
    """:func:`dh_matrix` from cos / sin of theta and alpha (scalars, or arrays broadcast with ct)."""
    A = np.zeros(np.shape(ct) + (16,))
    # row-major entries of [[ct, -st ca, st sa, a ct], [st, ct ca, -ct sa, a st], [0, sa, ca, d], [0, 0, 0, 1]]
    A[..., 0], A[..., 4] = ct, st
    A[..., 1], A[..., 5] = -ca * st, ca * ct
    A[..., 2], A[..., 6] = sa * st, -sa * ct
    A[..., 3], A[..., 7] = a * ct, a * st
    A[..., 9], A[..., 10], A[..., 11], A[..., 15] = sa, ca, d, 1.0
    return A.reshape(np.shape(ct) + (4, 4))


def hip_frame(geom: StriderGeometry, leg: int) -> np.ndarray:
    """Frame 0i in the body frame: ``Rz(leg angle) Tx(L0)`` (4, 4)."""
    phi = geom.leg_angles[_check_leg(leg) - 1]
    c, s = math.cos(phi), math.sin(phi)
    H = np.eye(4)
    H[:2, :2] = [[c, -s], [s, c]]
    H[:2, 3] = [geom.L0 * c, geom.L0 * s]
    return H


def rotator_frame(geom: StriderGeometry, leg: int, dh: tuple[DHRow, ...] | None = None) -> np.ndarray:
    """Frame 1i (base of the elbow manipulator, z_1i = rotator axis J2) in the body frame, (4, 4) [m]
    (read-only: cached per geometry, it is constant)."""
    return _rotator_frame(geom, _check_leg(leg), dh or dh_corrected(geom))


@functools.lru_cache(maxsize=256)
def _rotator_frame(geom: StriderGeometry, leg: int, dh: tuple[DHRow, ...]) -> np.ndarray:
    row = dh[0]
    H = hip_frame(geom, leg) @ dh_matrix(row.a, row.alpha, row.d, geom.theta1 + row.theta_offset)
    H.flags.writeable = False
    return H


@functools.lru_cache(maxsize=64)
def _rotator_frames(geom: StriderGeometry, dh: tuple[DHRow, ...]) -> np.ndarray:
    H = np.stack([_rotator_frame(geom, leg, dh) for leg in LEGS])
    H.flags.writeable = False
    return H


def leg_frames(geom: StriderGeometry, leg: int, angles, dh: tuple[DHRow, ...] | None = None) -> np.ndarray:
    """DH frames 1i..4i of one leg in the body frame.

    Args:
        geom: the geometry.
        leg: 1, 2 or 3.
        angles: (..., 3) joint angles (Θ2, Θ3, Θ4) [rad].
        dh: DH table (default :func:`dh_corrected`).

    Returns:
        (..., 4, 4, 4): ``[..., k]`` is frame (k+1)i in the body frame (frame 4i origin = foot P_i).

    Raises:
        InputError: bad ``leg`` or ``angles``.
    """
    dh = dh or dh_corrected(_check_geom(geom))
    angles = as_angles(angles, "angles", (3,), batch=True)
    return _chain(rotator_frame(geom, leg, dh), angles, dh)


@functools.lru_cache(maxsize=64)
def _joint_rows(dh: tuple[DHRow, ...]) -> np.ndarray:
    """DH rows 2-4 as (3 joints, 5): a [m], cos α, sin α, d [m], θ offset [rad] (read-only)."""
    rows = np.array([(r.a, math.cos(r.alpha), math.sin(r.alpha), r.d, r.theta_offset) for r in dh[1:]])
    rows.flags.writeable = False
    return rows


def chain_constants(geom: StriderGeometry, dh: tuple[DHRow, ...] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The constants of the three leg chains, for compiled kernels (read-only, cached per geometry).

    Returns:
        ``(H, rows)``: rotator frames 1i of legs 1-3 in the body frame (3, 4, 4) [m], and the DH rows of
        joints 2-4 (3, 5) = (a [m], cos α, sin α, d [m], θ offset [rad]).
    """
    dh = dh or dh_corrected(_check_geom(geom))
    return _rotator_frames(geom, dh), _joint_rows(dh)


def _chain(H1: np.ndarray, angles: np.ndarray, dh: tuple[DHRow, ...]) -> np.ndarray:
    """Frames 1..4 from frame 1 (broadcastable to (..., 4, 4)) and (..., 3) angles -> (..., 4, 4, 4).

    The three link transforms are :func:`dh_matrix` entries computed for all joints at once (one cos /
    sin call, the same numbers), then chained."""
    a, ca, sa, d, offset = _joint_rows(dh).T
    theta = angles + offset
    A = _dh(a, ca, sa, d, np.cos(theta), np.sin(theta))                 # (..., 3 joints, 4, 4)
    frames = np.empty(angles.shape[:-1] + (4, 4, 4))
    H = np.broadcast_to(H1, angles.shape[:-1] + (4, 4))
    frames[..., 0, :, :] = H
    for k in range(3):
        H = H @ A[..., k, :, :]
        frames[..., k + 1, :, :] = H
    return frames


def foot_in_body(geom: StriderGeometry, leg: int, angles, dh: tuple[DHRow, ...] | None = None) -> np.ndarray:
    """Foot contact point P_i in the body frame [m].

    Args:
        geom: the geometry.
        leg: 1, 2 or 3.
        angles: (..., 3) joint angles (Θ2, Θ3, Θ4) [rad].
        dh: DH table (default :func:`dh_corrected`; pass :func:`dh_published` to see the printed one).

    Returns:
        (..., 3) position of P_i in the body frame [m].
    """
    return leg_frames(geom, leg, angles, dh)[..., 3, :3, 3]


def all_leg_frames(geom: StriderGeometry, angles: np.ndarray, dh: tuple[DHRow, ...] | None = None) -> np.ndarray:
    """DH frames 1i..4i of all three legs at once (the legs are one more batch axis).

    Args:
        geom: the geometry.
        angles: (..., 3, 3) rows legs 1-3, columns Θ2, Θ3, Θ4 [rad] (not validated: hot path).
        dh: DH table (default corrected).

    Returns:
        (..., 3, 4, 4, 4): ``[..., leg - 1, k]`` is frame (k+1)i of that leg in the body frame.
    """
    dh = dh or dh_corrected(geom)
    return _chain(_rotator_frames(geom, dh), angles, dh)


def feet_in_body(geom: StriderGeometry, angles, dh: tuple[DHRow, ...] | None = None) -> np.ndarray:
    """All three feet in the body frame: ``angles`` (..., 3, 3) rows legs 1-3 -> (..., 3, 3) [m].

    Raises:
        ParameterError: ``geom`` is not a :class:`StriderGeometry`.
        InputError: ``angles`` of the wrong shape or not finite.
    """
    geom = _check_geom(geom)
    angles = as_angles(angles, "angles", (3, 3), batch=True)
    return all_leg_frames(geom, angles, dh)[..., 3, :3, 3]


def joint_axes_in_body(geom: StriderGeometry, leg: int, angles,
                       dh: tuple[DHRow, ...] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Axes of J2, J3, J4 of one leg in the body frame.

    Joint j turns about z_(j-1),i, so J2 is z_1i through O_1i, J3 is z_2i through O_2i, J4 is z_3i
    through O_3i. Later axes depend on earlier angles (J2's axis does not depend on any).

    Args:
        geom: the geometry.
        leg: 1, 2 or 3.
        angles: (..., 3) joint angles (Θ2, Θ3, Θ4) [rad].
        dh: DH table (default corrected).

    Returns:
        ``(points, directions)``, each (..., 3, 3): row 0, 1, 2 for J2, J3, J4; a point on the axis [m]
        and its unit direction, both in the body frame.
    """
    frames = leg_frames(geom, leg, angles, dh)[..., :3, :3, :]
    return frames[..., :3, 3].copy(), frames[..., :3, 2].copy()
