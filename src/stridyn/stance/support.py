"""Static stability of a stance: the centre of mass over the support polygon of the footholds, and
optionally the body over the polygon and above the ground.

Gravity is -Z of the ground frame, so the support region is the convex hull of the footholds
projected on the ground plane (x, y). The margin is the signed distance [m] of the projected centre of
mass to the region's boundary: positive inside (distance to the nearest edge), negative outside (minus
the distance to the region). With two feet (or collinear ones) the region is a segment, with one foot
a point: the margin is then minus the distance to it and the stance is never strictly stable.

The verdict checks a choice of :data:`CRITERIA`: ``"com"`` (the centre of mass projected inside),
``"body"`` (the body origin projected inside), ``"height"`` (the body origin above the ground) and
``"upright"`` (the body's z axis on the upper side of the ground plane: a robot lying on its back
with its centre of mass over its feet is not standing); a :class:`~stridyn.stance.Stance` checks all
four by default (:data:`FULL`), the CoM-only test on request (``stability="com"``). The ground is the plane through the footholds (a least-squares plane for more than three,
horizontal through their mean height for fewer than three or collinear ones) with its normal toward
+Z, or a horizontal plane at a given height. STriDER's paper calls a posture unstable when "the
positions of the body are either below the ground or projected out of the range of base triangle":
its verdict is all three (:mod:`stridyn.strider.model.stability`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from stridyn.errors import InputError


#: The stability criteria a verdict can check.
CRITERIA = ("com", "body", "height", "upright")
#: The full verdict (the default of :class:`~stridyn.stance.Stance`); ``"full"`` names it too.
FULL = CRITERIA


@dataclass(frozen=True)
class SupportReport:
    """Static stability of one configuration.

    Attributes:
        stable: True when every checked criterion (``criteria``) holds.
        margin: signed distance [m] of the projected centre of mass inside the support region.
        com: (3,) centre of mass in the ground frame [m].
        support: (m, 2) vertices of the support region in the ground plane [m] (counter-clockwise;
            2 for a segment, 1 for a point).
        reason: why it is not stable, the failed criteria's sentences joined by "; " (empty when stable).
        body_height: signed height [m] of the body origin (free-flyer frame) above the ground plane.
        body_margin: signed distance [m] of the body origin projected inside the support region.
        criteria: the criteria of the verdict (:data:`CRITERIA`).
        body_tilt: angle [rad] between the body's z axis and the ground normal (upright below π/2).
    """

    stable: bool
    margin: float
    com: np.ndarray
    support: np.ndarray
    reason: str = ""
    body_height: float = float("nan")
    body_margin: float = float("nan")
    criteria: tuple = ("com",)
    body_tilt: float = float("nan")


def convex_hull(points) -> np.ndarray:
    """Counter-clockwise convex hull (m, 2) of 2-D points (n, 2) (Andrew's monotone chain); collinear
    points give the segment's two ends, coincident ones a single point."""
    pts = np.unique(np.round(np.asarray(points, dtype=float), 12), axis=0)
    if len(pts) <= 2:
        return pts

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 1e-15:
            lower.pop()
        lower.append(p)
    for p in pts[::-1]:
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 1e-15:
            upper.pop()
        upper.append(p)
    hull = np.array(lower[:-1] + upper[:-1])
    return hull if len(hull) >= 2 else pts[[0, -1]]


def _segment_distance(x: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of points x (..., 2) to the segments a-b ((m, 2) each) -> (..., m)."""
    d = b - a
    L2 = np.maximum((d ** 2).sum(axis=-1), 1e-300)
    t = np.clip(((x[..., None, :] - a) * d).sum(axis=-1) / L2, 0.0, 1.0)
    return np.linalg.norm(x[..., None, :] - (a + t[..., None] * d), axis=-1)


def margin(points_xy, hull: np.ndarray) -> np.ndarray:
    """Signed distance [m] of 2-D points (..., 2) inside the convex region ``hull`` (m, 2)
    (:func:`convex_hull`): > 0 inside, <= 0 on or outside (and always <= 0 for a segment or point)."""
    x = np.asarray(points_xy, dtype=float)
    if len(hull) == 1:
        return -np.linalg.norm(x - hull[0], axis=-1)
    a, b = hull, np.roll(hull, -1, axis=0)
    if len(hull) == 2:
        return -_segment_distance(x, a[:1], b[:1])[..., 0]
    e = b - a
    # counter-clockwise: inside is to the left of every edge
    inside = (e[:, 0] * (x[..., None, 1] - a[:, 1]) - e[:, 1] * (x[..., None, 0] - a[:, 0])) / np.linalg.norm(e, axis=1)
    inner = inside.min(axis=-1)
    return np.where(inner > 0, inner, -_segment_distance(x, a, b).min(axis=-1))


def check_criteria(criteria) -> tuple[str, ...]:
    """``criteria`` as a tuple of distinct members of :data:`CRITERIA` (a single name allowed;
    ``"full"`` for all of them).

    Raises:
        InputError: empty, or an unknown criterion (named, with the known ones).
    """
    if isinstance(criteria, str) and criteria == "full":
        return FULL
    items = (criteria,) if isinstance(criteria, str) else (
        tuple(criteria) if isinstance(criteria, (tuple, list)) else None)
    if not items:
        raise InputError(f"stability criteria must be a non-empty tuple of {', '.join(map(repr, CRITERIA))}, "
                         f"got {criteria!r}", criteria)
    for c in items:
        if c not in CRITERIA:
            raise InputError(f"unknown stability criterion {c!r}; known: {', '.join(map(repr, CRITERIA))}", c)
    return tuple(dict.fromkeys(items))


def ground_plane(footholds, height: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The ground as ``(point (3,) [m], unit normal (3,) toward +Z)`` in the ground frame.

    Args:
        footholds: (k, 3) footholds in the ground frame [m].
        height: a horizontal ground at z = ``height`` [m]; default the plane through the footholds
            (least squares for k > 3; horizontal through their mean height for k < 3 or collinear ones).
    """
    if height is not None:
        return np.array([0.0, 0.0, float(height)]), np.array([0.0, 0.0, 1.0])
    F = np.asarray(footholds, dtype=float)
    c = F.mean(axis=0)
    if len(F) >= 3:
        _, sv, Vt = np.linalg.svd(F - c)
        if sv[1] > 1e-9 * max(sv[0], 1e-300):
            n = Vt[2] / np.linalg.norm(Vt[2])
            return c, (n if n[2] >= 0 else -n)
    return c, np.array([0.0, 0.0, 1.0])


def report(com, footholds, *, body=None, ground: tuple[np.ndarray, np.ndarray] | None = None,
           criteria=("com",), body_z=None) -> SupportReport:
    """The :class:`SupportReport` of a configuration standing on ``footholds``.

    Args:
        com: (3,) centre of mass in the ground frame [m].
        footholds: (k, 3) footholds in the ground frame [m].
        body: (3,) body origin (free-flyer frame) in the ground frame [m]; needed by the ``"body"`` and
            ``"height"`` criteria (default: those margins are NaN).
        ground: ``(point, normal)`` of the ground plane (default :func:`ground_plane` of the footholds).
        criteria: the criteria of the verdict, a subset of :data:`CRITERIA`.
        body_z: (3,) the body's z axis in the ground frame, needed by ``"upright"``.

    Raises:
        InputError: an unknown criterion, ``"body"`` / ``"height"`` without ``body``, ``"upright"``
            without ``body_z``.
    """
    criteria = check_criteria(criteria)
    if body is None and {"body", "height"} & set(criteria):
        raise InputError(f"the criteria {criteria} need the body origin (body=...)", criteria)
    if body_z is None and "upright" in criteria:
        raise InputError(f"the criteria {criteria} need the body's z axis (body_z=...)", criteria)
    com = np.asarray(com, dtype=float)
    footholds = np.asarray(footholds, dtype=float)
    hull = convex_hull(footholds[:, :2])
    m = float(margin(com[:2], hull))
    shape = {1: "a point", 2: "a segment"}.get(len(hull), "the support polygon")
    where = "outside" if len(hull) > 2 else "off"
    height = body_m = float("nan")
    if body is not None:
        body = np.asarray(body, dtype=float)
        point, normal = ground if ground is not None else ground_plane(footholds)
        height = float((body - point) @ normal)
        body_m = float(margin(body[:2], hull))
    tilt = float("nan")
    if body_z is not None:
        z = np.asarray(body_z, dtype=float)
        normal = (ground if ground is not None else ground_plane(footholds))[1]
        tilt = float(np.arccos(np.clip(z @ normal / np.linalg.norm(z), -1.0, 1.0)))
    reasons = []
    if "upright" in criteria and not tilt < np.pi / 2:
        reasons.append(f"body not upright: its z axis is {np.degrees(tilt):.4g} deg ({tilt:.4g} rad) from the ground "
                       "normal (more than 90 deg: lying on its side or back)")
    if "height" in criteria and not height > 0:
        reasons.append(f"body below the ground: body origin {-height:.4g} m under the ground plane")
    if "body" in criteria and not body_m > 0:
        reasons.append(f"body origin projected {where} {shape} by {-body_m:.4g} m" if body_m < 0 else
                       f"body origin projected on the boundary of {shape}")
    if "com" in criteria and m <= 0:
        reasons.append(f"centre of mass projected {where} {shape} by {-m:.4g} m" if m < 0 else
                       f"centre of mass projected on the boundary of {shape}")
    if reasons and len(hull) <= 2:
        reasons[-1] += (f" ({len(footholds)} foot{'hold' if len(footholds) == 1 else 'holds'} support only {shape}: "
                        "never strictly stable)")
    return SupportReport(not reasons, m, com.copy(), hull, "; ".join(reasons), height, body_m, tuple(criteria), tilt)
