"""The sole of a flat foot: the contact rectangle its support polygon is made of.

A flat foot touches the ground over its sole, so a biped's support polygon is the convex hull of
its soles, not of two points. The sole is a rectangle in the foot frame's x-y plane (the foot frame's
+z is the sole's outward normal, up when standing): by default read from the robot's collision
geometry, the x-y bounds of every collision vertex on the foot's link that lies within
:data:`SOLE_BAND` of the lowest one along the foot frame's z (meshes by their vertices, primitive
shapes by the corners of their local bounding box); or given as ``(length, width)`` [m], centred on
the foot frame. Its corners, placed by the foothold, are the flat foot's support points.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from stridyn._validation import as_float_array
from stridyn.errors import InputError

#: Collision vertices this close [m] to the lowest one (along the foot frame's z) belong to the sole.
SOLE_BAND = 5e-3


def _vertices(geometry) -> np.ndarray:
    """(n, 3) vertices of a collision shape in its own frame: a mesh's own, else its bounding box's."""
    if hasattr(geometry, "vertices"):
        try:
            V = np.asarray(geometry.vertices(), dtype=float).reshape(-1, 3)
            if len(V):
                return V
        except (TypeError, RuntimeError):
            pass
    geometry.computeLocalAABB()
    lo, hi = np.asarray(geometry.aabb_local.min_), np.asarray(geometry.aabb_local.max_)
    return np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])


def rectangle(length: float, width: float) -> np.ndarray:
    """(4, 3) corners [m] of a ``length`` (x) by ``width`` (y) sole centred on the foot frame,
    counter-clockwise seen from +z."""
    a, b = 0.5 * length, 0.5 * width
    return np.array([[-a, -b, 0.0], [a, -b, 0.0], [a, b, 0.0], [-a, b, 0.0]])


def sole_from_collision(model: pin.Model, collision: pin.GeometryModel | None, frame_id: int) -> np.ndarray:
    """(4, 3) sole corners [m] in the foot frame, from the collision geometry of the foot's link.

    Args:
        model: the Pinocchio model.
        collision: its collision ``GeometryModel``.
        frame_id: the foot frame.

    Raises:
        InputError: no collision geometry on the foot's link (give the sole's size instead).
    """
    frame = model.frames[frame_id]
    objects = [] if collision is None else [g for g in collision.geometryObjects
                                              if g.parentJoint == frame.parentJoint]
    if not objects:
        raise InputError(f"flat foot {frame.name!r}: its link has no collision geometry to read the sole from; "
                         f"give the sole's size, sole={{{frame.name!r}: (length, width)}} [m]", frame.name)
    fMj = frame.placement.inverse()
    pts = []
    for g in objects:
        M = fMj * g.placement
        pts.append(_vertices(g.geometry) @ M.rotation.T + M.translation)
    P = np.vstack(pts)
    low = P[P[:, 2] <= P[:, 2].min() + SOLE_BAND]
    (x0, y0), (x1, y1) = low[:, :2].min(axis=0), low[:, :2].max(axis=0)
    z = float(P[:, 2].min())
    return np.array([[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]])


def sole_of(model: pin.Model, collision, frame_id: int, size=None) -> np.ndarray:
    """(4, 3) sole corners [m] in the foot frame: a ``(length, width)`` [m] rectangle, or from collision.

    Raises:
        InputError: a malformed or non-positive size, or no collision geometry (see
            :func:`sole_from_collision`).
    """
    if size is None:
        return sole_from_collision(model, collision, frame_id)
    name = model.frames[frame_id].name
    lw = as_float_array(size, f"sole size of {name!r}", (2,))
    if not (lw > 0).all():
        raise InputError(f"sole size of {name!r} must be (length, width) > 0 [m], got {lw.tolist()}", size)
    return rectangle(*lw)
