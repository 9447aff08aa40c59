"""ReducedPlant: the same integrator as simulate(), one held torque at a time."""

import numpy as np
import pytest

from analytic import FORMS, ParameterError, SimulationError, VehicleParams, simulate
from analytic.reduced.plant import ReducedPlant
from analytic.reduced.stepper import MAX_SPEED

PARAMS = VehicleParams(com_x=0.02, f=(2.6, 2.0, 2.6, 3.0))
TAU = np.array([0.4, -0.1, 0.3, 0.2])


@pytest.mark.parametrize("form", list(FORMS))
def test_matches_simulate(form: str) -> None:
    q0, qdot0 = np.array([0.1, -0.2, 0.3]), np.array([0.05, 0.0, 0.4])
    plant = ReducedPlant(PARAMS, form, dt=1e-3, q0=q0, qdot0=qdot0)
    for _ in range(100):  # 100 held periods of 5 steps: the steps of one 500-step run
        plant.advance(TAU, 5)
    run = simulate(PARAMS, form, TAU, t_end=0.5, dt=1e-3, q0=q0, qdot0=qdot0, decimation=5,
                   squeeze=True)
    # One stepper (RK4, friction, divergence check) and the same force rows G tau: in one
    # process the plant's samples are simulate()'s records bit for bit.
    samples = plant.samples()
    for name in ("q", "qdot", "nu", "phi", "phidot", "tau"):
        np.testing.assert_array_equal(getattr(samples, name), getattr(run, name), err_msg=name)
    np.testing.assert_array_equal(plant.state, np.concatenate([run.q[-1], run.qdot[-1]]))
    # Sample times: the plant counts steps (k 5 dt), simulate multiplies (k 5) dt.
    np.testing.assert_allclose(samples.t, run.t, rtol=0, atol=1e-15)
    assert samples.forms == run.forms and samples.params == run.params


def test_samples_hold_each_torque_from_its_sample_on() -> None:
    plant = ReducedPlant(PARAMS, "corrected")
    torques = [TAU, 2 * TAU, -TAU]
    for tau in torques:
        plant.advance(tau, 3)
    samples = plant.samples()
    # K advances give K + 1 samples; the last repeats the torques held last.
    np.testing.assert_array_equal(samples.tau, [*torques, torques[-1]])
    np.testing.assert_allclose(samples.t, [0.0, 3e-3, 6e-3, 9e-3], rtol=0, atol=1e-15)
    plant.reset()
    assert plant.samples().t.tolist() == [0.0]  # reset forgets the samples


def test_one_divergence_limit_for_plant_and_simulate() -> None:
    # Torques that drive |nu| past MAX_SPEED within a few 1 s steps: both raise at the
    # same step with the same message, since they step through one ReducedStepper.
    tau = 1e6 * np.ones(4)
    with pytest.raises(SimulationError) as sim:
        simulate(VehicleParams(), "corrected", tau, t_end=5.0, dt=1.0)
    with pytest.raises(SimulationError) as plant:
        ReducedPlant(VehicleParams(), "corrected", dt=1.0).advance(tau, 5)
    assert str(sim.value) == str(plant.value)
    assert f"beyond {MAX_SPEED:g}" in str(sim.value)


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
