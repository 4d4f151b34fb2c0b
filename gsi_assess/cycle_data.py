"""Drive cycles kept as data files: a speed trace in CSV beside a small YAML of metadata.

A cycle ``NAME`` is two files in the packaged ``cycles/`` directory
(:func:`gsi_assess.resources.data_dir`):

* ``NAME.csv``: the trace, columns ``time_s,speed_kmh``, uniformly sampled from
  t = 0 s, after a provenance note in lines starting with ``#`` (source package,
  version, file, column or variable, licence, processing);
* ``NAME.yaml``: ``name``, ``data`` (the CSV's file name), ``description`` (one
  line), ``provenance`` (one sentence, for reports), ``phases`` (each ``name``,
  ``label``, ``kind``, ``start_s``, ``end_s``; together they must cover the trace)
  and, for the tests and readers, ``published`` and ``reference`` figures.

The files are part of gsi-assess, so a malformed one is a bug in the
installation, reported as :class:`CycleDataError` (a ``ValueError``), not as a
user error.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .cycle import DriveCycle, Phase
from .cycle_metadata import CycleDataError, read_cycle_metadata
from .resources import data_dir
from .units import kmh_to_m_s

PHASE_KINDS = ("urban", "rural", "motorway", "mixed")
"""Road types a phase may be of (:attr:`gsi_assess.cycle.Phase.kind`)."""

TRACE_COLUMNS = ("time_s", "speed_kmh")
"""Header of every cycle CSV."""

def read_trace_csv(path: Path) -> tuple[list[str], np.ndarray, np.ndarray]:
    """(provenance lines, time [s], speed [km/h]) of a cycle CSV."""
    from .csvtable import CsvSyntaxError, read_table

    try:
        table = read_table(path.read_text(encoding="utf-8"))
    except CsvSyntaxError as exc:
        raise CycleDataError(f"{path}:{exc.line}: not readable as CSV ({exc.reason})") from None
    if table.header_line is None:
        raise CycleDataError(f"{path}: fewer than two samples")
    if tuple(table.header) != TRACE_COLUMNS:
        raise CycleDataError(f"{path}:{table.header_line}: header must be {','.join(TRACE_COLUMNS)}, "
                             f"got {','.join(table.header)!r}")
    note = [text[1:].removeprefix(" ") for line, text in table.comments if line < table.header_line]
    columns = [table.numbers(j) for j in range(2)]
    bad = (table.widths != 2) | columns[0].bad | columns[1].bad
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise CycleDataError(f"{path}:{table.lines[i]}: expected two numbers")
    if table.rows < 2:
        raise CycleDataError(f"{path}: fewer than two samples")
    time, speed = columns[0].values, columns[1].values
    steps = np.diff(time)
    if time[0] != 0 or not np.allclose(steps, steps[0], rtol=0, atol=1e-9) or steps[0] <= 0:
        raise CycleDataError(f"{path}: time_s must start at 0 and rise in equal steps")
    if not np.all(np.isfinite(speed)) or np.any(speed < 0):
        raise CycleDataError(f"{path}: speed_kmh must be finite and not negative")
    return note, time, speed


def _phases(meta: dict, duration_s: float, where: Path) -> tuple[Phase, ...]:
    phases = []
    expected_start = 0.0
    for k, item in enumerate(meta["phases"]):
        try:
            phase = Phase(name=str(item["name"]), start_s=float(item["start_s"]), end_s=float(item["end_s"]),
                          label=str(item.get("label", item["name"])), kind=str(item["kind"]))
        except (KeyError, TypeError, ValueError) as exc:
            raise CycleDataError(f"{where}: phases[{k}] needs name, kind, start_s and end_s ({exc})") from None
        if phase.kind not in PHASE_KINDS:
            raise CycleDataError(f"{where}: phases[{k}].kind {phase.kind!r} is not one of {', '.join(PHASE_KINDS)}")
        if abs(phase.start_s - expected_start) > 1e-9 or phase.end_s <= phase.start_s:
            raise CycleDataError(f"{where}: phases[{k}] must start at {expected_start:g} s and end after it")
        expected_start = phase.end_s
        phases.append(phase)
    if not phases or abs(expected_start - duration_s) > 1e-9:
        raise CycleDataError(f"{where}: the phases end at {expected_start:g} s, the trace at {duration_s:g} s")
    if len({p.name for p in phases}) != len(phases):
        raise CycleDataError(f"{where}: phase names must be unique")
    return tuple(phases)


def load_csv_cycle(name: str, *, directory: Path | None = None) -> DriveCycle:
    """The cycle ``name`` from ``NAME.yaml`` and its CSV, at the CSV's own sampling rate."""
    directory = directory or data_dir("cycles")
    meta = read_cycle_metadata(name, directory=directory)
    csv_path = directory / meta["data"]
    note, time, speed_kmh = read_trace_csv(csv_path)
    phases = _phases(meta, float(time[-1]), directory / f"{name}.yaml")
    return DriveCycle(
        name=name,
        time_s=time,
        speed_m_s=kmh_to_m_s(speed_kmh),
        phases=phases,
        description=str(meta["description"]),
        provenance=" ".join(str(meta["provenance"]).split()),
        metadata={
            "data_file": f"cycles/{meta['data']}",
            "provenance_note": "\n".join(note),
            "published": meta.get("published", {}),
            "reference": meta.get("reference", {}),
        },
    )
