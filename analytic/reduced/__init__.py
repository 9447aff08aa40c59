"""The reduced (3-DOF) Lin & Shih model: Eq. (1) kinematics, Eq. (2) dynamics in its printed
and corrected forms, batched RK4 integration, energy books and a steppable plant."""

from analytic.reduced.energy import EnergyBalance, energy_balance, kinetic_energy
from analytic.reduced.forms import FORMS, ModelForm, get_form
from analytic.reduced.integrate import simulate
from analytic.reduced.kinematics import (
    WheelAngles,
    forward_kinematics,
    inverse_kinematics,
    jacobian,
    wheel_angles,
)
from analytic.reduced.plant import ReducedPlant
from analytic.reduced.trajectory import Trajectory

__all__ = [
    "FORMS",
    "EnergyBalance",
    "ModelForm",
    "ReducedPlant",
    "Trajectory",
    "WheelAngles",
    "energy_balance",
    "forward_kinematics",
    "get_form",
    "inverse_kinematics",
    "jacobian",
    "kinetic_energy",
    "simulate",
    "wheel_angles",
]
