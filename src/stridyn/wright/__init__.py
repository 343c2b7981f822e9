"""Wright's four-link walking-vehicle leg: published and corrected equations of motion (eq 18),
their Pinocchio reference, errata, kinematics and simulation."""

from stridyn.wright.params import BaseMotion, LegParameters
from stridyn.wright.equations import LegEquations, eom
from stridyn.wright.reference import reference_eom
from stridyn.wright.model import wright_model
from stridyn.wright.kinematics import (IKResult, IKSolutions, SingularityWarning, foot_angle, foot_jacobian, foot_orientation,
                                       foot_position, inverse_kinematics, inverse_kinematics_all)
from stridyn.wright.ik_errata import ik_errata_records
from stridyn.wright.simulation import SimulationResult, simulate, total_energy
from stridyn.wright.trajectory import BodyTrajectory, Harmonic, Sampled, Stride, joint_motion
from stridyn.wright.control import TrackingResult, track
from stridyn.wright.design import optimise, required_torques, torque_envelope

__all__ = ["BaseMotion", "LegParameters", "LegEquations", "eom", "reference_eom", "wright_model",
           "IKResult", "IKSolutions", "SingularityWarning", "foot_angle", "foot_jacobian", "foot_orientation", "foot_position",
           "inverse_kinematics", "inverse_kinematics_all", "ik_errata_records", "SimulationResult", "simulate",
           "total_energy", "BodyTrajectory", "Harmonic", "Sampled", "Stride", "joint_motion", "TrackingResult", "track",
           "optimise", "required_torques", "torque_envelope"]
