"""Bad inputs of the noise-aware STriDER forward displacement: least squares, covariance, tracker."""

import functools

import numpy as np

from bad_input_cases import Case
from stridyn.errors import InputError, SensingError, SolverError


@functools.lru_cache(maxsize=1)
def _robot():
    from stridyn.strider import Strider

    return Strider()


def _stance():
    from stridyn.strider import PAPER_FEET, PAPER_POSE, inverse_displacement

    return PAPER_POSE, PAPER_FEET, inverse_displacement(_robot(), PAPER_POSE, PAPER_FEET)


def _forward(**kw):
    from stridyn.strider import forward_displacement, sensed_from_angles

    _, feet, th = _stance()
    return lambda: forward_displacement(_robot(), sensed_from_angles(th, ((3, 4),)), feet, **kw)


def _solution():
    from stridyn.strider import forward_displacement, sensed_from_angles

    _, feet, th = _stance()
    return forward_displacement(_robot(), sensed_from_angles(th, ((1, 2), (2, 3), (3, 4))), feet).solutions[0]


def _tracker(unsensed=((1, 2), (2, 3), (3, 4)), **kw):
    from stridyn.strider import PoseTracker

    _, feet, _ = _stance()
    return lambda: PoseTracker(_robot(), kw.pop("feet", feet), unsensed, **kw)


def _update(sensed):
    from stridyn.strider import PoseTracker

    _, feet, _ = _stance()
    return lambda: PoseTracker(_robot(), feet, ((1, 2), (2, 3), (3, 4))).update(sensed)


def _warm_update(change):
    """A tracker started on the paper's readings, then updated with some of them replaced by ``change`` (the
    warm-started Newton path)."""
    from stridyn.strider import PoseTracker, sensed_from_angles

    def call():
        _, feet, th = _stance()
        sensed = sensed_from_angles(th, ((1, 2), (2, 3), (3, 4)))
        tracker = PoseTracker(_robot(), feet, ((1, 2), (2, 3), (3, 4)))
        tracker.update(sensed)
        return tracker.update({**sensed, **change})
    return call


def _impossible():
    from stridyn.strider import PoseTracker, sensed_from_angles

    _, feet, th = _stance()
    far = feet.copy()
    far[2] += np.array([10.0, 0.0, 0.0])
    return PoseTracker(_robot(), far, ((1, 2), (2, 3), (3, 4))).update(sensed_from_angles(th, ((1, 2), (2, 3), (3, 4))))


def _covariance(jac=None, mask=None, sigma=1e-3):
    from stridyn.strider.forward.sensitivity import pose_covariance

    return lambda: pose_covariance(np.zeros((9, 15)) if jac is None else jac,
                                   np.ones((3, 3), bool) if mask is None else mask, sigma)


CASES = [
    Case("strider.forward.noise-tol", _forward(noise_tol=-0.01), InputError, "noise_tol"),
    Case("strider.forward.noise-tol-nan", _forward(noise_tol=float("nan")), InputError, "nan"),
    Case("strider.batch.least-squares-kinematic", lambda: __import__("stridyn.strider", fromlist=["x"])
         .forward_displacement_batch(_robot(), {(l, j): np.zeros(2) for l in (1, 2, 3) for j in (2, 3, 4)},
                                     _stance()[1], least_squares=True), InputError, "least_squares"),
    Case("strider.solution.covariance-sigma", lambda: _solution().covariance(-1.0), InputError, "-1.0"),
    Case("strider.covariance.jacobian-shape", _covariance(jac=np.zeros((9, 14))), InputError, "(9, 14)"),
    Case("strider.covariance.mask-shape", _covariance(mask=np.ones(9, bool)), InputError, "(9,)"),
    Case("strider.covariance.sigma-inf", _covariance(sigma=float("inf")), InputError, "inf"),
    Case("strider.tracker.unsensed-leg", _tracker(unsensed=((1, 2), (1, 3), (1, 4))), SensingError, "leg 1"),
    Case("strider.tracker.unsensed-type", _tracker(unsensed=5), SensingError, "5"),
    Case("strider.tracker.initial-type", _tracker(initial=np.eye(4)), InputError, "ndarray"),
    Case("strider.tracker.feet-shape", _tracker(feet=np.zeros((2, 3))), InputError, "(2, 3)"),
    Case("strider.tracker.residual-tol", _tracker(residual_tol=0.0), InputError, "residual_tol"),
    Case("strider.tracker.update-not-a-mapping", _update([0.1] * 6), SensingError, "[0.1"),
    Case("strider.tracker.update-too-few", _update({(1, 3): 0.1, (1, 4): 0.1, (2, 2): 0.1}), SensingError, "3"),
    Case("strider.tracker.no-pose", _impossible, SolverError, "out of reach"),
    # found by the API sweep (tests/test_api_bad_shapes.py)
    Case("strider.tracker.unsensed-inf", _tracker(unsensed=((1, 2), (2, 3), (3, float("inf")))), SensingError, "inf"),
    Case("strider.tracker.update-vector-reading", _warm_update({(1, 3): np.array([0.1, 0.2])}), SensingError, "(1, 3)"),
]
