"""The speed-threshold search problem, decomposed per threshold.

For a speed-threshold schedule the gear is 1 + the number of switches that
are on (:func:`gsi_assess.shifting.threshold_gears`). Every per-sample
quantity q_g(t) that depends only on the gear therefore telescopes:

    Σ_t q_g(t)(t) = Σ_t q_1(t) + Σ_k Σ_t s_k(u_k, t) · (q_k+1(t) − q_k(t)),

so fuel (per phase), infeasible-sample counts and the summed torque reserve
of a whole schedule are a constant plus one table lookup per threshold
(``SEARCH-NOTES.md``). De-clutched intervals (kept from the baseline) have
no gear whatever the schedule and enter the constant. The minimum
post-upshift engine speed into gear k+1 depends on u_k alone; the minimum
torque reserve in gear k depends on the pair (u_k−1, u_k).

The identity needs nested switches (s_k+1 on ⇒ s_k on), which rising
thresholds with non-overlapping hysteresis bands guarantee; the searches
keep only such schedules (others are counted as "not rising" and their
numbers are never used). Within that, everything is exact, not
approximated: the search tests compare it, schedule for schedule, with the
plain per-sample simulation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..shifting import SPEED_TOLERANCE_M_S, switch_states
from ..simulate import GearFields

CHUNK_CANDIDATES = 512
"""Candidate thresholds whose switch states are held in memory at once (× intervals bytes each)."""


@dataclass(frozen=True)
class ThresholdTables:
    """Per-threshold contributions for a set of candidate speeds of one gear switch k (into gear k+1)."""

    speeds_m_s: np.ndarray
    """Candidate upshift speeds into gear k+1 [m/s], (M,)."""
    fuel_kg_by_phase: np.ndarray
    """Fuel added by this switch, per phase [kg], (M, phases)."""
    infeasible: np.ndarray
    """Infeasible intervals added by this switch (may be negative), (M,)."""
    reserve_sum_nm_intervals: np.ndarray
    """Torque reserve summed over traction intervals, added by this switch [N·m·intervals], (M,)."""
    post_upshift_rad_s: np.ndarray
    """Lowest geared engine speed right after an upshift into gear k+1 [rad/s]; +inf if none, (M,)."""
    upshift_events: np.ndarray
    """Number of upshifts into gear k+1, (M,)."""


class ThresholdProblem:
    """Evaluate many speed-threshold schedules on one cycle from per-threshold tables."""

    def __init__(self, fields: GearFields, declutched: np.ndarray, hysteresis_m_s: float) -> None:
        self.fields = fields
        self.declutched = np.asarray(declutched, dtype=bool)
        self.hysteresis_m_s = float(hysteresis_m_s)
        self.gear_count = fields.gear_count
        engaged = ~self.declutched
        dt = fields.dt_s
        phases = int(fields.phase_index.max()) + 1
        self.phase_count = phases
        self._onehot = np.zeros((fields.intervals, phases))
        self._onehot[np.arange(fields.intervals), fields.phase_index] = 1.0

        fuel = fields.fuel_rate_kg_s * dt
        infeasible = fields.infeasible.astype(np.int64)
        traction = fields.traction & engaged
        reserve = np.where(traction[None, :], np.nan_to_num(fields.reserve_nm, nan=0.0), 0.0)
        self.traction_intervals = int(traction.sum())

        # Constant part: gear 1 wherever a gear is engaged, gear 0 where de-clutched.
        base_fuel = np.where(engaged, fuel[1], fuel[0])
        self.constant_fuel_kg_by_phase = base_fuel @ self._onehot
        self.constant_infeasible = int(np.where(engaged, infeasible[1], infeasible[0]).sum())
        self.constant_reserve_sum = float(reserve[1].sum())

        # Increments of switch k (0-based: into gear k+2), masked to engaged intervals.
        self._d_fuel = [np.where(engaged, fuel[k + 1] - fuel[k], 0.0) for k in range(1, self.gear_count)]
        self._d_infeasible = [np.where(engaged, infeasible[k + 1] - infeasible[k], 0) for k in range(1, self.gear_count)]
        self._d_reserve = [reserve[k + 1] - reserve[k] for k in range(1, self.gear_count)]

    # -------------------------------------------------------------- tables
    def states(self, speeds_m_s: np.ndarray) -> np.ndarray:
        """Switch states (M, intervals) for candidate thresholds ``speeds_m_s``."""
        return switch_states(self.fields.speed_m_s, speeds_m_s, self.hysteresis_m_s)

    def _compressed(self, lowest: float, highest: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Intervals whose switch state can differ between thresholds in [lowest, highest].

        Where v ≥ highest every candidate switch is on, where v < lowest − h every one is off: those
        intervals are events of the same kind for all candidates, so of each run of them only the
        first (where a rising edge would sit) and the last (which sets the state the run hands on)
        are kept. Returns (kept indices, kept-and-ambiguous mask, always-on mask over all intervals).
        """
        v = self.fields.speed_m_s
        on = v >= highest - SPEED_TOLERANCE_M_S
        off = v < lowest - self.hysteresis_m_s - SPEED_TOLERANCE_M_S
        kind = np.where(on, 1, np.where(off, 2, 0)).astype(np.int8)
        ambiguous = kind == 0
        prev_kind = np.concatenate(([-1], kind[:-1]))
        next_kind = np.concatenate((kind[1:], [-1]))
        keep = ambiguous | (kind != prev_kind) | (kind != next_kind)
        kept = np.flatnonzero(keep)
        return kept, ambiguous[kept], on & ~ambiguous

    def tables(self, switch: int, speeds_m_s: np.ndarray, band: tuple[float, float] | None = None) -> ThresholdTables:
        """Contributions of switch ``switch`` (0-based; into gear switch+2) for each candidate speed.

        ``band`` (lowest, highest) [m/s] must contain every candidate; it fixes which intervals are
        evaluated, so results do not depend on how candidates are batched (default: the candidates' own
        range).
        """
        speeds = np.asarray(speeds_m_s, dtype=float)
        k = switch
        geared_next = self.fields.geared_speed_rad_s[k + 2]
        if len(speeds) == 0:
            empty = np.zeros((0, self.phase_count))
            return ThresholdTables(speeds, empty, np.zeros(0, np.int64), np.zeros(0), np.zeros(0), np.zeros(0, int))
        lowest, highest = band if band is not None else (float(speeds.min()), float(speeds.max()))
        if speeds.min() < lowest - 1e-12 or speeds.max() > highest + 1e-12:
            raise ValueError("candidate speeds outside the given band")
        kept, ambiguous, always_on = self._compressed(lowest, highest)
        # Intervals on for every candidate add the same amount to each: once, outside the loop.
        on_fuel = (self._d_fuel[k] * always_on) @ self._onehot
        on_infeasible = int(self._d_infeasible[k][always_on].sum())
        on_reserve = float(self._d_reserve[k][always_on].sum())
        d_fuel = (self._d_fuel[k][kept] * ambiguous)[:, None] * self._onehot[kept]
        d_infeasible = self._d_infeasible[k][kept] * ambiguous
        d_reserve = self._d_reserve[k][kept] * ambiguous
        speed_kept = self.fields.speed_m_s[kept]
        engaged_kept = ~self.declutched[kept]
        geared_kept = geared_next[kept]
        parts = []
        for start in range(0, len(speeds), CHUNK_CANDIDATES):
            s = switch_states(speed_kept, speeds[start:start + CHUNK_CANDIDATES], self.hysteresis_m_s)
            sf = s.astype(np.float64)
            fuel = sf @ d_fuel + on_fuel
            infeasible = s.astype(np.int64) @ d_infeasible + on_infeasible
            reserve = sf @ d_reserve + on_reserve
            rising = s.copy()
            rising[:, 1:] &= ~s[:, :-1]
            rising &= engaged_kept[None, :]
            post = np.where(rising, geared_kept[None, :], np.inf).min(axis=1)
            parts.append((fuel, infeasible, reserve, post, rising.sum(axis=1)))
        cat = [np.concatenate([p[i] for p in parts]) for i in range(5)]
        return ThresholdTables(speeds, *cat)

    def gear_mask_pairs(self, gear: int, lower: np.ndarray | None, upper: np.ndarray | None) -> np.ndarray:
        """Minimum torque reserve in ``gear`` for every (lower switch, upper switch) candidate pair [N·m].

        ``lower``/``upper``: candidate speeds of the switches into ``gear`` and into ``gear + 1``
        (None for 1st and top gear). Returns (len(lower) or 1, len(upper) or 1); +inf where the gear
        is never used under traction.
        """
        f = self.fields
        base = f.traction & ~self.declutched
        reserve = np.where(base, np.nan_to_num(f.reserve_nm[gear], nan=np.inf), np.inf)
        low = np.ones((1, f.intervals), bool) if lower is None else self.states(lower)
        high = np.zeros((1, f.intervals), bool) if upper is None else self.states(upper)
        out = np.empty((len(low), len(high)))
        for i in range(len(low)):
            mask = low[i][None, :] & ~high
            out[i] = np.where(mask, reserve[None, :], np.inf).min(axis=1)
        return out

    # ------------------------------------------------------------- direct
    def evaluate_direct(self, upshift_m_s: np.ndarray, bands=None) -> dict[str, np.ndarray]:
        """Fuel [kg] per phase, infeasible count, mean reserve and post-upshift speed of schedules
        (S, G−1) computed from their own switch states (for continuous searches)."""
        u = np.atleast_2d(np.asarray(upshift_m_s, dtype=float))
        fuel = np.tile(self.constant_fuel_kg_by_phase, (len(u), 1))
        infeasible = np.full(len(u), self.constant_infeasible, dtype=np.int64)
        reserve = np.full(len(u), self.constant_reserve_sum)
        post = np.full(len(u), np.inf)
        for k in range(self.gear_count - 1):
            t = self.tables(k, u[:, k], None if bands is None else bands[k])
            fuel += t.fuel_kg_by_phase
            infeasible += t.infeasible
            reserve += t.reserve_sum_nm_intervals
            post = np.minimum(post, t.post_upshift_rad_s)
        return {
            "fuel_kg_by_phase": fuel,
            "infeasible": infeasible,
            "mean_reserve_nm": reserve / max(self.traction_intervals, 1),
            "min_post_upshift_rad_s": post,
        }
