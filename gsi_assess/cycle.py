"""Drive cycles: a speed trace with phases and, where the regulation has them,
prescribed gears and clutch states.

Conventions (the glossary in README.md uses the same words):

* A trace is sampled uniformly from t = 0; ``speed_m_s[i]`` is the speed at
  ``time_s[i]`` and the trace is linear between samples.
* Per-sample gear and clutch values follow the *forward* convention: the value
  at sample ``i`` holds over the interval [t_i, t_i+1). The last sample's value
  is unused.
* The simulation works on intervals: interval ``i`` has mean speed
  (v_i + v_i+1)/2 and acceleration (v_i+1 − v_i)/dt, which is exact for a
  piecewise-linear trace (its distance is the trapezoidal integral).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from enum import IntEnum

import numpy as np

from .units import KMH_PER_M_S, M_PER_KM

STANDSTILL_M_S = 1e-6
"""Speeds at or below this [m/s] count as standing still."""


class Clutch(IntEnum):
    """What the driveline is doing over an interval."""

    DRIVE = 0
    """A gear is engaged and the clutch is closed."""
    NEUTRAL = 1
    """Gearbox in neutral, engine idling (R83 'PM')."""
    DISENGAGED = 2
    """A gear is selected but the clutch is open (R83 'K1', 'K2', 'K5')."""
    SHIFTING = 3
    """A prescribed gear change is in progress (R83 2-s gear-change operations)."""


@dataclass(frozen=True)
class Phase:
    """A named part of a cycle, e.g. NEDC Part 1."""

    name: str
    """Identifier used in results, e.g. ``part1``."""
    start_s: float
    """Start time [s], inclusive."""
    end_s: float
    """End time [s], exclusive (the last phase includes the cycle end)."""
    label: str = ""
    """Human-readable name, e.g. ``Part 1 (urban)``."""
    kind: str = ""
    """Road type: ``urban``, ``rural``, ``motorway`` or ``mixed`` (for cross-cycle summaries)."""


@dataclass(frozen=True, eq=False)
class DriveCycle:
    """A speed trace with its phases.

    ``gear`` and ``clutch`` are present only where the cycle itself prescribes
    them (the manual NEDC). ``shift_reference`` names a cycle on the same time
    base whose prescribed gear-change *times* define the standard schedule for
    this trace (the automatic NEDC refers to ``nedc_manual``).
    """

    name: str
    """Registered name, e.g. ``nedc_automatic``."""
    time_s: np.ndarray
    """Sample times [s], uniform, from 0."""
    speed_m_s: np.ndarray
    """Speed at each sample [m/s]."""
    phases: tuple[Phase, ...]
    """Phases in time order, covering the whole trace."""
    description: str = ""
    """One line saying what the cycle is."""
    provenance: str = ""
    """Where the numbers come from."""
    gear: np.ndarray | None = None
    """Prescribed gear per sample (forward convention); 0 when no gear drives the wheels."""
    clutch: np.ndarray | None = None
    """Prescribed :class:`Clutch` state per sample (forward convention)."""
    shift_reference: str | None = None
    """Cycle whose prescribed gear-change times give this trace's standard schedule."""
    grade_pct: np.ndarray | None = None
    """Road grade per sample [%], positive uphill; None means level road."""
    metadata: dict = field(default_factory=dict)
    """Free-form facts about the cycle (published figures, source files)."""
    resources: tuple = ()
    """Plugin package resources the trace was read from (:class:`~gsi_assess.resources.PluginResource`);
    results.json records each, by package and relative path, with its SHA-256."""

    # ---- derived quantities -------------------------------------------------
    @property
    def dt_s(self) -> float:
        """Sampling interval [s]."""
        return float(self.time_s[1] - self.time_s[0])

    @property
    def hz(self) -> float:
        """Sampling rate [Hz]."""
        return 1.0 / self.dt_s

    @property
    def duration_s(self) -> float:
        """Duration [s]."""
        return float(self.time_s[-1])

    @property
    def distance_m(self) -> float:
        """Distance [m]: trapezoidal integral of the trace."""
        return float(np.sum(0.5 * (self.speed_m_s[1:] + self.speed_m_s[:-1])) * self.dt_s)

    @property
    def speed_kmh(self) -> np.ndarray:
        """Speed at each sample [km/h] (for output only)."""
        return self.speed_m_s * KMH_PER_M_S

    def phase_distance_m(self, phase: Phase) -> float:
        """Distance driven in ``phase`` [m]."""
        mask = self.interval_phase_mask(phase)
        return float(np.sum(self.interval_mean_speed_m_s()[mask]) * self.dt_s)

    def interval_mean_speed_m_s(self) -> np.ndarray:
        """Mean speed of each interval [m/s] (length = samples − 1)."""
        return 0.5 * (self.speed_m_s[1:] + self.speed_m_s[:-1])

    def interval_acceleration_m_s2(self) -> np.ndarray:
        """Acceleration over each interval [m/s²]."""
        return np.diff(self.speed_m_s) / self.dt_s

    def interval_phase_mask(self, phase: Phase) -> np.ndarray:
        """Boolean mask of the intervals that start inside ``phase``."""
        starts = self.time_s[:-1]
        is_last = phase is self.phases[-1]
        upper = np.inf if is_last else phase.end_s
        return (starts >= phase.start_s - 1e-9) & (starts < upper - 1e-9)

    def interval_phase_index(self) -> np.ndarray:
        """Index into :attr:`phases` of every interval."""
        index = np.zeros(len(self.time_s) - 1, dtype=np.int32)
        for k, phase in enumerate(self.phases):
            index[self.interval_phase_mask(phase)] = k
        return index

    def microtrips(self) -> list[tuple[float, float]]:
        """(start, end) times [s] of every microtrip.

        A microtrip begins when the vehicle moves off from rest and ends when it
        is back at rest (the study's footnote to Figure 5).
        """
        moving = self.interval_mean_speed_m_s() > STANDSTILL_M_S
        edges = np.diff(np.concatenate(([0], moving.astype(np.int8), [0])))
        starts = np.flatnonzero(edges == 1)
        ends = np.flatnonzero(edges == -1)
        return [(float(self.time_s[s]), float(self.time_s[e])) for s, e in zip(starts, ends)]

    # ---- resampling ------------------------------------------------------------
    def resample(self, hz: float) -> "DriveCycle":
        """The same cycle at ``hz`` samples per second.

        Speed is interpolated linearly (exact for traces that are linear between
        their samples, as the regulation's are); gear, clutch and grade are held
        from the sample at or before each new time (forward convention).
        """
        if hz <= 0:
            raise ValueError("sampling rate must be positive")
        if abs(hz - self.hz) < 1e-12:
            return self
        n = int(round(self.duration_s * hz))
        if abs(n / hz - self.duration_s) > 1e-9:
            raise ValueError(
                f"{self.duration_s:g} s is not a whole number of samples at {hz:g} Hz")
        time = np.arange(n + 1) / hz
        speed = np.interp(time, self.time_s, self.speed_m_s)
        hold = np.clip(np.searchsorted(self.time_s, time + 1e-9, side="right") - 1, 0, len(self.time_s) - 1)
        return replace(
            self,
            time_s=time,
            speed_m_s=speed,
            gear=None if self.gear is None else self.gear[hold],
            clutch=None if self.clutch is None else self.clutch[hold],
            grade_pct=None if self.grade_pct is None else self.grade_pct[hold],
        )

    def summary(self) -> dict:
        """Duration, distance and per-phase figures, in output units."""
        return {
            "name": self.name,
            "description": self.description,
            "hz": self.hz,
            "duration_s": self.duration_s,
            "distance_km": self.distance_m / M_PER_KM,
            "max_speed_kmh": float(np.max(self.speed_m_s) * KMH_PER_M_S),
            "microtrips": len(self.microtrips()),
            "phases": [
                {
                    "name": p.name,
                    "label": p.label,
                    "kind": p.kind,
                    "start_s": p.start_s,
                    "end_s": p.end_s,
                    "distance_km": self.phase_distance_m(p) / M_PER_KM,
                }
                for p in self.phases
            ],
        }
