"""The prescribed motion of a leg's root (the body): attitude, angular velocity and acceleration,
linear acceleration; one state or a batch."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from stridyn._validation import as_float_array
from stridyn.errors import InputError


@dataclass(frozen=True)
class BaseState:
    """Motion of the root frame (the body the leg hangs on).

    Args:
        rotation: (3, 3) or (N, 3, 3), maps root-frame components to world components (orthonormal).
        omega: angular velocity of the root, root-frame components, (3,) or (N, 3) [rad/s].
        alpha: its angular acceleration d omega/dt, root-frame components [rad/s^2].
        accel: classical linear acceleration of the root frame origin (second time derivative of its
            world position), root-frame components [m/s^2].

    All four are stored with one leading axis M (1, or the batch size N), and packed row by row in
    ``packed`` (M, 18) = [R row-major, omega, alpha, accel], the generated code's input. ``BaseState()``
    is a root at rest with the identity attitude.

    Raises:
        InputError: wrong shapes, non-finite values, batch sizes that differ, or a rotation that is not
            orthonormal with determinant +1 (to 1e-6).
    """

    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    omega: np.ndarray = field(default_factory=lambda: np.zeros(3))
    alpha: np.ndarray = field(default_factory=lambda: np.zeros(3))
    accel: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self):
        R = as_float_array(self.rotation, "rotation", (3, 3), batch=True)
        vecs = {name: as_float_array(getattr(self, name), name, (3,), batch=True)
                for name in ("omega", "alpha", "accel")}
        if R.ndim > 3 or any(v.ndim > 2 for v in vecs.values()):
            raise InputError(f"BaseState takes one leading batch axis, got rotation {R.shape} and "
                             f"{ {k: v.shape for k, v in vecs.items()} }", R.shape)
        arrays = {"rotation": R.reshape(-1, 3, 3), **{k: v.reshape(-1, 3) for k, v in vecs.items()}}
        sizes = {k: v.shape[0] for k, v in arrays.items()}
        m = max(sizes.values())
        if any(s not in (1, m) for s in sizes.values()):
            raise InputError(f"BaseState batch sizes differ: {sizes}", sizes)
        err = np.abs(np.einsum("nji,njk->nik", arrays["rotation"], arrays["rotation"]) - np.eye(3)).max()
        det = np.linalg.det(arrays["rotation"])
        if err > 1e-6 or (det < 0).any():
            raise InputError(f"rotation must be orthonormal with det +1 (maps root to world components); "
                             f"R^T R - I is off by {err:.3g}, det {det.min():.6g}: {R.tolist()}", R)
        for k, v in arrays.items():
            v = np.ascontiguousarray(np.broadcast_to(v, (m,) + v.shape[1:]))
            object.__setattr__(self, k, v)
        packed = np.concatenate([self.rotation.reshape(m, 9), self.omega, self.alpha, self.accel], axis=1)
        object.__setattr__(self, "packed", np.ascontiguousarray(packed))

    @property
    def size(self) -> int:
        """Leading batch size M (1 for a single state)."""
        return self.rotation.shape[0]

    def __repr__(self) -> str:
        return f"BaseState(M={self.size}, omega={self.omega[0].tolist()}, alpha={self.alpha[0].tolist()}, " \
               f"accel={self.accel[0].tolist()})"
