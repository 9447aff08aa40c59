"""Work-energy balance of the integrated runs, with and without friction."""

import math

import numpy as np
import pytest

from analytic import FORMS, VehicleParams, simulate
from analytic.reduced import energy_balance, kinetic_energy

OFFSET = VehicleParams(com_x=0.03, com_y=-0.04)


def _torque(t: float) -> np.ndarray:
    return np.array([0.5 * math.sin(2 * t), 0.4 * math.cos(3 * t) - 0.1, 0.3 + 0.2 * t,
                     -0.6 * math.sin(t + 1)])


CLOSED_FORMS = [name for name, f in FORMS.items() if not f.memory]
"""The forms whose energy is 1/2 nu^T M nu alone (the roller store keeps its own books:
tests/analytic/reduced/test_roller_memory.py)."""


@pytest.mark.parametrize("form", CLOSED_FORMS)
def test_work_equals_kinetic_energy_change(form: str) -> None:
    tr = simulate(OFFSET, form, _torque, t_end=2.0, qdot0=[0.4, -0.3, 2.0], squeeze=True)
    bal = energy_balance(tr)
    scale = np.abs(bal.work).max() + bal.kinetic.max()
    # RK4 at 1 ms (state error ~1e-12) and cumulative Simpson on 1 ms samples (error
    # ~dt^4 |P''''| ~ 1e-12): the balance holds far inside 1e-9 of the energies.
    assert np.abs(bal.residual).max() < 1e-9 * scale
    assert np.abs(bal.work).max() > 0.1 * scale  # the torques did real work


@pytest.mark.parametrize("form", CLOSED_FORMS)
def test_coasting_keeps_kinetic_energy(form: str) -> None:
    tr = simulate(OFFSET, form, None, t_end=3.0, qdot0=[1.0, 0.0, 2.0], squeeze=True)
    ke = kinetic_energy(OFFSET, form, tr.nu)
    # The rotating-frame and gyroscopic terms do no work: only RK4's O(h^4) drift.
    np.testing.assert_allclose(ke, ke[0], rtol=1e-10)


def test_friction_balance_converges_at_first_order() -> None:
    p = VehicleParams(f=(0.8, 1.2, 0.6, 1.0))
    residuals = []
    for dt in (2e-3, 1e-3):
        # Fast enough that no wheel stops within the run: pure Coulomb slip.
        tr = simulate(p, "corrected", _torque, t_end=1.0, dt=dt, qdot0=[0.0, 3.0, 0.5],
                      squeeze=True)
        assert np.all(np.abs(tr.phidot) > 1.0)
        bal = energy_balance(tr)
        residuals.append(abs(bal.residual[-1]))
        dissipated = bal.dissipated[-1]
    # The friction splitting is first order: the balance error halves with dt
    # (ratio 2 within 10 %), and is a small fraction of the dissipated energy.
    assert 1.8 < residuals[0] / residuals[1] < 2.2
    assert residuals[1] < 2e-3 * dissipated
