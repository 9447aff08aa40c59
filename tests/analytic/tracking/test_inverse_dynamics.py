"""Inverse dynamics: exact against each form's forward model, and reproduced by simulate()."""

import numpy as np
import pytest

from analytic import FORMS, ParameterError, VectorizedTorque, VehicleParams, simulate
from analytic.reduced.dynamics import body_model
from analytic.tracking.inverse_dynamics import body_rates, inverse_dynamics
from analytic.tracking.paths import CirclePath, DesiredPath, FigureEightPath, tour_path

ECCENTRIC = VehicleParams(com_x=0.02, com_y=-0.03, f=(2.6, 2.0, 2.6, 3.0))


def _run(path: DesiredPath, params: VehicleParams, form: str, dt: float) -> float:
    """Largest pose error of simulate() driven by the inverse dynamics [m or rad]."""
    torque = VectorizedTorque(lambda t: inverse_dynamics(params, form, path.sample(t)))
    start = path.sample(0.0)
    t_end = round(path.duration / dt) * dt
    run = simulate(params, form, torque, t_end=t_end, dt=dt, q0=start.q[0],
                   qdot0=start.qdot[0], squeeze=True)
    return float(np.max(np.abs(run.q - path.sample(run.t).q)))


@pytest.mark.parametrize("form", list(FORMS))
def test_torques_give_the_desired_acceleration(form: str) -> None:
    path = FigureEightPath()
    s = path.sample(np.linspace(0.0, path.duration, 301))
    tau = inverse_dynamics(ECCENTRIC, form, s)
    nu, nudot = body_rates(s.q, s.qdot, s.qddot)
    model = body_model(ECCENTRIC, form)
    # An identity of Eq. (2R): J^T P = I, so the forward model returns nudot up to rounding
    # of M^-1 (|M| ~ 13, accelerations ~ 1): 1e-12.
    np.testing.assert_allclose(model.acceleration(nu, tau, friction=True), nudot, atol=1e-12)


@pytest.mark.parametrize("form", [name for name, f in FORMS.items() if not f.memory])
def test_forward_simulation_reproduces_the_path_fourth_order(form: str) -> None:
    params = VehicleParams(com_x=0.02, com_y=-0.03)
    path = CirclePath(period=4.0)
    coarse, fine = (_run(path, params, form, dt) for dt in (4e-3, 2e-3))
    # (A memory form's inverse dynamics has no store forces, so its own forward run leaves
    # the path: docs/tracking.md.) Without friction simulate() is classic RK4: the error
    # falls 2^4 = 16 times when h
    # halves (measured 15.9 to 16.0); [12, 20] allows the higher-order terms at 4 ms.
    assert 12.0 < coarse / fine < 20.0
    # Measured 2.5e-12 at 2 ms: 1e-9 is two orders of margin over integration error and
    # far below any model error.
    assert fine < 1e-9


def test_forward_simulation_with_friction_first_order() -> None:
    path = CirclePath(period=4.0)
    coarse, fine = (_run(path, ECCENTRIC, "corrected_rollers", dt) for dt in (2e-3, 1e-3))
    # With friction simulate() splits each RK4 step from an implicit Coulomb update, which
    # is first order: the error halves with h (measured ratio 2.22); [1.7, 2.6] allows
    # the O(h^2) remainder.
    assert 1.7 < coarse / fine < 2.6
    # Measured 1.2 mm at 1 ms for 0.17 N m axle friction torques over 5.5 s.
    assert fine < 3e-3


def test_tour_torques_stay_small() -> None:
    path = tour_path()
    tau = inverse_dynamics(VehicleParams(f=(2.6,) * 4), "corrected_rollers",
                           path.sample(np.arange(0.0, path.duration, 1e-3)))
    # 0.08 N m of inertia plus 0.17 N m of friction: the tour needs a quarter of the limit.
    assert np.max(np.abs(tau)) < 0.3


def test_bad_input() -> None:
    with pytest.raises(ParameterError, match="desired"):
        inverse_dynamics(VehicleParams(), "corrected", np.zeros((3, 3)))  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="form"):
        inverse_dynamics(VehicleParams(), "exact", CirclePath().sample(0.0))
