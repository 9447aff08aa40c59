"""The fit recovers known parameters from noisy synthetic logs, its intervals cover the
truth, and what runs cannot identify is found and named."""

from __future__ import annotations

import numpy as np
import pytest

from analytic.core.errors import ParameterError
from analytic.core.params import VehicleParams
from analytic.fit import (
    LogNoise,
    NoiseModel,
    RunData,
    Selection,
    analyse,
    design_programme,
    fit_runs,
    synthetic_runs,
)
from analytic.fit.problem import FitProblem

NOMINAL = VehicleParams(f=(0.4,) * 4)
"""The starting vehicle: the seed's, with 0.4 N of axle friction per wheel."""

TRUTH = NOMINAL.replace(m_b=NOMINAL.m_b * 1.10, I_b=NOMINAL.I_b * 0.92, com_x=0.02,
                        f=(0.6,) * 4)
"""The vehicle the logs come from: mass +10 %, yaw inertia -8 %, a 2 cm centre-of-mass
offset, friction x1.5."""

NOISE = NoiseModel(torque=0.02)
"""The fit's noise model: the defaults (1 mm, 0.5 degrees) and 2 % torque noise, as in
the logs (:class:`LogNoise`'s defaults)."""


def _truth(name: str) -> float:
    return float(TRUTH.f[0]) if name == "f" else float(getattr(TRUTH, name))


TRUTH_RUNS = {
    "corrected_rollers": (("north", "east", "north_east", "rotate_ccw", "north+rotate_ccw",
                           "east+rotate_ccw", "north_east+rotate_ccw", "south"), 2.0),
    # The memory form costs several times more per step in a small batch: five 1 s runs,
    # which still determine mass and yaw inertia to better than 1 % (0.64 % and 0.94 %).
    "roller_memory": (("north", "east", "rotate_ccw", "north+rotate_ccw", "north_east"), 1.0),
}
"""Per form, the truth-recovery logs: manoeuvres and duration [s]."""


@pytest.mark.parametrize("form", sorted(TRUTH_RUNS))
def test_truth_recovered_within_one_percent_where_the_data_determine_it(form: str) -> None:
    names, duration = TRUTH_RUNS[form]
    runs = synthetic_runs(names, params=TRUTH, form=form, duration=duration, seed=1)
    result = fit_runs(runs, form=form, params=NOMINAL,
                      selection=Selection(names=("m_b", "I_b", "com_x", "f")), noise=NOISE,
                      resample=False)
    assert result.identifiability.full_rank
    determined = 0
    for est in result.estimates:
        truth = _truth(est.name)
        # Those the data determine to better than 1 % (95 % half-width below 1 % of the
        # value) are within 1 % of it: the goal's bound, not a loosened one. (Whether the
        # intervals cover the truth is a matter of many seeds: the coverage test.)
        if est.gauss_newton.half_width < 0.01 * abs(truth):
            determined += 1
            assert abs(est.value - truth) < 0.01 * abs(truth), est
    # Mass and yaw inertia at least are determined to 1 % by these runs.
    assert determined >= 2
    # The fit starts 10 % away on a nearly linear problem: a few Gauss-Newton steps.
    assert result.evaluations <= 15


def test_gauss_newton_intervals_cover_the_truth_in_ninety_percent_of_fifty_seeds() -> None:
    # Small runs keep it fast: two 0.5 s manoeuvres at 40 Hz, two parameters.
    truth = VehicleParams().replace(m_b=VehicleParams().m_b * 1.1,
                                    I_b=VehicleParams().I_b * 0.92)
    covered = total = 0
    for seed in range(50):
        runs = synthetic_runs(["north", "rotate_ccw"], params=truth, form="corrected",
                              duration=0.5, rate=40.0, seed=seed)
        result = fit_runs(runs, form="corrected", selection=Selection(names=("m_b", "I_b")),
                          noise=NOISE, resample=False, refuse_unidentified=False)
        for est in result.estimates:
            covered += est.gauss_newton.covers(float(getattr(truth, est.name)))
            total += 1
    # 95 % intervals: 90 % of 100 is 4.6 binomial standard deviations below 95 %.
    assert covered >= 0.9 * total, covered


def test_same_seed_same_fit() -> None:
    runs = synthetic_runs(["north", "rotate_ccw"], params=TRUTH, form="corrected",
                          duration=0.3, rate=50.0, seed=4)
    again = synthetic_runs(["north", "rotate_ccw"], params=TRUTH, form="corrected",
                           duration=0.3, rate=50.0, seed=4)
    sel = Selection(names=("m_b", "I_b"))
    a = fit_runs(runs, form="corrected", selection=sel, resample=False)
    b = fit_runs(again, form="corrected", selection=sel, resample=False)
    # Bit for bit within one process: the same logs and the same arithmetic.
    assert [e.value for e in a.estimates] == [e.value for e in b.estimates]


def test_translation_only_runs_cannot_separate_mass_yaw_and_wheel_inertia() -> None:
    runs = synthetic_runs(["north", "east"], params=VehicleParams(), form="corrected",
                          duration=0.5, rate=50.0, noise=None)
    sel = Selection(names=("m_b", "I_b", "I_w"))
    problem = FitProblem(runs, form="corrected", params=VehicleParams(), selection=sel,
                         noise=NoiseModel())
    ident = analyse(problem.jacobian(problem.start()), sel.names)
    # Translation sees m_b + 4 I_w / r^2 only, and no yaw inertia at all: rank 1 of 3.
    assert ident.rank == 1
    assert ident.condition > 1e12
    assert set(ident.unidentified()) == {"m_b", "I_b", "I_w"}
    # The mass-wheel combination: a relative change dm/m_b = -(4 I_w / r^2) dI_w/I_w / m_b.
    combo = next(c for c in ident.combinations if "I_w" in c.weights and "m_b" in c.weights)
    ratio = combo.weights["m_b"] / combo.weights["I_w"]
    p = VehicleParams()
    # 1e-4: the singular vector carries the columns' forward-difference error (about 1e-6
    # relative, DIFFERENCE_STEP), ~1e-5 on the small m_b weight (0.13); ten times that.
    assert ratio == pytest.approx(-4 * p.I_w / p.r**2 / p.m_b, rel=1e-4)
    with pytest.raises(ParameterError, match=r"cannot all be identified.*rotate_c?c?w run"):
        fit_runs(runs, form="corrected", selection=sel, resample=False)


def test_a_log_too_short_is_refused() -> None:
    t = np.linspace(0.0, 0.01, 5)
    with pytest.raises(ParameterError, match="at least 10 samples"):
        RunData(name="short", t=t, tau=np.zeros((5, 4)), q=np.zeros((5, 3)))


def test_a_run_too_short_to_show_a_parameter_is_refused() -> None:
    # 0.1 s of north with exact torques: the vehicle does not turn, so the yaw inertia is
    # not seen at all.
    runs = synthetic_runs(["north"], params=VehicleParams(), form="corrected",
                          duration=0.1, rate=100.0, noise=None)
    with pytest.raises(ParameterError, match=r"\+1.00 I_b"):
        fit_runs(runs, form="corrected", selection=Selection(names=("m_b", "I_b")))


def test_a_log_with_a_gap_is_refused() -> None:
    t = np.r_[np.linspace(0.0, 0.5, 26), np.linspace(0.7, 1.0, 16)]
    with pytest.raises(ParameterError, match="gap"):
        RunData(name="gappy", t=t, tau=np.zeros((t.size, 4)), q=np.zeros((t.size, 3)))


def test_log_noise_is_the_stated_size() -> None:
    exact = synthetic_runs(["north"], params=VehicleParams(), form="corrected", noise=None)[0]
    noisy = synthetic_runs(["north"], params=VehicleParams(), form="corrected",
                           noise=LogNoise(), seed=2)[0]
    dev = noisy.q[:, 0] - exact.q[:, 0]
    # 201 samples: the sample deviation of a 1 mm normal is within 15 % at 3 sigma.
    assert np.std(dev) == pytest.approx(1e-3, rel=0.15)


def test_designed_programme_beats_table_2_on_the_same_budget() -> None:
    sel = Selection(names=("m_b", "I_b", "I_w"))
    design, table2 = design_programme(selection=sel, duration=3.0, segments=3)
    # Table 2's translations and rotations see two combinations of the three: whatever
    # three modes, some parameter is left with a standard deviation above its own size.
    assert np.max(table2.std) > 1.0
    # A translation with a rotation sees the gyroscopic term and separates all three: at
    # 1 mm / 0.5 degree noise in 1 s segments each to a few percent of its size at worst
    # (the wheel inertia, 1.2 % measured), against more than 100 % from Table 2 alone.
    assert any("+" in s for s in design.segments)
    assert np.max(design.std) < 0.05
    assert design.log_det > table2.log_det
