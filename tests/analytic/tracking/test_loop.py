"""Closed loop on reduced-form plants: designed decay rates, adaptive convergence, metrics."""

import math

import numpy as np
import pytest

from analytic import FORMS, ParameterError, VehicleParams
from analytic.finite_rollers.plant import FiniteRollerPlant
from analytic.reduced.plant import ReducedPlant
from analytic.tracking.control import (
    ADAPTED,
    AdaptiveGains,
    ComputedTorqueGains,
    LoopSettings,
    make_controller,
    true_parameters,
)
from analytic.tracking.loop import run_closed_loop, run_loop, tracking_metrics
from analytic.tracking.paths import CirclePath, DesiredPath, FigureEightPath
from analytic.tracking.plant import Plant

OFFSET = np.array([0.005, -0.003, 0.01])
"""Initial pose error [m, m, rad]: small, the linear regime."""


def _sampled_rate(kp: float, kd: float, period: float) -> float:
    """Slowest decay rate [1/s] of e'' = -kp e - kd e' under a zero-order hold of period T:
    the eigenvalues of the exact discretisation [[1 - kp T^2/2, T - kd T^2/2],
    [-kp T, 1 - kd T]]."""
    T = period
    A = np.array([[1 - kp * T * T / 2, T - kd * T * T / 2], [-kp * T, 1 - kd * T]])
    return float(-np.log(np.max(np.abs(np.linalg.eigvals(A)))) / T)


def _decay_rates(kind: str, form: str, gains: ComputedTorqueGains | AdaptiveGains,
                 ) -> tuple[float, float]:
    """Fitted decay rates [1/s] of the position and heading error a small offset adds."""
    params = VehicleParams(com_x=0.01)
    path = CirclePath(period=4.0)
    controller = make_controller(kind, path, params=params, design_form=form, gains=gains)
    start = path.sample(0.0).q[0]
    # The hold leaves a tiny forced error (3e-5 m) along the moving path; in the linear
    # regime it superposes, so the run without offset is subtracted.
    runs = [run_closed_loop(controller, plant_form=form, q0=start + k * OFFSET, t_end=2.0)
            for k in (0, 1)]
    t, e = runs[0].t, runs[1].q - runs[0].q
    window = (t > 0.5) & (t < 1.5)  # the fast poles (-37, -30 1/s) have died out by 0.5 s
    pos = np.polyfit(t[window], np.log(np.hypot(e[window, 0], e[window, 1])), 1)[0]
    head = np.polyfit(t[window], np.log(np.abs(e[window, 2])), 1)[0]
    return -float(pos), -float(head)


@pytest.mark.parametrize("form", list(FORMS))
def test_computed_torque_decays_at_the_designed_rate(form: str) -> None:
    gains = ComputedTorqueGains(zeta_position=2.0, zeta_heading=2.0, omega_heading=8.0)
    pos, head = _decay_rates("computed_torque", form, gains)
    period = LoopSettings().period
    kp, kd = gains.kp, gains.kd
    # Overdamped, the slow pole omega (zeta - sqrt(zeta^2 - 1)) dominates after 0.5 s: 2.680
    # and 2.144 1/s continuous, 2.678 and 2.143 under the 5 ms hold. Measured to 1e-4
    # relative of the sampled rate; 1e-3 is for the fit.
    assert pos == pytest.approx(_sampled_rate(kp[0], kd[0], period), rel=1e-3)
    assert head == pytest.approx(_sampled_rate(kp[2], kd[2], period), rel=1e-3)
    continuous = 10.0 * (2.0 - math.sqrt(3.0))
    assert pos == pytest.approx(continuous, rel=2e-3)  # the hold moves it 0.06 %


@pytest.mark.parametrize("form", list(FORMS))
def test_adaptive_kinematic_loop_decays_at_lambda(form: str) -> None:
    # Frozen estimates and no pose coupling: the velocity loop (30 1/s) is fast and the
    # pose error decays at lambda = 3 1/s (edot = -lambda e + R^T z, z -> 0).
    gains = AdaptiveGains(adaptation=(0.0,) * 5, damping=0.0, coupling=0.0, position_rate=3.0,
                          velocity_rate=30.0)
    pos, head = _decay_rates("adaptive", form, gains)
    # Measured 2.9974 and 2.9977: the velocity loop's 1/30 s lag and the hold, 0.1 %.
    assert pos == pytest.approx(3.0, rel=2e-3)
    assert head == pytest.approx(3.0, rel=2e-3)


def _converged(plant: VehicleParams, design: VehicleParams) -> tuple[np.ndarray, np.ndarray]:
    path = FigureEightPath(laps=2, period=6.0, heading_amplitude=1.0, amplitude=0.4)
    # sigma = 0: the estimates may converge to the plant, not towards the design. The
    # control rate equals the physics rate, so the hold's lag (which the parameters cannot
    # express) is 5 times smaller than at 200 Hz.
    controller = make_controller("adaptive", path, params=design, design_form="corrected",
                                 gains=AdaptiveGains(sigma=0.0),
                                 loop=LoopSettings(control_rate=1000.0))
    run = run_closed_loop(controller, plant_params=plant, plant_form="corrected")
    log = run.log
    # Average from 1.5 eights on (9 s: the eccentricities settle last, after about 8 s) to
    # the end of the cruise (12 s): the estimates wander about their limit by what is left
    # in the tracking error.
    cruise = (log.t > 9.0) & (log.t < path.duration - path.ramp)
    return log.estimates[cruise].mean(axis=0), true_parameters(plant, "corrected")


def test_adaptive_estimates_converge_without_friction() -> None:
    design = VehicleParams()
    plant = design.replace(m_b=10.5, I_b=2.0, com_x=0.03, com_y=-0.02)
    est, true = _converged(plant, design)
    # Start 11 % (mass), 13 % (inertia) and 100 % (eccentricity) off. Measured: 0.005 %,
    # 0.12 %, 0.08 % and 2.5 %; e_y is the least excited (the eight's yaw swings about
    # the x axis of travel). Tolerances: 0.3 % and 5 %, well inside the starting errors.
    np.testing.assert_allclose(est[:2], true[:2], rtol=3e-3)
    np.testing.assert_allclose(est[2:4], true[2:4], rtol=5e-2)
    assert est[4] == pytest.approx(0.0, abs=2e-3)  # no friction: tau_c stays near 0 N m


def test_adaptive_estimates_converge_with_friction() -> None:
    design = VehicleParams(f=(2.6,) * 4)
    plant = design.replace(m_b=10.5, I_b=2.0, com_x=0.03, com_y=-0.02, f=(3.64,) * 4)
    est, true = _converged(plant, design)
    # Coulomb friction with stiction, against the smoothed sign of the regressor, is the
    # mismatch the parameters cannot express. Measured: mass 0.4 %, inertia 0.02 %,
    # eccentricity 1.3 and 2.0 %, friction 0.18 % (from 29 % off).
    np.testing.assert_allclose(est[[0, 1, 4]], true[[0, 1, 4]], rtol=1e-2)
    np.testing.assert_allclose(est[2:4], true[2:4], rtol=6e-2)
    assert ADAPTED[4] == "friction"


def test_metrics() -> None:
    q_d = np.zeros((4, 3))
    q = np.array([[0.0, 0.0, 0.0], [0.003, 0.004, 0.1], [0.0, 0.0, 2 * np.pi], [0, 0, 0]])
    tau = np.array([[0.0] * 4, [1.0, -1.0, 0.0, 0.0], [0.0] * 4, [0.0] * 4])
    m = tracking_metrics(q, q_d, tau, saturated=False)
    assert m.max_position_error_m == pytest.approx(0.005)
    assert m.rms_position_error_m == pytest.approx(0.005 / 2)
    assert m.max_heading_error_rad == pytest.approx(0.1)  # a full turn is no heading error
    assert m.peak_torque_Nm == 1.0
    assert m.rms_torque_Nm == pytest.approx(math.sqrt(2 / 16))
    assert set(m.as_dict()) == {"rms_position_error_m", "max_position_error_m",
                                "rms_heading_error_rad", "max_heading_error_rad",
                                "rms_torque_Nm", "peak_torque_Nm", "saturated"}


def test_control_rate_above_physics_rate() -> None:
    controller = make_controller("computed_torque", CirclePath(),
                                 loop=LoopSettings(control_rate=2000.0))
    with pytest.raises(ParameterError, match=r"control_rate.*physics rate 1 / dt = 1000 Hz"):
        run_closed_loop(controller, dt=1e-3)
    controller = make_controller("computed_torque", CirclePath(),
                                 loop=LoopSettings(control_rate=300.0))
    with pytest.raises(ParameterError, match="whole number of physics steps"):
        run_closed_loop(controller, dt=1e-3)


class _Cruise(DesiredPath):
    """A straight line at constant speed along x from t = 0 (not from rest)."""

    speed = 0.3  # [m/s]

    @property
    def duration(self) -> float:
        return 1.0

    def _evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        zero = np.zeros_like(t)
        q = np.stack([self.speed * t, zero, zero], axis=1)
        qdot = np.stack([np.full_like(t, self.speed), zero, zero], axis=1)
        return q, qdot, np.zeros_like(q)


def test_the_loop_starts_on_the_path_pose_and_velocity() -> None:
    # Without friction or offsets a straight cruise needs no torque (c(nu) = 0 at w = 0 for
    # a symmetric vehicle): started on the path's velocity the plant coasts along it; from
    # rest it would stay behind by speed x t (0.3 m at the end).
    controller = make_controller("feedforward", _Cruise())
    run = run_closed_loop(controller, plant_form="corrected")
    np.testing.assert_array_equal(run.qdot[0], [_Cruise.speed, 0.0, 0.0])
    np.testing.assert_array_equal(run.tau, 0.0)
    # x = speed t to rounding of 1000 RK4 steps of O(0.3 mm) each: 1e-12 m.
    assert run.metrics.max_position_error_m < 1e-12


def _plants() -> list[Plant]:
    params = VehicleParams(com_x=0.01, f=(2.6,) * 4)
    return [ReducedPlant(params, "corrected_rollers", dt=1e-3),
            FiniteRollerPlant(params, dt=2.5e-3)]


@pytest.mark.parametrize("plant", _plants(), ids=lambda p: p.name)
def test_the_loop_samples_what_the_controller_measured_and_held(plant: Plant) -> None:
    path = CirclePath(period=4.0)
    controller = make_controller("computed_torque", path, params=VehicleParams(f=(2.6,) * 4))
    run = run_loop(controller, plant, t_end=0.5)
    period = controller.loop.period
    K = 100  # 0.5 s at 200 Hz
    # One sample per control period and the end: the plant's clock sums steps of dt.
    np.testing.assert_allclose(run.t, np.arange(K + 1) * period, rtol=0, atol=1e-12)
    # Without noise the controller measured the plant's state at each sample and the plant
    # held the torque it chose: the same numbers in one process.
    log = run.log
    np.testing.assert_array_equal(log.measured, np.column_stack([run.q, run.qdot])[:K])
    np.testing.assert_array_equal(log.tau, run.tau[:K])
    np.testing.assert_array_equal(run.tau[K], run.tau[K - 1])
    np.testing.assert_array_equal(run.q_d, path.sample(run.t).q)
    # Designed on corrected_rollers, both plants follow the circle to well under 1 mm
    # (measured 0.06 mm on corrected_rollers, 0.29 mm on the rolling finite rollers).
    assert run.metrics.max_position_error_m < 1e-3
