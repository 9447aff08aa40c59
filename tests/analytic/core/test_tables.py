"""The one CSV reader of timed tables: the torque profile and the desired path follow the
same rules and say the same thing about the same defect."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from analytic.core.errors import ParameterError
from analytic.core.tables import MIN_TIME_STEP, read_time_table
from analytic.tracking.paths import read_path_csv
from mecanum_mj.scenarios import read_torque_csv

TORQUE = ("t,tau1,tau2,tau3,tau4", read_torque_csv, 4)
PATH = ("t,x,y,theta", read_path_csv, 3)


def _write(tmp_path: Path, name: str, text: str | bytes) -> Path:
    file = tmp_path / name
    if isinstance(text, bytes):
        file.write_bytes(text)
    else:
        file.write_text(text, encoding="utf-8")
    return file


def _rows(width: int, *times: str) -> str:
    return "".join(f"{t}{',0.1' * width}\n" for t in times)


@pytest.mark.parametrize("kind", [TORQUE, PATH], ids=["torque", "path"])
def test_a_byte_order_mark_comments_and_blank_lines_are_accepted_by_both(tmp_path, kind):
    header, read, width = kind
    text = "\ufeff# written by a spreadsheet\n" + header + "\n\n" + _rows(width, "0", "0.5")
    got = read(_write(tmp_path, "bom.csv", text))
    plain = read(_write(tmp_path, "plain.csv", header + "\n" + _rows(width, "0", "0.5")))
    # The same numbers parsed from the same text: equal bit for bit in one process.
    np.testing.assert_array_equal(got.t, plain.t)
    assert got.t.tolist() == [0.0, 0.5]


# (defect of the text after the header, the words of the message with {f} for the file)
DEFECTS = [
    (lambda w: _rows(w, "0") + "1" + ",abc" + ",0" * (w - 1) + "\n", "{f}:3 column 2"),
    (lambda w: _rows(w, "0") + "1" + ",nan" * w + "\n", "{f}:3 column 2"),
    (lambda w: _rows(w, "0") + "1" + ",0" * (w - 1) + "\n", "{f}:3 column {w1}"),
    (lambda w: _rows(w, "0", "1", "0.5"), "{f}:4 column 1 (t)='0.5' is invalid: times must "
     "increase strictly"),
    (lambda w: _rows(w, "0", "1e-300"), "{f}:3 column 1 (t)='1e-300' is invalid: times must "
     "increase by at least 1e-06 s"),
    (lambda w: _rows(w, "0") + "1" + ",0" * (w + 1) + "\n", "{f}:3='"),
]


@pytest.mark.parametrize("kind", [TORQUE, PATH], ids=["torque", "path"])
@pytest.mark.parametrize(("defect", "words"), DEFECTS,
                         ids=["word", "nan", "short", "back", "tiny-step", "long"])
def test_both_readers_name_file_line_and_column_in_the_same_words(tmp_path, kind, defect,
                                                                  words):
    header, read, width = kind
    file = _write(tmp_path, "bad.csv", header + "\n" + defect(width))
    expected = words.format(f=file, w1=width + 1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflow warning on the way to the refusal
        with pytest.raises(ParameterError) as caught:
            read(file)
    assert expected in str(caught.value), str(caught.value)


@pytest.mark.parametrize("kind", [TORQUE, PATH], ids=["torque", "path"])
def test_both_readers_refuse_headers_alike(tmp_path, kind):
    header, read, width = kind
    first = header.split(",")[1]
    for text, words in [(header.replace("," + first, "") + "\n0" + ",0" * (width - 1) + "\n",
                         f"is missing column(s) {first}"),
                        (header + "," + first + "\n0" + ",0" * (width + 1) + "\n",
                         f"names column(s) {first} twice"),
                        ("", "is empty; needs a header " + header),
                        (b"\xff" + header.encode(), "is not UTF-8 text")]:
        file = _write(tmp_path, "head.csv", text)
        with pytest.raises(ParameterError) as caught:
            read(file)
        assert words in str(caught.value)


def test_columns_in_any_order_and_extra_columns_are_read_by_name(tmp_path):
    file = _write(tmp_path, "order.csv", "theta,note,y,x,t\n0.3,a,0.2,0.1,0\n0.6,b,0.4,0.2,1\n")
    table = read_time_table(file, ("t", "x", "y", "theta"), what="path")
    np.testing.assert_array_equal(table.values, [[0, 0.1, 0.2, 0.3], [1, 0.2, 0.4, 0.6]])
    assert table.where(1, "y") == f"{file}:3 column 3 (y)"


def test_the_smallest_accepted_time_step_is_read(tmp_path):
    # Twice the minimum: the factor 2 keeps the difference of the parsed times clear of
    # the bound whatever the rounding of the decimal text (a relative 1e-16).
    step = 2 * MIN_TIME_STEP
    file = _write(tmp_path, "fine.csv", f"t,x,y,theta\n0,0,0,0\n{step!r},1e-9,0,0\n")
    assert read_path_csv(file).duration == step
