"""Identify a vehicle's reduced model from its logs: the parameters of any reduced form
fitted to logged runs by simulation-error least squares, what the runs identify, and
intervals that say how sure the fit is (docs/fit.md)."""

from analytic.fit.data import RunData
from analytic.fit.design import Design, design_programme
from analytic.fit.identifiability import Combination, Identifiability, analyse
from analytic.fit.manoeuvres import MANOEUVRES, manoeuvre_runs, separating_manoeuvre
from analytic.fit.parameters import (
    PARAMETERS,
    FitParameter,
    Prior,
    Selection,
    form_multiplier,
    get_parameter,
    register_parameter,
)
from analytic.fit.problem import FitProblem, NoiseModel, RunPrediction, simulate_runs
from analytic.fit.solve import FitResult, Interval, ParameterEstimate, fit_runs
from analytic.fit.synthetic import LogNoise, synthetic_runs

__all__ = [
    "MANOEUVRES",
    "PARAMETERS",
    "Combination",
    "Design",
    "FitParameter",
    "FitProblem",
    "FitResult",
    "Identifiability",
    "Interval",
    "LogNoise",
    "NoiseModel",
    "ParameterEstimate",
    "Prior",
    "RunData",
    "RunPrediction",
    "Selection",
    "analyse",
    "design_programme",
    "fit_runs",
    "form_multiplier",
    "get_parameter",
    "manoeuvre_runs",
    "register_parameter",
    "separating_manoeuvre",
    "simulate_runs",
    "synthetic_runs",
]
