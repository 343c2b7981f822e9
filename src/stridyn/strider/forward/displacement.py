"""Forward displacement of STriDER: body pose(s) from sensed joint angles and known footholds (§3.2).

The dispatch between the methods: ``"3-3-3"`` (closed form, eqs 9-10), ``"analytic"``
(:mod:`stridyn.strider.forward.analytic`, every case) and ``"numeric"`` (multi-start, any pattern,
:mod:`stridyn.strider.forward.numeric`). The closed form and the analytic method run the batch pipeline with
N = 1 (:func:`~stridyn.strider.forward.analytic.batch.forward_displacement_batch`), the numeric one its own
candidates through the same verification (:mod:`stridyn.strider.forward.verify`); result types are in
:mod:`stridyn.strider.forward.solution`.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from stridyn._validation import as_count, as_float_array, as_positive, check_option
from stridyn.errors import InputError, SensingError
from stridyn.strider.forward import numeric
from stridyn.strider.forward.analytic.batch import explain, forward_displacement_batch
from stridyn.strider.forward.sensing import SensingPattern, classify
from stridyn.strider.model.pose import triangle_frame
from stridyn.strider.forward.solution import (DUPLICATE_TOL, RESIDUAL_TOL, SINGULAR_TOL, ForwardResult,  # noqa: F401
                                      Solution, representatives)
from stridyn.strider.forward.verify import (LS_CANDIDATE_TOL, NOISE_TOL, finalize, finalize_batch,  # noqa: F401
                                    is_redundant, tripod_for, verify_batch)

METHODS = ("auto", "numeric", "analytic", "3-3-3")


def closed_form_333(robot, pattern: SensingPattern) -> np.ndarray:
    """The single candidate of 3-3-3 sensing: all nine angles as sensed, (1, 3, 3) [rad] (eqs 9-10
    then give the pose in :func:`finalize`)."""
    if pattern.case != "3-3-3":
        raise SensingError(f"method '3-3-3' needs all nine joints sensed, got case {pattern.case}", pattern.case)
    th = np.zeros((1, 3, 3))
    for (leg, j), val in pattern.sensed.items():
        th[0, leg - 1, j - 2] = val
    return th


def forward_displacement(robot, sensed, feet, *, method: str = "auto", residual_tol: float = RESIDUAL_TOL,
                         grid: int | None = None, least_squares: bool | None = None,
                         noise_tol: float = NOISE_TOL) -> ForwardResult:
    """Body pose(s) of STriDER from sensed joint angles, feet fixed on known footholds.

    Args:
        robot: the :class:`~stridyn.strider.model.robot.Strider`.
        sensed: ``{(leg, joint): angle [rad]}``, leg in {1, 2, 3}, joint in {2, 3, 4}; >= 6 joints,
            >= 1 per leg.
        feet: (3, 3) footholds P_1..P_3 in the ground frame [m].
        method: ``"auto"`` (3-3-3 closed form, else analytic where available, else numeric),
            ``"numeric"``, ``"analytic"`` or ``"3-3-3"``.
        residual_tol: largest accepted foot-to-foothold distance [m] of a solution on the Pinocchio
            tripod constraints (default :data:`RESIDUAL_TOL`, 1e-10 m). Every method uses it: the
            analytic solver keeps roots that miss the foothold distances by at most this
            (``analytic.solve(tol=)``), the numeric one minima of the side-length errors up to it, and
            :func:`finalize` verifies against it. Raise it (e.g. 1e-3 m) for noisy redundant sensing
            (3-3-3, 3-3-2, 3-3-1, 3-2-2), where no pose fits every sensed angle exactly: the
            least-squares poses within it are then returned (with ``least_squares=False``).
        grid: numeric method only: starts per unsensed-angle axis (default
            :data:`stridyn.strider.forward.numeric.GRID`); ``grid ** n_unsensed`` may not exceed
            :data:`stridyn.strider.forward.numeric.MAX_STARTS` (10⁵).
        least_squares: with redundant sensing (more than six sensed joints, noisy readings have no
            exact pose) return the pose nearest to the readings: the configuration on the tripod
            constraints that changes the sensed angles least (``Solution.correction`` [rad]; the
            readings' foot misfit is ``Solution.misfit`` [m]). Default ``None``: for redundant sensing,
            the readings are first solved as exact (to ``residual_tol``) and the least-squares pass runs
            only if no candidate fits them; off otherwise (where it changes nothing).
        noise_tol: least-squares mode: largest sensed-angle correction [rad] a pose may need (default
            :data:`~stridyn.strider.forward.verify.NOISE_TOL`, 1°); readings further from every pose give no
            solution, and ``reason`` says by how much they are inconsistent.

    Returns:
        The :class:`ForwardResult`; with no solutions its ``reason`` says why (footholds out of reach,
        inconsistent readings, or the residual of the best rejected candidate).

    Raises:
        SensingError: invalid sensing (or a method that cannot handle the pattern).
        DegenerateGeometryError: coincident or collinear footholds.
        UnknownOptionError: bad ``method``.
        InputError: ``residual_tol`` not > 0, ``grid`` not an integer >= 2 or above its cap, bad ``feet``.
    """
    check_option(method, "method", METHODS)
    residual_tol = as_positive(residual_tol, "residual_tol")
    noise_tol = as_positive(noise_tol, "noise_tol")
    if grid is not None and (isinstance(grid, bool) or not isinstance(grid, (int, np.integer)) or grid < 2):
        raise InputError(f"grid must be an integer >= 2 (starts per unsensed-angle axis), got {grid!r}", grid)
    pattern = classify(sensed)
    if grid is not None and method == "numeric":
        n_unknown = max(1, 9 - pattern.n_sensed)          # grid ** n_unknown starts, each a Newton solve
        cap = numeric.max_grid(n_unknown)
        as_count(grid, "grid", low=2, cap=cap, what=f"for {n_unknown} unsensed angle(s) ({cap}**{n_unknown} <= "
                                                   f"{numeric.MAX_STARTS} starts)")
    feet = as_float_array(feet, "feet", (3, 3))
    triangle_frame(feet)             # rejects degenerate footholds here, before any stage runs
    ls = is_redundant(pattern) if least_squares is None else bool(least_squares)
    if method == "auto":
        method = "3-3-3" if pattern.case == "3-3-3" else "analytic"
    if method == "3-3-3":
        closed_form_333(robot, pattern)                                 # checks the pattern
    if method in ("3-3-3", "analytic"):
        # the batch pipeline with N = 1: one implementation for one pose and for many
        res = forward_displacement_batch(robot, (list(pattern.sensed), np.array([list(pattern.sensed.values())])), feet,
                                         verify="pinocchio", residual_tol=residual_tol, least_squares=least_squares,
                                         noise_tol=noise_tol, pattern=pattern)[0]
        return dataclasses.replace(res, method=method)
    # as the analytic path: exact readings first; with least squares only when none fits them
    passes = [False, True] if ls and least_squares is None else [ls]
    for refine in passes:
        accept = max(residual_tol, LS_CANDIDATE_TOL) if refine else residual_tol
        cands, nearest = numeric.find_roots(robot, pattern, feet, grid=grid, accept=accept, with_nearest=True)
        sols, rejected = verify_batch(robot, pattern, feet[None], cands, np.zeros(len(cands), dtype=int),
                                      tripod=tripod_for(robot, feet), residual_tol=residual_tol, least_squares=refine,
                                      noise_tol=noise_tol)
        if sols[0]:
            break
    reason = None if sols[0] else explain(robot, pattern, feet, rejected[0], None, nearest, least_squares=ls,
                                          residual_tol=residual_tol, noise_tol=noise_tol)
    return ForwardResult(pattern.case, pattern.subcase, sols[0], None, method, pattern, reason)
