"""Feet held on their footholds: one Pinocchio anchor constraint per stance foot, 3-D or 6-D.

A point foot is a Pinocchio 4 ``PointAnchorConstraintModel`` between the world (anchor at the
foothold) and the foot frame: its position error is ``foot - foothold`` in the ground frame [m]. A flat
foot (a sole held flat on the ground: position and orientation) is a ``FrameAnchorConstraintModel``,
the 6-D contact (Pinocchio's ``CONTACT_6D``): its error is ``log6(foothold^-1 foot)``, linear [m] then
angular [rad], in the foothold frame. ``getConstraintsJacobian`` (after each constraint's ``calc``)
stacks d(error)/dv of every contact (v: Pinocchio velocity, free flyer in the base frame), 3 rows
per point foot and 6 per flat one. This is the generalisation of STriDER's tripod to any number of
feet and any robot; every solution of :class:`~stridyn.stance.Stance` is polished and verified on it.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin


class Contacts:
    """Contacts of the feet ``frame_ids`` on ``footholds``: point feet, or flat feet where ``flat``.

    Args:
        model: free-flyer Pinocchio model (a private ``data`` is created).
        frame_ids: foot frame ids.
        footholds: (k, 3) footholds in the ground frame [m], one per foot.
        rotations: (k, 3, 3) orientation of each flat foot's foothold (its sole frame) in the ground
            frame; default identity (only the flat feet's are used).
        flat: (k,) True for a 6-D (flat-foot) contact; default all point contacts.

    Attributes:
        dims: (k,) constraint rows of each contact (3 point, 6 flat); ``dim`` their sum.
    """

    def __init__(self, model: pin.Model, frame_ids, footholds: np.ndarray, rotations=None, flat=None):
        self.model = model
        self.data = model.createData()
        self.footholds = np.array(footholds, dtype=float).reshape(-1, 3)
        self.k = len(self.footholds)
        self.rotations = (np.tile(np.eye(3), (self.k, 1, 1)) if rotations is None
                          else np.array(rotations, dtype=float).reshape(self.k, 3, 3))
        self.flat = np.zeros(self.k, dtype=bool) if flat is None else np.array(flat, dtype=bool).reshape(self.k)
        self.dims = np.where(self.flat, 6, 3)
        self.dim = int(self.dims.sum())
        self.constraint_models = pin.StdVec_ConstraintModel()
        self.constraint_datas = pin.StdVec_ConstraintData()
        for fid, point, rot, flat_foot in zip(frame_ids, self.footholds, self.rotations, self.flat):
            frame = model.frames[fid]
            kind = pin.FrameAnchorConstraintModel if flat_foot else pin.PointAnchorConstraintModel
            anchor = kind(model, 0, pin.SE3(rot if flat_foot else np.eye(3), point), frame.parentJoint,
                          frame.placement)
            self.constraint_models.append(pin.ConstraintModel(anchor))
        for cm in self.constraint_models:
            self.constraint_datas.append(cm.createData())
        # references into the std::vector elements: taken once the vectors stop growing (iterating the
        # bound vectors on every call costs more than the Pinocchio work itself)
        self._anchors = [cd.extract() for cd in self.constraint_datas]
        self._pairs = list(zip(self.constraint_models, self.constraint_datas))

    def _calc(self, q: np.ndarray, jacobians: bool) -> None:
        if jacobians:
            pin.computeJointJacobians(self.model, self.data, q)  # also the forward kinematics
        else:
            pin.forwardKinematics(self.model, self.data, q)
        model, data = self.model, self.data
        for cm, cd in self._pairs:
            cm.calc(model, data, cd)

    def errors(self, q) -> np.ndarray:
        """(rows, 3) constraint errors: per point foot one row, foot - foothold in the ground frame [m];
        per flat foot two, the linear [m] and angular [rad] parts of ``log6(foothold^-1 foot)`` (foothold
        frame)."""
        self._calc(np.asarray(q, dtype=float), False)
        return np.concatenate([a.constraint_position_error for a in self._anchors]).reshape(-1, 3)

    def residual(self, q) -> float:
        """Largest distance [m] of a foot from its foothold at configuration ``q`` (for a flat foot also its
        sole's rotation angle [rad] from the foothold orientation)."""
        return float(np.linalg.norm(self.errors(q), axis=1).max())

    def errors_and_jacobian(self, q) -> tuple[np.ndarray, np.ndarray]:
        """Stacked errors (dim,) ([m], [rad] for flat feet) and the constraint Jacobian (dim, nv) at ``q``."""
        e, J = np.empty(self.dim), np.empty((self.dim, self.model.nv))
        self.errors_and_jacobian_into(np.asarray(q, dtype=float), e, J)
        return e, J

    def errors_and_jacobian_into(self, q: np.ndarray, e: np.ndarray, J: np.ndarray) -> None:
        """:meth:`errors_and_jacobian` written into ``e`` (dim,) and ``J`` (dim, nv) (a verification
        loop's preallocated rows; ``q`` a float64 (nq,) array, not validated)."""
        self._calc(q, True)
        i = 0
        for a, d in zip(self._anchors, self.dims):
            e[i:i + d] = a.constraint_position_error
            i += d
        J[:] = pin.getConstraintsJacobian(self.model, self.data, self.constraint_models, self.constraint_datas)

    def center_of_mass(self, q) -> np.ndarray:
        """(3,) whole-robot centre of mass in the ground frame [m] at ``q``."""
        return pin.centerOfMass(self.model, self.data, np.asarray(q, dtype=float)).copy()

    def solve(self, q0, unknown_v, *, tol: float = 1e-14, max_iter: int = 12,
              step_limit: float = 0.5) -> tuple[np.ndarray, float]:
        """Gauss-Newton on the contact constraints, moving only the velocity columns ``unknown_v``.

        The least-squares step (``lstsq``) makes this the Gauss-Newton iteration of the sum of squared
        foot errors: with redundant, noisy sensing it converges to the least-squares configuration.

        Args:
            q0: start configuration (nq,).
            unknown_v: v indices that may move (free flyer 0..5, unsensed joints); the others stay locked.
            tol: stop when the largest foot error is below this [m].
            max_iter: iteration limit.
            step_limit: largest step norm per iteration (keeps far starts on their branch).

        Returns:
            ``(q, residual [m])``.
        """
        q, res, _ = self.gauss_newton(q0, unknown_v, tol=tol, max_iter=max_iter, step_limit=step_limit,
                                      stop_on_stall=True)
        return q, res

    def gauss_newton(self, q0, unknown_v, *, tol: float, max_iter: int, step_limit: float,
                     stop_on_stall: bool) -> tuple[np.ndarray, float, int]:
        """The Gauss-Newton iteration of :meth:`solve` (``stop_on_stall``: also stop once the error
        stops shrinking, for least-squares solutions); returns ``(q, residual [m], iterations)``."""
        q = np.array(q0, dtype=float)
        cols = np.asarray(unknown_v, dtype=int)
        dv = np.zeros(self.model.nv)
        prev = res = np.inf
        for it in range(max_iter + 1):
            e, J = self.errors_and_jacobian(q)
            res = float(np.sqrt((e.reshape(-1, 3) ** 2).sum(axis=1).max()))
            # exact solutions stop at tol; least-squares ones once the error stops shrinking
            if res <= tol or it == max_iter or stop_on_stall and res > prev * (1 - 1e-9) and res > 1e-9:
                return q, res, it
            prev = res
            step = np.linalg.lstsq(J[:, cols], -e, rcond=None)[0]
            n = np.linalg.norm(step)
            if n > step_limit:
                step *= step_limit / n
            dv[:] = 0.0
            dv[cols] = step
            q = pin.integrate(self.model, q, dv)
        return q, res, max_iter
