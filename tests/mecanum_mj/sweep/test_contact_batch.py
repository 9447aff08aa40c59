"""One rollout for many sweep points: the batch against one run at a time, and the
per-run divergence checks."""

from __future__ import annotations

import numpy as np
import pytest

from analytic.core.errors import SimulationError
from mecanum_mj import sim
from mecanum_mj.sim import RunStatus, run_contact_batch, structure_key
from mecanum_mj.sim.checks import check_states
from mecanum_mj.sweep.space import resolve

DT = 0.002


def test_a_batch_of_different_models_matches_single_runs_bit_for_bit():
    setups = [resolve({"contact.preset": "fast", "vehicle.n_rollers": 8, "vehicle.m_roller": m,
                       "contact.friction": mu, "contact.roller_phase": "random",
                       "contact.seed": seed, "scenario.mode": mode, "scenario.duration": 0.3})
              for m, mu, seed, mode in ((0.01, 1.0, 0, "north"), (0.03, 0.6, 1, "east"),
                                        (0.02, 1.2, 2, "rotate_cw"))]
    runs = [(s.vehicle, s.contact, s.scenario) for s in setups]
    assert len({structure_key(*r) for r in runs}) == 1
    batch = run_contact_batch(runs, nthread=2)
    for setup, result in zip(setups, batch, strict=True):
        ref = sim.simulate_contact(setup.vehicle, setup.contact, setup.scenario.torque,
                                   setup.scenario.duration, q0=setup.scenario.q0,
                                   qdot0=setup.scenario.qdot0)
        assert result.status is RunStatus.OK and result.run is not None
        # one conversion from recorded states serves both paths, so every field is equal
        for field in ("t", "q", "qdot", "phi", "phidot", "tau", "pos", "quat", "roller_angle"):
            np.testing.assert_array_equal(getattr(result.run, field), getattr(ref, field))


def test_points_of_different_structure_cannot_share_a_batch():
    a = resolve({"contact.preset": "fast", "vehicle.n_rollers": 8, "scenario.duration": 0.1})
    b = resolve({"contact.preset": "fast", "vehicle.n_rollers": 10, "scenario.duration": 0.1})
    with pytest.raises(ValueError, match="structures"):
        run_contact_batch([(a.vehicle, a.contact, a.scenario), (b.vehicle, b.contact, b.scenario)])


def _run(n: int = 5) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = np.arange(n) * DT
    qpos = np.zeros((n, 7))
    qpos[:, 3] = 1.0  # upright
    return t, qpos, np.zeros((n, 6))


def test_the_divergence_checks_say_when():
    t, qpos, qvel = _run()
    check_states(t, qpos, qvel, DT)  # a quiet run passes
    bad = qvel.copy()
    bad[3, 1] = np.nan
    with pytest.raises(SimulationError, match=r"NaN at t=0\.006"):
        check_states(t, qpos, bad, DT)
    reset = t.copy()
    reset[2:] -= 2 * DT
    with pytest.raises(SimulationError, match=r"reset the run .* t=0\.004"):
        check_states(reset, qpos, qvel, DT)
    fast = qvel.copy()
    fast[4, 0] = 2 * sim.MAX_SPEED
    with pytest.raises(SimulationError, match=r"diverged at t=0\.008"):
        check_states(t, qpos, fast, DT)
    tipped = qpos.copy()
    tipped[1, 3:5] = (np.cos(0.6), np.sin(0.6))  # 69 deg roll, beyond MAX_TILT = 60 deg
    with pytest.raises(SimulationError, match=r"tipped over at t=0\.002"):
        check_states(t, tipped, qvel, DT)
