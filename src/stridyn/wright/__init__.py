"""Wright's four-link walking-vehicle leg: published and corrected equations of motion (eq 18),
their Pinocchio reference, errata, kinematics and simulation."""

from stridyn.wright.params import BaseMotion, LegParameters
from stridyn.wright.equations import LegEquations, eom
from stridyn.wright.reference import reference_eom
from stridyn.wright.model import wright_model

__all__ = ["BaseMotion", "LegParameters", "LegEquations", "eom", "reference_eom", "wright_model"]
