"""The closed loop: a controller driving any :class:`~analytic.tracking.plant.Plant`, and
tracking metrics.

Per control period T = 1 / control_rate, :func:`run_loop` samples the plant's state, asks the
controller for its torque (``controller.torque(k T, state)``: the controller adds its noise,
evaluates its law and limits the torque) and has the plant record the sample and hold the
torque for the period's T / dt physics steps (a zero-order hold). The plant starts on the
path, at its pose and velocity at t = 0, unless told otherwise. The metrics
(:func:`tracking_metrics`) compare the plant's poses at the K + 1 sample times with the
desired poses there.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import Generic

import numpy as np
import numpy.typing as npt

from analytic.core.bounds import check_steps
from analytic.core.errors import check_positive
from analytic.core.params import VehicleParams
from analytic.reduced.forms import ModelForm
from analytic.reduced.plant import ReducedPlant
from analytic.reduced.trajectory import Trajectory
from analytic.tracking.control.base import Controller, ControllerLog, wrap_angle
from analytic.tracking.plant import Plant, PlantSamplesT_co


@dataclasses.dataclass(frozen=True)
class TrackingMetrics:
    """How well a run followed its desired path.

    Attributes:
      rms_position_error_m: RMS over samples of |(x, y) - (x_d, y_d)| [m].
      max_position_error_m: Its maximum [m].
      rms_heading_error_rad: RMS of the wrapped theta - theta_d [rad].
      max_heading_error_rad: Largest |theta - theta_d| [rad].
      rms_torque_Nm: RMS over samples and wheels of the applied torque [N m].
      peak_torque_Nm: Largest |tau_i| applied [N m].
      saturated: Whether the torque limit cut any command.
    """

    rms_position_error_m: float
    max_position_error_m: float
    rms_heading_error_rad: float
    max_heading_error_rad: float
    rms_torque_Nm: float
    peak_torque_Nm: float
    saturated: bool

    def as_dict(self) -> dict[str, float | bool]:
        """The metrics by name (for ``summary.json``)."""
        return dataclasses.asdict(self)


def tracking_metrics(q: npt.ArrayLike, q_d: npt.ArrayLike, tau: npt.ArrayLike, *,
                     saturated: bool) -> TrackingMetrics:
    """Metrics of poses q (T, 3) against desired q_d (T, 3) and torques tau (T, 4)."""
    qa, qd, ta = (np.asarray(v, dtype=float) for v in (q, q_d, tau))
    pos = np.hypot(qa[:, 0] - qd[:, 0], qa[:, 1] - qd[:, 1])
    head = np.abs(wrap_angle(qa[:, 2] - qd[:, 2]))
    return TrackingMetrics(
        rms_position_error_m=float(np.sqrt(np.mean(pos**2))),
        max_position_error_m=float(np.max(pos)),
        rms_heading_error_rad=float(np.sqrt(np.mean(head**2))),
        max_heading_error_rad=float(np.max(head)),
        rms_torque_Nm=float(np.sqrt(np.mean(ta**2))),
        peak_torque_Nm=float(np.max(np.abs(ta))),
        saturated=bool(saturated))


@dataclasses.dataclass(frozen=True, eq=False)
class ClosedLoopResult(Generic[PlantSamplesT_co]):
    """One closed-loop run, sampled once per control period.

    Attributes:
      samples: The plant's K + 1 samples (:meth:`Plant.samples`): times t (K + 1,), poses
        q and velocities qdot (K + 1, 3), torques tau (K + 1, 4) held from each sample on
        (the last repeats the one before: no step follows it).
      q_d: The desired pose at the sample times, shape (K + 1, 3).
      metrics: :class:`TrackingMetrics` over the K + 1 samples.
      log: The controller's per-sample log (measured state, torques, estimates).
    """

    samples: PlantSamplesT_co
    q_d: np.ndarray
    metrics: TrackingMetrics
    log: ControllerLog

    @property
    def t(self) -> np.ndarray:
        """Sample times (K + 1,) [s]."""
        return self.samples.t

    @property
    def q(self) -> np.ndarray:
        """Plant poses (K + 1, 3)."""
        return self.samples.q

    @property
    def qdot(self) -> np.ndarray:
        """Plant inertial velocities (K + 1, 3)."""
        return self.samples.qdot

    @property
    def tau(self) -> np.ndarray:
        """Torques held from each sample on (K + 1, 4) [N m]."""
        return self.samples.tau


PROGRESS_INTERVAL = 0.1
"""Simulated time between calls of :func:`run_loop`'s ``progress`` callback [s]."""


def run_loop(controller: Controller, plant: Plant[PlantSamplesT_co], *,
             t_end: float | None = None, q0: npt.ArrayLike | None = None,
             qdot0: npt.ArrayLike | None = None,
             progress: Callable[[float], None] | None = None,
             ) -> ClosedLoopResult[PlantSamplesT_co]:
    """Close ``controller``'s loop around ``plant`` (module doc).

    Args:
      controller: The controller (reset here first).
      plant: Any :class:`~analytic.tracking.plant.Plant` (reset here first).
      t_end: Duration [s]; None for the path's. The run has K = ceil(t_end / T) periods.
      q0, qdot0: Initial pose and inertial velocity (3,) each; None starts on the path,
        at its pose and velocity at t = 0 (what a tracking user expects: no start error).
      progress: Called with the plant's time [s] about every :data:`PROGRESS_INTERVAL`.

    Raises:
      ParameterError: a control rate above the plant's physics rate, a period that is not a
        whole number of its steps, or a run of more than
        :data:`analytic.core.bounds.MAX_STEPS` steps, before any step.
      SimulationError: the plant failed.
    """
    period = controller.loop.period
    steps = controller.loop.substeps(plant.dt)
    duration = controller.path.duration if t_end is None else t_end
    check_positive("t_end", duration, "s")
    n = max(1, math.ceil(duration / period - 1e-9))
    check_steps("t_end", duration, n * period, plant.dt)
    start = controller.path.sample(0.0)
    plant.reset(start.q[0] if q0 is None else q0, start.qdot[0] if qdot0 is None else qdot0)
    controller.reset()
    report = max(1, round(PROGRESS_INTERVAL / period))
    for k in range(n):
        plant.advance(controller.torque(k * period, plant.state), steps)
        if progress is not None and (k + 1) % report == 0:
            progress(plant.t)
    samples = plant.samples()
    log = controller.log()
    q_d = controller.path.sample(samples.t).q
    metrics = tracking_metrics(samples.q, q_d, samples.tau,
                               saturated=bool(np.any(log.saturated)))
    return ClosedLoopResult(samples=samples, q_d=q_d, metrics=metrics, log=log)


def run_closed_loop(controller: Controller, *, plant_params: VehicleParams | None = None,
                    plant_form: str | ModelForm = "corrected_rollers", dt: float = 1e-3,
                    t_end: float | None = None, q0: npt.ArrayLike | None = None,
                    qdot0: npt.ArrayLike | None = None) -> ClosedLoopResult[Trajectory]:
    """:func:`run_loop` on a reduced-form plant (:class:`ReducedPlant`).

    Args:
      controller: The controller.
      plant_params: The plant's vehicle; None uses the design's.
      plant_form: The plant's form.
      dt: Physics step [s]; the control period must be a whole number of steps.
      t_end, q0, qdot0: As :func:`run_loop`.
    """
    params = controller.model.params if plant_params is None else plant_params
    return run_loop(controller, ReducedPlant(params, plant_form, dt=dt), t_end=t_end, q0=q0,
                    qdot0=qdot0)
