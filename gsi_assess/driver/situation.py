"""What a driver model decides on: the indicator's advice, the driver's own gears, and where they differ.

A gear shift indicator advises; a driver follows or not. On one cycle, the advice is the gear
sequence of the GSI schedule and the driver's *fallback* the gear sequence they drive without
it (the baseline, or the typical driver). Wherever the two differ, the indicator is showing
something the driver would not do unprompted: an **advice segment** is a maximal run of
intervals where advice and fallback differ, and an **advice event** is a moment an advice is
shown within it — the segment's start and every change of the advised gear inside it. An
event is an *upshift advice* when the advised gear is above the fallback's, otherwise a
downshift (or "not yet") advice.

A driver model turns this into, per simulated driver and interval, whether the driver is in the
advised gear (True) or keeps the fallback (False); the driven gear is then exactly one of the
two, so with every advice followed at once the driven sequence *is* the advice, and with none
it is the fallback.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class AdviceSituation:
    """The advice, the fallback and their advice segments and events on one cycle (interval arrays)."""

    dt_s: float
    """Interval length [s]."""
    time_s: np.ndarray
    """Start time of each interval [s] (intervals,)."""
    speed_m_s: np.ndarray
    """Mean road speed of each interval [m/s] (intervals,)."""
    advice: np.ndarray
    """Advised gear of each interval (the GSI schedule), 0 = none (intervals,)."""
    fallback: np.ndarray
    """Gear the driver drives without advice (intervals,)."""
    segment_of: np.ndarray
    """Advice segment of each interval, −1 where advice and fallback agree (intervals,)."""
    segment_start: np.ndarray
    """First interval of each segment (segments,)."""
    segment_end: np.ndarray
    """One past the last interval of each segment (segments,)."""
    event_index: np.ndarray
    """Interval at which each advice event is shown, in time order (events,)."""
    event_segment: np.ndarray
    """Segment of each event (events,)."""
    event_upshift: np.ndarray
    """True for an upshift advice (advised gear above the fallback's) (events,)."""

    @property
    def intervals(self) -> int:
        return len(self.advice)

    @property
    def segments(self) -> int:
        return len(self.segment_start)

    @property
    def events(self) -> int:
        return len(self.event_index)

    def delay_intervals(self, delay_s: np.ndarray) -> np.ndarray:
        """Reaction delays [s] as whole intervals (rounded up: an advice followed after 0.05 s at 10 Hz
        takes effect in the next interval)."""
        return np.ceil(np.asarray(delay_s, dtype=float) / self.dt_s - 1e-9).astype(np.int64)

    def follows_from_switch(self, switch: np.ndarray) -> np.ndarray:
        """The follow mask (drivers, intervals) of drivers who switch to the advice at interval
        ``switch[d, k]`` of each segment k and keep it to the segment's end (a switch at or past the end:
        not followed)."""
        switch = np.atleast_2d(switch)
        inside = self.segment_of >= 0
        mask = np.zeros((switch.shape[0], self.intervals), dtype=bool)
        cols = np.flatnonzero(inside)
        if cols.size:
            mask[:, cols] = cols[None, :] >= switch[:, self.segment_of[cols]]
        return mask


def advice_situation(time_s: np.ndarray, dt_s: float, speed_m_s: np.ndarray, advice: np.ndarray,
                     fallback: np.ndarray) -> AdviceSituation:
    """Segments and events of ``advice`` against ``fallback`` (gear sequences over the same intervals)."""
    advice = np.asarray(advice)
    fallback = np.asarray(fallback)
    differ = advice != fallback
    n = len(advice)
    edges = np.diff(np.concatenate([[0], differ.astype(np.int8), [0]]))
    starts = np.flatnonzero(edges == 1)
    ends = np.flatnonzero(edges == -1)
    segment_of = np.full(n, -1, dtype=np.int64)
    for k, (a, b) in enumerate(zip(starts, ends)):
        segment_of[a:b] = k
    changed = np.zeros(n, dtype=bool)
    changed[1:] = advice[1:] != advice[:-1]
    is_event = differ & (changed | (np.arange(n) == 0) | np.isin(np.arange(n), starts))
    events = np.flatnonzero(is_event)
    return AdviceSituation(dt_s=float(dt_s), time_s=np.asarray(time_s, dtype=float),
                           speed_m_s=np.asarray(speed_m_s, dtype=float), advice=advice, fallback=fallback,
                           segment_of=segment_of, segment_start=starts, segment_end=ends, event_index=events,
                           event_segment=segment_of[events], event_upshift=advice[events] > fallback[events])
