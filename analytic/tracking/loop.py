"""A controller closing the loop around a reduced-form plant, and tracking metrics.

The plant (:class:`analytic.reduced.plant.ReducedPlant`) may be any form with any parameters, not
necessarily the design's. Each physics step of size dt asks the controller for its torque;
the controller samples every 1 / control_rate seconds and holds its torque in between, so
the plant sees a zero-order hold, as a MuJoCo stepping loop calling the same controller
would.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import numpy.typing as npt

from analytic.core.bounds import check_steps
from analytic.core.errors import check_positive
from analytic.core.params import NUM_WHEELS, VehicleParams
from analytic.reduced.forms import ModelForm
from analytic.reduced.plant import ReducedPlant
from analytic.tracking.control.base import Controller, ControllerLog, wrap_angle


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
class ClosedLoopResult:
    """One closed-loop run on a reduced-form plant, sampled every physics step.

    Attributes:
      t: Times, shape (T,) [s].
      q: Plant pose, shape (T, 3); q_d: desired pose, shape (T, 3).
      qdot: Plant inertial velocity, shape (T, 3).
      tau: Torque applied over the step that starts at t, shape (T, 4) [N m] (the last row
        repeats the one before: no step follows it).
      metrics: :class:`TrackingMetrics` over all T samples.
      log: The controller's per-sample log (measured state, torques, estimates).
      plant_form: The plant's form name; plant_params: its parameters.
    """

    t: np.ndarray
    q: np.ndarray
    q_d: np.ndarray
    qdot: np.ndarray
    tau: np.ndarray
    metrics: TrackingMetrics
    log: ControllerLog
    plant_form: str
    plant_params: VehicleParams


def run_closed_loop(controller: Controller, *, plant_params: VehicleParams | None = None,
                    plant_form: str | ModelForm = "corrected_rollers", dt: float = 1e-3,
                    t_end: float | None = None, q0: npt.ArrayLike | None = None,
                    qdot0: npt.ArrayLike | None = None) -> ClosedLoopResult:
    """Run ``controller`` on a reduced-form plant over its path.

    Args:
      controller: The controller (reset here first).
      plant_params: The plant's vehicle; None uses the design's.
      plant_form: The plant's form.
      dt: Physics step [s]; the control period must be a whole number of steps (so the
        control rate is at most the physics rate 1 / dt).
      t_end: Duration [s], a whole number of steps; None for the path's duration.
      q0, qdot0: Initial state; None starts on the path (its pose and velocity at t = 0).

    Raises:
      ParameterError: a control rate above the physics rate, a period that is not a
        whole number of physics steps, or a run of more than
        :data:`analytic.core.bounds.MAX_STEPS` steps.
    """
    controller.loop.substeps(dt)
    duration = controller.path.duration if t_end is None else t_end
    check_positive("t_end", duration, "s")
    check_steps("t_end", duration, duration, dt)
    n = math.ceil(duration / dt - 1e-9)
    params = controller.model.params if plant_params is None else plant_params
    start = controller.path.sample(0.0)
    plant = ReducedPlant(params, plant_form, dt=dt,
                         q0=start.q[0] if q0 is None else q0,
                         qdot0=start.qdot[0] if qdot0 is None else qdot0)
    controller.reset()
    q = np.empty((n + 1, 3))
    qdot = np.empty((n + 1, 3))
    tau = np.empty((n + 1, NUM_WHEELS))
    for k in range(n + 1):
        state = plant.state
        q[k], qdot[k] = state[:3], state[3:]
        if k == n:
            tau[k] = tau[k - 1] if k else 0.0
            break
        tau[k] = controller.torque(plant.t, state)
        plant.advance(tau[k])
    t = np.arange(n + 1) * dt
    q_d = controller.path.sample(t).q
    log = controller.log()
    metrics = tracking_metrics(q, q_d, tau, saturated=bool(np.any(log.saturated)))
    return ClosedLoopResult(t=t, q=q, q_d=q_d, qdot=qdot, tau=tau, metrics=metrics, log=log,
                            plant_form=plant.model.form.name, plant_params=params)
