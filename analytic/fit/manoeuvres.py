"""Candidate manoeuvres for a fit: Table 2's modes and translations combined with a
rotation, and which of them best separates a combination the fitted runs cannot."""

from __future__ import annotations

import types
from collections.abc import Mapping, Sequence

import numpy as np

from analytic.core.params import VehicleParams
from analytic.fit.data import RunData
from analytic.fit.identifiability import Combination, pose_free_columns
from analytic.fit.parameters import Selection
from analytic.fit.problem import FitProblem, NoiseModel, simulate_runs
from analytic.modes import MODES
from analytic.reduced.forms import ModelForm


def _combined(a: str, b: str) -> tuple[float, ...]:
    signs = np.asarray(MODES[a].signs, dtype=float) + np.asarray(MODES[b].signs, dtype=float)
    return tuple(float(s) for s in signs / np.max(np.abs(signs)))


MANOEUVRES: Mapping[str, tuple[float, ...]] = types.MappingProxyType({
    **{name: tuple(float(s) for s in mode.signs) for name, mode in MODES.items()},
    "north+rotate_ccw": _combined("north", "rotate_ccw"),
    "east+rotate_ccw": _combined("east", "rotate_ccw"),
    "north_east+rotate_ccw": _combined("north_east", "rotate_ccw"),
})
"""Wheel-torque patterns per unit torque, wheels 1..4: the ten Table 2 modes, and three
translations with a counter-clockwise rotation added (the sum of the two patterns scaled to
a largest entry of 1): the vehicle drives along an arc, so the translation and the rotation
are seen together, and with them the gyroscopic term (erratum 3), whose centripetal mass
m_b + 4 m_w lacks the wheel spin inertia that the accelerating mass has."""


def manoeuvre_runs(names: Sequence[str], *, torque: float, duration: float,
                   params: VehicleParams, form: ModelForm, samples: int = 201,
                   ) -> list[RunData]:
    """Noise-free runs of the named manoeuvres from rest at ``torque`` [N m], simulated on
    ``params`` in ``form``, sampled at ``samples`` evenly spaced times over ``duration`` [s]."""
    t = np.linspace(0.0, duration, samples)
    stubs = [RunData(name=n, t=t, tau=np.tile(torque * np.asarray(MANOEUVRES[n]), (samples, 1)),
                     q=np.zeros((samples, 3))) for n in names]
    dt = min(1e-3, duration / (samples - 1))
    predicted = simulate_runs(stubs, [(params, form)], dt=dt)[0]
    return [RunData(name=s.name, t=s.t, tau=s.tau, q=p.q) for s, p in zip(stubs, predicted,
                                                                        strict=True)]


def separating_manoeuvre(combination: Combination, *, selection: Selection,
                         params: VehicleParams, form: ModelForm, torque: float,
                         duration: float) -> tuple[str, float]:
    """The manoeuvre of :data:`MANOEUVRES` that sees an unseen combination best.

    Each candidate is simulated once on the fitted vehicle and its pose-free Jacobian taken
    (one batch for all candidates and parameters); its score is the residual change of a
    unit step along the combination relative to the candidate's largest change along any
    direction, ||A_c dz|| / ||A_c||_2 in [0, 1] (1: the combination is what the candidate
    sees best).

    Returns:
      (name, score).
    """
    names = tuple(MANOEUVRES)
    runs = manoeuvre_runs(names, torque=torque, duration=duration, params=params, form=form)
    problem = FitProblem(runs, form=form, params=params,
                         selection=Selection(names=selection.names), noise=NoiseModel())
    x = problem.start()
    jac = problem.jacobian(x)
    dz = np.array([combination.weights.get(n, 0.0) for n in selection.names])
    dz = dz / np.linalg.norm(dz)
    scores = []
    for k, rows in enumerate(problem.run_rows()):
        cols = list(range(problem.n_global)) + [problem.n_global + 3 * k + i for i in range(3)]
        a = pose_free_columns(jac[rows][:, cols], problem.n_global)
        top = np.linalg.norm(a, 2)
        scores.append(float(np.linalg.norm(a @ dz) / top) if top > 0 else 0.0)
    best = int(np.argmax(scores))
    return names[best], scores[best]


def largest_torque(runs: Sequence[RunData]) -> float:
    """The largest wheel torque magnitude of the runs [N m] (the candidates' level)."""
    return float(max(np.max(np.abs(run.tau)) for run in runs)) if runs else 0.0


__all__ = ["MANOEUVRES", "largest_torque", "manoeuvre_runs",
           "separating_manoeuvre"]
