"""Every write appears complete or not at all."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from analytic.core.errors import ParameterError
from mecanum_mj import files


def test_partial_file_commits_on_success_and_is_removed_on_any_exception(tmp_path: Path
                                                                         ) -> None:
    target = tmp_path / "out.bin"
    with files.PartialFile(target) as part:
        part.temp.write_bytes(b"done")
        assert not target.exists() and part.temp.suffix == ".bin"
    assert target.read_bytes() == b"done"
    for error in (ValueError, KeyboardInterrupt):
        with pytest.raises(error), files.PartialFile(tmp_path / "never.bin") as part:
            part.temp.write_bytes(b"half")
            raise error
        assert not (tmp_path / "never.bin").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.bin"]


def test_partial_file_with_a_chosen_temporary_name(tmp_path: Path) -> None:
    target = tmp_path / "run.mcap"
    part = files.PartialFile(target, temp=str(target) + ".part")
    part.temp.write_bytes(b"x")
    part.commit()
    assert target.read_bytes() == b"x" and not part.temp.exists()


def test_json_is_standard_with_numpy_values(tmp_path: Path) -> None:
    path = files.write_json(tmp_path / "s.json", {"a": np.float64(1.5), "b": math.nan,
                                                  "c": (1, 2), "d": np.arange(2)})
    text = path.read_text()
    assert text.endswith("\n") and "NaN" not in text
    assert json.loads(text) == {"a": 1.5, "b": None, "c": [1, 2], "d": [0, 1]}


def test_an_output_set_renames_its_files_together_when_the_block_succeeds(tmp_path: Path
                                                                          ) -> None:
    with files.output_set() as current:
        files.write_bytes(tmp_path / "a.bin", b"a")
        with files.PartialFile(tmp_path / "b.bin") as part:
            part.temp.write_bytes(b"b")
        with files.output_set() as inner:  # a nested set joins the outer one
            files.write_json(tmp_path / "c.json", {"c": 1})
        assert inner is current
        # Complete but not yet in place: only the temporaries exist.
        assert sorted(p.name for p in tmp_path.iterdir()
                      if not files.TEMPORARY_NAME.fullmatch(p.name)) == []
        assert len(current.parts) == 3
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.bin", "b.bin", "c.json"]
    assert (tmp_path / "b.bin").read_bytes() == b"b"


def test_an_output_set_leaves_nothing_when_the_block_fails(tmp_path: Path) -> None:
    (tmp_path / "kept.bin").write_bytes(b"old")
    with pytest.raises(KeyboardInterrupt), files.output_set():
        files.write_bytes(tmp_path / "kept.bin", b"new")
        with files.made_folder(tmp_path / "made" / "deeper") as folder:
            files.write_bytes(folder / "x.bin", b"x")
        raise KeyboardInterrupt  # as SIGINT unwinds
    assert sorted(p.name for p in tmp_path.iterdir()) == ["kept.bin"]
    assert (tmp_path / "kept.bin").read_bytes() == b"old"


def test_made_folder_removes_every_folder_it_made_on_failure(tmp_path: Path) -> None:
    with pytest.raises(RuntimeError), files.made_folder(tmp_path / "runs" / "coast"):
        raise RuntimeError("the run failed")
    assert not list(tmp_path.iterdir())
    with pytest.raises(RuntimeError), files.made_folder(tmp_path / "runs" / "coast") as out:
        (out.parent / "other").mkdir()  # what the run did not make stays, and its parent
        raise RuntimeError("the run failed")
    assert [p.name for p in tmp_path.rglob("*")] == ["runs", "other"]


def test_temporaries_of_a_name_near_the_limit_fit_beside_it(tmp_path: Path) -> None:
    target = tmp_path / ("n" * (files.NAME_MAX - 4) + ".mp4")
    files.write_bytes(target, b"x")
    assert target.read_bytes() == b"x"
    with pytest.raises(ParameterError, match="--out"):
        files.writable_folder(tmp_path / ("o" * (files.NAME_MAX + 1)))
