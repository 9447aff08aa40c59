"""Fit a reduced form's parameters to logged runs: :func:`fit_runs`.

Simulation error (output error) least squares on whole runs with
:func:`scipy.optimize.least_squares` (trust-region reflective, for the bounds), its
Jacobian from one batch of perturbed parameter sets (:class:`~analytic.fit.problem.FitProblem`);
then what the runs identify (:mod:`analytic.fit.identifiability`), Gauss-Newton intervals
and leave-one-run-out intervals. docs/fit.md gives the reasons for each choice.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence

import numpy as np
import scipy.optimize
import scipy.stats

from analytic.core.errors import ParameterError
from analytic.core.params import VehicleParams
from analytic.fit.data import RunData
from analytic.fit.identifiability import Combination, Identifiability, analyse
from analytic.fit.manoeuvres import largest_torque, separating_manoeuvre
from analytic.fit.parameters import Selection
from analytic.fit.problem import FitProblem, NoiseModel
from analytic.reduced.forms import ModelForm, get_form

CONFIDENCE = 0.95
"""Coverage of every interval reported."""

TOLERANCE = 1e-10
"""``ftol``, ``xtol`` and ``gtol`` of the optimiser: the relative change of the cost and of
the unknowns at which it stops. The unknowns are scaled to their size, so 1e-10 stops seven
decades inside the 1e-3 relative accuracy the data give."""

MAX_EVALUATIONS = 60
"""Most residual evaluations of one fit; a fit from the nominal vehicle converges in 4 to
10 (Gauss-Newton steps on a nearly linear problem), so reaching it means a bad start."""

REFIT_EVALUATIONS = 12
"""Most residual evaluations of a leave-one-run-out refit: it starts at the full fit's
optimum, a run's worth of data away, and converges in 2 to 5."""


@dataclasses.dataclass(frozen=True)
class Interval:
    """A two-sided interval of one parameter at :data:`CONFIDENCE`.

    Attributes:
      low: Lower end [the parameter's unit].
      high: Upper end.
    """

    low: float
    high: float

    @property
    def half_width(self) -> float:
        """Half the width."""
        return 0.5 * (self.high - self.low)

    def covers(self, value: float) -> bool:
        """Whether ``value`` lies inside."""
        return self.low <= value <= self.high


@dataclasses.dataclass(frozen=True)
class ParameterEstimate:
    """One fitted parameter.

    Attributes:
      name: Its name.
      unit: Its unit.
      start: Its starting value.
      value: Its fitted value (the optimum; meaningless when not ``identified``).
      identified: Outside every combination the runs cannot separate, and its
        Gauss-Newton interval narrower than its own size (twice its half-width below the
        larger of |value| and its scale): only then is a value reported.
      gauss_newton: The Gauss-Newton interval, value -+ z s_p: s_p^2 = s^2 (J^T J)^-1_pp
        with s^2 the residuals' mean square (the noise level the fit itself measured)
        when the torques are exact, else the sandwich of
        :meth:`~analytic.fit.problem.FitProblem.input_noise_information` with the noise
        as stated.
      resampled: The leave-one-run-out (jackknife) interval, value -+ t_{n-1} s_jack, or
        None with fewer than three runs or without resampling.
    """

    name: str
    unit: str
    start: float
    value: float
    identified: bool
    gauss_newton: Interval
    resampled: Interval | None

    @property
    def interval(self) -> Interval:
        """The interval to believe: the wider of the two (docs/fit.md says why)."""
        if self.resampled is None or self.resampled.half_width < self.gauss_newton.half_width:
            return self.gauss_newton
        return self.resampled


@dataclasses.dataclass(frozen=True, eq=False)
class FitResult:
    """The outcome of :func:`fit_runs`.

    Attributes:
      form: The form fitted.
      params: The fitted vehicle (every parameter not freed as it started).
      fitted_form: The fitted form (a form's freed multipliers set).
      estimates: One per freed parameter, in order.
      identifiability: What the runs identify, at the optimum.
      separating: Per unseen combination, (the manoeuvre that separates it best, its score)
        (:func:`~analytic.fit.manoeuvres.separating_manoeuvre`).
      cost: Half the sum of squared weighted residuals at the optimum.
      rms: Root-mean-square weighted residual at the optimum (about 1 when the model is
        right and the noise is as stated).
      evaluations: Residual evaluations of the main fit.
      simulations: Vehicle runs simulated in all, Jacobians and resampling included.
      runs: The names of the fitted runs.
      poses: Each run's fitted initial pose, (runs, 3).
      leave_one_out: The refitted parameters without each run, (runs, P), or None.
      residuals: Each run's weighted pose residuals at the optimum, (T_k, 3).
    """

    form: ModelForm
    params: VehicleParams
    fitted_form: ModelForm
    estimates: tuple[ParameterEstimate, ...]
    identifiability: Identifiability
    separating: tuple[tuple[str, float], ...]
    cost: float
    rms: float
    evaluations: int
    simulations: int
    runs: tuple[str, ...]
    poses: np.ndarray
    leave_one_out: np.ndarray | None
    residuals: tuple[np.ndarray, ...]

    def estimate(self, name: str) -> ParameterEstimate:
        """The estimate of parameter ``name``."""
        for est in self.estimates:
            if est.name == name:
                return est
        raise ParameterError("name", name, f"is not fitted ({', '.join(self.names)})")

    @property
    def names(self) -> tuple[str, ...]:
        """The freed parameters, in order."""
        return tuple(e.name for e in self.estimates)


def _solve(problem: FitProblem, x0: np.ndarray,
           max_nfev: int = MAX_EVALUATIONS) -> scipy.optimize.OptimizeResult:
    lower, upper = problem.bounds()
    x0 = np.clip(x0, lower, upper)
    return scipy.optimize.least_squares(
        problem.residuals, x0, jac=problem.jacobian, bounds=(lower, upper), method="trf",
        x_scale="jac", ftol=TOLERANCE, xtol=TOLERANCE, gtol=TOLERANCE,
        max_nfev=max_nfev)


def _refusal(problem: FitProblem, ident: Identifiability, separating: Sequence[tuple[str, float]],
             ) -> ParameterError:
    parts = [f"{c.describe()}: add a {name} run" for c, (name, _) in
             zip(ident.combinations, separating, strict=True)]
    return ParameterError(
        "params", " ".join(problem.selection.names),
        f"cannot all be identified from these runs (rank {ident.rank} of "
        f"{len(ident.names)}, condition {ident.condition:.1e}); unseen: " + "; ".join(parts)
        + "; or fit fewer parameters, or give the unseen ones a prior")


def _separating(problem: FitProblem, ident: Identifiability, z: np.ndarray,
                ) -> tuple[tuple[str, float], ...]:
    params, form = problem.vehicle(z)
    return tuple(separating_manoeuvre(c, selection=problem.selection, params=params,
                                      form=form, torque=largest_torque(problem.runs)
                                      or 0.5,
                                      duration=max(r.duration for r in problem.runs))
                 for c in ident.combinations)


def fit_runs(runs: Sequence[RunData], *, form: str | ModelForm = "corrected_rollers",
             params: VehicleParams | None = None, selection: Selection,
             noise: NoiseModel | None = None, dt: float = 1e-3, resample: bool = True,
             refuse_unidentified: bool = True,
             progress: Callable[[float], None] | None = None) -> FitResult:
    """Fit the freed parameters of a reduced form to logged runs.

    Args:
      runs: The runs fitted.
      form: The reduced form (a :data:`~analytic.reduced.forms.FORMS` name or a
        :class:`ModelForm`).
      params: The starting vehicle (default the seed's); the parameters not freed keep
        their values.
      selection: The freed parameters, bounds and priors.
      noise: The measurement noise weighting the residuals (default
        :class:`NoiseModel`'s).
      dt: Integration step [s].
      resample: Also refit leaving out each run in turn (the resampled intervals).
      refuse_unidentified: Raise, before fitting, when the runs cannot identify every
        freed parameter that has no prior; False fits anyway and reports such parameters
        as not identified.
      progress: Called with the fraction of the work done, in [0, 1].

    Returns:
      The :class:`FitResult`.

    Raises:
      ParameterError: bad input, too short runs, or (``refuse_unidentified``) an
        unidentifiable request: the message names the combination and the manoeuvre that
        separates it.
    """
    form = get_form(form)
    params = VehicleParams() if params is None else params
    noise = NoiseModel() if noise is None else noise
    problem = FitProblem(runs, form=form, params=params, selection=selection, noise=noise, dt=dt)
    report = progress or (lambda fraction: None)
    report(0.0)
    x0 = problem.start()
    if refuse_unidentified:
        jac0 = problem.jacobian(x0)
        start_ident = analyse(jac0, selection.names)
        unseen = [n for n in start_ident.unidentified() if n not in selection.priors]
        if unseen:
            raise _refusal(problem, start_ident, _separating(problem, start_ident,
                                                             x0[:problem.n_global]))
        # Seen, but so weakly that the interval would be wider than the parameter's size
        # at the stated noise: refused the same way, as that parameter alone.
        sd = np.sqrt(np.clip(np.diag(np.linalg.pinv(jac0.T @ jac0, hermitian=True)),
                             0.0, None))[:problem.n_global]
        zq = float(scipy.stats.norm.ppf(0.5 + CONFIDENCE / 2))
        weak = [j for j, n in enumerate(selection.names)
                if 2 * zq * sd[j] > 1 and n not in selection.priors]
        if weak:
            combos = tuple(Combination(weights={selection.names[j]: 1.0},
                                       singular_value=float("nan")) for j in weak)
            ident = dataclasses.replace(start_ident, combinations=combos)
            raise _refusal(problem, ident, _separating(problem, ident, x0[:problem.n_global]))
    solution = _solve(problem, x0)
    n_runs = len(problem.runs)
    report(1.0 / (1 + (n_runs if resample else 0)))
    x = solution.x
    jac = solution.jac
    ident = analyse(jac, selection.names)
    separating = _separating(problem, ident, x[:problem.n_global]) if ident.combinations \
        else ()
    r = solution.fun
    h_inv = np.linalg.pinv(jac.T @ jac, rcond=1e-15, hermitian=True)
    if noise.torque > 0:
        # Noise as stated: white pose noise, torque noise through the model.
        cov = h_inv @ (jac.T @ jac + problem.input_noise_information(x)) @ h_inv
    else:
        # Noise level measured by the fit itself: s^2, the residuals' mean square.
        dof = max(problem.n_residuals - problem.n_unknowns, 1)
        cov = float(r @ r) / dof * h_inv
    z = x[:problem.n_global]
    value = problem.physical(z)
    sd = problem.scales * np.sqrt(np.clip(np.diag(cov)[:problem.n_global], 0.0, None))
    zq = float(scipy.stats.norm.ppf(0.5 + CONFIDENCE / 2))
    loo = None
    if resample and n_runs >= 3:
        rows = []
        for k in range(n_runs):
            keep = [i for i in range(n_runs) if i != k]
            sub = FitProblem([problem.runs[i] for i in keep], form=form, params=params,
                             selection=selection, noise=noise, dt=dt)
            poses = np.concatenate([x[problem.n_global + 3 * i: problem.n_global + 3 * i + 3]
                                    for i in keep])
            rows.append(sub.physical(_solve(sub, np.concatenate([z, poses]),
                                            REFIT_EVALUATIONS).x[:sub.n_global]))
            problem.simulations += sub.simulations
            report((2 + k) / (1 + n_runs))
        loo = np.array(rows)
    tq = float(scipy.stats.t.ppf(0.5 + CONFIDENCE / 2, n_runs - 1)) if n_runs > 1 else math.inf
    estimates = []
    for j, par in enumerate(selection.parameters):
        gn = Interval(float(value[j] - zq * sd[j]), float(value[j] + zq * sd[j]))
        resampled = None
        if loo is not None:
            jack = math.sqrt((n_runs - 1) / n_runs * float(np.sum((loo[:, j]
                                                                   - loo[:, j].mean()) ** 2)))
            resampled = Interval(float(value[j] - tq * jack), float(value[j] + tq * jack))
        size = max(abs(float(value[j])), float(problem.scales[j]))
        wide = max(gn.half_width, resampled.half_width if resampled else 0.0) * 2 > size
        estimates.append(ParameterEstimate(
            name=par.name, unit=par.unit, start=float(problem.p0[j]), value=float(value[j]),
            identified=ident.identified[j] and not wide, gauss_newton=gn,
            resampled=resampled))
    fitted, fitted_form = problem.vehicle(z)
    residuals = tuple(r[rows].reshape(run.samples, -1)[:, :3]
                      for run, rows in zip(problem.runs, problem.run_rows(), strict=True))
    report(1.0)
    return FitResult(
        form=form, params=fitted, fitted_form=fitted_form, estimates=tuple(estimates),
        identifiability=ident, separating=separating, cost=float(solution.cost),
        rms=float(np.sqrt(np.mean(r**2))), evaluations=int(solution.nfev),
        simulations=problem.simulations, runs=tuple(run.name for run in problem.runs),
        poses=x[problem.n_global:].reshape(-1, 3), leave_one_out=loo, residuals=residuals)
