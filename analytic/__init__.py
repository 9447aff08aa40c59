"""The reduced (3-DOF) Lin & Shih model of a four-mecanum-wheeled vehicle, as printed and
corrected, integrated in numpy over a batch of vehicles; the rigid finite-roller model
(:mod:`analytic.finite_rollers`) that both it and the contact model are measured against;
and path tracking designed on the reduced model (desired paths, inverse dynamics, the
controllers of :mod:`analytic.tracking.control`, closed loops on reduced plants).

This namespace holds what a user needs; the building blocks (body-frame matrices, the
friction update, the roller terms) stay importable from their modules."""

from analytic.core.errors import MecanumError, ParameterError, SimulationError
from analytic.core.layout import LAYOUT_NAMES, RollerLayout, get_layout
from analytic.core.params import NUM_WHEELS, WHEEL_NAMES, VehicleParams
from analytic.core.profiles import TorqueProfile, VectorizedTorque
from analytic.core.rollers import RollerMassProperties, roller_mass_properties, roller_profile
from analytic.core.wheel_mass import WheelMass, wheel_mass
from analytic.finite_rollers import (
    EnergyBooks,
    FiniteRollerPlant,
    FiniteRollerRun,
    RollerSpinStart,
    simulate_finite_rollers,
)
from analytic.modes import (
    MODE_NAMES,
    MODES,
    Mode,
    ModeEffect,
    ModeRecord,
    get_mode,
    mode_effect,
    mode_effects,
    run_modes,
)
from analytic.reduced.energy import EnergyBalance, energy_balance, kinetic_energy
from analytic.reduced.forms import FORMS, ModelForm, get_form
from analytic.reduced.integrate import TorqueInput, simulate
from analytic.reduced.kinematics import (
    JacobianRank,
    WheelAngles,
    forward_kinematics,
    inverse_kinematics,
    jacobian,
    jacobian_rank,
    wheel_angles,
)
from analytic.reduced.plant import ReducedPlant
from analytic.reduced.trajectory import Trajectory
from analytic.tracking.inverse_dynamics import inverse_dynamics
from analytic.tracking.loop import (
    ClosedLoopResult,
    TrackingMetrics,
    run_closed_loop,
    tracking_metrics,
)
from analytic.tracking.paths import (
    CirclePath,
    DesiredPath,
    FigureEightPath,
    PathSample,
    SplinePath,
    WaypointPath,
    read_path_csv,
    tour_path,
)

__all__ = [
    "FORMS",
    "LAYOUT_NAMES",
    "MODES",
    "MODE_NAMES",
    "NUM_WHEELS",
    "WHEEL_NAMES",
    "CirclePath",
    "ClosedLoopResult",
    "DesiredPath",
    "EnergyBalance",
    "EnergyBooks",
    "FigureEightPath",
    "FiniteRollerPlant",
    "FiniteRollerRun",
    "JacobianRank",
    "MecanumError",
    "Mode",
    "ModeEffect",
    "ModeRecord",
    "ModelForm",
    "ParameterError",
    "PathSample",
    "ReducedPlant",
    "RollerLayout",
    "RollerMassProperties",
    "RollerSpinStart",
    "SimulationError",
    "SplinePath",
    "TorqueInput",
    "TorqueProfile",
    "TrackingMetrics",
    "Trajectory",
    "VectorizedTorque",
    "VehicleParams",
    "WaypointPath",
    "WheelAngles",
    "WheelMass",
    "energy_balance",
    "forward_kinematics",
    "get_form",
    "get_layout",
    "get_mode",
    "inverse_dynamics",
    "inverse_kinematics",
    "jacobian",
    "jacobian_rank",
    "kinetic_energy",
    "mode_effect",
    "mode_effects",
    "read_path_csv",
    "roller_mass_properties",
    "roller_profile",
    "run_closed_loop",
    "run_modes",
    "simulate",
    "simulate_finite_rollers",
    "tour_path",
    "tracking_metrics",
    "wheel_angles",
    "wheel_mass",
]
