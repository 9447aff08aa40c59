"""tools/same_outputs.py: equal folders pass, a changed value is found and named, the
provenance is left out, and bad input exits 2."""

from __future__ import annotations

import json
import pathlib

import pytest
from tool_modules import load_tool

same_outputs = load_tool("same_outputs")


def _folder(root: pathlib.Path, speed: float, commit: str) -> pathlib.Path:
    (root / "mode_north").mkdir(parents=True)
    summary = {"models": {"contact": {"final_qdot": [speed, 0.0, 0.0]}},
               "provenance": {"git_commit": commit}, "last_run": {"wall_s": len(commit)}}
    (root / "mode_north" / "summary.json").write_text(json.dumps(summary))
    (root / "results.csv").write_text(f"point_id,versions_id,corrected.headline\na,{commit},"
                                      f"{speed / 10}\n")
    return root


def test_equal_runs_pass_and_the_record_of_how_they_were_made_is_left_out(
        tmp_path: pathlib.Path, capsys: pytest.CaptureFixture[str]) -> None:
    old = _folder(tmp_path / "old", 0.5, "aaaa")
    new = _folder(tmp_path / "new", 0.5, "bbbbbb")
    assert same_outputs.main([str(old), str(new)]) == 0
    assert capsys.readouterr().out.count("identical") == 2


def test_a_changed_value_fails_naming_its_key(tmp_path: pathlib.Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    old = _folder(tmp_path / "old", 0.5, "aaaa")
    new = _folder(tmp_path / "new", 0.5 * (1 + 1e-12), "aaaa")
    assert same_outputs.main([str(old), str(new)]) == 1
    out = capsys.readouterr().out
    assert "models.contact.final_qdot[0]" in out and "corrected.headline" in out
    # 1e-12 relative in the data, up to rounding of the printed ratio
    assert same_outputs.main([str(old), str(new), "--rtol", "1e-11"]) == 0


@pytest.mark.parametrize(("args", "needle"), [
    (["{root}/missing", "{root}/new"], "old"),
    (["{root}/empty", "{root}/new"], "holds none of"),
    (["{root}/old", "{root}/new", "--rtol", "-1"], "--rtol"),
    (["{root}/old", "{root}/new", "--rtol", "nan"], "--rtol"),
])
def test_bad_input_exits_2_naming_it(tmp_path: pathlib.Path, args: list[str], needle: str,
                                     capsys: pytest.CaptureFixture[str]) -> None:
    _folder(tmp_path / "old", 0.5, "aaaa")
    _folder(tmp_path / "new", 0.5, "aaaa")
    (tmp_path / "empty").mkdir()
    assert same_outputs.main([a.format(root=tmp_path) for a in args]) == 2
    assert needle in capsys.readouterr().err
