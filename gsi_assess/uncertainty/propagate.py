"""Fuel of many schedules under many calibration replicates, from the per-gear decomposition of one cycle.

:func:`gsi_assess.simulate.gear_fields` already fixes, for every gear and interval, whether the
model is asked at all (traction) and at which road speed and force; only the fuel *rate* there
depends on the surfaces. So the fuel of every schedule under R replicate surfaces is

    fuel[s, phase, r] = Σ_(g, i) use[s, g, i] · dt · max(X_g[i] · c_g[r], idle[r])  +  idle time · idle[r]

with X_g the quadratic design at the traction intervals some schedule drives in gear g: one
matrix product per gear for all replicates, and a sparse sum per schedule. ``use`` is 1 where a
schedule drives gear g in interval i; it may be any non-negative weight, e.g. the share of
simulated drivers in gear g (the driver-response mixture). Intervals the model is not asked
about (standstill, no gear engaged, overrun) use the idle fuelling or the overrun cut-off exactly
as :func:`~gsi_assess.simulate.gear_fields` does.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..models.quadratic import design_matrix
from ..simulate import GearFields

if TYPE_CHECKING:
    from scipy import sparse

REPLICATE_BLOCK = 256
"""Replicates evaluated per block: bounds the memory at this many × intervals driven in a gear."""


def occupancy(fields: GearFields, gears: np.ndarray) -> np.ndarray:
    """One-hot use of each gear (gears + 1, intervals) by one gear sequence (intervals,)."""
    out = np.zeros((fields.gear_count + 1, fields.intervals))
    out[np.asarray(gears, dtype=int), np.arange(fields.intervals)] = 1.0
    return out


class CycleFuel:
    """Fuel of a set of items (schedules or mixtures) on one cycle, for any surfaces of the model.

    :param fields: the cycle's per-gear physics, computed with the calibrated model.
    :param items: item name → gear sequence (intervals,) or gear use (gears + 1, intervals).
    """

    def __init__(self, fields: GearFields, items: dict[str, np.ndarray]) -> None:
        from scipy import sparse  # a third of a second to import: only for a run that propagates

        self.fields = fields
        self.names = list(items)
        vehicle = fields.vehicle
        n = fields.intervals
        phases = int(fields.phase_index.max()) + 1
        self.phases = phases
        use = np.stack([occupancy(fields, v) if np.ndim(v) == 1 else np.asarray(v, dtype=float)
                        for v in items.values()])                       # (items, gears + 1, n)
        rows = np.arange(len(self.names))[:, None] * phases + fields.phase_index[None, :]   # (items, n)
        dt = fields.dt_s
        # Intervals the model is asked about: traction in a gear (row 0 idles even under traction).
        self.gear_index: dict[int, np.ndarray] = {}
        self.design: dict[int, np.ndarray] = {}
        self.weights: dict[int, sparse.csr_matrix] = {}
        self.point_rate: dict[int, np.ndarray] = {}
        idle_time = np.zeros(len(self.names) * phases)
        standstill = fields.standstill
        for g in range(fields.gear_count + 1):
            u = use[:, g, :]
            if g == 0:
                modelled = np.zeros(n, dtype=bool)
                idles = np.ones(n, dtype=bool)
            else:
                modelled = fields.traction
                cut_off = fields.engine_speed_rad_s[g] >= vehicle.cutoff_speed_rad_s
                idles = ~fields.traction & (standstill | ~cut_off)
            idle_time += np.bincount(rows[:, idles].ravel(), (u[:, idles] * dt).ravel(),
                                     minlength=len(self.names) * phases)
            if g == 0:
                continue
            used = modelled & (u > 0).any(axis=0)
            idx = np.flatnonzero(used)
            if idx.size == 0:
                continue
            k = vehicle.engine_speed_per_road_speed(g)
            self.gear_index[g] = idx
            # The road speed the engine speed corresponds to (a slipping clutch), as gear_fields asks the model.
            self.design[g] = design_matrix(fields.engine_speed_rad_s[g, idx] / k, fields.force_n[idx])
            w = u[:, idx] * dt                                           # (items, m)
            item, col = np.nonzero(w)
            self.weights[g] = sparse.csr_matrix((w[item, col], (rows[item, idx[col]], col)),
                                                shape=(len(self.names) * phases, idx.size))
            self.point_rate[g] = fields.fuel_rate_kg_s[g, idx]
        self.idle_time_s = idle_time
        self._point_idle = float(fields.fuel_rate_kg_s[0, 0])

    def _shape(self, flat: np.ndarray) -> np.ndarray:
        return flat.reshape((len(self.names), self.phases) + flat.shape[1:])

    def point_fuel_kg(self) -> np.ndarray:
        """Fuel [kg] per item and phase (items, phases) with the model's own surfaces."""
        total = self.idle_time_s * self._point_idle
        for g, w in self.weights.items():
            total = total + w @ self.point_rate[g]
        return self._shape(total)

    def fuel_kg(self, coefficients: dict[int, np.ndarray], idle_kg_s: np.ndarray) -> np.ndarray:
        """Fuel [kg] per item, phase and replicate (items, phases, R) with replicate surfaces
        (gear → (R, 6) SI coefficients) and idle fuelling (R,) [kg/s]."""
        idle = np.asarray(idle_kg_s, dtype=float)
        total = self.idle_time_s[:, None] * idle[None, :]
        for start in range(0, idle.size, REPLICATE_BLOCK):
            block = slice(start, start + REPLICATE_BLOCK)
            for g, w in self.weights.items():
                rate = np.maximum(self.design[g] @ coefficients[g][block].T, idle[None, block])   # (m, block)
                total[:, block] += w @ rate
        return self._shape(total)

    def perturbed_kg(self, gear: int, relative_error: np.ndarray) -> np.ndarray:
        """Change of fuel [kg] per item and phase (items, phases) when ``gear``'s fuel rate is off by
        ``relative_error`` at its :meth:`operating_points` (where the rate is above idle; below, the idle
        fuelling holds whatever the surface says)."""
        if gear not in self.weights:
            return np.zeros((len(self.names), self.phases))
        rate = self.point_rate[gear]
        above_idle = rate > self._point_idle
        return self._shape(self.weights[gear] @ (np.where(above_idle, relative_error, 0.0) * rate))

    def operating_points(self, gear: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(interval index, road speed [m/s], force [N]) where some item drives ``gear`` under traction."""
        idx = self.gear_index.get(gear, np.zeros(0, dtype=int))
        k = self.fields.vehicle.engine_speed_per_road_speed(gear)
        return idx, self.fields.engine_speed_rad_s[gear, idx] / k, self.fields.force_n[idx]
