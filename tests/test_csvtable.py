"""The shared CSV reader: comments, header and rows with their file lines, the same cells whichever path
reads them, numbers as Python's ``float`` reads them."""

from __future__ import annotations

import numpy as np
import pytest

from gsi_assess.csvtable import CsvSyntaxError, read_table

CLEAN = "# made up\n# second note\ntime_s,speed_kmh\n0.0,0.0\n0.1,1.5\n0.2,3.25\n"


def test_comments_header_and_rows_keep_their_file_lines():
    t = read_table(CLEAN)
    assert t.comments == [(1, "# made up"), (2, "# second note")]
    assert t.header == ["time_s", "speed_kmh"] and t.header_line == 3
    assert t.lines.tolist() == [4, 5, 6] and t.widths.tolist() == [2, 2, 2]
    assert t.numbers(1).values.tolist() == [0.0, 1.5, 3.25]


@pytest.mark.parametrize("text", [
    CLEAN,
    CLEAN.replace("\n", "\r\n"),
    CLEAN.replace("0.1,1.5\n", "0.1,1.5\n\n# a note between rows\n"),  # Python path
    CLEAN.replace("0.1,1.5", '"0.1","1.5"'),  # quoted: Python path
    "\ufeff" + CLEAN,
])
def test_the_fast_and_the_python_paths_give_the_same_table(text, monkeypatch):
    from gsi_assess import csvtable

    monkeypatch.setattr(csvtable, "FAST_MIN_BYTES", 0)  # pyarrow for any size
    fast = read_table(text)
    slow = csvtable._python_table(text.lstrip("\ufeff"), ",")
    assert fast.header == slow.header and fast.header_line == slow.header_line
    assert fast.lines.tolist() == slow.lines.tolist() and fast.widths.tolist() == slow.widths.tolist()
    for j in range(2):
        assert fast.strings(j).tolist() == slow.strings(j).tolist()
        assert np.array_equal(fast.numbers(j).values, slow.numbers(j).values, equal_nan=True)


def test_numbers_are_pythons_floats_where_the_fast_cast_would_differ(monkeypatch):
    from gsi_assess import csvtable

    monkeypatch.setattr(csvtable, "FAST_MIN_BYTES", 0)
    t = read_table("a,b\n 1_000 ,2\n3 , 4\n")
    assert not isinstance(t._columns[0], list)  # read by pyarrow, converted by Python
    assert t.numbers(0).values.tolist() == [1000.0, 3.0] and t.numbers(1).values.tolist() == [2.0, 4.0]


@pytest.mark.parametrize("fast", [False, True])
def test_missing_tokens_and_unreadable_cells_are_told_apart(fast, monkeypatch):
    from gsi_assess import csvtable

    monkeypatch.setattr(csvtable, "FAST_MIN_BYTES", 0 if fast else 1 << 20)
    t = read_table("a\n1\nNaN\nn/a\n\nx\n12,5\n")
    n = t.numbers(0, missing=("", "nan", "n/a"))
    assert n.missing.tolist() == [False, True, True, False, False]
    assert n.bad.tolist() == [False, False, False, True, False]  # 'x'; '12,5' is two cells of a 1-column file
    assert t.widths.tolist() == [1, 1, 1, 1, 2] and t.extra_cells(4) == ["5"]
    assert t.lines.tolist() == [2, 3, 4, 6, 7]


def test_rows_of_another_width_are_reported_with_their_cells():
    t = read_table("a,b\n1,2\n3\n4,5,,\n")
    assert t.widths.tolist() == [2, 1, 4] and t.cell(1, 1) == "" and t.extra_cells(2) == ["", ""]


def test_the_delimiter_can_be_taken_from_the_header():
    t = read_table("time_s;speed_kmh\n0;1,5\n", delimiter=None)
    assert t.delimiter == ";" and t.cell(0, 1) == "1,5" and t.numbers(1).bad.tolist() == [True]


def test_a_file_of_comments_only_has_no_header():
    t = read_table("# nothing\n\n")
    assert t.header_line is None and t.rows == 0


def test_a_line_csv_cannot_read_names_its_line():
    with pytest.raises(CsvSyntaxError) as info:
        read_table('a,b\n1,2\n"' + "x" * 200_000 + '",3\n', delimiter=",")  # beyond csv's field size limit
    assert info.value.line == 3


def test_a_long_file_is_read_fast_path_and_whole():
    n = 200_000
    text = "t,v\n" + "".join(f"{i / 10:.1f},{(i % 977) / 7:.3f}\n" for i in range(n))
    text = text.replace("\n0.5,", "\n 0.5 ,", 1).replace("\n0.7,", "\nNA,", 1)
    t = read_table(text)
    assert not isinstance(t._columns[0], list)  # a file this size goes through pyarrow
    assert t.rows == n and t.lines[-1] == n + 1
    assert t.numbers(1).values[976] == float(f"{976 / 7:.3f}")
    time = t.numbers(0, missing=("na",))
    assert time.values[5] == 0.5 and time.missing.tolist()[:8] == [False] * 7 + [True]
    assert np.isnan(time.values[7]) and not time.bad.any()
