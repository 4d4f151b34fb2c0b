"""A known engine as a vehicle model: for known-truth tests and for comparing backends.

A vehicle plugin may offer the engine its data were generated from
(:attr:`gsi_assess.contract.VehicleSpec.truth_engine`): an object with
``fuel_rate_kg_s(omega, net_torque)``, ``full_load_net_torque_nm(omega)`` and
``idle_fuel_rate_kg_s()``. :class:`EngineModel` evaluates it exactly, through the gear
ratios, with the same protocol as every backend.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import UserError
from ..models.base import road_to_engine
from ..units import G_PER_KG

TRUTH_ENGINE_METHODS = ("fuel_rate_kg_s", "full_load_net_torque_nm", "idle_fuel_rate_kg_s")


@dataclass(frozen=True, eq=False)
class EngineModel:
    """Fuel rate straight from an engine object: ω = v·i/r, T = F·r/i."""

    engine: object
    overall_ratios: tuple[float, ...]
    wheel_radius_m: float
    idle_fuel_rate_kg_s: float
    source: str = "truth engine"
    backend: str = "truth_engine"

    @classmethod
    def for_vehicle(cls, engine, vehicle, source: str = "truth engine") -> "EngineModel":
        return cls(engine=engine, overall_ratios=tuple(vehicle.overall_ratio(g) for g in range(1, vehicle.gear_count + 1)),
                   wheel_radius_m=vehicle.wheel_radius_m, idle_fuel_rate_kg_s=float(engine.idle_fuel_rate_kg_s()),
                   source=source)

    def fuel_rate_kg_s(self, gear: int, speed_m_s, force_n) -> np.ndarray:
        omega, torque = road_to_engine(self.overall_ratios[gear - 1], self.wheel_radius_m, speed_m_s, force_n)
        return np.asarray(self.engine.fuel_rate_kg_s(omega, torque), dtype=float)

    def describe(self) -> dict:
        return {"backend": self.backend, "source": self.source, "idle_fuel_g_s": self.idle_fuel_rate_kg_s * G_PER_KG}


def truth_engine_of(registry, vehicle_name: str):
    """The truth engine a vehicle plugin offers; a :class:`UserError` if it offers none."""
    spec = registry.get("vehicle", vehicle_name, field="--vehicle")
    factory = getattr(spec, "truth_engine", None)
    if factory is None:
        raise UserError(f"vehicle {vehicle_name!r} offers no truth engine", field="--vehicle",
                        hint="the virtual dynamometer needs a vehicle plugin whose VehicleSpec sets truth_engine")
    engine = factory()
    absent = [m for m in TRUTH_ENGINE_METHODS if not callable(getattr(engine, m, None))]
    if absent:
        raise UserError(f"the truth engine of vehicle {vehicle_name!r} lacks {', '.join(absent)}", field="--vehicle",
                        hint="see gsi_assess.contract.VehicleSpec.truth_engine")
    return engine
