"""The reduced (3-DOF) Lin & Shih model of a four-mecanum-wheeled vehicle, as printed and
corrected, integrated in numpy over a batch of vehicles."""

from analytic.errors import MecanumError, ParameterError, SimulationError
from analytic.params import NUM_WHEELS, WHEEL_NAMES, VehicleParams

__all__ = [
    "NUM_WHEELS",
    "WHEEL_NAMES",
    "MecanumError",
    "ParameterError",
    "SimulationError",
    "VehicleParams",
]
