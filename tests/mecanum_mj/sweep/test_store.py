"""The results folder: durable rows, torn-line recovery, resume and the sweep-hash guard."""

from __future__ import annotations

import json

import pytest

from analytic.core.errors import ParameterError
from mecanum_mj.sim import RunStatus
from mecanum_mj.sweep.store import (
    MANIFEST_FILE,
    RESULTS_FILE,
    Outcome,
    ResultStore,
    read_results,
)

COLUMNS = ("vehicle.n_rollers", "corrected.err")


def _store(tmp_path, planned=("a", "b", "c"), source_hash="h1", force=False):
    return ResultStore(tmp_path, name="t", source_hash=source_hash, columns=COLUMNS,
                       planned=list(planned), force=force)


def test_rows_round_trip_exactly(tmp_path):
    value = 0.1 + 0.2  # not representable in few digits: checks repr round-trip
    with _store(tmp_path) as store:
        store.write(0, {"vehicle.n_rollers": 8}, Outcome("a", RunStatus.OK,
                                                         metrics={"corrected.err": value}))
        store.write(1, {"vehicle.n_rollers": 10},
                    Outcome("b", RunStatus.FAILED, "diverged at t=0.5 s\nin chassis"))
    res = read_results(tmp_path)
    assert res.columns[:4] == ("point_id", "index", "status", "error")
    assert float(res.rows[0]["corrected.err"]) == value
    assert res.rows[1]["status"] == "failed"
    assert res.rows[1]["corrected.err"] == ""
    assert "\n" not in res.rows[1]["error"]


def test_resume_keeps_finished_rows_and_drops_a_torn_line(tmp_path):
    with _store(tmp_path) as store:
        store.write(0, {"vehicle.n_rollers": 8}, Outcome("a", RunStatus.OK,
                                                         metrics={"corrected.err": 1.5}))
    with open(tmp_path / RESULTS_FILE, "a", encoding="utf-8") as fh:
        fh.write("b,1,ok,,10,0.2")  # a kill in the middle of a row: no newline
    store = _store(tmp_path)
    assert set(store.done) == {"a"}
    store.close()
    res = read_results(tmp_path)
    assert [r["point_id"] for r in res.rows] == ["a"]


def test_rows_of_points_no_longer_planned_are_dropped(tmp_path):
    with _store(tmp_path) as store:
        store.write(0, {}, Outcome("a", RunStatus.INVALID, "n_rollers=2"))
    with _store(tmp_path, planned=("b",)) as store:
        assert store.done == {}


def test_a_different_sweep_is_refused_unless_forced(tmp_path):
    with _store(tmp_path) as store:
        store.write(0, {}, Outcome("a", RunStatus.OK, metrics={"corrected.err": 1.0}))
    with pytest.raises(ParameterError, match="another sweep"):
        _store(tmp_path, source_hash="h2")
    with _store(tmp_path, source_hash="h2", force=True) as store:
        assert set(store.done) == {"a"}
    manifest = json.loads((tmp_path / MANIFEST_FILE).read_text())
    assert manifest["source_hash"] == "h2"


def test_an_ok_outcome_cannot_carry_an_error():
    with pytest.raises(ParameterError, match="error"):
        Outcome("a", RunStatus.OK, "boom")


def test_rows_of_other_code_are_refused_unless_forced(tmp_path):
    def store(code, force=False):
        return ResultStore(tmp_path, name="t", source_hash="h", columns=COLUMNS,
                           planned=["a"], code_hash=code, force=force)

    with store("c1") as s:
        s.write(0, {}, Outcome("a", RunStatus.OK, metrics={"corrected.err": 1.0}))
    with pytest.raises(ParameterError, match="different version"):
        store("c2")
    with store("c2", force=True) as s:
        assert set(s.done) == {"a"}


def _record(mujoco="3.0.0", commit=None):
    """A provenance record (:func:`mecanum_mj.provenance.provenance`) of made-up versions."""
    return {"versions": {"mecanum-mj": "0.1.0", "mujoco": mujoco, "numpy": "2.0.0",
                         "scipy": "1.14.0"}, "git_commit": commit, "python": "3.11.7",
            "platform": "CPython 3.11.7, Linux, x86_64"}


def _versioned(tmp_path, record, code="c1", force=False):
    return ResultStore(tmp_path, name="t", source_hash="h", columns=COLUMNS,
                       planned=["a", "b"], code_hash=code, provenance=record, force=force)


def test_rows_of_other_numerical_versions_are_refused_or_recomputed(tmp_path):
    with _versioned(tmp_path, _record()) as s:
        s.write(0, {}, Outcome("a", RunStatus.OK, metrics={"corrected.err": 1.0}))
    with pytest.raises(ParameterError, match=r"mujoco 3\.0\.0 \(now 3\.1\.0\).*--force"):
        _versioned(tmp_path, _record("3.1.0"))
    assert [r["point_id"] for r in read_results(tmp_path).rows] == ["a"]  # left as it was
    with _versioned(tmp_path, _record("3.1.0"), force=True) as s:
        assert s.done == {}  # to be recomputed, never mixed
    manifest = json.loads((tmp_path / MANIFEST_FILE).read_text())
    assert manifest["provenance"]["versions"]["mujoco"] == "3.1.0"
    assert list(manifest["version_sets"]) == [s.versions_id]


def test_each_row_names_the_version_set_that_computed_it(tmp_path):
    with _versioned(tmp_path, _record(commit="1" * 40)) as s:
        s.write(0, {}, Outcome("a", RunStatus.OK, metrics={"corrected.err": 1.0}))
    # Other code, the same numerical versions: forced, the rows are kept and mixed.
    with _versioned(tmp_path, _record(commit="2" * 40), code="c2", force=True) as s:
        assert set(s.done) == {"a"}
        s.write(1, {}, Outcome("b", RunStatus.OK, metrics={"corrected.err": 2.0}))
    manifest = json.loads((tmp_path / MANIFEST_FILE).read_text())
    rows = read_results(tmp_path).rows
    # The key depends on the numerical versions alone: one set, both runs listed in it.
    (key,) = {r["versions_id"] for r in rows}
    entry = manifest["version_sets"][key]
    assert entry["versions"] == {"mecanum-mj": "0.1.0", "mujoco": "3.0.0", "numpy": "2.0.0",
                                 "scipy": "1.14.0"}
    assert [(r["git_commit"], r["code_hash"]) for r in entry["runs"]] == [("1" * 40, "c1"),
                                                                          ("2" * 40, "c2")]
    assert all("contact" not in r for r in entry["runs"])  # the rows' parameters say those
    with _versioned(tmp_path, _record("3.1.0"), force=True) as s:
        s.write(0, {}, Outcome("a", RunStatus.OK, metrics={"corrected.err": 1.0}))
    (other,) = {r["versions_id"] for r in read_results(tmp_path).rows}
    assert other != key
