"""Analytic forward displacement of STriDER for every sensing case of paper §3.2.

The unsensed joint angles are found in closed or polynomial form (circle-circle, circle-sphere /
torus / annulus, the degree-16 polynomial of 2-2-2), for any choice of unsensed joints over the legs;
:func:`stridyn.strider.forward.verify.finalize` then recovers and verifies the body poses.
``forward_displacement(..., method="analytic")`` calls :func:`solve`; :func:`forward_displacement_batch`
solves many poses of one sensing pattern at once (a state estimator's per-cycle call).
"""

from stridyn.strider.forward.analytic.batch import forward_displacement_batch
from stridyn.strider.forward.analytic.cases import CANDIDATE_TOL, Candidates, solve


def supports(pattern) -> bool:
    """Every valid sensing pattern has an analytic solution here."""
    return pattern.case in ("3-3-3", "3-3-2", "3-3-1", "3-2-2", "3-2-1", "2-2-2")


__all__ = ["solve", "supports", "Candidates", "CANDIDATE_TOL", "forward_displacement_batch"]
