"""Forward displacement across control cycles: follow one solution branch as the readings change.

A state estimator sees the sensed angles change a little each cycle. Instead of solving the whole
polynomial system every time and guessing which of up to 16 poses is the robot, :class:`PoseTracker`
continues the previous estimate: a warm start from the last pose, Gauss-Newton on the
Pinocchio tripod constraints with the new readings locked, and the shared verification pipeline
(:func:`stridyn.strider.forward.verify.verify_batch`). Near a singularity (two branches about to merge) or
when the Newton iteration fails (the branch has vanished) it solves in full and takes the solution
nearest to the prediction, and says so in :attr:`PoseTracker.status` / :attr:`PoseTracker.branch_lost`.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pinocchio as pin

from stridyn._validation import as_float_array, as_positive
from stridyn.errors import InputError, SensingError, SolverError
from stridyn.strider.inverse import wrap_angle
from stridyn.strider.model.pose import BodyPose
from stridyn.strider.forward.sensing import classify, unsensed_pairs
from stridyn.strider.forward.solution import RESIDUAL_TOL, Solution
from stridyn.strider.model.tripod import Tripod
from stridyn.strider.forward.verify import NOISE_TOL, is_redundant, least_squares_step, pattern_constants, verified_solution

#: Below this smallest singular value of the constraint Jacobian (over the unknowns) the tracker
#: double-checks its Newton step against the full solution set ([m], [m/rad]; 5 x SINGULAR_TOL).
TRACK_SINGULAR_TOL = 5e-3
#: Newton iterations per update at most.
TRACK_ITER = 8
#: Largest Newton step [m] + [rad]: keeps a warm start from jumping to another branch.
STEP_LIMIT = 0.1


class PoseTracker:
    """Track one forward-displacement solution of STriDER from control cycle to control cycle.

    Args:
        robot: the :class:`~stridyn.strider.model.robot.Strider`.
        feet: (3, 3) footholds in the ground frame [m] (fixed while tracking).
        unsensed: the unsensed joints, a sequence of (leg, joint) (e.g. ``((1, 2), (2, 3), (3, 4))``);
            an :meth:`update` whose readings cover other joints switches the pattern (a sensor failed or
            came back) and says so in :attr:`status`.
        initial: a :class:`~stridyn.strider.model.pose.BodyPose` (body in the ground frame) to start from: the
            first update takes the solution nearest to it. Without it the first update takes the first
            solution in the solver's order (and :attr:`status` says how many there were).
        residual_tol: largest accepted foot-to-foothold distance [m] on the Pinocchio tripod.
        noise_tol: redundant sensing: largest sensed-angle correction [rad] of the least-squares pose.

    Attributes:
        solution: the last estimate (a :class:`~stridyn.strider.forward.solution.Solution`) or ``None``.
        status: one sentence on the last update ("tracked", "started ...", "branch lost ...", ...).
        branch_lost: True when the last update could not continue the previous branch (it vanished,
            or two solutions were too close to tell apart) and took the nearest solution instead.
        full_solves: how many updates needed the full solution set.

    Raises:
        SensingError: bad ``unsensed``. DegenerateGeometryError: degenerate footholds.
        InputError: bad ``feet`` / ``initial`` / tolerances.
    """

    def __init__(self, robot, feet, unsensed, initial: BodyPose | None = None, *,
                 residual_tol: float = RESIDUAL_TOL, noise_tol: float = NOISE_TOL):
        self.robot = robot
        self.feet = as_float_array(feet, "feet", (3, 3)).copy()
        self.tripod = Tripod(robot, self.feet)
        self.residual_tol = as_positive(residual_tol, "residual_tol")
        self.noise_tol = as_positive(noise_tol, "noise_tol")
        unsensed = tuple(unsensed_pairs(unsensed))         # integers: (1.7, 2.2) is refused, not truncated
        self.pattern = classify({(leg, j): 0.0 for leg in (1, 2, 3) for j in (2, 3, 4) if (leg, j) not in unsensed})
        if initial is not None and not isinstance(initial, BodyPose):
            raise InputError(f"initial must be a BodyPose, got {type(initial).__name__}", initial)
        self.initial = initial
        self.solution: Solution | None = None
        self.status = "not started"
        self.branch_lost = False
        self.full_solves = 0
        self._q: list[np.ndarray] = []            # the last configurations, newest last

    def _set_pattern(self, sensed: Mapping) -> str:
        if set(sensed) == set(self.pattern.sensed):
            return ""
        old = self.pattern.case
        self.pattern = classify({k: 0.0 for k in sensed})
        return f"sensing changed from {old} to {self.pattern.case}; "

    def _prediction(self) -> np.ndarray:
        """The warm start: the previous estimate (a constant-velocity extrapolation would amplify the
        readings' noise, most where the pose is least observed, near a singularity)."""
        return self._q[-1].copy()

    def _full(self, sensed: Mapping, near: np.ndarray | None,
              pose_only: bool = False) -> tuple[Solution, list[Solution]]:
        from stridyn.strider.forward.displacement import forward_displacement

        self.full_solves += 1
        res = forward_displacement(self.robot, sensed, self.feet, residual_tol=self.residual_tol,
                                   noise_tol=self.noise_tol)
        if not res.solutions:
            raise SolverError(f"no pose fits these readings: {res.reason}", res.reason)
        if near is None:
            return res.solutions[0], res.solutions
        # the initial guess is a pose only (its angles are placeholders): compare the body poses then
        dist = (lambda s: _distance(self.robot, s.q, near, 6)) if pose_only else (lambda s: _distance(self.robot, s.q, near))
        ranked = sorted(res.solutions, key=dist)
        return ranked[0], ranked

    def update(self, sensed: Mapping) -> Solution:
        """The estimate for new readings, continuous with the previous one.

        Args:
            sensed: ``{(leg, joint): angle [rad]}`` (>= 6 joints, >= 1 per leg), this cycle's readings.

        Returns:
            the :class:`~stridyn.strider.forward.solution.Solution` on the tracked branch (Pinocchio-verified;
            with redundant sensing the least-squares pose).

        Raises:
            SensingError: invalid readings. SolverError: no pose fits the readings at all (the message
            carries :attr:`ForwardResult.reason`).
        """
        if not isinstance(sensed, Mapping):
            raise SensingError(f"sensed must be a mapping {{(leg, joint): angle [rad]}}, got {sensed!r}", sensed)
        sensed = classify(sensed).sensed                       # keys and finite scalar angles checked
        note = self._set_pattern(sensed)
        self.branch_lost = False
        if self.solution is None:
            near = None
            if self.initial is not None:
                near = self.robot.q_from(self.initial, np.zeros((3, 3)))
            sol, alls = self._full(sensed, near, pose_only=True)
            how = "nearest to the initial pose" if near is not None else "the first (pass initial= to choose)"
            self.status = f"{note}started on {how} of {len(alls)} solutions"
            return self._accept(sol, reset=True)
        pattern = self.pattern if not note else classify(sensed)
        pred = self._prediction()
        idx_q = self.robot.idx_q
        for (leg, j), val in sensed.items():
            pred[idx_q[leg - 1, j - 2]] = val
        if not np.all(np.isfinite(pred)):
            classify(sensed)                                   # raises with the offending reading
        measured = pred[idx_q].copy()
        _, unk_v, cols, mask, _ = pattern_constants(self.robot, pattern)
        q, e, J, res = self._newton(pred, unk_v)
        misfit = 0.0
        evaluated = (e, J)
        if is_redundant(pattern) and res > self.residual_tol:
            misfit = res                                       # noisy redundant readings: least squares
            q = least_squares_step(self.robot, self.tripod, q, measured, mask, cols)
            evaluated = None
        q[idx_q] = wrap_angle(q[idx_q])
        sol = verified_solution(self.robot, self.tripod, q, pattern, measured, residual_tol=self.residual_tol,
                                noise_tol=self.noise_tol, misfit=misfit, evaluated=evaluated)
        if sol is not None and sol.min_singular_value >= TRACK_SINGULAR_TOL:
            self.status = f"{note}tracked"
            return self._accept(sol)
        # near a singularity, or the branch is gone: look at every solution
        near = pred if sol is None else sol.q
        best, ranked = self._full(sensed, pred)
        if sol is None:
            self.branch_lost = True
            self.status = (f"{note}branch lost: the tracked solution vanished (no Newton convergence from the "
                           f"prediction); continued on the nearest of {len(ranked)} solutions, "
                           f"{_distance(self.robot, best.q, pred):.3g} from the prediction")
            return self._accept(best)
        d_pred = [_distance(self.robot, s.q, pred) for s in ranked]
        step = _distance(self.robot, self._q[-1], pred) + _distance(self.robot, sol.q, near)
        if len(ranked) > 1 and d_pred[1] < 3 * max(d_pred[0], 1e-12) and d_pred[1] < 10 * max(step, 1e-6):
            self.branch_lost = True
            self.status = (f"{note}branch lost: near a singularity (sigma_min {best.min_singular_value:.2g}) two "
                           f"solutions are {d_pred[0]:.3g} and {d_pred[1]:.3g} from the prediction; took the nearer")
            return self._accept(best)
        jumped = _distance(self.robot, best.q, sol.q) > 1e-6
        self.status = (f"{note}tracked near a singularity (sigma_min {best.min_singular_value:.2g})"
                       + ("; Newton had jumped to another branch, kept the continuation" if jumped else ""))
        return self._accept(best)

    def _newton(self, q: np.ndarray, cols: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """Gauss-Newton on the Pinocchio tripod constraints over the columns ``cols`` (sensed joints
        locked), steps limited to :data:`STEP_LIMIT`; returns ``(q, e, J, residual [m])`` with the
        errors and Jacobian at the returned ``q``."""
        dv = np.zeros(self.robot.model.nv)
        square = len(cols) == 9
        for it in range(TRACK_ITER + 1):
            e, J = self.tripod.errors_and_jacobian(q)
            res = float(np.sqrt((e.reshape(3, 3) ** 2).sum(axis=1).max()))
            if res <= 1e-13 or it == TRACK_ITER:
                break
            Ju = J[:, cols]
            try:
                step = np.linalg.solve(Ju, -e) if square else np.linalg.lstsq(Ju, -e, rcond=None)[0]
            except np.linalg.LinAlgError:
                step = np.linalg.lstsq(Ju, -e, rcond=None)[0]
            n = float(np.sqrt(step @ step))
            if n > STEP_LIMIT:
                step *= STEP_LIMIT / n
            dv[cols] = step
            q = pin.integrate(self.robot.model, q, dv)
        return q, e, J, res

    def _accept(self, sol: Solution, reset: bool = False) -> Solution:
        self._q = ([] if reset else self._q[-1:]) + [sol.q.copy()]
        self.solution = sol
        return sol

    def __repr__(self) -> str:
        return f"PoseTracker(case={self.pattern.case!r}, status={self.status!r})"


def _distance(robot, q1: np.ndarray, q2: np.ndarray, n: int | None = None) -> float:
    """Distance of two configurations: |Δ pose twist| + |Δ angles| ([m] + [rad]); the first ``n``
    tangent components only (6: the body pose) when given."""
    return float(np.linalg.norm(pin.difference(robot.model, q1, q2)[:n]))


__all__ = ["PoseTracker", "TRACK_SINGULAR_TOL"]
