"""tools/bench_finite_rollers.py refuses bad input before any measurement, exit 2 naming it."""

from __future__ import annotations

import pytest
from tool_modules import load_tool

bench = load_tool("bench_finite_rollers")


@pytest.mark.parametrize(("args", "needle"), [
    (["--batch", "0"], "--batch"),
    (["--repeats", "-3"], "--repeats"),
])
def test_bad_counts_exit_2_naming_them(args: list[str], needle: str,
                                       capsys: pytest.CaptureFixture[str],
                                       monkeypatch: pytest.MonkeyPatch) -> None:
    def never(*_: object) -> None:
        raise AssertionError("measured before checking its input")

    monkeypatch.setattr(bench, "bench", never)
    assert bench.main(args) == 2
    err = capsys.readouterr().err
    assert needle in err and "must be an integer >= 1" in err
