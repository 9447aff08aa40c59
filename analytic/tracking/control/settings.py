"""What every controller shares: its kind, the sampling loop, torque limit and sensor noise."""

from __future__ import annotations

import dataclasses
import enum
import math

from analytic.core.errors import ParameterError, check_integer, check_positive, check_range

DEFAULT_CONTROL_RATE = 200.0
"""Control rate [Hz]: 5 ms periods; at the default gains' 10 rad/s loop bandwidth the
hold's half-period delay costs omega T / 2 = 1.4 degrees of phase."""
DEFAULT_TORQUE_LIMIT = 1.0
"""Wheel torque limit [N m] (the issue's |tau| <= 1 N m)."""


class ControllerKind(enum.Enum):
    """The control laws of :mod:`analytic.tracking.control`."""

    FEEDFORWARD = "feedforward"
    COMPUTED_TORQUE = "computed_torque"
    ADAPTIVE = "adaptive"

    @classmethod
    def parse(cls, value: str | ControllerKind) -> ControllerKind:
        """The kind named ``value``; a ParameterError lists the valid names."""
        if isinstance(value, cls):
            return value
        try:
            return cls(value)
        except ValueError:
            raise ParameterError("controller", value, "must be one of "
                                 + ", ".join(repr(k.value) for k in cls)) from None


@dataclasses.dataclass(frozen=True)
class SensorNoise:
    """White Gaussian noise on each measured state, one draw per control sample.

    Attributes:
      position_std: On x and y [m].
      heading_std: On theta [rad].
      velocity_std: On xdot and ydot [m/s].
      yaw_rate_std: On thetadot [rad/s].
      seed: Seed of the generator (``numpy.random.default_rng``); the same seed gives the
        same noise sequence after every ``reset``.
    """

    position_std: float = 0.0
    heading_std: float = 0.0
    velocity_std: float = 0.0
    yaw_rate_std: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        for name, unit in (("position_std", "m"), ("heading_std", "rad"),
                           ("velocity_std", "m/s"), ("yaw_rate_std", "rad/s")):
            check_range(name, getattr(self, name), 0.0, math.inf, high_open=True, unit=unit)
        check_integer("seed", self.seed, 0)

    @property
    def std(self) -> tuple[float, ...]:
        """Standard deviations of (x, y, theta, xdot, ydot, thetadot)."""
        p, h, v, w = self.position_std, self.heading_std, self.velocity_std, self.yaw_rate_std
        return (p, p, h, v, v, w)

    @property
    def active(self) -> bool:
        """True when any standard deviation is positive."""
        return any(s > 0 for s in self.std)


@dataclasses.dataclass(frozen=True)
class LoopSettings:
    """The sampled loop around any control law.

    Attributes:
      control_rate: Sampling rate of the controller [Hz]; it holds its torque (zero-order
        hold) between samples. It must not exceed the plant's physics rate (checked by the
        runner, :func:`analytic.tracking.loop.run_loop`).
      torque_limit: Largest |tau_i| [N m]; a command beyond it is scaled down as a whole
        (tau * limit / max |tau_i|), which keeps the direction of the commanded force.
      noise: Sensor noise on the sampled state.
    """

    control_rate: float = DEFAULT_CONTROL_RATE
    torque_limit: float = DEFAULT_TORQUE_LIMIT
    noise: SensorNoise = SensorNoise()

    def __post_init__(self) -> None:
        check_positive("control_rate", self.control_rate, "Hz")
        check_positive("torque_limit", self.torque_limit, "N m")
        if not isinstance(self.noise, SensorNoise):
            raise ParameterError("noise", type(self.noise).__name__, "must be a SensorNoise")

    @property
    def period(self) -> float:
        """Control period 1 / rate [s]."""
        return 1.0 / self.control_rate

    def substeps(self, dt: float) -> int:
        """Physics steps of size ``dt`` [s] per control period.

        Raises:
          ParameterError: the control rate exceeds the physics rate 1 / dt, or its period
            is not a whole number of physics steps.
        """
        check_positive("dt", dt, "s")
        ratio = self.period / dt
        if ratio < 1.0 - 1e-9:
            raise ParameterError("control_rate", self.control_rate,
                                 f"must not exceed the physics rate 1 / dt = {1.0 / dt:g} Hz")
        n = round(ratio)
        if abs(n - ratio) > 1e-6 * ratio:
            raise ParameterError("control_rate", self.control_rate,
                                 f"its period must be a whole number of physics steps dt = "
                                 f"{dt:g} s (e.g. {1.0 / (max(n, 1) * dt):g} Hz)")
        return n
