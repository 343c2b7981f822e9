"""Static stability of a STriDER tripod posture: the criteria the paper uses to sort Table 6.

The paper calls a forward-displacement solution unstable when "the positions of the body are either
below the ground or projected out of the range of base triangle". stridyn checks three criteria, each
with a signed margin: the body centre above the ground (the support plane through the footholds,
oriented up = +Z of the ground frame), the body centre projected along gravity (-Z) inside the support
triangle, and the whole-robot centre of mass (Pinocchio ``centerOfMass``) projected inside it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from stridyn.strider.model.stability_jit import support_margins


@dataclass(frozen=True)
class StabilityReport:
    """Margins [m] of each criterion (positive = satisfied) and the failed ones.

    Attributes:
        body_height: signed distance of the body centre above the support plane [m].
        body_margin: signed distance of the body centre's ground projection inside the support triangle
            (min over the three edges, in the XY plane) [m].
        com_margin: the same for the whole-robot centre of mass [m].
        com: the centre of mass in the ground frame [m].
        reasons: one sentence per failed criterion (empty when stable).
    """

    body_height: float
    body_margin: float
    com_margin: float
    com: np.ndarray
    reasons: tuple[str, ...]

    @property
    def stable(self) -> bool:
        """True when every criterion holds."""
        return not self.reasons


def triangle_margin(points_xy, feet_xy) -> np.ndarray:
    """Signed distance [m] of 2-D points (..., 2) inside a triangle (3, 2): min over the edges,
    negative outside."""
    P = np.asarray(feet_xy, dtype=float)
    x = np.asarray(points_xy, dtype=float)
    area2 = (P[1, 0] - P[0, 0]) * (P[2, 1] - P[0, 1]) - (P[1, 1] - P[0, 1]) * (P[2, 0] - P[0, 0])
    a, edge = P, P[[1, 2, 0]] - P                                          # edges P1P2, P2P3, P3P1
    cross = edge[:, 0] * (x[..., None, 1] - a[:, 1]) - edge[:, 1] * (x[..., None, 0] - a[:, 0])
    return (np.sign(area2) or 1.0) * (cross / np.hypot(edge[:, 0], edge[:, 1])).min(axis=-1)


def support_plane_height(points, feet) -> np.ndarray:
    """Signed height [m] of points (..., 3) above the plane through the three footholds (normal toward +Z)."""
    feet = np.asarray(feet, dtype=float)
    n = np.cross(feet[1] - feet[0], feet[2] - feet[0])
    n = n / np.linalg.norm(n) * (1.0 if n[2] >= 0 else -1.0)
    return (np.asarray(points, dtype=float) - feet[0]) @ n


def reasons(height: float, body_margin: float, com_margin: float) -> tuple[str, ...]:
    """One sentence per failed criterion, from the three margins [m] (empty when stable)."""
    reasons = []
    if height <= 0:
        reasons.append(f"body below the ground: body centre {-height:.4g} m under the support plane")
    if body_margin <= 0:
        reasons.append(f"body centre projected outside the support triangle by {-body_margin:.4g} m")
    if com_margin <= 0:
        reasons.append(f"centre of mass projected outside the support triangle by {-com_margin:.4g} m")
    return tuple(reasons)


def evaluate(robot, q: np.ndarray, feet: np.ndarray, *, data: pin.Data | None = None) -> StabilityReport:
    """Check the stability criteria of configuration ``q`` standing on ``feet``.

    Args:
        robot: the :class:`~stridyn.strider.model.robot.Strider`.
        q: configuration (nq,); the body pose is ``q[:7]``.
        feet: (3, 3) footholds in the ground frame [m].
        data: Pinocchio data to use (default ``robot.data``).

    Returns:
        The :class:`StabilityReport`.
    """
    data = data if data is not None else robot.data
    com = pin.centerOfMass(robot.model, data, np.asarray(q, dtype=float)).copy()
    return reports(np.asarray(q[:3], dtype=float)[None], com[None], np.asarray(feet, dtype=float))[0]


def margins(body: np.ndarray, com: np.ndarray, feet: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The three margins [m] of many postures, compiled (:func:`stridyn.strider.model.stability_jit.support_margins`;
    :func:`support_plane_height` and :func:`triangle_margin` are the numpy reference).

    Args:
        body: (n, 3) body centres in the ground frame [m].
        com: (n, 3) centres of mass in the ground frame [m].
        feet: (3, 3) footholds in the ground frame [m].

    Returns:
        ``(body_height, body_margin, com_margin)``, each (n,) [m], positive when the criterion holds.
    """
    return support_margins(np.ascontiguousarray(body, dtype=float), np.ascontiguousarray(com, dtype=float),
                           np.ascontiguousarray(feet, dtype=float))


def reports(body: np.ndarray, com: np.ndarray, feet: np.ndarray) -> list[StabilityReport]:
    """The criteria for many postures at once.

    Args:
        body: (n, 3) body centres in the ground frame [m].
        com: (n, 3) centres of mass in the ground frame [m].
        feet: (3, 3) footholds in the ground frame [m].

    Returns:
        One :class:`StabilityReport` per posture.
    """
    height, body_margin, com_margin = margins(body, com, feet)
    return [StabilityReport(float(h), float(b), float(c), com[k].copy(), reasons(h, b, c))
            for k, (h, b, c) in enumerate(zip(height, body_margin, com_margin))]
