"""Wright's corrected eq 18 as the equation generator's output for the leg's Xacro: compiled, fast.

:func:`stridyn.symbolic.generated` derives the leg from ``robots/urdf/wright_leg.urdf.xacro`` (root
``e0``, the paper's body frame; tip ``foot``) with symbolic parameters once, and compiles it; the
parameters are the Xacro's arguments (found by :func:`stridyn.symbolic.xacro_args.xacro_parameters`),
so one compiled module serves every :class:`LegParameters`. Only the paper's layout is added here:
the velocity products in its order (``equations.PRODUCTS_CORRECTED``) and G against eq 18's
gravity-direction vector in link-1 components (e13, e11, e12) instead of body components.
"""

from __future__ import annotations

from functools import lru_cache

import numba
import numpy as np

from stridyn.symbolic import generated
from stridyn.symbolic.xacro_args import xacro_parameters
from stridyn.wright.params import BaseMotion, LegParameters

ROOT, TIP = "e0", "foot"


class _Leg:
    def __init__(self, pairs: tuple[tuple[int, int], ...]):
        from stridyn import descriptions

        self.eom = generated("wright", TIP, root=ROOT, parameters="symbolic")
        mapping = xacro_parameters("wright", TIP, root=ROOT)
        keys = list(LegParameters.example().xacro_overrides())
        self.index = np.array([keys.index(mapping[n][0]) for n in self.eom.parameter_names])
        self.sign = np.array([float(mapping[n][1]) for n in self.eom.parameter_names])
        self.perm = np.array([self.eom.products.index(p) for p in pairs])
        self.pairs = np.array(pairs) - 1
        model = descriptions.load("wright").model
        self.R_body_e0 = model.frames[model.getFrameId(ROOT)].placement.rotation.copy()
        self._last: tuple[LegParameters, np.ndarray] | None = None
        self._last_base: tuple[BaseMotion, np.ndarray, np.ndarray] | None = None

    def base(self, base: BaseMotion, world_e0) -> tuple[np.ndarray, np.ndarray]:
        """(R_world_e0, packed (1, 18) root state) for ``base`` (the last one is remembered)."""
        if self._last_base is not None and self._last_base[0] is base:
            return self._last_base[1], self._last_base[2]
        R = np.ascontiguousarray(world_e0(base, self.R_body_e0))
        packed = np.concatenate((R.ravel(), base.omega, base.alpha, base.accel)).reshape(1, 18)
        self._last_base = (base, R, packed)
        return R, packed

    def gp(self, params: LegParameters) -> np.ndarray:
        """[gravity (world, [m/s^2]), parameters] for ``params`` (the last one is remembered)."""
        if self._last is not None and self._last[0] is params:
            return self._last[1]
        values = np.fromiter(params.xacro_overrides().values(), dtype=float)
        gp = np.concatenate([(0.0, 0.0, -params.g), self.sign * values[self.index]])
        self._last = (params, gp)
        return gp


@lru_cache(maxsize=4)
def leg(pairs: tuple[tuple[int, int], ...]) -> _Leg:
    """The compiled leg with B columns in the order of ``pairs`` (derived and compiled on first use,
    then loaded from the on-disk cache)."""
    return _Leg(pairs)


def corrected(params: LegParameters, q: np.ndarray, qd: np.ndarray, base: BaseMotion,
              pairs: tuple[tuple[int, int], ...], world_e0) -> dict[str, np.ndarray]:
    """Eq 18's corrected H, B, G, A, coriolis, gravity and d from the compiled generated code.

    Args:
        params: leg parameters.
        q, qd: (N, 4) joint angles [rad] and rates [rad/s] (C-contiguous float64; finiteness is checked
            by the compiled code, which raises ValueError).
        base: body motion (Euler angles; omega, alpha, accel in e0 components).
        pairs: the velocity products (1-based joint pairs) in the order B's columns should have.
        world_e0: ``world_e0(base, R_body_e0)`` -> (3, 3) e0 to URDF-world components (eq 11).

    Returns:
        H (N,4,4), B (N,4,len(pairs)) in the order of ``pairs``, G (N,4,3) against eq 18's
        gravity-direction vector, that vector (N,3), A (N,4,3), coriolis, gravity, d, spring (N,4) and the
        products (N,len(pairs)).
    """
    lg = leg(pairs)
    f = lg.eom
    # the kernels' explicit signatures take no read-only arrays (a caller's broadcast q, say): copy those
    q, qd = np.require(q, float, ("C", "W")), np.require(qd, float, ("C", "W"))
    R, packed = lg.base(base, world_e0)
    out = f.allocate(q.shape[0], with_B=True)
    f._into(q, qd, packed, lg.gp(params), *out)
    n, m = q.shape[0], len(pairs)
    G, B, gdir, products, spring = np.empty((n, 4, 3)), np.empty((n, 4, m)), np.empty((n, 3)), np.empty((n, m)), \
        np.empty((n, 4))
    _paper_layout(out.G, out.B, lg.perm, lg.pairs, q, qd, R, params.k, G, B, gdir, products, spring)
    return {"H": out.H, "B": B, "G": G, "A": out.A, "coriolis": out.coriolis, "gravity": out.gravity, "d": out.d,
            "gravity_direction": gdir, "products": products, "spring": spring}


@numba.njit(cache=True)
def _paper_layout(G_e0, B_gen, perm, pairs, q, qd, R_world_e0, k, G, B, gdir, products, spring):  # pragma: no cover
    """B's columns and the products in the paper's order; G and the gravity direction in link-1 components
    (e13, e11, e12); the foot spring -k q4 (eq 18).

    Eq 13: e11 = e03, e12 = -S1 e01 + C1 e02, e13 = -C1 e01 - S1 e02, so G_eq18 = G_e0 [e13 e11 e12] and
    the gravity direction is [e13 e11 e12]^T u_e0, u_e0 = R^T (0, 0, -1) the unit vector along gravity.
    """
    u0, u1, u2 = -R_world_e0[2, 0], -R_world_e0[2, 1], -R_world_e0[2, 2]
    for i in range(q.shape[0]):
        c1, s1 = np.cos(q[i, 0]), np.sin(q[i, 0])
        for r in range(4):
            g0, g1, g2 = G_e0[i, r, 0], G_e0[i, r, 1], G_e0[i, r, 2]
            G[i, r, 0] = -c1 * g0 - s1 * g1
            G[i, r, 1] = g2
            G[i, r, 2] = -s1 * g0 + c1 * g1
            for c in range(perm.shape[0]):
                B[i, r, c] = B_gen[i, r, perm[c]]
        for c in range(perm.shape[0]):
            products[i, c] = qd[i, pairs[c, 0]] * qd[i, pairs[c, 1]]
        spring[i, 0] = spring[i, 1] = spring[i, 2] = 0.0
        spring[i, 3] = -k * q[i, 3]
        gdir[i, 0] = -c1 * u0 - s1 * u1
        gdir[i, 1] = u2
        gdir[i, 2] = -s1 * u0 + c1 * u1
