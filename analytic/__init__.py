"""The reduced (3-DOF) Lin & Shih model of a four-mecanum-wheeled vehicle, as printed and
corrected, integrated in numpy over a batch of vehicles, and the rigid finite-roller model
(:mod:`analytic.finite_rollers`) that both it and the contact model are measured against.

This namespace holds what a user needs to run the models: the vehicle, the wheel torques,
the reduced model's forms and :func:`simulate`, :func:`simulate_finite_rollers`, the Table 2
modes and the errors. The building blocks stay importable from their packages:

- :mod:`analytic.core`: what every model shares (roller layout and profile, wheel mass);
- :mod:`analytic.reduced`: Eq. (1) kinematics, the body-frame dynamics, energy books and the
  steppable :class:`~analytic.reduced.ReducedPlant`;
- :mod:`analytic.finite_rollers`: the finite-roller model's parts and its plant;
- :mod:`analytic.modes`: Table 2 across the models (:func:`~analytic.modes.run_modes`);
- :mod:`analytic.tracking`: path tracking designed on the reduced model (desired paths,
  inverse dynamics, the closed loop; controllers in :mod:`analytic.tracking.control`).
"""

from analytic.core.errors import MecanumError, ParameterError, SimulationError
from analytic.core.layout import RollerLayout
from analytic.core.params import WHEEL_NAMES, VehicleParams
from analytic.core.profiles import TorqueProfile, VectorizedTorque
from analytic.finite_rollers.run import FiniteRollerRun, simulate_finite_rollers
from analytic.modes import MODE_NAMES, MODES, Mode
from analytic.reduced.forms import FORMS, ModelForm
from analytic.reduced.integrate import simulate
from analytic.reduced.trajectory import Trajectory

__all__ = [
    "FORMS",
    "MODES",
    "MODE_NAMES",
    "WHEEL_NAMES",
    "FiniteRollerRun",
    "MecanumError",
    "Mode",
    "ModelForm",
    "ParameterError",
    "RollerLayout",
    "SimulationError",
    "TorqueProfile",
    "Trajectory",
    "VectorizedTorque",
    "VehicleParams",
    "simulate",
    "simulate_finite_rollers",
]
