"""Wright's four-link walking-vehicle leg: published and corrected equations of motion (eq 18),
their Pinocchio reference, errata, kinematics and simulation."""

from stridyn.wright.params import BaseMotion, LegParameters

__all__ = ["BaseMotion", "LegParameters"]
