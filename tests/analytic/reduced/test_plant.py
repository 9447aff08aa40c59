"""ReducedPlant: the same integrator as simulate(), one held torque at a time."""

import numpy as np
import pytest

from analytic import FORMS, ParameterError, SimulationError, VehicleParams, simulate
from analytic.reduced.plant import ReducedPlant

PARAMS = VehicleParams(com_x=0.02, f=(2.6, 2.0, 2.6, 3.0))
TAU = np.array([0.4, -0.1, 0.3, 0.2])


@pytest.mark.parametrize("form", list(FORMS))
def test_matches_simulate(form: str) -> None:
    q0, qdot0 = np.array([0.1, -0.2, 0.3]), np.array([0.05, 0.0, 0.4])
    plant = ReducedPlant(PARAMS, form, dt=1e-3, q0=q0, qdot0=qdot0)
    plant.advance(TAU, 500)
    run = simulate(PARAMS, form, TAU, t_end=0.5, dt=1e-3, q0=q0, qdot0=qdot0, squeeze=True)
    # Same RK4 step and friction update on the same state; only the force rows G tau are
    # formed in another order: 1e-13 is rounding carried over 500 steps.
    np.testing.assert_allclose(plant.q, run.q[-1], atol=1e-13)
    np.testing.assert_allclose(plant.qdot, run.qdot[-1], atol=1e-13)
    assert plant.t == pytest.approx(0.5)


def test_held_by_friction() -> None:
    plant = ReducedPlant(PARAMS, "corrected", q0=(1.0, 2.0, 0.5))
    plant.advance(0.05 * np.ones(4), 100)  # below the 0.13 to 0.2 N m axle friction
    np.testing.assert_array_equal(plant.state, [1.0, 2.0, 0.5, 0.0, 0.0, 0.0])


def test_bad_input() -> None:
    plant = ReducedPlant(PARAMS, "corrected")
    with pytest.raises(ParameterError, match="tau"):
        plant.advance(np.zeros(3))
    with pytest.raises(ParameterError, match="q0"):
        plant.reset(q0=(0.0, float("nan"), 0.0))
    with pytest.raises(ParameterError, match="dt"):
        ReducedPlant(PARAMS, "corrected", dt=0.0)
    with pytest.raises(SimulationError, match="diverged"):
        ReducedPlant(VehicleParams(), "corrected", dt=1.0).advance(1e6 * np.ones(4), 3)
