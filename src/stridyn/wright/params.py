"""Parameters of Wright's four-link leg and of the vehicle-body motion it rides on.

The leg (Wright, "Derivation of Equations of Motion for a Four Link Robotic Leg for Walking
Vehicle") has links 1-4: link i runs along its frame axis e_i1 with length ``L[i]`` and centre of
mass at distance ``xc[i]`` from joint i-1 on that axis, principal moments of inertia about its CM in
its own frame (e_i1, e_i2, e_i3). The paper gives no numbers; :meth:`LegParameters.example` is a
plausible 1.2 m-class walking-vehicle leg chosen for stridyn (see ``docs/wright.md``), and the same
numbers are the defaults of ``robots/urdf/wright_leg.urdf.xacro``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from stridyn._validation import as_angles, as_float_array
from stridyn.errors import ParameterError


def _box_inertia(m: float, length: float, width: float, height: float) -> tuple[float, float, float]:
    """Principal moments [kg m^2] of a solid box, length along axis 1."""
    return (m * (width**2 + height**2) / 12, m * (length**2 + height**2) / 12, m * (length**2 + width**2) / 12)


@dataclass(frozen=True)
class LegParameters:
    """Geometry, inertia and foot spring of the four-link leg.

    Args:
        L: link lengths ``(L1, L2, L3, L4)`` [m], each > 0.
        xc: CM positions ``(x_C1, ..., x_C4)`` along each link's e_i1 axis from its proximal joint [m].
        m: link masses ``(m1, ..., m4)`` [kg], each > 0.
        inertia: shape (4, 3); row i = principal moments ``(I_i,11, I_i,22, I_i,33)`` of link i about
            its CM in its link frame [kg m^2]; each > 0 and satisfying the triangle inequality.
        k: foot-spring stiffness [N m/rad], >= 0 (the spring torque is ``-k q4``, eq 18).
        X0: shoulder-joint position relative to the body CM, in body components e0 [m].
        g: gravitational acceleration magnitude [m/s^2], >= 0.

    Raises:
        ParameterError: non-finite values, wrong shapes, non-positive masses or lengths, negative
            k or g, non-physical inertias.
    """

    L: np.ndarray
    xc: np.ndarray
    m: np.ndarray
    inertia: np.ndarray
    k: float = 0.0
    X0: np.ndarray = field(default_factory=lambda: np.zeros(3))
    g: float = 9.81

    def __post_init__(self):
        def arr(name, shape):
            try:
                return as_float_array(getattr(self, name), name, shape)
            except ParameterError:
                raise
            except Exception as exc:  # InputError -> ParameterError, same message
                raise ParameterError(str(exc), getattr(self, name)) from None

        L, xc, m = arr("L", (4,)), arr("xc", (4,)), arr("m", (4,))
        inertia, X0 = arr("inertia", (4, 3)), arr("X0", (3,))
        k, g = float(arr("k", ())), float(arr("g", ()))
        for name, val in (("L", L), ("m", m)):
            bad = np.flatnonzero(val <= 0)
            if bad.size:
                raise ParameterError(f"{name}[{bad[0] + 1}] must be > 0, got {float(val[bad[0]])!r} ({name}={val.tolist()})",
                                     val)
        bad = np.argwhere(inertia <= 0)
        if bad.size:
            i, j = bad[0]
            raise ParameterError(f"inertia of link {i + 1} must be positive definite, got moment {float(inertia[i, j])!r} "
                                 f"(row {inertia[i].tolist()})", inertia)
        for i, (a, b, c) in enumerate(inertia):
            if a > b + c or b > a + c or c > a + b:
                raise ParameterError(
                    f"inertia of link {i + 1} {inertia[i].tolist()} violates the triangle inequality "
                    "(no rigid body has these principal moments)", inertia[i])
        if k < 0:
            raise ParameterError(f"k (foot-spring stiffness) must be >= 0, got {k!r}", k)
        if g < 0:
            raise ParameterError(f"g must be >= 0 (the gravity direction is fixed by eq 18), got {g!r}", g)
        for name, val in (("L", L), ("xc", xc), ("m", m), ("inertia", inertia), ("X0", X0)):
            val.setflags(write=False)
            object.__setattr__(self, name, val)
        object.__setattr__(self, "k", k)
        object.__setattr__(self, "g", g)

    @classmethod
    def example(cls) -> LegParameters:
        """stridyn's documented default leg (an assumption: the paper gives no numbers).

        Links 0.08 / 0.42 / 0.36 / 0.12 m, aluminium-box-like masses 0.6 / 1.6 / 1.2 / 0.3 kg with CMs
        slightly proximal of mid-link (0.035 / 0.19 / 0.16 / 0.05 m), box inertias (cross-sections
        6x5, 5x4, 4x3, 3x2.5 cm), foot spring 40 N m/rad, shoulder 0.25 m forward (e01), 0.10 m to the
        side (e02) and 0.15 m below (e03, the axis the equations treat as vertical, pointing down; see
        ``docs/wright.md``) the body CM.

        The numbers avoid coincidences (no two lengths equal, no square cross-section, no CM at
        mid-link) so that every published entry the errata call wrong is wrong for this leg too: with
        L2 = L3, for instance, the misprinted gamma24 of h22 equals the correct gamma22 and the
        published H would agree with Pinocchio (``tests/wright/test_params.py`` checks this).
        """
        L = np.array([0.08, 0.42, 0.36, 0.12])
        m = np.array([0.6, 1.6, 1.2, 0.3])
        xc = np.array([0.035, 0.19, 0.16, 0.05])
        sections = [(0.06, 0.05), (0.05, 0.04), (0.04, 0.03), (0.03, 0.025)]
        inertia = np.array([_box_inertia(mi, li, w, h) for mi, li, (w, h) in zip(m, L, sections)])
        return cls(L=L, xc=xc, m=m, inertia=inertia, k=40.0, X0=np.array([0.25, 0.10, 0.15]), g=9.81)

    @classmethod
    def random(cls, rng: np.random.Generator) -> LegParameters:
        """A random physically valid parameter set (for tests and errata sampling)."""
        L = rng.uniform(0.05, 0.6, 4)
        m = rng.uniform(0.1, 3.0, 4)
        xc = L * rng.uniform(0.1, 0.9, 4)
        dims = rng.uniform(0.01, 0.08, (4, 2))
        inertia = np.array([_box_inertia(mi, li, w, h) for mi, li, (w, h) in zip(m, L, dims)])
        return cls(L=L, xc=xc, m=m, inertia=inertia, k=float(rng.uniform(0, 80)),
                   X0=rng.uniform(-0.3, 0.3, 3), g=9.81)

    def xacro_overrides(self) -> dict[str, float]:
        """The ``robots/urdf/wright_leg.urdf.xacro`` arguments that build this leg."""
        out: dict[str, float] = {}
        for i in range(4):
            n = i + 1
            out[f"L{n}"] = float(self.L[i])
            out[f"xc{n}"] = float(self.xc[i])
            out[f"m{n}"] = float(self.m[i])
            for j, ax in enumerate(("11", "22", "33")):
                out[f"I{n}_{ax}"] = float(self.inertia[i, j])
        out.update(k=self.k, X0_1=float(self.X0[0]), X0_2=float(self.X0[1]), X0_3=float(self.X0[2]))
        return out


@dataclass(frozen=True)
class BaseMotion:
    """Motion of the vehicle body the leg is mounted on (the source of the disturbance d, eqs 25-39).

    Args:
        euler: Euler angles ``(psi, theta, phi)`` of eq 11 [rad] (body frame e0 relative to inertial E).
        omega: body angular velocity omega_0, components in body frame e0 [rad/s].
        alpha: its time derivative alpha_0 = d omega_0 / dt, components in e0 [rad/s^2].
        accel: acceleration d^2 R_0 / dt^2 of the body CM, components in body frame e0 [m/s^2].

    A body at rest and level is ``BaseMotion()`` (all zeros); functions also accept ``None`` for it.
    """

    euler: np.ndarray = field(default_factory=lambda: np.zeros(3))
    omega: np.ndarray = field(default_factory=lambda: np.zeros(3))
    alpha: np.ndarray = field(default_factory=lambda: np.zeros(3))
    accel: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self):
        for name in ("euler", "omega", "alpha", "accel"):
            val = (as_angles if name == "euler" else as_float_array)(getattr(self, name), name, (3,))
            val.setflags(write=False)
            object.__setattr__(self, name, val)

    @classmethod
    def random(cls, rng: np.random.Generator) -> BaseMotion:
        """A random body motion (for tests and errata sampling): Euler angles uniform in [-pi, pi) [rad],
        omega ~ N(0, 1) [rad/s], alpha ~ N(0, 2) [rad/s^2], accel ~ N(0, 3) [m/s^2], body components."""
        return cls(euler=rng.uniform(-np.pi, np.pi, 3), omega=rng.normal(0, 1.0, 3),
                   alpha=rng.normal(0, 2.0, 3), accel=rng.normal(0, 3.0, 3))

    @classmethod
    def resolve(cls, base: BaseMotion | None) -> BaseMotion:
        """``base`` itself, or a body at rest and level for ``None``."""
        if base is None:
            return cls()
        if not isinstance(base, cls):
            raise ParameterError(f"base must be a BaseMotion or None, got {base!r}", base)
        return base

    @property
    def at_rest(self) -> bool:
        """True when omega, alpha and accel are all zero (Euler angles may be non-zero)."""
        return not (self.omega.any() or self.alpha.any() or self.accel.any())
