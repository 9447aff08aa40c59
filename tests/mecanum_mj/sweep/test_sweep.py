"""Sweeps end to end on the real contact and reduced models: tiny grids of short runs."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from contact_presets import FAST_SWEEP

from analytic.core.errors import ParameterError
from mecanum_mj import sim
from mecanum_mj.comparison import DEFAULT_FORMS, compare, metric_names
from mecanum_mj.sweep.config import config_from_dict
from mecanum_mj.sweep.run import run_sweep
from mecanum_mj.sweep.space import resolve
from mecanum_mj.sweep.store import RESULTS_FILE, read_results

DURATION = 0.2
"""Short runs: the vehicle moves a few millimetres, enough for every metric to be defined."""


def _config(**overrides):
    data = {
        "sweep": {"name": "tiny", "batch": 3,
                  "metrics": ["*.headline", "*.final_position_error", "contact.direction_ok"]},
        "base": {"scenario": {"duration": DURATION}, "contact": {"preset": "fast"}},
        "grid": {"vehicle": {"n_rollers": [8, 10]},
                 "scenario": {"mode": ["north", "east", "rotate_ccw"]}},
    }
    data.update(overrides)
    return config_from_dict(data)


def _rows(out_dir):
    return sorted(read_results(out_dir).rows, key=lambda r: r["point_id"])


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    return out, run_sweep(_config(), out, workers=1, progress=False)


def test_every_point_runs_both_models_and_matches_a_single_comparison(serial):
    out, result = serial
    assert result.counts == {"ok": 6, "failed": 0, "invalid": 0}
    rows = read_results(out).rows
    assert len(rows) == 6
    # The batched fast path against the plain one-point comparison of the same point.
    row = next(r for r in rows if r["scenario.mode"] == "east")
    point = next(p for p in _config().points() if p.point_id == row["point_id"])
    setup = resolve(point.mapping)
    ref = compare(setup.vehicle, setup.contact, setup.scenario,
                          budget=False).metrics_dict()
    kept = [c for c in read_results(out).columns if c in ref]
    # Two metrics of each of the five default models against the contact model, two of
    # contact and the four reduced forms against finite_rollers, and contact.direction_ok.
    assert len(kept) == 2 * 5 + 2 * 5 + 1
    # The contact rollout is bit-identical to simulate_contact; the yaw rate is rotated to
    # the world frame by a different formula, and the reduced and finite-roller batches
    # take a vectorised torque path: all differ from the single comparison only by rounding
    # (~1e-16).
    np.testing.assert_allclose([float(row[c]) for c in kept], [ref[c] for c in kept],
                               rtol=1e-12, atol=1e-15)


def test_results_do_not_depend_on_the_number_of_workers(serial, tmp_path):
    out, _ = serial
    run_sweep(_config(), tmp_path, workers=2, progress=False)
    assert _rows(tmp_path) == _rows(out)
    # A finished table is in sweep order, so the files are identical byte for byte.
    assert (tmp_path / RESULTS_FILE).read_bytes() == (out / RESULTS_FILE).read_bytes()


def test_a_killed_sweep_resumes_without_recomputing_or_losing_points(serial, tmp_path):
    out, _ = serial
    full = (out / RESULTS_FILE).read_text().splitlines(keepends=True)
    (tmp_path / RESULTS_FILE).write_text("".join(full[:3]) + full[3][:20])  # torn 3rd row
    (tmp_path / "sweep.json").write_text((out / "sweep.json").read_text())
    result = run_sweep(_config(), tmp_path, workers=1, progress=False)
    assert (result.reused, result.computed) == (2, 4)
    assert _rows(tmp_path) == _rows(out)
    again = run_sweep(_config(), tmp_path, workers=1, progress=False)
    assert (again.reused, again.computed) == (6, 0)


def test_another_sweep_into_the_same_folder_is_refused_unless_forced(serial, tmp_path):
    other = _config(grid={"vehicle": {"n_rollers": [8]}, "scenario": {"mode": ["north"]}})
    run_sweep(_config(), tmp_path, workers=1, progress=False, report=False)
    with pytest.raises(ParameterError, match="another sweep"):
        run_sweep(other, tmp_path, workers=1, progress=False)
    forced = run_sweep(other, tmp_path, workers=1, progress=False, force=True)
    # The one point of the new sweep has the same parameters as one already run.
    assert (forced.reused, forced.computed) == (1, 0)


def test_failing_points_are_recorded_and_do_not_stop_the_sweep(tmp_path, monkeypatch):
    # 10 rollers of 35 g fit the wheel; 12 of 35 g exceed its spin inertia I_w, which only
    # the contact-model build finds: an invalid combination of two valid values.
    cfg = _config(grid={"vehicle": {"n_rollers": [10, 12], "m_roller": [0.01, 0.035]},
                        "scenario": {"mode": ["north"]}})
    result = run_sweep(cfg, tmp_path, workers=1, progress=False)
    rows = {(r["vehicle.n_rollers"], r["vehicle.m_roller"]): r for r in read_results(tmp_path).rows}
    assert rows[("12", "0.035")]["status"] == "invalid"
    assert "m_roller" in rows[("12", "0.035")]["error"]
    assert all(rows[k]["status"] == "ok" for k in rows if k != ("12", "0.035"))
    assert result.counts == {"ok": 3, "failed": 0, "invalid": 1}
    # The divergence check with its speed limit lowered below the run's speed: every point
    # now "diverges", and each is recorded with the time it happened.
    monkeypatch.setattr(sim.checks, "MAX_SPEED", 1e-3)
    diverged = run_sweep(_config(), tmp_path / "div", workers=1, progress=False)
    assert diverged.counts["failed"] == 6
    diverged_rows = read_results(tmp_path / "div").rows
    assert len(diverged_rows) == 6
    assert all("diverged at t=" in r["error"] for r in diverged_rows)


def test_summary_and_plots_describe_the_table(serial):
    out, result = serial
    summary = json.loads(result.summary.read_text())
    assert summary["counts"] == {"ok": 6, "failed": 0, "invalid": 0}
    rows = read_results(out).rows
    for name in ("corrected.headline", "lin_shih.final_position_error"):
        values = [float(r[name]) for r in rows]
        stats = summary["metrics"][name]
        assert stats["min"] == min(values) and stats["max"] == max(values)
        # numpy's pairwise mean and a plain sum differ only by rounding.
        assert math.isclose(stats["mean"], sum(values) / len(values), rel_tol=1e-12)
        worst = max(rows, key=lambda r: abs(float(r[name])))
        assert stats["worst"]["point_id"] == worst["point_id"]
    metrics = [c for c in read_results(out).columns if "." in c and c in metric_names(
        DEFAULT_FORMS)]
    assert len(result.plots) == len(metrics) > 0
    # a drawn plot: 1000 bytes is well above a PNG header with an empty or truncated image
    assert all(p.stat().st_size > 1000 and p.read_bytes()[:4] == b"\x89PNG" for p in result.plots)


def test_an_invalid_file_fails_before_any_work(tmp_path):
    with pytest.raises(ParameterError, match="no such sweep file"):
        run_sweep(tmp_path / "missing.toml", tmp_path / "out", workers=1)
    bad = tmp_path / "bad.toml"
    bad.write_text("[grid]\nvehicle.n_rollers = [8, 2]\n")
    with pytest.raises(ParameterError, match=r"grid\.vehicle\.n_rollers"):
        run_sweep(bad, tmp_path / "out", workers=1)
    assert not (tmp_path / "out").exists()


def test_the_dask_path_gives_the_same_rows(serial, tmp_path):
    pytest.importorskip("dask.distributed")
    out, _ = serial
    run_sweep(_config(), tmp_path, workers=2, scheduler="local", progress=False, report=False)
    assert _rows(tmp_path) == _rows(out)


def test_rollout_threads_give_the_same_rows_as_one_thread(tmp_path):
    # One structure group in one batch: two workers become two rollout threads.
    cfg = _config(sweep={"name": "threads", "batch": 4, "metrics": ["*.headline"]},
                  grid={"vehicle": {"m_roller": [0.01, 0.02]},
                        "scenario": {"mode": ["north", "rotate_cw"]}})
    run_sweep(cfg, tmp_path / "one", workers=1, progress=False, report=False)
    run_sweep(cfg, tmp_path / "two", workers=2, progress=False, report=False)
    assert _rows(tmp_path / "two") == _rows(tmp_path / "one")


def test_the_command_line_runs_and_resumes(tmp_path, capsys):
    from mecanum_mj.cli import sweep as sweep_cli

    path = tmp_path / "tiny.toml"
    path.write_text(f'[sweep]\nmetrics = ["*.headline"]\n'
                    f'[base]\nscenario.duration = {DURATION}\n{FAST_SWEEP}'
                    '[grid]\nscenario.mode = ["north", "west"]\n')
    args = [str(path), "--out", str(tmp_path / "out"), "--workers", "1", "--no-progress"]
    assert sweep_cli.main(args) == 0
    assert "2 computed, 0 reused" in capsys.readouterr().out
    assert sweep_cli.main(args) == 0
    assert "0 computed, 2 reused" in capsys.readouterr().out
    path.write_text(path.read_text().replace('"west"', '"east"'))
    assert sweep_cli.main(args) == 2
    assert "--force" in capsys.readouterr().err


def test_each_batch_is_stored_as_soon_as_it_is_evaluated(tmp_path, monkeypatch):
    from mecanum_mj.sweep import evaluate
    from mecanum_mj.sweep.store import ResultStore

    # Six points in two batches of three (one per roller count), run in this process: the
    # first row must be durable before the second batch's reduced runs start.
    reduced_points: list[int] = []
    reduced_at_write: list[int] = []
    original_reduced, original_write = evaluate.reduced_runs, ResultStore.write

    def reduced(setups, forms):
        reduced_points.append(len(setups))
        return original_reduced(setups, forms)

    def write(self, index, varied, outcome):
        original_write(self, index, varied, outcome)
        reduced_at_write.append(sum(reduced_points))

    monkeypatch.setattr(evaluate, "reduced_runs", reduced)
    monkeypatch.setattr(ResultStore, "write", write)
    run_sweep(_config(), tmp_path, workers=1, progress=False, report=False)
    assert reduced_points == [3, 3]  # vectorised across a batch, one call per batch
    assert reduced_at_write == [3, 3, 3, 6, 6, 6]


def test_manifest_rows_and_summary_record_the_provenance(serial):
    import mujoco

    from mecanum_mj.provenance import numerical_versions, provenance
    from mecanum_mj.sweep.store import MANIFEST_FILE, VERSIONS_COLUMN

    out, result = serial
    manifest = json.loads((out / MANIFEST_FILE).read_text())
    record = manifest["provenance"]
    assert record["versions"]["mujoco"] == mujoco.__version__
    assert numerical_versions(record) == numerical_versions(provenance())
    # Every point of the sweep runs the base contact model: the fast preset, resolved.
    assert record["contact"]["preset"] == "fast"
    assert record["contact"]["settings"]["timestep"] == 0.002
    ids = {r[VERSIONS_COLUMN] for r in read_results(out).rows}
    assert len(ids) == 1 and ids <= set(manifest["version_sets"])
    (only,) = ids
    assert manifest["version_sets"][only]["versions"] == numerical_versions(record)
    (run,) = manifest["version_sets"][only]["runs"]
    assert run["versions"] == record["versions"]
    assert (run["git_commit"], run["code_hash"]) == (record["git_commit"],
                                                     manifest["code_hash"])
    summary = json.loads(result.summary.read_text())
    assert summary["provenance"] == record
    assert summary["version_sets"] == manifest["version_sets"]


def test_the_common_contact_is_none_when_a_contact_key_is_swept():
    from mecanum_mj.model.params import ContactParams
    from mecanum_mj.sweep.evaluate import prepare
    from mecanum_mj.sweep.run import common_contact

    setups, _ = prepare(_config().points())
    assert common_contact(setups.values(), []) == ContactParams.preset("fast")
    swept = _config(grid={"contact": {"damping": [8.0, 12.0]}})
    setups, _ = prepare(swept.points())
    assert common_contact(setups.values(), []) is None


def _cli_sweep(tmp_path, grid, capsys, *extra):
    from mecanum_mj.cli import sweep as sweep_cli

    path = tmp_path / "small.toml"
    path.write_text(f'[sweep]\nmetrics = ["*.headline"]\n'
                    f'[base]\nscenario.duration = {DURATION}\n{FAST_SWEEP}[grid]\n{grid}')
    capsys.readouterr()
    code = sweep_cli.main([str(path), "--out", str(tmp_path / "out"), "--workers", "1",
                           "--no-progress", *extra])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_a_resume_under_other_numerical_versions_is_refused_unless_forced(tmp_path, capsys):
    from mecanum_mj.sweep.store import MANIFEST_FILE

    grid = 'scenario.mode = ["north", "west"]\n'
    assert _cli_sweep(tmp_path, grid, capsys)[0] == 0
    before = _rows(tmp_path / "out")
    manifest_path = tmp_path / "out" / MANIFEST_FILE
    manifest = json.loads(manifest_path.read_text())
    now = manifest["provenance"]["versions"]["mujoco"]
    manifest["provenance"]["versions"]["mujoco"] = "0.0.1"  # as if run under another MuJoCo
    for versions in manifest["version_sets"].values():
        versions["versions"]["mujoco"] = "0.0.1"
    manifest_path.write_text(json.dumps(manifest))
    code, _, err = _cli_sweep(tmp_path, grid, capsys)
    assert code == 2
    (line,) = err.splitlines()
    assert f"mujoco 0.0.1 (now {now})" in line and "--force" in line
    assert _rows(tmp_path / "out") == before  # refused before touching the table
    code, out, _ = _cli_sweep(tmp_path, grid, capsys, "--force")
    assert code == 0 and "2 computed, 0 reused" in out
    # Recomputed in this process by the same code: the same rows.
    assert _rows(tmp_path / "out") == before
    assert json.loads(manifest_path.read_text())["provenance"]["versions"]["mujoco"] == now


def test_failed_or_invalid_points_are_named_on_stderr(tmp_path, capsys):
    # 12 rollers of 35 g exceed the wheel's spin inertia: one invalid point of two.
    code, _, err = _cli_sweep(tmp_path, "vehicle.n_rollers = [10, 12]\n"
                              "vehicle.m_roller = [0.035]\n", capsys)
    assert code == 1
    (line,) = err.splitlines()
    assert line.startswith("mecanum-mj sweep: 1 of 2 points not ok (0 failed, 1 invalid)")
    assert "point 1 (invalid)" in line and "m_roller" in line
    assert str(tmp_path / "out" / RESULTS_FILE) in line
