"""The one CSV reader of gsi-assess: recorded trips, ramp-test recordings, fuel maps, full-load curves, cycles.

:func:`read_table` splits a CSV text into ``#`` comment lines, the header and the data rows, and
keeps the file line of every row, so that every message about a cell can name its line and
column. Files of a megabyte or more (long recorded trips) have their cells tokenised by pyarrow's
CSV reader (C++, in one thread: more are no faster on a shared machine, and cost CPU) and their
numbers converted by its cast, where the text allows; where a cell is one pyarrow would read
differently from Python's ``float`` (surrounding spaces, ``1_000``), that column is converted as
Python does instead, so the numbers are always Python's.
Smaller files, and anything unusual about the layout — rows of another width, quotes, comment or
blank lines between data rows, line breaks other than LF and CRLF — go through Python's :mod:`csv`
module and numpy's conversion (which reads numbers as ``float`` does): the same cells and numbers.

The reader reports nothing itself: callers check the cells (each kind of file has its own rules
and messages) through :meth:`CsvTable.numbers`, :meth:`CsvTable.strings` and
:attr:`CsvTable.widths`. Reading the file (size limits, regular files) is the caller's business too
(:mod:`gsi_assess.inputfiles`).
"""

from __future__ import annotations

import csv
import io
import re
from dataclasses import dataclass, field

import numpy as np

_PYTHON_ONLY = tuple(c.encode("utf-8") for c in '"\r\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029')
"""What sends a file down the Python path: quotes, and the characters other than LF that
``str.splitlines`` breaks lines at (the CR of a CRLF is removed before the check)."""

FAST_MIN_BYTES = 1 << 20
"""Files smaller than this are read by Python alone: they take milliseconds either way, and pyarrow
would add its import (a tenth of a second) and some 40 MiB to the process."""

_BLANK = np.zeros(256, dtype=bool)
_BLANK[[9, 10, 11, 12, 13, 32]] = True


class CsvSyntaxError(ValueError):
    """A line Python's :mod:`csv` cannot read (``line``: its number in the file)."""

    def __init__(self, reason: str, line: int) -> None:
        super().__init__(f"line {line}: {reason}")
        self.reason, self.line = reason, line


@dataclass(frozen=True)
class Numbers:
    """One column as numbers."""

    values: np.ndarray
    """float64 per data row; NaN where missing or not a number (and where the cell holds 'nan')."""
    missing: np.ndarray
    """True where the cell (stripped, lower-cased) is one of the missing-value tokens asked for."""
    bad: np.ndarray
    """True where the cell is not missing and Python's ``float`` cannot read it."""


@dataclass
class CsvTable:
    """A CSV text split into comments, header and data rows, with the file line of each."""

    comments: list[tuple[int, str]]
    """(line, the line stripped, ``#`` included) of every comment line, in order."""
    header: list[str]
    """Column names, stripped; empty if the file has no header line."""
    header_line: int | None
    """File line of the header (1-based), None if the file has none."""
    lines: np.ndarray
    """File line of each data row (1-based)."""
    widths: np.ndarray
    """Cells in each data row (the header's width for every row where the file is regular)."""
    delimiter: str
    _columns: list = field(repr=False, default_factory=list)
    """Per column: a pyarrow string array (fast path) or a list of str (Python path)."""
    _extra: dict = field(repr=False, default_factory=dict)
    """Data row index → its cells beyond the header's width (Python path only)."""

    @property
    def rows(self) -> int:
        return len(self.lines)

    def extra_cells(self, row: int) -> list[str]:
        """The cells of data row ``row`` beyond the header's width ([] where it has none)."""
        return self._extra.get(row, [])

    def strings(self, column: int) -> np.ndarray:
        """The stripped cells of ``column`` (object array of str; '' where a row is shorter)."""
        data = self._columns[column]
        if isinstance(data, list):
            return np.array([s.strip() for s in data], dtype=object)
        import pyarrow.compute as pc

        return np.array(pc.utf8_trim_whitespace(data).to_pylist(), dtype=object)

    def cell(self, row: int, column: int) -> str:
        """One cell, stripped ('' where the row is shorter)."""
        data = self._columns[column]
        return (data[row] if isinstance(data, list) else data[row].as_py()).strip()

    def numbers(self, column: int, missing: tuple[str, ...] = ()) -> Numbers:
        """``column`` as float64; ``missing``: lower-case tokens (e.g. ``""``, ``"nan"``) that mean no value."""
        data = self._columns[column]
        if not isinstance(data, list):
            fast = _arrow_numbers(data, missing)
            if fast is not None:
                return fast
            data = data.to_pylist()
        return _python_numbers(data, missing)


def _arrow_numbers(data, missing: tuple[str, ...]) -> Numbers | None:
    """The column converted by pyarrow, or None if some cell needs Python's ``float``.

    Only arrow's own arrays and plain numpy are used on the way (no Python values handed to pyarrow,
    no ``to_numpy``): those would make pyarrow import pandas, some 40 MiB, for nothing.
    """
    import pyarrow as pa
    import pyarrow.compute as pc

    whole = data.combine_chunks() if isinstance(data, pa.ChunkedArray) else data
    n = len(whole)
    try:  # the usual column: plain numbers, nothing missing
        plain = pc.cast(whole, pa.float64())
    except (pa.ArrowInvalid, pa.ArrowNotImplementedError):
        plain = None
    if plain is not None:
        out = np.frombuffer(plain.buffers()[1], dtype=np.float64, count=n, offset=8 * plain.offset).copy()
        if not (missing and np.isnan(out).any()):  # a 'nan' cell may be a missing-value token
            return Numbers(values=out, missing=np.zeros(n, dtype=bool), bad=np.zeros(n, dtype=bool))
    trimmed = pc.utf8_trim_whitespace(whole)
    if missing:
        pattern = "^(" + "|".join(re.escape(token) for token in missing) + ")$"
        is_missing = pc.match_substring_regex(pc.utf8_lower(trimmed), pattern=pattern)
        to_convert = pc.if_else(is_missing, pa.nulls(n, pa.string()), trimmed)
        missing_mask = _bools(is_missing)
    else:
        to_convert = trimmed
        missing_mask = np.zeros(n, dtype=bool)
    try:
        values = pc.cast(to_convert, pa.float64())
    except (pa.ArrowInvalid, pa.ArrowNotImplementedError):
        return None
    out = np.frombuffer(values.buffers()[1], dtype=np.float64, count=n, offset=8 * values.offset).copy()
    if values.null_count:
        out[~_bools(values.is_valid())] = np.nan
    return Numbers(values=out, missing=missing_mask, bad=np.zeros(n, dtype=bool))


def _bools(mask) -> np.ndarray:
    """A pyarrow boolean array as numpy (through uint8: arrow packs booleans in bits)."""
    import pyarrow as pa
    import pyarrow.compute as pc

    as_bytes = pc.cast(mask, pa.uint8())
    return np.frombuffer(as_bytes.buffers()[1], dtype=np.uint8, count=len(as_bytes), offset=as_bytes.offset) != 0


def _python_numbers(cells: list[str], missing: tuple[str, ...]) -> Numbers:
    tokens = set(missing)
    stripped = [cell.strip() for cell in cells]
    missing_mask = np.array([s.lower() in tokens for s in stripped], dtype=bool) if tokens else \
        np.zeros(len(cells), dtype=bool)
    present = [s for s, m in zip(stripped, missing_mask) if not m] if missing_mask.any() else stripped
    values = np.full(len(cells), np.nan)
    bad = np.zeros(len(cells), dtype=bool)
    try:
        values[~missing_mask] = np.array(present, dtype=np.float64)  # numpy reads numbers as float() does
    except ValueError:
        for i in np.flatnonzero(~missing_mask).tolist():
            try:
                values[i] = float(stripped[i])
            except ValueError:
                bad[i] = True
    return Numbers(values=values, missing=missing_mask, bad=bad)


def sniff_delimiter(header_text: str) -> str:
    """The delimiter a header line uses most among ``,``, ``;`` and tab (``,`` if none)."""
    counts = {d: header_text.count(d) for d in (",", ";", "\t")}
    return max(counts, key=counts.get) if max(counts.values()) else ","


def read_table(text: str, *, delimiter: str | None = ",") -> CsvTable:
    """Split ``text`` (a decoded CSV file) into comments, header and data rows.

    Lines that are blank or whose first non-blank character is ``#`` are not rows (their text is
    kept in :attr:`CsvTable.comments` for ``#`` lines). The first other line is the header; the rest
    are data rows. ``delimiter=None`` takes it from the header (:func:`sniff_delimiter`).
    Line numbers are those of ``str.splitlines``.
    """
    if text.startswith("\ufeff"):
        text = text[1:]
    raw = text.replace("\r\n", "\n").encode("utf-8")
    if len(raw) >= FAST_MIN_BYTES and not any(mark in raw for mark in _PYTHON_ONLY):
        table = _fast_table(raw, delimiter)
        if table is not None:
            return table
    return _python_table(text, delimiter)


def _classify(text: str):
    """(comments, [(line, text)] of the header and data lines) by ``str.splitlines``."""
    comments, rows = [], []
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            comments.append((number, stripped))
        else:
            rows.append((number, line))
    return comments, rows


def _python_table(text: str, delimiter: str | None) -> CsvTable:
    comments, rows = _classify(text)
    if not rows:
        return CsvTable(comments, [], None, np.zeros(0, np.int64), np.zeros(0, np.int64), delimiter or ",")
    header_line, header_text = rows[0]
    delimiter = delimiter or sniff_delimiter(header_text)
    reader = csv.reader([line for _, line in rows], delimiter=delimiter)
    try:
        parsed = list(reader)
    except csv.Error as exc:
        raise CsvSyntaxError(str(exc), rows[max(reader.line_num - 1, 0)][0]) from None
    header = [c.strip() for c in parsed[0]]
    width = len(header)
    data = parsed[1:]
    columns: list[list[str]] = [[row[j] if j < len(row) else "" for row in data] for j in range(width)]
    extra = {i: row[width:] for i, row in enumerate(data) if len(row) > width}
    return CsvTable(comments, header, header_line, np.asarray([n for n, _ in rows[1:]], dtype=np.int64),
                    np.asarray([len(row) for row in data], dtype=np.int64), delimiter, columns, extra)


def _fast_table(raw: bytes, delimiter: str | None) -> CsvTable | None:
    """The table through pyarrow, or None where the file needs the Python path (see the module doc)."""
    import pyarrow as pa
    import pyarrow.csv as pacsv

    buf = np.frombuffer(raw, dtype=np.uint8)
    breaks = np.flatnonzero(buf == 10)
    starts = np.r_[0, breaks + 1]
    ends = np.r_[breaks, len(buf)]
    if raw.endswith(b"\n"):  # splitlines gives no line after a final break
        starts, ends = starts[:-1], ends[:-1]
    # First character of each line that is not an ASCII blank (lines rarely start with one).
    first = starts.copy()
    pending = np.flatnonzero(first < ends)
    pending = pending[_BLANK[buf[first[pending]]]]
    while len(pending):
        first[pending] += 1
        pending = pending[first[pending] < ends[pending]]
        pending = pending[_BLANK[buf[first[pending]]]]
    empty = first >= ends
    lead = buf[np.minimum(first, max(len(buf) - 1, 0))] if len(buf) else np.zeros(len(first), np.uint8)
    if np.any(lead[~empty] >= 0x80):
        return None  # a line starting with a non-ASCII character (perhaps a Unicode space): Python decides
    comment = ~empty & (lead == ord("#"))
    data_lines = np.flatnonzero(~empty & ~comment)
    comments = [(int(k) + 1, raw[first[k]:ends[k]].decode("utf-8").strip()) for k in np.flatnonzero(comment)]
    if len(data_lines) == 0:
        return CsvTable(comments, [], None, np.zeros(0, np.int64), np.zeros(0, np.int64), delimiter or ",")
    head = int(data_lines[0])
    if data_lines[-1] - head + 1 != len(data_lines):  # a comment or blank line among the rows
        return None
    header_text = raw[starts[head]:ends[head]].decode("utf-8")
    delimiter = delimiter or sniff_delimiter(header_text)
    try:
        header = [c.strip() for c in next(csv.reader([header_text], delimiter=delimiter))]
    except csv.Error:
        return None
    width = len(header)
    lines = data_lines[1:] + 1
    if width == 0 or len(lines) == 0:
        return None
    invalid = []

    def on_invalid(row):
        invalid.append(row)
        return "skip"

    region = raw[starts[int(data_lines[1])]:ends[int(data_lines[-1])]]
    names = [f"c{j}" for j in range(width)]
    try:
        table = pacsv.read_csv(
            io.BytesIO(region),
            read_options=pacsv.ReadOptions(column_names=names, use_threads=False),
            parse_options=pacsv.ParseOptions(delimiter=delimiter, quote_char=False, invalid_row_handler=on_invalid,
                                             ignore_empty_lines=False),
            convert_options=pacsv.ConvertOptions(column_types={n: pa.string() for n in names},
                                                 strings_can_be_null=False, quoted_strings_can_be_null=False),
        )
    except pa.ArrowInvalid:
        return None
    if invalid or table.num_rows != len(lines):
        return None
    return CsvTable(comments, header, head + 1, lines.astype(np.int64), np.full(len(lines), width, np.int64),
                    delimiter, [table.column(j) for j in range(width)])
