"""The sampled-data shell of every controller: zero-order hold, noise, saturation, log."""

from __future__ import annotations

import abc
import dataclasses

import numpy as np
import numpy.typing as npt

from analytic.core.bounds import MAX_SAMPLES, check_samples
from analytic.core.errors import ParameterError
from analytic.core.params import NUM_WHEELS, VehicleParams
from analytic.reduced.dynamics import BodyModel, body_model
from analytic.reduced.forms import ModelForm
from analytic.tracking.control.settings import ControllerKind, LoopSettings
from analytic.tracking.paths import DesiredPath

STATE_NAMES = ("x", "y", "theta", "xdot", "ydot", "thetadot")
"""The measured state a controller takes, in order [m, m, rad, m/s, m/s, rad/s]."""


@dataclasses.dataclass(frozen=True, eq=False)
class ControllerLog:
    """What a controller did at each of its K samples.

    Attributes:
      t: Sample times, shape (K,) [s].
      measured: The state it used (with noise), shape (K, 6), :data:`STATE_NAMES`.
      command: Torques before the limit, shape (K, 4) [N m].
      tau: Torques applied (held until the next sample), shape (K, 4) [N m].
      saturated: Whether the limit cut the command, shape (K,).
      estimates: Parameter estimates after each sample's update, shape (K, P), or (K, 0)
        for a controller that adapts nothing.
      estimate_names: Names of the P estimates.
    """

    t: np.ndarray
    measured: np.ndarray
    command: np.ndarray
    tau: np.ndarray
    saturated: np.ndarray
    estimates: np.ndarray
    estimate_names: tuple[str, ...]


class Controller(abc.ABC):
    """A tracking controller for the desired path, designed on one reduced form.

    Call :meth:`reset` before a run, then :meth:`torque` from the plant's stepping loop as
    often as it likes: the controller samples the measured state at its control rate (at
    the first call at or after each sample time k / rate), adds sensor noise, evaluates its
    law, limits the torque and holds it until the next sample.

    Args:
      path: The desired trajectory.
      params: The vehicle the design assumes (its ``f`` is the friction compensated).
      design_form: The reduced form the law is designed on.
      loop: Control rate, torque limit and noise.
    """

    kind: ControllerKind

    def __init__(self, path: DesiredPath, *, params: VehicleParams = VehicleParams(),  # noqa: B008
                 design_form: str | ModelForm = "corrected_rollers",
                 loop: LoopSettings = LoopSettings()) -> None:  # noqa: B008
        if not isinstance(path, DesiredPath):
            raise ParameterError("path", type(path).__name__, "must be a DesiredPath")
        if not isinstance(loop, LoopSettings):
            raise ParameterError("loop", type(loop).__name__, "must be a LoopSettings")
        # reset() samples the path once per control period (the table of desired()).
        check_samples("control_rate", loop.control_rate, path.duration, loop.control_rate)
        self.path = path
        self.model: BodyModel = body_model(params, design_form)
        self.loop = loop
        self.reset()

    @property
    def estimate_names(self) -> tuple[str, ...]:
        """Names of the adapted parameters (none by default)."""
        return ()

    def reset(self) -> None:
        """Forget the held torque, the log and the noise state; adaptive laws restart."""
        period = self.loop.period
        grid = np.arange(int(np.ceil(self.path.duration / period)) + 2) * period
        self._table = self.path.sample(grid)
        self._rng = np.random.default_rng(self.loop.noise.seed)
        self._next_sample = 0
        self._held = np.zeros(NUM_WHEELS)
        self._log: dict[str, list[np.ndarray | float | bool]] = {
            k: [] for k in ("t", "measured", "command", "tau", "saturated", "estimates")}

    def torque(self, t: float, measured_state: npt.ArrayLike) -> np.ndarray:
        """Wheel torques to apply at time ``t`` [s], shape (4,) [N m].

        Args:
          t: Plant time [s].
          measured_state: (x, y, theta, xdot, ydot, thetadot), shape (6,).

        Raises:
          ParameterError: a bad state, or a sample beyond the
            :data:`analytic.core.bounds.MAX_SAMPLES` the log holds (each keeps the state, the
            torques and the estimates).
        """
        period = self.loop.period
        if t >= (self._next_sample - 1e-9) * period:
            if len(self._log["t"]) >= MAX_SAMPLES:  # what the log holds per sample
                raise ParameterError("t", t, f"a controller logs at most {MAX_SAMPLES:.3g} "
                                     "samples between resets (analytic.core.bounds.MAX_SAMPLES)")
            state = np.asarray(measured_state, dtype=float)
            if state.shape != (len(STATE_NAMES),) or not np.all(np.isfinite(state)):
                raise ParameterError("measured_state", state.tolist(),
                                     f"must be 6 finite numbers ({', '.join(STATE_NAMES)})")
            if self.loop.noise.active:
                state = state + self._rng.standard_normal(6) * np.asarray(self.loop.noise.std)
            command = np.asarray(self._law(float(t), state[:3], state[3:]), dtype=float)
            peak = float(np.max(np.abs(command)))
            limit = self.loop.torque_limit
            saturated = peak > limit
            self._held = command * (limit / peak) if saturated else command
            for key, val in (("t", float(t)), ("measured", state), ("command", command),
                             ("tau", self._held.copy()), ("saturated", saturated),
                             ("estimates", self._estimates())):
                self._log[key].append(val)
            self._next_sample = int(np.floor(t / period + 1e-9)) + 1
        return self._held.copy()

    def desired(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The desired (q, qdot, qddot) at time t, each (3,): from a table of the sample
        times k / rate when t is one of them (the path sampled once, vectorised), else
        from the path."""
        k = round(t * self.loop.control_rate)
        table = self._table
        if k < table.t.size and abs(table.t[k] - t) <= 1e-9 * max(1.0, abs(t)):
            return table.q[k], table.qdot[k], table.qddot[k]
        d = self.path.sample(t)
        return d.q[0], d.qdot[0], d.qddot[0]

    def log(self) -> ControllerLog:
        """The samples since the last :meth:`reset`."""
        n = len(self._log["t"])
        P = len(self.estimate_names)
        return ControllerLog(
            t=np.asarray(self._log["t"], dtype=float),
            measured=np.asarray(self._log["measured"], dtype=float).reshape(n, 6),
            command=np.asarray(self._log["command"], dtype=float).reshape(n, NUM_WHEELS),
            tau=np.asarray(self._log["tau"], dtype=float).reshape(n, NUM_WHEELS),
            saturated=np.asarray(self._log["saturated"], dtype=bool),
            estimates=np.asarray(self._log["estimates"], dtype=float).reshape(n, P),
            estimate_names=self.estimate_names)

    def _estimates(self) -> np.ndarray:
        return np.zeros(0)

    @abc.abstractmethod
    def _law(self, t: float, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        """The unlimited torque command (4,) from the sampled pose q (3,) and velocity
        qdot (3,) at time t."""


def wrap_angle(angle: npt.ArrayLike) -> np.ndarray:
    """Angle wrapped into [-pi, pi) [rad]."""
    a = np.asarray(angle, dtype=float)
    return (a + np.pi) % (2.0 * np.pi) - np.pi
