"""What every model of the vehicle shares: its parameters, roller layout and exact roller
profile, wheel mass split, torque inputs, axle friction, errors and work bounds."""

from analytic.core.errors import MecanumError, ParameterError, SimulationError
from analytic.core.forcing import TorqueInput
from analytic.core.layout import LAYOUT_NAMES, NUM_WHEELS, RollerLayout, get_layout
from analytic.core.params import WHEEL_NAMES, VehicleParams
from analytic.core.profiles import TorqueProfile, VectorizedTorque
from analytic.core.rollers import RollerMassProperties, roller_mass_properties, roller_profile
from analytic.core.wheel_mass import WheelMass, wheel_mass

__all__ = [
    "LAYOUT_NAMES",
    "NUM_WHEELS",
    "WHEEL_NAMES",
    "MecanumError",
    "ParameterError",
    "RollerLayout",
    "RollerMassProperties",
    "SimulationError",
    "TorqueInput",
    "TorqueProfile",
    "VectorizedTorque",
    "VehicleParams",
    "WheelMass",
    "get_layout",
    "roller_mass_properties",
    "roller_profile",
    "wheel_mass",
]
