"""Sweep files: grids, samples, validation before any work, stable point keys."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

from analytic.core.errors import ParameterError
from analytic.modes import MODE_NAMES
from mecanum_mj.scenarios import TOUR_FRICTION
from mecanum_mj.sweep.config import config_from_dict, load_config, point_hash
from mecanum_mj.sweep.space import resolve, resolve_point

SWEEPS = Path(__file__).resolve().parents[3] / "mecanum_mj" / "sweep" / "sweeps"


def _grid(**axes):
    return {"sweep": {"name": "t"}, "grid": axes}


def test_grid_is_the_cartesian_product_in_file_order():
    cfg = config_from_dict(_grid(vehicle={"n_rollers": [8, 10], "m_roller": [0.01, 0.02]},
                                 scenario={"mode": ["north", "east", "rotate_cw"]}))
    pts = cfg.points()
    assert cfg.n_points == len(pts) == 12
    got = [tuple(v for _, v in p.varied) for p in pts]
    assert got == list(itertools.product([8, 10], [0.01, 0.02], ["north", "east", "rotate_cw"]))
    assert [p.index for p in pts] == list(range(12))
    assert len({p.point_id for p in pts}) == 12


def test_ranges_and_all_modes():
    cfg = config_from_dict(_grid(
        vehicle={"m_roller": {"start": 0.01, "stop": 0.03, "num": 3},
                 "n_rollers": {"start": 8, "stop": 12, "step": 2}},
        scenario={"mode": "all"}))
    axes = {a.key: a.values for a in cfg.axes}
    # linspace's values differ from the decimal literals by rounding only.
    np.testing.assert_allclose(np.array(axes["vehicle.m_roller"], dtype=float),
                               [0.01, 0.02, 0.03], rtol=1e-12)
    assert axes["vehicle.n_rollers"] == (8, 10, 12)
    assert all(isinstance(n, int) for n in axes["vehicle.n_rollers"])
    assert axes["scenario.mode"] == MODE_NAMES


@pytest.mark.parametrize("method", ["sobol", "halton", "lhs"])
def test_sample_is_reproducible_and_inside_its_ranges(method):
    data = {"sweep": {"name": "s"},
            "sample": {"method": method, "n": 16, "seed": 3,
                       "ranges": {"contact": {"friction": [0.5, 1.5]},
                                  "vehicle": {"n_rollers": [8, 14]}}}}
    a = config_from_dict(data).points()
    b = config_from_dict(data).points()
    assert [p.params for p in a] == [p.params for p in b]
    mu = np.array([dict(p.varied)["contact.friction"] for p in a])
    n = [dict(p.varied)["vehicle.n_rollers"] for p in a]
    # the sampled values stay in the configured ranges (bounds of the config, not tolerances)
    assert np.all((mu >= 0.5) & (mu <= 1.5))
    assert all(isinstance(k, int) and 8 <= k <= 14 for k in n)
    # A space-filling sample of 16 points covers each half of the range.
    assert np.any(mu < 1.0) and np.any(mu > 1.0)
    other = config_from_dict({**data, "sample": {**data["sample"], "seed": 4}}).points()
    assert [p.params for p in other] != [p.params for p in a]


def test_grid_times_sample():
    cfg = config_from_dict({"grid": {"scenario": {"mode": ["north", "east"]}},
                            "sample": {"n": 4, "ranges": {"contact": {"damping": [10, 101]}}}})
    pts = cfg.points()
    assert len(pts) == 8
    assert cfg.swept_keys == ("scenario.mode", "contact.damping")


@pytest.mark.parametrize("data, key", [
    (_grid(vehicle={"rollers": [8]}), "grid.vehicle.rollers"),
    (_grid(chassis={"m_b": [8]}), "grid.chassis.m_b"),
    ({"sweeep": {}}, "sweeep"),
    ({"sweep": {"nmae": "x"}, "grid": {"vehicle": {"m_b": [9.0]}}}, "sweep.nmae"),
    ({"base": {"vehicle": {"mb": 9.0}}, "grid": {"vehicle": {"m_b": [9.0]}}}, "base.vehicle.mb"),
])
def test_unknown_names_are_rejected_with_the_valid_ones(data, key):
    with pytest.raises(ParameterError) as err:
        config_from_dict(data)
    assert err.value.name == key
    assert "valid" in err.value.valid


@pytest.mark.parametrize("axes, key, fragment", [
    ({"vehicle": {"n_rollers": [8, 2]}}, "grid.vehicle.n_rollers", ">= 3"),
    ({"vehicle": {"m_roller": [-0.01]}}, "grid.vehicle.m_roller", "> 0"),
    ({"contact": {"collision": ["cube"]}}, "grid.contact.collision[0]", "ellipsoid"),
    ({"scenario": {"mode": ["up"]}}, "grid.scenario.mode[0]", "north"),
    ({"vehicle": {"n_rollers": [8.5]}}, "grid.vehicle.n_rollers[0]", "int"),
    ({"vehicle": {"n_rollers": []}}, "grid.vehicle.n_rollers", "at least one"),
    ({"vehicle": {"n_rollers": [8, 8]}}, "grid.vehicle.n_rollers", "distinct"),
    ({"vehicle": {"m_b": {"start": 1, "stop": 2}}}, "grid.vehicle.m_b", "num or step"),
])
def test_bad_values_name_the_key_and_the_valid_range(axes, key, fragment):
    with pytest.raises(ParameterError) as err:
        config_from_dict(_grid(**axes))
    assert err.value.name == key
    assert fragment in str(err.value)


def test_a_sweep_needs_points_and_only_numeric_ranges_can_be_sampled():
    with pytest.raises(ParameterError, match="grid"):
        config_from_dict({"sweep": {"name": "empty"}})
    with pytest.raises(ParameterError, match="numeric"):
        config_from_dict({"sample": {"n": 2, "ranges": {"scenario": {"mode": [0, 1]}}}})
    with pytest.raises(ParameterError, match="low < high"):
        config_from_dict({"sample": {"n": 2, "ranges": {"contact": {"friction": [1, 1]}}}})
    with pytest.raises(ParameterError, match="takes only"):
        config_from_dict(_grid(scenario={"kind": ["coast"], "mode": ["north"]}))


def test_point_keys_hash_the_parameters_not_their_order():
    a: dict[str, bool | int | float | str] = {"vehicle.n_rollers": 8, "scenario.mode": "north"}
    b = dict(reversed(list(a.items())))
    assert point_hash(a) == point_hash(b)
    assert point_hash(a) != point_hash({**a, "vehicle.n_rollers": 10})
    # 8 and 8.0 are different parameter texts: types are part of the key.
    assert point_hash({"x": 8}) != point_hash({"x": 8.0})


def test_file_hash_ignores_layout_but_not_values(tmp_path):
    one = tmp_path / "one.toml"
    two = tmp_path / "two.toml"
    three = tmp_path / "three.toml"
    one.write_text('[grid]\nvehicle.n_rollers = [8, 10]\n')
    two.write_text('# a comment\n[grid]\nvehicle.n_rollers   =   [ 8,10 ]  # rollers\n')
    three.write_text('[grid]\nvehicle.n_rollers = [8, 12]\n')
    assert load_config(one).source_hash == load_config(two).source_hash
    assert load_config(one).source_hash != load_config(three).source_hash


def test_missing_or_broken_file(tmp_path):
    with pytest.raises(ParameterError, match="rollers_by_mode"):
        load_config(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[grid\n")
    with pytest.raises(ParameterError, match="TOML"):
        load_config(bad)


def test_scenario_friction_applies_unless_the_sweep_sets_it():
    tour = resolve({"scenario.kind": "tour"})
    assert tour.vehicle.f == (TOUR_FRICTION,) * 4
    mine = resolve({"scenario.kind": "tour", "vehicle.f": 0.5})
    assert mine.vehicle.f == (0.5,) * 4


@pytest.mark.parametrize("path", sorted(SWEEPS.glob("*.toml")), ids=lambda p: p.name)
def test_shipped_sweeps_are_valid_and_found_by_name(path):
    cfg = load_config(path)
    assert cfg.n_points >= 1
    assert load_config(path.stem).source_hash == cfg.source_hash


def test_a_csv_scenario_path_is_relative_to_the_sweep_file(tmp_path):
    from mecanum_mj.scenarios import write_torque_csv

    write_torque_csv(tmp_path / "push.csv", [0.0, 0.5],
                     np.array([[0, 0, 0, 0], [-0.2, 0.2, 0.2, -0.2]]))
    sweep = tmp_path / "s.toml"
    sweep.write_text('[base]\nscenario.kind = "csv"\nscenario.path = "push.csv"\n'
                     '[grid]\nvehicle.n_rollers = [8, 10]\n')
    cfg = load_config(sweep)
    assert dict(cfg.base)["scenario.path"] == str(tmp_path / "push.csv")
    assert resolve(cfg.points()[0].mapping).scenario.duration == 0.5


def test_plots_name_swept_keys_and_kept_metrics():
    grid = {"vehicle": {"n_rollers": [8, 10]}, "scenario": {"mode": ["north"]}}
    ok = {"metric": "corrected.headline", "x": "vehicle.n_rollers", "panel": "scenario.mode"}
    cfg = config_from_dict({"sweep": {"metrics": ["*.headline"]}, "grid": grid, "plot": [ok]})
    assert cfg.plots[0].hue is None
    with pytest.raises(ParameterError, match=r"plot\[0\]\.x"):
        config_from_dict({"grid": grid, "plot": [{**ok, "x": "vehicle.m_b"}]})
    with pytest.raises(ParameterError, match="kept metric"):
        config_from_dict({"sweep": {"metrics": ["*.headline"]}, "grid": grid,
                          "plot": [{**ok, "metric": "corrected.turn_ratio"}]})
    with pytest.raises(ParameterError, match="matches no metric"):
        config_from_dict({"sweep": {"metrics": ["corrected.speed"]}, "grid": grid})


def test_contact_preset_key_applies_before_the_other_contact_keys():
    from mecanum_mj.model.params import ContactParams

    assert resolve({}).contact == ContactParams()  # the reference preset
    assert resolve({"contact.preset": "fast"}).contact == ContactParams.preset("fast")
    # the override wins whatever the order of the keys
    orders: list[dict[str, float | str]] = [{"contact.timestep": 0.001, "contact.preset": "fast"},
                                            {"contact.preset": "fast", "contact.timestep": 0.001}]
    for params in orders:
        assert resolve(params).contact == ContactParams.preset("fast", timestep=0.001)
    cfg = config_from_dict(_grid(contact={"preset": ["reference", "fast"]}))
    steps = [resolve(p.mapping).contact.solver.timestep for p in cfg.points()]
    assert steps == [0.00025, 0.002]
    with pytest.raises(ParameterError, match="preset"):
        config_from_dict(_grid(contact={"preset": ["slow"]}))


@pytest.mark.parametrize("base, meant", [
    ({"scenario": {"kind": "track", "contact_preset": "fast"}}, "contact.preset"),
    ({"scenario": {"n_rollers": 10}}, "vehicle.n_rollers"),
])
def test_a_misplaced_key_names_the_key_it_means(base, meant):
    with pytest.raises(ParameterError) as err:
        config_from_dict({"base": base, "grid": {"vehicle": {"m_b": [9.0]}}})
    assert f"did you mean {meant!r}?" in err.value.valid
    assert "valid parameters are" in err.value.valid


def test_a_track_point_takes_the_contact_preset_key():
    cfg = config_from_dict({"base": {"scenario": {"kind": "track", "duration": 1.0},
                                     "contact": {"preset": "fast"}},
                            "grid": {"control": {"omega_position": [5.0]}}})
    spec = resolve_point(cfg.points()[0].mapping)
    # fast is 2 ms, shortened to 5/3 ms to divide the 5 ms control period (200 Hz).
    assert spec.contact.solver.timestep == pytest.approx(0.005 / 3, rel=1e-12)
