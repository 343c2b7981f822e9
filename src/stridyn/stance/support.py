"""Static stability of a stance: the centre of mass over the support polygon of the footholds.

Gravity is -Z of the ground frame, so the support region is the convex hull of the footholds
projected on the ground plane (x, y). The margin is the signed distance [m] of the projected centre of
mass to the region's boundary: positive inside (distance to the nearest edge), negative outside (minus
the distance to the region). With two feet (or collinear ones) the region is a segment, with one foot
a point: the margin is then minus the distance to it and the stance is never strictly stable.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SupportReport:
    """Static stability of one configuration.

    Attributes:
        stable: True when the projected centre of mass is strictly inside the support polygon.
        margin: signed distance [m] of the projected centre of mass inside the support region.
        com: (3,) centre of mass in the ground frame [m].
        support: (m, 2) vertices of the support region in the ground plane [m] (counter-clockwise;
            2 for a segment, 1 for a point).
        reason: why it is not stable (empty when stable).
    """

    stable: bool
    margin: float
    com: np.ndarray
    support: np.ndarray
    reason: str = ""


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


def report(com, footholds) -> SupportReport:
    """The :class:`SupportReport` of centre of mass ``com`` (3,) [m] over ``footholds`` (k, 3) [m],
    both in the ground frame."""
    com = np.asarray(com, dtype=float)
    hull = convex_hull(np.asarray(footholds, dtype=float)[:, :2])
    m = float(margin(com[:2], hull))
    if m > 0:
        return SupportReport(True, m, com.copy(), hull)
    shape = {1: "a point", 2: "a segment"}.get(len(hull), "the support polygon")
    where = "outside" if len(hull) > 2 else "off"
    reason = (f"centre of mass projected {where} {shape} by {-m:.4g} m" if m < 0 else
              f"centre of mass projected on the boundary of {shape}")
    if len(hull) <= 2:
        reason += f" ({len(footholds)} foot{'hold' if len(footholds) == 1 else 'holds'} support only {shape}: "\
                  "never strictly stable)"
    return SupportReport(False, m, com.copy(), hull, reason)
