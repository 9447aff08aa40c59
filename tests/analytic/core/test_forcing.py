"""Torque inputs: a vectorised callable is the plain callable, evaluated once per block."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from analytic import ParameterError, VectorizedTorque, VehicleParams, simulate

AMP = np.array([0.5, -0.3, 0.4, 0.2])


def _plain(t: float) -> np.ndarray:
    return AMP * (1.0 - 0.3 * t) + 0.1 * t * t


def _many(times: np.ndarray) -> np.ndarray:
    t = times[:, None]
    return AMP * (1.0 - 0.3 * t) + 0.1 * t * t


def test_vectorized_callable_equals_the_plain_callable_bit_for_bit():
    # Polynomial torques: the same elementwise float operations whether t is a scalar or an
    # array element, so the two inputs must give identical runs, not merely close ones.
    kw: dict[str, Any] = {"t_end": 1.0, "dt": 1e-3, "qdot0": [0.1, 0.2, 0.3], "squeeze": True}
    a = simulate(VehicleParams(), "corrected", _plain, **kw)
    b = simulate(VehicleParams(), "corrected", VectorizedTorque(_many), **kw)
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_array_equal(a.tau, b.tau)


def test_vectorized_callable_per_vehicle():
    gains = np.array([1.0, 2.0, -1.0])

    def batch(times: np.ndarray) -> np.ndarray:
        return _many(times)[:, None, :] * gains[None, :, None]

    traj = simulate(VehicleParams(), "corrected", VectorizedTorque(batch), t_end=0.5)
    assert traj.batch == 3
    np.testing.assert_array_equal(traj.tau[1], 2.0 * traj.tau[0])


@pytest.mark.parametrize(
    ("fn", "needle"),
    [
        (lambda times: np.zeros((times.size, 3)), "must have shape"),
        (lambda times: np.zeros(4), "must have shape"),
        (lambda times: np.full((times.size, 4), np.nan), "finite"),
    ],
)
def test_bad_vectorized_torques_are_named(fn, needle):
    with pytest.raises(ParameterError, match=needle):
        simulate(VehicleParams(), "corrected", VectorizedTorque(fn), t_end=0.1)


def test_vectorized_torque_needs_a_callable():
    with pytest.raises(ParameterError, match="fn"):
        VectorizedTorque(3.0)  # type: ignore[arg-type]
