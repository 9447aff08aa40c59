"""Controllers: the hold, the torque limit, seeded noise, parameter checks, feed-forward."""

import numpy as np
import pytest

from analytic import ParameterError, VehicleParams
from analytic.tracking.control import (
    AdaptiveGains,
    ComputedTorque,
    ComputedTorqueGains,
    ControllerKind,
    Feedforward,
    LoopSettings,
    SensorNoise,
    make_controller,
)
from analytic.tracking.inverse_dynamics import inverse_dynamics
from analytic.tracking.loop import run_closed_loop
from analytic.tracking.paths import CirclePath, FigureEightPath

PATH = CirclePath(period=4.0)
EPS = float(np.finfo(float).eps)
"""The float64 machine epsilon, 2.2e-16 (twice the unit roundoff of one operation)."""
KINDS = [k.value for k in ControllerKind]


@pytest.mark.parametrize("kind", KINDS)
def test_zero_order_hold_at_the_control_rate(kind: str) -> None:
    controller = make_controller(kind, PATH)
    state = np.concatenate([PATH.start, np.zeros(3)])
    taus = [controller.torque(k * 1e-3, state + 1e-3 * k) for k in range(20)]
    # 200 Hz: a new sample at 0, 5, 10, 15 ms, the same torque held for the steps between.
    assert len(controller.log().t) == 4
    np.testing.assert_array_equal(controller.log().t, [0.0, 0.005, 0.01, 0.015])
    for k in range(20):
        np.testing.assert_array_equal(taus[k], taus[5 * (k // 5)])


def test_feedforward_is_the_inverse_dynamics() -> None:
    params = VehicleParams(f=(2.6,) * 4)
    controller = Feedforward(PATH, params=params, design_form="lin_shih")
    t = 1.234
    tau = controller.torque(t, np.zeros(6))  # feed-forward ignores the measured state
    np.testing.assert_array_equal(tau, inverse_dynamics(params, "lin_shih", PATH.sample(t))[0])


@pytest.mark.parametrize("kind", KINDS)
def test_saturation_respected(kind: str) -> None:
    limit = 0.1
    controller = make_controller(kind, FigureEightPath(), params=VehicleParams(f=(2.6,) * 4),
                                 loop=LoopSettings(torque_limit=limit))
    run = run_closed_loop(controller, plant_form="corrected", t_end=3.0)
    # Scaling keeps the largest wheel at the limit up to the two roundings of
    # peak * (limit / peak), each at most eps/2 relative: within limit * (1 + EPS).
    assert np.max(np.abs(run.tau)) <= limit * (1 + EPS)
    assert run.metrics.saturated
    assert run.metrics.peak_torque_Nm == pytest.approx(limit, rel=EPS)
    log = run.log
    cut = log.saturated
    # A cut command keeps its direction: tau = command * (limit / max |command|). Both
    # sides are a quotient and a product, each rounded to eps/2: they agree to 2 eps
    # relative however the scaling is grouped.
    scale = limit / np.max(np.abs(log.command[cut]), axis=1)
    np.testing.assert_allclose(log.tau[cut], log.command[cut] * scale[:, None], rtol=2 * EPS)
    np.testing.assert_array_equal(log.tau[~cut], log.command[~cut])


@pytest.mark.parametrize("kind", KINDS)
def test_noise_is_deterministic_with_its_seed(kind: str) -> None:
    def run(seed: int) -> tuple[np.ndarray, np.ndarray]:
        noise = SensorNoise(position_std=1e-3, heading_std=2e-3, velocity_std=1e-2,
                            yaw_rate_std=2e-2, seed=seed)
        controller = make_controller(kind, PATH, loop=LoopSettings(noise=noise))
        result = run_closed_loop(controller, plant_form="corrected", t_end=1.0)
        return result.log.measured, result.q

    first, again, other = run(7), run(7), run(8)
    for a, b in zip(first, again, strict=True):
        np.testing.assert_array_equal(a, b)
    assert not np.array_equal(first[0], other[0])
    # Feed-forward ignores what it measures; the feedback laws move with the noise.
    assert np.array_equal(first[1], other[1]) == (kind == "feedforward")


def test_reset_replays_the_noise() -> None:
    noise = SensorNoise(position_std=1e-3, seed=3)
    controller = ComputedTorque(PATH, loop=LoopSettings(noise=noise))
    state = np.concatenate([PATH.start, np.zeros(3)])
    first = [controller.torque(k * 5e-3, state) for k in range(5)]
    controller.reset()
    again = [controller.torque(k * 5e-3, state) for k in range(5)]
    np.testing.assert_array_equal(first, again)
    assert not np.array_equal(first[0], first[1])  # the noise differs sample to sample


def test_adaptive_logs_its_estimates() -> None:
    controller = make_controller("adaptive", PATH, params=VehicleParams(f=(2.6,) * 4))
    run = run_closed_loop(controller, plant_params=VehicleParams(m_b=10.0, f=(2.6,) * 4),
                          plant_form="corrected_rollers", t_end=1.0)
    log = run.log
    assert log.estimate_names == ("mass", "yaw_inertia", "eccentricity_x", "eccentricity_y",
                                  "friction")
    assert log.estimates.shape == (200, 5)
    assert log.estimates[-1, 0] > log.estimates[0, 0]  # the heavier plant raises the mass


@pytest.mark.parametrize(("make", "name"), [
    (lambda: ComputedTorqueGains(omega_position=-1.0), "omega_position"),
    (lambda: ComputedTorqueGains(zeta_heading=0.0), "zeta_heading"),
    (lambda: AdaptiveGains(position_rate=-2.0), "position_rate"),
    (lambda: AdaptiveGains(adaptation=(1.0, 1.0, -1.0, 1.0, 1.0)),
     r"adaptation\[eccentricity_x\]"),
    (lambda: AdaptiveGains(adaptation=(1.0, 1.0)), "adaptation"),  # type: ignore[arg-type]
    (lambda: AdaptiveGains(sigma=-0.1), "sigma"),
    (lambda: AdaptiveGains(damping=float("nan")), "damping"),
    (lambda: LoopSettings(control_rate=0.0), "control_rate"),
    (lambda: LoopSettings(torque_limit=-1.0), "torque_limit"),
    (lambda: SensorNoise(position_std=-1e-3), "position_std"),
    (lambda: SensorNoise(seed=-1), "seed"),
    (lambda: make_controller("pid", PATH), "controller.*'feedforward', 'computed_torque'"),
    (lambda: make_controller("computed_torque", PATH, design_form="exact"), "form"),
    (lambda: make_controller("computed_torque", PATH, gains=AdaptiveGains()), "gains"),
    (lambda: make_controller("feedforward", PATH, gains=ComputedTorqueGains()), "gains"),
    (lambda: make_controller("adaptive", "tour"), "path"),  # type: ignore[arg-type]
])
def test_bad_input(make: object, name: str) -> None:
    with pytest.raises(ParameterError, match=name):
        make()  # type: ignore[operator]


def test_bad_measured_state() -> None:
    controller = make_controller("computed_torque", PATH)
    with pytest.raises(ParameterError, match="measured_state"):
        controller.torque(0.0, np.zeros(3))
