"""Compiled stability margins of many postures on one set of footholds.

The numba kernel (``cache=True``) behind :func:`stridyn.strider.model.stability.margins`: the body
centres' height above the support plane and the signed distances of the body centres' and centres of
mass's ground projections inside the support triangle, as
:func:`stridyn.strider.model.stability.support_plane_height` and ``triangle_margin`` compute them.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from stridyn._jit import JIT as _JIT


@njit(**_JIT)
def _edge_margin(x, y, feet, sign):
    out = np.inf
    for e in range(3):
        n = (e + 1) % 3
        ex, ey = feet[n, 0] - feet[e, 0], feet[n, 1] - feet[e, 1]
        v = (ex * (y - feet[e, 1]) - ey * (x - feet[e, 0])) / math.hypot(ex, ey)
        out = min(out, v)
    return sign * out


@njit(**_JIT)
def _margins(body, com, feet, height, body_margin, com_margin, k):
    ax, ay, az = feet[1, 0] - feet[0, 0], feet[1, 1] - feet[0, 1], feet[1, 2] - feet[0, 2]
    bx, by, bz = feet[2, 0] - feet[0, 0], feet[2, 1] - feet[0, 1], feet[2, 2] - feet[0, 2]
    nx, ny, nz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
    norm = math.sqrt(nx * nx + ny * ny + nz * nz) * (1.0 if nz >= 0 else -1.0)
    nx, ny, nz = nx / norm, ny / norm, nz / norm
    sign = 1.0 if ax * by - ay * bx >= 0 else -1.0
    height[k] = (body[k, 0] - feet[0, 0]) * nx + (body[k, 1] - feet[0, 1]) * ny + (body[k, 2] - feet[0, 2]) * nz
    body_margin[k] = _edge_margin(body[k, 0], body[k, 1], feet, sign)
    com_margin[k] = _edge_margin(com[k, 0], com[k, 1], feet, sign)


@njit(**_JIT)
def support_margins(body, com, feet):
    """Stability margins [m] of n postures on the footholds ``feet`` (3, 3): the body centres' height
    above the support plane (normal toward +Z), and the signed distances of the body centres' and
    the centres of mass's ground projections inside the support triangle (min over its edges), as
    :func:`stridyn.strider.model.stability.support_plane_height` and ``triangle_margin``."""
    n = body.shape[0]
    height, body_margin, com_margin = np.empty(n), np.empty(n), np.empty(n)
    for k in range(n):
        _margins(body, com, feet, height, body_margin, com_margin, k)
    return height, body_margin, com_margin


__all__ = ["support_margins"]
