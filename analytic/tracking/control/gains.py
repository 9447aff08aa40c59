"""Gains of the feedback laws, as frozen dataclasses checked on construction."""

from __future__ import annotations

import dataclasses
import math

from analytic.core.errors import ParameterError, check_positive, check_range

_MAX_RATE = 1000.0
"""Largest loop rate or bandwidth accepted [1/s]: beyond it no sampled loop here is stable."""


def _rate(name: str, value: float, unit: str = "1/s") -> None:
    check_range(name, value, 0.0, _MAX_RATE, low_open=True, unit=unit)


@dataclasses.dataclass(frozen=True)
class ComputedTorqueGains:
    """PD gains of computed torque as natural frequency and damping ratio per channel.

    The closed loop on the design form itself is e'' + 2 zeta omega e' + omega^2 e = 0 for
    each of x, y (``position``) and theta (``heading``): K_p = omega^2, K_d = 2 zeta omega.

    Defaults: omega = 10 rad/s, zeta = 1 (critically damped, no overshoot, errors decay as
    (1 + omega t) e^(-omega t)). The size: a relative model error eps on a desired
    acceleration a_d leaves a tracking error about eps a_d / omega^2; the tour's legs peak at
    a_d = 5.77 D / T^2 = 0.37 m/s^2 (D = 0.28 m in T = 2.1 s) and the contact model's yaw
    and strafe errors against ``corrected_rollers`` are 1 to 5 %, i.e. 0.2 mm at 10 rad/s;
    the contact model's rolling resistance (0.01 to 0.03 N m per wheel, about 1.2 N on the
    body) is 0.1 m/s^2 of unmodelled deceleration, 1 mm at omega^2 = 100 s^-2 against a
    5 mm RMS goal (measured on the tour with a ``corrected_rollers`` plant whose wheel
    friction is 0.03 N m higher than the design's: 1.05 mm RMS, 1.4 mm max, 0.08 degrees
    RMS; 4.2 mm RMS at 5 rad/s, 0.25 mm at 20 rad/s). Higher is limited by the hold: at
    200 Hz, omega T = 0.05, so 10 rad/s keeps the sampled loop within 2 degrees of phase
    of the continuous design, and a 5 mm error asks only m omega^2 e = 6.6 N, about
    0.11 N m per wheel, of the 1 N m limit.

    Attributes:
      omega_position: Natural frequency of the x and y error [rad/s].
      zeta_position: Damping ratio of the x and y error [-].
      omega_heading: Natural frequency of the heading error [rad/s].
      zeta_heading: Damping ratio of the heading error [-].
    """

    omega_position: float = 10.0
    zeta_position: float = 1.0
    omega_heading: float = 10.0
    zeta_heading: float = 1.0

    def __post_init__(self) -> None:
        _rate("omega_position", self.omega_position, "rad/s")
        _rate("omega_heading", self.omega_heading, "rad/s")
        check_range("zeta_position", self.zeta_position, 0.0, 10.0, low_open=True)
        check_range("zeta_heading", self.zeta_heading, 0.0, 10.0, low_open=True)

    @property
    def kp(self) -> tuple[float, float, float]:
        """K_p = omega^2 for (x, y, theta) [1/s^2]."""
        return (self.omega_position**2,) * 2 + (self.omega_heading**2,)

    @property
    def kd(self) -> tuple[float, float, float]:
        """K_d = 2 zeta omega for (x, y, theta) [1/s]."""
        p = 2.0 * self.zeta_position * self.omega_position
        return (p, p, 2.0 * self.zeta_heading * self.omega_heading)


ADAPTED = ("mass", "yaw_inertia", "eccentricity_x", "eccentricity_y", "friction")
"""The parameters the adaptive law estimates (:mod:`analytic.tracking.control.adaptive`)."""
ADAPTED_UNITS = ("kg", "kg m^2", "kg m", "kg m", "N m")
"""Units of the :data:`ADAPTED` estimates: m, I = M_33, e_x = m_b d_x, e_y = m_b d_y and the
axle friction torque tau_c = r f."""


@dataclasses.dataclass(frozen=True)
class AdaptiveGains:
    """Gains of the backstepping adaptive law (:mod:`analytic.tracking.control.adaptive`).

    Defaults: lambda = k_v = 10 1/s and k_e = 1 1/s^2 give the linearised loop per channel
    s^2 + (lambda + k_v) s + lambda k_v + k_e = (s + 10)^2 + 1: both poles near -10 1/s,
    the same bandwidth as computed torque's defaults (and for the same reasons). The
    adaptation rates (20, 20, 2e4, 2e4, 20) 1/J settle mass, yaw inertia and friction in
    about 2 s on a figure-eight and the eccentricities, whose regressor columns are about
    100 times weaker (w^2 and wdot terms on a 0.09 kg m scale), in about 8 s; sigma =
    0.01 W keeps estimates bounded where a path does not excite them (the tour's straight
    legs never excite the eccentricities) at a bias that the convergence tests turn off.

    Attributes:
      position_rate: lambda, the rate of the kinematic loop e' = -lambda e + R^T z [1/s].
      velocity_rate: k_v, the velocity loop K_2 = k_v diag(M^_0) [1/s].
      coupling: k_e, the pose weight K_e = k_e diag(M^_0) of the Lyapunov function [1/s^2].
      adaptation: gamma_k per adapted parameter, in the order of :data:`ADAPTED`
        [1/J: rate of the relative estimate per unit power z . Ybar_k].
      sigma: sigma-modification rate [W]: pulls each relative estimate back towards its
        design value; 0 switches it off.
      damping: kappa, nonlinear damping kappa Ybar Ybar^T z [1/W].
      friction_speed: Wheel speed of the smoothed sign tanh(phidot / phidot_eps) in the
        friction regressor [rad/s].
      friction_scale: Axle friction torque that counts as a relative estimate of 1 when the
        design has no friction [N m].
    """

    position_rate: float = 10.0
    velocity_rate: float = 10.0
    coupling: float = 1.0
    adaptation: tuple[float, float, float, float, float] = (20.0, 20.0, 20000.0, 20000.0, 20.0)
    sigma: float = 0.01
    damping: float = 0.01
    friction_speed: float = 0.2
    friction_scale: float = 0.2

    def __post_init__(self) -> None:
        _rate("position_rate", self.position_rate)
        _rate("velocity_rate", self.velocity_rate)
        check_range("coupling", self.coupling, 0.0, _MAX_RATE**2, unit="1/s^2")
        gamma = tuple(self.adaptation)
        if len(gamma) != len(ADAPTED):
            raise ParameterError("adaptation", self.adaptation,
                                 f"needs {len(ADAPTED)} rates, for {', '.join(ADAPTED)}")
        for name, g in zip(ADAPTED, gamma, strict=True):
            check_range(f"adaptation[{name}]", g, 0.0, math.inf, high_open=True, unit="1/J")
        object.__setattr__(self, "adaptation", tuple(float(g) for g in gamma))
        check_range("sigma", self.sigma, 0.0, math.inf, high_open=True, unit="W")
        check_range("damping", self.damping, 0.0, math.inf, high_open=True, unit="1/W")
        check_positive("friction_speed", self.friction_speed, "rad/s")
        check_positive("friction_scale", self.friction_scale, "N m")
