"""The NEDC built from the UN/ECE R83 Annex 4a operation tables.

The tables live as data in ``cycles/nedc_r83_operations.csv``. From them come
both traces the study uses:

* ``nedc_manual``: R83's trace for manual gearboxes, with the prescribed gear
  and clutch state of every second;
* ``nedc_automatic``: R83's trace for automatic-shift gearboxes, where every
  acceleration phase made of several operations (accelerations with 2-s
  gear-change plateaus between them) becomes one straight line from the end of
  the idle to the start of the following steady speed. Everything else is
  second for second as in the manual trace.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from .cycle import Clutch, DriveCycle, Phase
from .resources import data_dir
from .units import kmh_to_m_s

OPERATIONS_FILE = "nedc_r83_operations.csv"
ECE_REPEATS = 4
"""Part One is the elementary urban cycle run four times (R83 para. 6.1)."""

_PROVENANCE = (
    "Built by gsi-assess from the UN/ECE R83 Annex 4a operation tables "
    "(cycles/nedc_r83_operations.csv; see the provenance note in that file)."
)


@dataclass(frozen=True)
class Operation:
    """One row of an R83 Annex 4a table."""

    part: str
    """``ece`` (elementary urban cycle) or ``eudc`` (extra-urban cycle)."""
    number: int
    """Operation number in its table."""
    kind: str
    """idling, acceleration, steady speed, deceleration, gear change, ..."""
    phase: int
    """Phase number in its table."""
    speed_start_kmh: float
    speed_end_kmh: float
    duration_s: int
    segments: tuple[tuple[str, int], ...]
    """(code, seconds) pieces of the gear column; see the data file."""


def _parse_segments(text: str, duration: int, where: str) -> tuple[tuple[str, int], ...]:
    pieces = []
    for token in text.split():
        code, _, seconds = token.partition(":")
        pieces.append((code, int(seconds) if seconds else duration))
    if sum(s for _, s in pieces) != duration:
        raise ValueError(f"{where}: gear segments do not add up to the operation's {duration} s")
    return tuple(pieces)


@lru_cache(maxsize=1)
def load_operations(path: Path | None = None) -> tuple[Operation, ...]:
    """Read the operation tables (cached)."""
    path = path or data_dir("cycles") / OPERATIONS_FILE
    with open(path, newline="", encoding="utf-8") as handle:
        rows = csv.DictReader(line for line in handle if not line.startswith("#"))
        ops = []
        for row in rows:
            where = f"{path.name} {row['part']} op {row['op']}"
            duration = int(row["duration_s"])
            ops.append(Operation(
                part=row["part"],
                number=int(row["op"]),
                kind=row["operation"],
                phase=int(row["phase"]),
                speed_start_kmh=float(row["speed_start_kmh"]),
                speed_end_kmh=float(row["speed_end_kmh"]),
                duration_s=duration,
                segments=_parse_segments(row["gear"], duration, where),
            ))
    return tuple(ops)


def _straightened(ops: list[Operation]) -> list[Operation]:
    """Merge each acceleration phase of several operations into one straight ramp."""
    out: list[Operation] = []
    by_phase: dict[int, list[Operation]] = {}
    for op in ops:
        by_phase.setdefault(op.phase, []).append(op)
    done: set[int] = set()
    for op in ops:
        if op.phase in done:
            continue
        group = by_phase[op.phase]
        accelerating = all(o.kind in ("acceleration", "gear change") for o in group)
        if len(group) > 1 and accelerating:
            out.append(Operation(
                part=op.part, number=group[0].number, kind="acceleration", phase=op.phase,
                speed_start_kmh=group[0].speed_start_kmh, speed_end_kmh=group[-1].speed_end_kmh,
                duration_s=sum(o.duration_s for o in group),
                segments=tuple(seg for o in group for seg in o.segments),
            ))
            done.add(op.phase)
        else:
            out.append(op)
    return out


def _gear_and_clutch(code: str, previous_gear: int, next_gear: int) -> tuple[int, Clutch]:
    if code == "PM":
        return 0, Clutch.NEUTRAL
    if code.startswith("K"):
        return 0, Clutch.DISENGAGED
    if code == "GC":
        return 0, Clutch.SHIFTING
    if code.startswith("G"):
        return int(code[1:]), Clutch.DRIVE
    raise ValueError(f"unknown gear code {code!r}")


def _build(part_ops: list[list[Operation]]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """1-Hz speed [km/h], gear and clutch arrays from consecutive operation lists."""
    speeds = [0.0]
    gears: list[int] = []
    clutches: list[int] = []
    for ops in part_ops:
        for op in ops:
            n = op.duration_s
            step = (op.speed_end_kmh - op.speed_start_kmh) / n
            speeds.extend(op.speed_start_kmh + step * np.arange(1, n + 1))
            for code, seconds in op.segments:
                gear, clutch = _gear_and_clutch(code, 0, 0)
                gears.extend([gear] * seconds)
                clutches.extend([int(clutch)] * seconds)
    gears.append(0)
    clutches.append(int(Clutch.NEUTRAL))
    speed = np.asarray(speeds)
    time = np.arange(len(speed), dtype=float)
    return time, speed, np.asarray(gears, dtype=np.int8), np.asarray(clutches, dtype=np.int8)


def _phases() -> tuple[Phase, ...]:
    ops = load_operations()
    ece = sum(o.duration_s for o in ops if o.part == "ece") * ECE_REPEATS
    eudc = sum(o.duration_s for o in ops if o.part == "eudc")
    return (
        Phase("part1", 0.0, float(ece), "Part 1 (urban, 4 × ECE)", "urban"),
        Phase("part2", float(ece), float(ece + eudc), "Part 2 (extra-urban, EUDC)", "rural"),
    )


def nedc_manual() -> DriveCycle:
    """R83 NEDC for manual gearboxes, 1 Hz, with prescribed gears and clutch states."""
    ops = load_operations()
    ece = [o for o in ops if o.part == "ece"]
    eudc = [o for o in ops if o.part == "eudc"]
    time, speed, gear, clutch = _build([ece] * ECE_REPEATS + [eudc])
    return DriveCycle(
        name="nedc_manual",
        time_s=time,
        speed_m_s=kmh_to_m_s(speed),
        phases=_phases(),
        description="NEDC, UN/ECE R83 Annex 4a, manual-gearbox trace with prescribed gears",
        provenance=_PROVENANCE,
        gear=gear,
        clutch=clutch,
        metadata={"published": {"duration_s": 1180, "part1_km": 4.052, "part2_km": 6.955}},
    )


def nedc_automatic() -> DriveCycle:
    """R83 NEDC for automatic-shift gearboxes, 1 Hz; standard shift times from ``nedc_manual``."""
    ops = load_operations()
    ece = _straightened([o for o in ops if o.part == "ece"])
    eudc = _straightened([o for o in ops if o.part == "eudc"])
    time, speed, _, _ = _build([ece] * ECE_REPEATS + [eudc])
    return DriveCycle(
        name="nedc_automatic",
        time_s=time,
        speed_m_s=kmh_to_m_s(speed),
        phases=_phases(),
        description="NEDC, UN/ECE R83 Annex 4a, automatic-transmission trace (straight-line accelerations)",
        provenance=_PROVENANCE,
        shift_reference="nedc_manual",
        metadata={"published": {"duration_s": 1180}},
    )
