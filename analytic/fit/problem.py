"""The least-squares problem of a fit: simulation-error residuals of a reduced form against
logged runs, and their Jacobian from perturbed parameter sets run as one batch.

The unknowns are z, the freed parameters scaled to their size, z_j = (p_j - p_0j) / s_j
(:meth:`~analytic.fit.parameters.FitParameter.scale`), and per run the initial pose
(X_0, Y_0, Theta_0) [m, m, rad]. The planar dynamics do not depend on the pose, so each run
is simulated once from the origin in its own frame (pose p(t), heading theta(t)) and placed
by its initial pose exactly: x = X_0 + R(Theta_0) p, theta = Theta_0 + theta(t); the initial
pose's Jacobian columns are then closed-form and cost no simulation. The residuals, divided
by the measurement noise (:class:`NoiseModel`), are::

    r = [(x - x_m) / s_xy, (y - y_m) / s_xy, (theta - theta_m) / s_theta,
         (phidot - phidot_m) / s_phidot (runs with wheel speeds)] at every sample,
        [(p_j - mu_j) / sigma_j] for each Gaussian prior.

docs/fit.md explains the choice of simulation error over multiple shooting.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np

from analytic.core.errors import ParameterError
from analytic.core.params import NUM_WHEELS, VehicleParams
from analytic.core.profiles import TorqueProfile
from analytic.fit.data import RunData
from analytic.fit.parameters import Selection
from analytic.reduced.forms import ModelForm, get_form
from analytic.reduced.integrate import simulate
from analytic.reduced.kinematics import body_velocity

POSE_WIDTH = 3
"""Residual rows per sample from the pose: x, y, theta."""

DIFFERENCE_STEP = 1e-6
"""Forward-difference step in the scaled unknowns z (a millionth of each parameter's size).
The simulation is deterministic to rounding (about 1e-16 relative), so the rounding part of
the difference error is about 1e-10, and the truncation part (the residuals' curvature
times the step) about 1e-6 relative: both far below the 1e-3 relative noise of a fit."""


@dataclasses.dataclass(frozen=True)
class NoiseModel:
    """Standard deviations of the measurement noise; they weight the residuals.

    Attributes:
      position: Of x and y [m] (default 1 mm: motion capture).
      heading: Of theta [rad] (default 0.5 degrees).
      wheel_speed: Of each wheel speed [rad/s] (default 0.05).
      torque: Relative standard deviation of each logged torque sample [1] (default 0:
        exact torques). Torque noise enters through the model, so its effect on the
        residuals is correlated in time; the Gauss-Newton covariance takes it in by
        :meth:`FitProblem.input_noise_information`.
    """

    position: float = 1e-3
    heading: float = math.radians(0.5)
    wheel_speed: float = 0.05
    torque: float = 0.0

    def __post_init__(self) -> None:
        for name in ("position", "heading", "wheel_speed"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ParameterError(f"noise {name}", value, "must be a finite number > 0")
        if not (isinstance(self.torque, (int, float)) and math.isfinite(self.torque)
                and 0 <= self.torque < 1):
            raise ParameterError("noise torque", self.torque, "must lie in [0, 1)")


@dataclasses.dataclass(frozen=True, eq=False)
class RunPrediction:
    """A form's prediction of one logged run at the run's sample times.

    Attributes:
      q: Pose (x, y, theta), shape (T, 3) [m, m, rad]: from the run's measured initial
        pose, or from the origin of the run's own frame.
      qdot: Inertial velocity, shape (T, 3) [m/s, rad/s].
      phidot: Wheel speeds, shape (T, 4) [rad/s].
    """

    q: np.ndarray
    qdot: np.ndarray
    phidot: np.ndarray


def _sampled(t: np.ndarray, grid: np.ndarray, values: np.ndarray,
             index: np.ndarray | None) -> np.ndarray:
    """values (G, W) on ``grid`` at the times t: picked where t lies on the grid (index),
    else linear between grid points (second order in the step)."""
    if index is not None:
        return values[index]
    return np.stack([np.interp(t, grid, values[:, i]) for i in range(values.shape[1])],
                    axis=-1)


def simulate_runs(runs: Sequence[RunData], vehicles: Sequence[tuple[VehicleParams, ModelForm]],
                  *, dt: float = 1e-3, placed: bool = True) -> list[list[RunPrediction]]:
    """Replay logged runs on reduced-form vehicles: every run on every vehicle, as one batch
    of len(vehicles) x len(runs) through :func:`~analytic.reduced.integrate.simulate`.

    Each run is driven by its own torques (linear between its samples, held after its end),
    from its initial velocity ``qdot0``, for the longest run's duration rounded up to whole
    steps.

    Args:
      runs: The logged runs.
      vehicles: (vehicle, form) pairs.
      dt: Integration step [s].
      placed: Start each run at its measured initial pose; False starts it at the origin
        of its own frame (heading 0, ``qdot0`` turned into that frame).

    Returns:
      out[s][k]: vehicle s's prediction of run k.
    """
    if not runs:
        return [[] for _ in vehicles]
    steps = max(math.ceil(run.duration / dt - 1e-9) for run in runs)
    grid = np.unique(np.concatenate([run.t for run in runs]))
    torque = np.stack([np.stack([np.interp(grid, run.t, run.tau[:, i])
                                 for i in range(NUM_WHEELS)], axis=-1) for run in runs])
    if placed:
        q0 = np.array([run.q[0] for run in runs])
        qdot0 = np.array([run.qdot0 for run in runs])
    else:
        q0 = np.zeros((len(runs), 3))
        qdot0 = np.array([body_velocity(run.q[0, 2], run.qdot0) for run in runs])
    n = len(vehicles)
    traj = simulate([v[0] for v in vehicles for _ in runs], [v[1] for v in vehicles for _ in runs],
                    TorqueProfile(t=grid, tau=np.tile(torque, (n, 1, 1))), t_end=steps * dt,
                    dt=dt, q0=np.tile(q0, (n, 1)), qdot0=np.tile(qdot0, (n, 1)))
    index = []
    for run in runs:
        steps_at = np.rint(run.t / dt).astype(int)
        index.append(steps_at if np.allclose(steps_at * dt, run.t, rtol=0, atol=1e-9)
                     else None)
    out: list[list[RunPrediction]] = []
    for s in range(n):
        per_run = []
        for k, run in enumerate(runs):
            b = s * len(runs) + k
            per_run.append(RunPrediction(
                q=_sampled(run.t, traj.t, traj.q[b], index[k]),
                qdot=_sampled(run.t, traj.t, traj.qdot[b], index[k]),
                phidot=_sampled(run.t, traj.t, traj.phidot[b], index[k])))
        out.append(per_run)
    return out


def _rotate(theta: np.ndarray | float, xy: np.ndarray) -> np.ndarray:
    """R(theta) xy for points xy (..., 2)."""
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([c * xy[..., 0] - s * xy[..., 1], s * xy[..., 0] + c * xy[..., 1]],
                    axis=-1)


class FitProblem:
    """Residuals and Jacobian of one fit (see the module docstring).

    Args:
      runs: The logged runs.
      form: The reduced form fitted (a :data:`~analytic.reduced.forms.FORMS` name or a
        :class:`ModelForm`).
      params: The starting vehicle: every parameter not freed keeps its value.
      selection: The freed parameters, their bounds and priors.
      noise: Measurement noise, the residuals' weights.
      dt: Integration step [s]; every run's duration is rounded up to whole steps.

    Raises:
      ParameterError: no runs, fewer residuals than unknowns, or a starting value outside
        its bounds.
    """

    def __init__(self, runs: Sequence[RunData], *, form: str | ModelForm,
                 params: VehicleParams, selection: Selection, noise: NoiseModel,
                 dt: float = 1e-3) -> None:
        if not runs:
            raise ParameterError("runs", len(runs), "a fit needs at least one run")
        self.runs = tuple(runs)
        self.form = get_form(form)
        self.params = params
        self.selection = selection
        self.noise = noise
        self.dt = float(dt)
        self.p0 = np.array(selection.values(params, self.form))
        self.scales = np.array([par.scale(params, self.form) for par in selection.parameters])
        limits = np.array(selection.limits(params))
        self.lower = (limits[:, 0] - self.p0) / self.scales
        self.upper = (limits[:, 1] - self.p0) / self.scales
        for j, name in enumerate(selection.names):
            if not limits[j, 0] <= self.p0[j] <= limits[j, 1]:
                raise ParameterError(name, float(self.p0[j]),
                                     f"the starting value must lie in [{limits[j, 0]:g}, "
                                     f"{limits[j, 1]:g}]")
        self.rows = [run.samples * (POSE_WIDTH + (NUM_WHEELS if run.phidot is not None else 0))
                     for run in self.runs]
        self.n_global = len(selection.names)
        self.n_unknowns = self.n_global + POSE_WIDTH * len(self.runs)
        self.n_residuals = sum(self.rows) + len(selection.priors)
        if sum(self.rows) <= self.n_unknowns:
            raise ParameterError(
                "runs", f"{sum(self.rows)} residuals",
                f"too short: fitting {self.n_global} parameters and {len(self.runs)} initial "
                f"poses needs more than {self.n_unknowns} residuals; give longer or more runs")
        self.simulations = 0
        self._cache: tuple[bytes, list[tuple[np.ndarray, np.ndarray]]] | None = None

    # -- parameters ---------------------------------------------------------------
    def physical(self, z: np.ndarray) -> np.ndarray:
        """The freed parameters' values p = p_0 + s z, shape (P,) [their units]."""
        return self.p0 + self.scales * np.asarray(z, dtype=float)

    def scaled(self, p: np.ndarray) -> np.ndarray:
        """z = (p - p_0) / s, shape (P,)."""
        return (np.asarray(p, dtype=float) - self.p0) / self.scales

    def vehicle(self, z: np.ndarray) -> tuple[VehicleParams, ModelForm]:
        """The vehicle and form at the scaled unknowns z (P,)."""
        return self.selection.apply(self.params, self.form, self.physical(z).tolist())

    def start(self) -> np.ndarray:
        """The starting unknowns: z = 0 and each run's measured initial pose, (n_unknowns,)."""
        poses = np.concatenate([run.q[0] for run in self.runs])
        return np.concatenate([np.zeros(self.n_global), poses])

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of the unknowns (the initial poses are free)."""
        free = np.full(POSE_WIDTH * len(self.runs), np.inf)
        return (np.concatenate([self.lower, -free]), np.concatenate([self.upper, free]))

    # -- simulation ---------------------------------------------------------------
    def predict(self, zs: np.ndarray) -> list[list[tuple[np.ndarray, np.ndarray]]]:
        """Simulate every run at each parameter set, in one batch of S x runs vehicles
        (:func:`simulate_runs`, from the origin of each run's own frame).

        Args:
          zs: Scaled parameter sets, shape (S, P).

        Returns:
          out[s][k] = (pose (T_k, 3), wheel speeds (T_k, 4)) at run k's sample times.
        """
        zs = np.atleast_2d(np.asarray(zs, dtype=float))
        predictions = simulate_runs(self.runs, [self.vehicle(z) for z in zs], dt=self.dt,
                                    placed=False)
        self.simulations += len(zs) * len(self.runs)
        return [[(run.q, run.phidot) for run in per_set] for per_set in predictions]

    def _base(self, z: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        key = np.asarray(z, dtype=float).tobytes()
        if self._cache is None or self._cache[0] != key:
            self._cache = (key, self.predict(z[None])[0])
        return self._cache[1]

    # -- residuals ----------------------------------------------------------------
    def place(self, x: np.ndarray, k: int, pose: np.ndarray) -> np.ndarray:
        """Run k's pose (T, 3) in its own frame placed at its initial pose in x."""
        x0, y0, th0 = x[self.n_global + POSE_WIDTH * k: self.n_global + POSE_WIDTH * (k + 1)]
        xy = np.array([x0, y0]) + _rotate(th0, pose[:, :2])
        return np.column_stack([xy, th0 + pose[:, 2]])

    def _run_residuals(self, x: np.ndarray, k: int, pose: np.ndarray,
                       speeds: np.ndarray) -> np.ndarray:
        run, noise = self.runs[k], self.noise
        placed = self.place(x, k, pose)
        parts = [(placed[:, :2] - run.q[:, :2]) / noise.position,
                 ((placed[:, 2] - run.q[:, 2]) / noise.heading)[:, None]]
        if run.phidot is not None:
            parts.append((speeds - run.phidot) / noise.wheel_speed)
        return np.concatenate(parts, axis=1).ravel()

    def _prior_residuals(self, z: np.ndarray) -> np.ndarray:
        p = self.physical(z)
        names = self.selection.names
        return np.array([(p[names.index(n)] - prior.mean) / prior.sigma
                         for n, prior in self.selection.priors.items()])

    def residuals(self, x: np.ndarray) -> np.ndarray:
        """The weighted residuals at the unknowns x, shape (n_residuals,)."""
        x = np.asarray(x, dtype=float)
        z = x[:self.n_global]
        base = self._base(z)
        parts = [self._run_residuals(x, k, *base[k]) for k in range(len(self.runs))]
        return np.concatenate([*parts, self._prior_residuals(z)])

    def jacobian(self, x: np.ndarray) -> np.ndarray:
        """d residuals / d x, shape (n_residuals, n_unknowns): the parameter columns by
        forward differences of one batch of P perturbed sets (:data:`DIFFERENCE_STEP`,
        stepping down where the upper bound is near), the initial-pose columns closed-form.
        """
        x = np.asarray(x, dtype=float)
        z = x[:self.n_global]
        P = self.n_global
        steps = np.full(P, DIFFERENCE_STEP) * np.maximum(1.0, np.abs(z))
        steps = np.where(z + steps > self.upper, -steps, steps)
        base = self._base(z)
        perturbed = self.predict(z[None] + np.diag(steps))
        jac = np.zeros((self.n_residuals, self.n_unknowns))
        row = 0
        for k, run in enumerate(self.runs):
            r0 = self._run_residuals(x, k, *base[k])
            n = r0.size
            for j in range(P):
                jac[row:row + n, j] = (self._run_residuals(x, k, *perturbed[j][k]) - r0) / steps[j]
            width = n // run.samples
            col = P + POSE_WIDTH * k
            placed = self.place(x, k, base[k][0])
            block = jac[row:row + n].reshape(run.samples, width, self.n_unknowns)
            block[:, 0, col] = 1.0 / self.noise.position
            block[:, 1, col + 1] = 1.0 / self.noise.position
            # d/dTheta_0 of X_0 + R(Theta_0) p is the placed point turned by 90 degrees.
            block[:, 0, col + 2] = -(placed[:, 1] - x[col + 1]) / self.noise.position
            block[:, 1, col + 2] = (placed[:, 0] - x[col]) / self.noise.position
            block[:, 2, col + 2] = 1.0 / self.noise.heading
            row += n
        names = self.selection.names
        for i, (name, prior) in enumerate(self.selection.priors.items()):
            j = names.index(name)
            jac[row + i, j] = self.scales[j] / prior.sigma
        return jac

    def input_noise_information(self, x: np.ndarray, *, replicas: int = 64,
                                seed: int = 0) -> np.ndarray:
        """E[J^T e e^T J] for e, the change of the residuals that the logged torques' noise
        makes, shape (n_unknowns, n_unknowns); zeros without torque noise.

        By Monte Carlo: ``replicas`` copies of every run, each logged torque sample scaled
        by 1 + N(0, noise.torque^2) (seeded), run as one batch at x; e is each copy's
        residual change. The Gauss-Newton covariance is then the sandwich
        (J^T J)^-1 (J^T J + this) (J^T J)^-1: pose noise white and as stated, torque noise
        carried through the model to first order.
        """
        x = np.asarray(x, dtype=float)
        n_runs = len(self.runs)
        if self.noise.torque == 0:
            return np.zeros((self.n_unknowns, self.n_unknowns))
        rng = np.random.default_rng(seed)
        copies = [dataclasses.replace(run, tau=run.tau * (1.0 + rng.normal(
            0.0, self.noise.torque, run.tau.shape))) for _ in range(replicas) for run in self.runs]
        vehicle = self.vehicle(x[:self.n_global])
        noisy = simulate_runs(copies, [vehicle], dt=self.dt, placed=False)[0]
        self.simulations += len(copies)
        base = self._base(x[:self.n_global])
        jac = self.jacobian(x)
        rows = self.run_rows()
        info = np.zeros((self.n_unknowns, self.n_unknowns))
        for m in range(replicas):
            e = np.zeros(self.n_residuals)
            for k in range(n_runs):
                pred = noisy[m * n_runs + k]
                e[rows[k]] = (self._run_residuals(x, k, pred.q, pred.phidot)
                              - self._run_residuals(x, k, *base[k]))
            g = jac.T @ e
            info += np.outer(g, g)
        return info / replicas

    def run_rows(self) -> list[slice]:
        """The residual rows of each run."""
        out, row = [], 0
        for n in self.rows:
            out.append(slice(row, row + n))
            row += n
        return out
