"""The three-way comparison: the reduced forms and the contact model against the rigid
finite-roller model, wherever a comparison is made (compare, summary.json, MCAP, sweeps, the
command line). Short runs (0.4 s) on a 2 ms contact model: these tests check that the pairs
are computed, recorded and consistent, not how large they are (``tools/trust.py`` measures
that)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from analytic.core.params import VehicleParams
from mecanum_mj import scenarios
from mecanum_mj.comparison import (
    BUDGET_STEPS,
    DEFAULT_FORMS,
    FINITE_ROLLERS,
    Comparison,
    check_models,
    compare,
    form_metrics,
    metric_names,
)
from mecanum_mj.comparison.metrics import METRIC_FIELDS
from mecanum_mj.model.params import ContactParams
from mecanum_mj.sim import CONTACT

CONTACT_PARAMS = ContactParams.from_fields(timestep=0.002)
"""A cheap contact model, given explicitly so a change of the default preset does not move
these runs."""

DURATION = 0.4


@pytest.fixture(scope="module")
def east() -> Comparison:
    # Strafing spins the contact rollers, so hand-overs dissipate and every pair differs.
    return compare(VehicleParams(), CONTACT_PARAMS,
                   scenarios.mode_scenario("east", torque=0.5, duration=DURATION))


def test_finite_rollers_is_a_default_model_of_every_comparison(east):
    assert FINITE_ROLLERS in DEFAULT_FORMS
    assert list(east.tracks) == [CONTACT, *DEFAULT_FORMS]
    np.testing.assert_array_equal(east.tracks[FINITE_ROLLERS].t, east.tracks[CONTACT].t)
    assert set(east.metrics) == set(DEFAULT_FORMS)
    assert list(east.metrics_vs_finite_rollers) == [
        CONTACT, *(f for f in DEFAULT_FORMS if f != FINITE_ROLLERS)]
    assert east.finite_rollers is not None
    assert east.directions[FINITE_ROLLERS].passed


def test_three_way_pairs_are_the_direct_metrics_of_their_tracks(east):
    tracks = east.tracks
    exact = tracks[FINITE_ROLLERS]
    planar, yaw = east.motions
    for model, m in east.metrics_vs_finite_rollers.items():
        # The same function on the same tracks: equal to the last bit.
        assert m == form_metrics(model, exact, tracks[model], planar=planar, yaw=yaw)
    assert east.metrics[FINITE_ROLLERS] == form_metrics(
        FINITE_ROLLERS, tracks[CONTACT], exact, planar=planar, yaw=yaw)
    # The budget against finite_rollers: its steps 0, 3 and 4 are the presets, run in the
    # same batch, so their errors agree exactly.
    assert [label for label, _ in east.budget_vs_finite_rollers] == [
        label for label, _ in BUDGET_STEPS]
    for step, preset in ((0, "lin_shih"), (3, "corrected"), (4, "corrected_rollers")):
        assert east.budget_vs_finite_rollers[step][1].headline == \
            east.metrics_vs_finite_rollers[preset].headline


def test_three_way_final_position_errors_are_the_final_distances(east):
    # Every pair's final position error is the distance between its two tracks' final
    # positions (all tracks share the contact model's times, so resampling reproduces the
    # samples; rel 1e-12 covers the rounding of the interpolation weights). Strafing makes
    # the three points distinct: each distance is a real gap, not 0 = 0.
    final = {name: track.q[-1, :2] for name, track in east.tracks.items()}

    def gap(a: str, b: str) -> float:
        return float(np.hypot(*(final[a] - final[b])))

    pairs = [(east.metrics_vs_finite_rollers[CONTACT], CONTACT, FINITE_ROLLERS)]
    for form in ("lin_shih", "corrected", "corrected_rollers"):
        pairs += [(east.metrics_vs_finite_rollers[form], form, FINITE_ROLLERS),
                  (east.metrics[form], form, CONTACT)]
    for metrics, a, b in pairs:
        assert gap(a, b) > 1e-6, (a, b)  # a micrometre: far above rounding
        assert math.isclose(metrics.final_position_error, gap(a, b), rel_tol=1e-12), (a, b)


def test_summary_records_the_three_way_metrics_and_closed_energy_books(east):
    summary = json.loads(json.dumps(east.summary()))
    assert set(summary["metrics"]) == set(DEFAULT_FORMS)
    vs = summary["metrics_vs_finite_rollers"]
    assert set(vs) == {CONTACT, "lin_shih", "corrected", "corrected_rollers", "roller_memory"}
    assert set(vs[CONTACT]) == set(METRIC_FIELDS)
    assert vs[CONTACT]["headline"] == east.metrics_vs_finite_rollers[CONTACT].headline
    assert len(summary["budget_vs_finite_rollers"]) == len(BUDGET_STEPS)
    books = summary["energy"][FINITE_ROLLERS]
    assert set(books["kinetic_energy_change_J"]) == {"chassis", "wheels", "rollers", "total"}
    assert set(books["dissipated_J"]) == {"wheel_friction", "handover_impact"}
    work = books["motor_work_J"]
    lost = books["dissipated_J"]
    # Work = kinetic energy change + losses, to integration accuracy: RK4 at 10/3 ms with
    # exactly located hand-overs closes the books to about 1e-7 of the work (measured
    # 2e-7 over 0.5 s); 1e-5 leaves room for other runs without hiding a missing term
    # (the impact loss alone is about 1e-2 of the work here).
    closing = books["kinetic_energy_change_J"]["total"] + sum(lost.values())
    assert abs(work - closing) < 1e-5 * work
    assert books["residual_J"] == pytest.approx(work - closing, abs=1e-12)
    # Strafing dissipates at the hand-overs; a Table 2 mode has no wheel friction.
    assert lost["handover_impact"] > 1e-3 * work and lost["wheel_friction"] == 0.0
    assert books["dissipated_fraction"] == pytest.approx(lost["handover_impact"] / work,
                                                         rel=1e-12)
    run = east.finite_rollers
    assert run is not None
    assert work == float(run.energy.work[-1])


def test_flat_metrics_name_the_pairs(east):
    flat = east.metrics_dict()
    names = set(metric_names(DEFAULT_FORMS))
    assert {k for k in flat if not k.startswith("budget.")} == names
    assert flat["contact.vs_finite_rollers.headline"] == \
        east.metrics_vs_finite_rollers[CONTACT].headline
    assert flat["corrected_rollers.headline"] == east.metrics["corrected_rollers"].headline
    # Without finite_rollers, no pair against it is named.
    assert not [n for n in metric_names(("corrected",)) if "vs_finite_rollers" in n]


def test_the_mcap_log_has_a_finite_rollers_ghost_and_its_errors(east, tmp_path):
    from mcap.reader import make_reader

    from mecanum_mj.outputs import write_outputs

    write_outputs(east, tmp_path, log_rate=20.0)
    with open(tmp_path / "run.mcap", "rb") as fh:
        reader = make_reader(fh)
        summary = reader.get_summary()
        assert summary is not None
        topics = {ch.topic for ch in summary.channels.values()}
    from mcap_signals import signal_rows

    errors = signal_rows(tmp_path / "run.mcap", "/errors")
    assert {"/finite_rollers/pose", "/finite_rollers/state"} <= topics
    last = errors[-1]
    # The MCAP carries the same series as the comparison (the log samples at 20 Hz, on the
    # 100 Hz grid: the last sample is the run's last).
    assert last["contact_vs_finite_rollers_dpos"] == pytest.approx(
        east.metrics_vs_finite_rollers[CONTACT].final_position_error, rel=1e-12)
    assert "finite_rollers_dpos" in last


def test_model_names_are_checked():
    from analytic.core.errors import ParameterError

    assert check_models(["finite_rollers"]) == ("finite_rollers",)
    with pytest.raises(ParameterError, match="finite_rollers"):
        check_models(["finite_roller"])
    with pytest.raises(ParameterError, match="twice"):
        check_models(["corrected", "corrected"])


def test_a_sweep_with_finite_rollers_records_its_metrics(tmp_path):
    from mecanum_mj.sweep.config import config_from_dict
    from mecanum_mj.sweep.run import run_sweep
    from mecanum_mj.sweep.space import resolve
    from mecanum_mj.sweep.store import read_results

    config = config_from_dict({
        "sweep": {"name": "three_way", "batch": 2, "forms": ["corrected", "finite_rollers"],
                  "metrics": ["*.headline", "*.vs_finite_rollers.final_position_error"]},
        "base": {"scenario": {"duration": 0.3}, "contact": {"timestep": 0.002}},
        "grid": {"scenario": {"mode": ["east", "rotate_ccw"]}},
    })
    result = run_sweep(config, tmp_path / "out", workers=1, progress=False)
    assert result.counts == {"ok": 2, "failed": 0, "invalid": 0}
    table = read_results(tmp_path / "out")
    for name in ("finite_rollers.headline", "contact.vs_finite_rollers.headline",
                 "corrected.vs_finite_rollers.headline",
                 "contact.vs_finite_rollers.final_position_error"):
        assert name in table.columns
    row = next(r for r in table.rows if r["scenario.mode"] == "east")
    point = next(p for p in config.points() if p.point_id == row["point_id"])
    setup = resolve(point.mapping)
    single = compare(setup.vehicle, setup.contact, setup.scenario, models=config.forms,
                     budget=False).metrics_dict()
    # The sweep runs the same finite-roller model on the same grid and the reduced forms in
    # a batch with a vectorised torque path: equal to the single comparison to rounding.
    for name in ("corrected.vs_finite_rollers.headline", "contact.vs_finite_rollers.headline",
                 "finite_rollers.headline"):
        assert math.isclose(float(row[name]), single[name], rel_tol=1e-9, abs_tol=1e-12)


def test_cli_forms_finite_rollers(capsys):
    from mecanum_mj.cli import main

    code = main(["modes", "--mode", "north", "--duration", "0.3", "--timestep", "0.002",
                 "--forms", "finite_rollers"])
    out = capsys.readouterr().out
    assert code == 0
    rows = [line.split() for line in out.splitlines() if line.startswith("mode_north")]
    assert [r[1] for r in rows] == ["finite_rollers", "contact"]
    assert "vs finite_rollers %" in out
    code = main(["modes", "--mode", "north", "--duration", "0.3", "--timestep", "0.002",
                 "--forms", "finite_rollers", "--json"])
    summary = json.loads(capsys.readouterr().out)[0]
    assert code == 0
    assert set(summary["metrics_vs_finite_rollers"]) == {CONTACT}
    # The table's last two columns of the contact row are its headline against
    # finite_rollers, then its own dissipation (short runs from rest may book slightly
    # negative: stored contact energy); the same run in one process gives the same
    # headline, printed in percent to two decimals (half a unit: 0.005).
    headline = summary["metrics_vs_finite_rollers"][CONTACT]["headline"]
    assert headline > 0
    assert abs(float(rows[1][-2]) - 100 * headline) <= 0.005 + 1e-12
    assert FINITE_ROLLERS in summary["energy"]
    code = main(["modes", "--reduced-only", "--forms", "finite_rollers", "--mode", "north",
                 "--duration", "0.3", "--json"])
    records = json.loads(capsys.readouterr().out)
    assert code == 0
    assert [(r["mode"], r["form"]) for r in records] == [("north", FINITE_ROLLERS)]
    code = main(["modes", "--reduced-only", "--forms", "finite_rollers", "--seed", "3"])
    assert code == 2  # contact-model options go with the contact model, not --reduced-only
    assert "--reduced-only" in capsys.readouterr().err
