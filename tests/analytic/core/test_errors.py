"""Bad input: every case raises ParameterError naming the parameter, value and valid range."""

import math
from collections.abc import Callable

import numpy as np
import pytest

from analytic import ModelForm, ParameterError, TorqueProfile, VehicleParams, simulate
from analytic.core import roller_mass_properties, roller_profile
from analytic.modes import get_mode, run_modes
from analytic.reduced import get_form, inverse_kinematics

P = VehicleParams()


def _sim(**kw: object) -> Callable[[], object]:
    args = {"t_end": 0.01, **kw}
    return lambda: simulate(**args)  # type: ignore[arg-type]


CASES: list[tuple[str, Callable[[], object], str, str]] = [
    ("m_b", lambda: VehicleParams(m_b=-1.0), "-1.0", "> 0"),
    ("m_w", lambda: VehicleParams(m_w=0.0), "0.0", "> 0"),
    ("I_b", lambda: VehicleParams(I_b=math.nan), "nan", "> 0"),
    ("r", lambda: VehicleParams(r=-0.06), "-0.06", "> 0"),
    ("a", lambda: VehicleParams(a=0.0), "0.0", "> 0"),
    ("com_x", lambda: VehicleParams(com_x=0.3), "0.3", "(-0.237, 0.237)"),
    ("f[2]", lambda: VehicleParams(f=(0, 0, -1, 0)), "-1.0", "[0, inf)"),
    ("n_rollers", lambda: VehicleParams(n_rollers=2), "2", ">= 3"),
    ("tau[1, 0]", lambda: TorqueProfile(np.array([0.0, 1.0]),
                                       np.array([[0, 0, 0, 0], [math.nan, 0, 0, 0]])),
     "nan", "finite"),
    ("tau[0, 0]", lambda: TorqueProfile.constant([math.inf, 0, 0, 0]), "inf", "finite"),
    ("t[2]", lambda: TorqueProfile(np.array([0.0, 1.0, 1.0]), np.zeros((3, 4))), "1.0", "increase"),
    ("tau", lambda: TorqueProfile(np.array([0.0, 1.0]), np.zeros((2, 3))), "(2, 3)", "(2, 4)"),
    ("form", lambda: get_form("seed"), "'seed'", "lin_shih, corrected, corrected_rollers"),
    ("yaw_inertia", lambda: ModelForm(yaw_inertia="printed"),  # type: ignore[arg-type]
     "'printed'", "'lin_shih', 'exact'"),
    ("gyroscopic", lambda: ModelForm(gyroscopic=1), "1", "True or False"),  # type: ignore
    ("dt", _sim(dt=0.0), "0.0", "> 0"),
    ("t_end", _sim(t_end=-1.0), "-1.0", "> 0"),
    ("t_end", _sim(t_end=0.0105), "0.0105", "whole number of steps"),
    ("decimation", _sim(decimation=3), "3", "divide"),
    ("q0", _sim(q0=[0.0, 0.0]), "(2,)", "(3,) or (batch, 3)"),
    ("qdot0", _sim(qdot0=[0.0, math.nan, 0.0]), "nan", "finite"),
    ("torque", _sim(torque=np.zeros(5)), "(5,)", "(4,) or (batch, 4)"),
    ("torque(t=0)", _sim(torque=lambda t: np.zeros(3)), "(3,)", "(4,) or (batch, 4)"),
    ("torque(t=0.0005)", _sim(torque=lambda t: np.full(4, math.nan if t > 0 else 0.0)),
     "nan", "finite"),
    ("batch", _sim(params=[P, P], q0=np.zeros((3, 3))), "params: 2, q0: 3", "same length"),
    ("params", _sim(params={"m_b": 9.0}), "{'m_b': 9.0}", "VehicleParams"),
    ("psi", lambda: roller_profile(P, 0.5), "0.5", "[-pi/n, pi/n]"),
    ("rho_mid", lambda: roller_profile(VehicleParams(n_rollers=3, rho_mid=0.02), 0.0),
     "0.02", "must exceed R (1 - cos(pi/n))"),
    ("nodes", lambda: roller_mass_properties(P, nodes=1), "1", ">= 2"),
    ("qdot", lambda: inverse_kinematics(P, 0.0, [1.0, 2.0]), "(2,)", "(..., 3)"),
    ("mode", lambda: get_mode("up"), "'up'", "north, south"),
    ("torque", lambda: run_modes(torque=math.inf), "inf", "finite"),
]


@pytest.mark.parametrize(("name", "call", "value", "valid"), CASES,
                         ids=[f"{i}-{c[0]}" for i, c in enumerate(CASES)])
def test_bad_input_is_named(name: str, call: Callable[[], object], value: str,
                            valid: str) -> None:
    with pytest.raises(ParameterError) as info:
        call()
    err = info.value
    msg = str(err)
    assert err.name == name, msg
    assert value in msg and valid in msg, msg


def test_parameter_error_survives_pickling():
    import pickle

    from analytic.core.errors import ParameterError

    err = ParameterError("m_b", -1.0, "must be a finite number > 0 kg")
    back = pickle.loads(pickle.dumps(err))
    assert type(back) is ParameterError and str(back) == str(err)
    assert (back.name, back.value, back.valid) == (err.name, err.value, err.valid)


def test_step_refusal_suggests_only_a_step_an_integrator_takes():
    from analytic.core.bounds import LARGEST_TIMESTEP, MAX_STEPS, check_steps
    from analytic.core.errors import ParameterError

    check_steps("--duration", 10.0, 10.0, 1e-3)  # 1e4 steps: within the bound
    with pytest.raises(ParameterError) as short:  # 2e7 steps of 0.5 ms: 2 ms would do
        check_steps("--duration", 1e4, 1e4, 5e-4)
    assert "a duration of at most 5000 s" in str(short.value)
    assert "or a timestep of at least 0.001 s" in str(short.value)
    long = 10 * LARGEST_TIMESTEP * MAX_STEPS  # would need steps no integrator takes
    with pytest.raises(ParameterError) as far:
        check_steps("--duration", long, long, 2.5e-4)
    assert "or a timestep" not in str(far.value)


@pytest.mark.parametrize(
    ("value", "low", "high", "accepted"),
    [(3, 3, None, True), (np.int64(7), 3, None, True), (2, 3, None, False),
     (16, 16, 32, True), (32, 16, 32, True), (33, 16, 32, False), (15, 16, 32, False),
     (True, 0, None, False), (np.bool_(True), 0, None, False), (3.0, 0, None, False),
     ("3", 0, None, False)],
)
def test_the_one_integer_check_takes_integers_in_range_only(value, low, high, accepted):
    from analytic.core.errors import check_integer

    if accepted:
        result = check_integer("count", value, low, high)
        assert result == value and type(result) is int
        return
    with pytest.raises(ParameterError) as info:
        check_integer("count", value, low, high, unit="pixels")
    bound = f">= {low}" if high is None else f"in [{low}, {high}] pixels"
    assert info.value.name == "count" and f"must be an integer {bound}" in str(info.value)
