"""Excitation design: which manoeuvres, within a torque limit and a time budget, make the
chosen parameters best identified (D-optimal: the largest determinant of the information
matrix).

Each candidate of :data:`~analytic.fit.manoeuvres.MANOEUVRES` is a run from rest at the
torque limit for one segment (budget / segments). Its information about the scaled
parameters, F_c = A_c^T A_c with A_c its pose-free Jacobian at the stated noise
(:func:`~analytic.fit.identifiability.pose_free_columns`), is computed once for all
candidates in one batch; runs add their information, so a programme of segments is chosen
greedily, one segment at a time, each maximising log det of the sum (repeats allowed).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from analytic.core.errors import ParameterError, check_integer
from analytic.core.params import VehicleParams
from analytic.fit.identifiability import pose_free_columns
from analytic.fit.manoeuvres import MANOEUVRES, manoeuvre_runs
from analytic.fit.parameters import Selection
from analytic.fit.problem import FitProblem, NoiseModel
from analytic.modes import MODE_NAMES
from analytic.reduced.forms import ModelForm, get_form

RIDGE = 1e-12
"""Added to the information's diagonal (relative to its trace) so that a programme that does
not yet see every parameter still has a finite log det to compare."""


@dataclasses.dataclass(frozen=True)
class Design:
    """A chosen programme of segments.

    Attributes:
      segments: The manoeuvre of each segment, in order.
      log_det: log det of the programme's information about the scaled parameters.
      std: Each parameter's Gauss-Newton standard deviation relative to its size at the
        stated noise, (P,) (about 1e6 for a parameter the programme does not see).
    """

    segments: tuple[str, ...]
    log_det: float
    std: np.ndarray


def _information(names: Sequence[str], *, selection: Selection, params: VehicleParams,
                 form: ModelForm, torque: float, segment: float,
                 noise: NoiseModel) -> dict[str, np.ndarray]:
    runs = manoeuvre_runs(names, torque=torque, duration=segment, params=params, form=form)
    problem = FitProblem(runs, form=form, params=params,
                         selection=Selection(names=selection.names), noise=noise)
    jac = problem.jacobian(problem.start())
    out = {}
    for k, rows in enumerate(problem.run_rows()):
        cols = list(range(problem.n_global)) + [problem.n_global + 3 * k + i for i in range(3)]
        a = pose_free_columns(jac[rows][:, cols], problem.n_global)
        out[names[k]] = a.T @ a
    return out


def _greedy(info: dict[str, np.ndarray], count: int) -> Design:
    total = np.zeros_like(next(iter(info.values())))
    chosen: list[str] = []
    ridge = RIDGE * max(float(np.trace(f)) for f in info.values())
    for _ in range(count):
        best = max(info, key=lambda c: np.linalg.slogdet(total + info[c]
                                                         + ridge * np.eye(len(total)))[1])
        chosen.append(best)
        total = total + info[best]
    sign, log_det = np.linalg.slogdet(total)
    # With the ridge, a direction the programme does not see gets a standard deviation of
    # order 1e6 of its size instead of the pseudo-inverse's silent zero.
    std = np.sqrt(np.diag(np.linalg.inv(total + ridge * np.eye(len(total)))))
    return Design(segments=tuple(chosen), log_det=float(log_det) if sign > 0 else -np.inf,
                  std=std)


def design_programme(*, selection: Selection, params: VehicleParams | None = None,
                     form: str | ModelForm = "corrected_rollers", torque: float = 0.5,
                     duration: float = 6.0, segments: int = 3,
                     noise: NoiseModel | None = None) -> tuple[Design, Design]:
    """The D-optimal programme of ``segments`` runs of duration / segments [s] each at
    ``torque`` [N m] among all :data:`MANOEUVRES`, and the best one among Table 2's modes
    alone on the same budget, for comparison.

    Returns:
      (design, table2).

    Raises:
      ParameterError: a torque or duration that is not positive, or segments < 1.
    """
    check_integer("segments", segments, 1)
    for name, value in (("torque", torque), ("duration", duration)):
        if not (isinstance(value, (int, float)) and value > 0):
            raise ParameterError(name, value, "must be a number > 0")
    params = VehicleParams() if params is None else params
    info = _information(tuple(MANOEUVRES), selection=selection, params=params,
                        form=get_form(form), torque=torque, segment=duration / segments,
                        noise=NoiseModel() if noise is None else noise)
    return (_greedy(info, segments),
            _greedy({n: f for n, f in info.items() if n in MODE_NAMES}, segments))
