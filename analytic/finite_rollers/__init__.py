"""The rigid finite-roller model: every roller a body, the exact profile deciding which one
touches the floor, integrated with its hand-overs; the reference for the reduced model."""

from analytic.finite_rollers.model import (
    MODEL_NAME,
    FiniteRollerModel,
    RollerSpinStart,
    finite_roller_model,
)
from analytic.finite_rollers.plant import FiniteRollerPlant
from analytic.finite_rollers.run import (
    DEFAULT_DT,
    MAX_DT,
    EnergyBooks,
    FiniteRollerRun,
    simulate_finite_rollers,
)

__all__ = [
    "DEFAULT_DT",
    "MAX_DT",
    "MODEL_NAME",
    "EnergyBooks",
    "FiniteRollerModel",
    "FiniteRollerPlant",
    "FiniteRollerRun",
    "RollerSpinStart",
    "finite_roller_model",
    "simulate_finite_rollers",
]
