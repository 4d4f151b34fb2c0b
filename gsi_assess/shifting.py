"""Shift schedules: which gear drives each interval of a cycle.

The two the study uses (each registered as a shift-strategy plugin, in
:mod:`gsi_assess.builtins.r83_schedule` and
:mod:`gsi_assess.builtins.threshold_schedules`):

* ``r83`` — the standard (STD) schedule: the gear-change *times* prescribed by
  UN/ECE R83 for the manual NEDC, applied to whatever trace is being driven
  (the study applies them to the automatic-transmission trace);
* ``speed_thresholds`` — an upshift speed per gear, downshift at that speed
  minus a hysteresis, de-clutch points as in the baseline schedule.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .cycle import STANDSTILL_M_S, Clutch, DriveCycle
from .units import kmh_to_m_s, m_s_to_kmh

SPEED_TOLERANCE_M_S = 1e-9
"""Speeds within this of a threshold count as reaching it, so that an upshift at
exactly 50.0 km/h happens on a steady 50 km/h (the study's schedule C does)."""


class NotApplicable(Exception):
    """Raised by a schedule's ``gears()`` when it cannot be used on a cycle (the reason is the message);
    the schedule is then left out on that cycle and the results say why."""


@dataclass(frozen=True, eq=False)
class GearSequence:
    """Gear per interval of a cycle, 0 where no gear drives the wheels."""

    gear: np.ndarray
    """Gear per interval, int8, 0…G."""
    declutched: np.ndarray
    """True where the schedule holds the clutch open or the gearbox in neutral
    (standstill, de-clutched decelerations); these are the 'de-clutch points'
    speed-threshold schedules keep from their baseline."""


def resolve_prescription(gear: np.ndarray, clutch: np.ndarray) -> GearSequence:
    """Turn prescribed per-interval gear and clutch states into a gear sequence.

    A prescribed gear change (R83's 2-s operation) is modelled as an
    instantaneous shift at its middle: the first half stays in the gear before,
    the second half is in the gear after. The clutch-open time of a real shift
    is not modelled; it is a fraction of a second and the trace being driven
    (the automatic NEDC) has no plateau for it.
    """
    gear = gear.astype(np.int8).copy()
    shifting = clutch == Clutch.SHIFTING
    n = len(gear)
    i = 0
    while i < n:
        if not shifting[i]:
            i += 1
            continue
        j = i
        while j < n and shifting[j]:
            j += 1
        before = int(gear[i - 1]) if i > 0 else 0
        after = int(gear[j]) if j < n else before
        mid = i + (j - i) // 2
        gear[i:mid] = before
        gear[mid:j] = after
        i = j
    declutched = (clutch == Clutch.NEUTRAL) | (clutch == Clutch.DISENGAGED)
    gear[declutched] = 0
    return GearSequence(gear=gear, declutched=declutched)


def default_declutch(speed_m_s: np.ndarray, force_n: np.ndarray, idle_speed_per_road_speed_1st: float,
                     idle_speed_rad_s: float) -> np.ndarray:
    """De-clutch points for a trace that prescribes none.

    Standstill, and decelerating (no traction) at road speeds where 1st gear
    would pull the engine below idle: the clutch is opened there, as R83 asks
    for "the speed at which the engine would idle".
    """
    standstill = speed_m_s <= STANDSTILL_M_S
    below_idle = speed_m_s * idle_speed_per_road_speed_1st < idle_speed_rad_s
    return standstill | ((force_n <= 0) & below_idle)


def declutch_points(fields, vehicle, baseline: GearSequence | None) -> np.ndarray:
    """De-clutch points of a schedule that keeps its baseline's: the baseline's, or
    :func:`default_declutch` where there is no baseline yet (the schedule is the baseline).

    :param fields: per-gear physics of the cycle (:class:`~gsi_assess.simulate.GearFields`).
    :param vehicle: the SI :class:`~gsi_assess.vehicle.Vehicle`.
    :param baseline: the baseline's gear sequence on this cycle, or None.
    """
    if baseline is not None:
        return baseline.declutched
    return default_declutch(fields.speed_m_s, fields.force_n, vehicle.engine_speed_per_road_speed(1),
                            vehicle.idle_speed_rad_s)


def switch_states(speed_m_s: np.ndarray, thresholds_m_s: np.ndarray, hysteresis_m_s: float) -> np.ndarray:
    """States of two-level switches over a speed trace, one switch per threshold.

    A switch turns on at v ≥ u, off at v < u − h, and otherwise keeps its
    state (off at the start).

    :param speed_m_s: mean speed of each interval [m/s], shape (N,).
    :param thresholds_m_s: switch-on speeds [m/s], any shape T.
    :param hysteresis_m_s: switch-off happens below threshold − hysteresis [m/s].
    :returns: bool array of shape T + (N,).
    """
    u = np.asarray(thresholds_m_s, dtype=float)[..., None]
    v = speed_m_s
    index = np.arange(v.shape[-1], dtype=np.int32)
    # The state is that of the latest event: on if the last "reach u" came after the last "drop below u − h".
    last_on = np.maximum.accumulate(np.where(v >= u - SPEED_TOLERANCE_M_S, index, -1), axis=-1)
    last_off = np.maximum.accumulate(np.where(v < u - hysteresis_m_s - SPEED_TOLERANCE_M_S, index, -1), axis=-1)
    return last_on > last_off


def threshold_gears(
    speed_m_s: np.ndarray,
    upshift_m_s: np.ndarray,
    hysteresis_m_s: float,
    declutched: np.ndarray,
) -> np.ndarray:
    """Gear sequences of speed-threshold schedules, vectorised over schedules.

    :param speed_m_s: mean speed of each interval [m/s], shape (N,).
    :param upshift_m_s: upshift speeds into gears 2…G [m/s], shape (S, G−1) or (G−1,).
    :param hysteresis_m_s: downshift happens below upshift − hysteresis [m/s].
    :param declutched: intervals forced to no gear, shape (N,).
    :returns: gears, int8, shape (S, N).

    Each threshold is a two-level switch (:func:`switch_states`); the gear is
    1 + the number of switches that are on. With rising thresholds whose
    hysteresis bands do not overlap (the schedule validation guarantees it)
    the switches are nested, so this is exactly a gear-by-gear
    upshift/downshift logic — and the fuel of a schedule decomposes into a
    sum of one term per threshold (:mod:`gsi_assess.search.problem`).
    """
    thresholds = np.atleast_2d(upshift_m_s)
    state = switch_states(speed_m_s, thresholds, hysteresis_m_s)
    gear = (1 + state.sum(axis=1)).astype(np.int8)
    gear[:, declutched] = 0
    return gear


def upshift_speeds_kmh(gear: np.ndarray, speed_m_s: np.ndarray, standstill: np.ndarray) -> dict[int, list[float]]:
    """Road speed [km/h] at every upshift, by the gear shifted into."""
    from .simulate import shift_events

    up, _ = shift_events(gear[None, :], standstill)
    events: dict[int, list[float]] = {}
    for i in np.flatnonzero(up[0]):
        events.setdefault(int(gear[i]), []).append(float(m_s_to_kmh(speed_m_s[i])))
    return dict(sorted(events.items()))


def check_thresholds(upshift_kmh: list[float], hysteresis_kmh: float, gear_count: int) -> tuple[int, str] | None:
    """Why a threshold schedule is invalid, as (index of the offending value, message), or None."""
    if len(upshift_kmh) != gear_count - 1:
        return -1, (f"needs {gear_count - 1} upshift speeds (into gears 2…{gear_count}) for this "
                    f"{gear_count}-speed vehicle, got {len(upshift_kmh)}")
    for i, value in enumerate(upshift_kmh):
        if value <= 0:
            return i, f"upshift speed into gear {i + 2} must be positive, got {value}"
        if i > 0 and value - hysteresis_kmh <= upshift_kmh[i - 1]:
            return i, (f"upshift speeds must rise by more than the hysteresis ({hysteresis_kmh} km/h): "
                       f"gear {i + 2} at {value} km/h follows gear {i + 1} at {upshift_kmh[i - 1]} km/h")
    return None


def to_m_s(values_kmh) -> np.ndarray:
    """km/h list → m/s array."""
    return kmh_to_m_s(np.asarray(values_kmh, dtype=float))


R83_SPEEDS_HYSTERESIS_KMH = 0.5
"""Downshift this far below each upshift speed in the speeds reading of R83 [km/h] (the study's, section 2.2)."""


def r83_gear_change_speeds_kmh(prescribing: DriveCycle) -> list[float]:
    """Road speed [km/h] at which R83 engages each of gears 2…G on the cycle that prescribes its gears.

    Read from the prescription itself: the trace's speed at the first upshift into each gear (on the
    manual NEDC: 15, 35, 50 and 70 km/h, the speeds of R83 Annex 4a's gear-change operations).
    """
    sequence = resolve_prescription(prescribing.gear[:-1], prescribing.clutch[:-1])
    speed = prescribing.interval_mean_speed_m_s()
    events = upshift_speeds_kmh(sequence.gear, speed, speed <= STANDSTILL_M_S)
    top = int(sequence.gear.max())
    missing = [g for g in range(2, top + 1) if g not in events]
    if missing:
        raise ValueError(f"{prescribing.name} never shifts up into gear(s) {missing}")
    return [round(events[g][0], 6) for g in range(2, top + 1)]


def speeds_reading_sequence(cycle: DriveCycle, reference: DriveCycle | None, speed_m_s: np.ndarray) -> tuple[
        GearSequence, list[float]]:
    """R83 read as gear-change *speeds* on ``cycle``: an upshift into each gear at the speed R83 engages it,
    a downshift 0.5 km/h lower, the de-clutch points of the R83 times (the study's Table 3 reading of STD).

    :returns: the gear sequence and the upshift speeds [km/h] used.
    """
    prescribing = cycle if cycle.gear is not None else reference
    times = standard_sequence(cycle, reference)
    speeds = r83_gear_change_speeds_kmh(prescribing.resample(cycle.hz))
    gear = threshold_gears(speed_m_s, to_m_s(speeds), kmh_to_m_s(R83_SPEEDS_HYSTERESIS_KMH), times.declutched)[0]
    return GearSequence(gear=gear, declutched=times.declutched), speeds


def standard_sequence(cycle: DriveCycle, reference: DriveCycle | None) -> GearSequence:
    """The R83 schedule on ``cycle``: its own prescription, or ``reference``'s shift times."""
    source = cycle if cycle.gear is not None else reference
    if source is None or source.gear is None or source.clutch is None:
        raise ValueError(f"cycle {cycle.name!r} prescribes no gear-change times")
    if abs(source.duration_s - cycle.duration_s) > 1e-9:
        raise ValueError(f"{source.name} ({source.duration_s:g} s) does not share the time base of {cycle.name}")
    source = source.resample(cycle.hz)
    return resolve_prescription(source.gear[:-1], source.clutch[:-1])
