"""Logs made by a reduced form with known parameters and stated noise: the truth a fit
must recover (tests, ``tools/bench_fit.py``, docs/fit.md)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np

from analytic.core.params import VehicleParams
from analytic.fit.data import RunData
from analytic.fit.manoeuvres import MANOEUVRES
from analytic.fit.problem import simulate_runs
from analytic.reduced.forms import ModelForm, get_form


@dataclasses.dataclass(frozen=True)
class LogNoise:
    """Noise added to a synthetic log, independent at every sample.

    Attributes:
      position: Standard deviation of x and y [m].
      heading: Standard deviation of theta [rad].
      torque: Relative standard deviation of the logged torques (the vehicle is driven by
        the exact ones) [1].
    """

    position: float = 1e-3
    heading: float = math.radians(0.5)
    torque: float = 0.02


def synthetic_runs(manoeuvres: Sequence[str], *, params: VehicleParams,
                   form: str | ModelForm, torque: float = 0.5, duration: float = 2.0,
                   rate: float = 100.0, noise: LogNoise | None = LogNoise(),
                   seed: int = 0) -> list[RunData]:
    """Runs of the named :data:`~analytic.fit.manoeuvres.MANOEUVRES` from rest, simulated
    on ``params`` in ``form`` at 1 ms steps and logged at ``rate`` [Hz] with ``noise``
    (None: exact), from one seeded generator (same seed, identical logs).

    Returns:
      One :class:`RunData` per manoeuvre, named after it.
    """
    samples = round(duration * rate) + 1
    t = np.linspace(0.0, duration, samples)
    exact = [RunData(name=n, t=t, tau=np.tile(torque * np.asarray(MANOEUVRES[n]), (samples, 1)),
                     q=np.zeros((samples, 3))) for n in manoeuvres]
    predicted = simulate_runs(exact, [(params, get_form(form))])[0]
    rng = np.random.default_rng(seed)
    runs = []
    for run, pred in zip(exact, predicted, strict=True):
        q, tau = pred.q.copy(), run.tau.copy()
        if noise is not None:
            q[:, :2] += rng.normal(0.0, noise.position, q[:, :2].shape)
            q[:, 2] += rng.normal(0.0, noise.heading, samples)
            tau *= 1.0 + rng.normal(0.0, noise.torque, tau.shape)
        runs.append(RunData(name=run.name, t=t, tau=tau, q=q))
    return runs
