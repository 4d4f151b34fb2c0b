"""Built-in shift strategies beyond the NEDC's: ``typical_driver``, ``gtr15`` and ``gsi_logic``."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from gsi_assess import hookimpl
from gsi_assess.shifting import GearSequence, default_declutch, threshold_gears, to_m_s
from gsi_assess.specs import ShiftStrategySpec
from gsi_assess.units import KMH_PER_M_S, RPM_PER_RAD_S, kmh_to_m_s

TYPICAL_DRIVER_KMH = (15.0, 35.0, 50.0, 70.0, 90.0, 110.0, 130.0)
"""Upshift speeds into gears 2, 3, … of the "typical driver" used in EU GSI type approval (as quoted in
issue 7 of this project: 15, 35, 50, 70, 90, 110, 130 km/h); each is raised, where needed, to the lowest
speed at which the gear shifted into can be driven."""


def _declutched(context, cycle):
    fields = context.fields
    v = context.vehicle
    if context.baseline_sequence is not None:
        return context.baseline_sequence.declutched
    return default_declutch(fields.speed_m_s, fields.force_n, v.engine_speed_per_road_speed(1), v.idle_speed_rad_s)


# ------------------------------------------------------------ typical driver
class TypicalParams(BaseModel):
    """The typical driver's upshift speeds, limited by the lowest speed each gear can be driven at."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    name: str
    strategy: Literal["typical_driver"] = "typical_driver"
    hysteresis_kmh: float = Field(0.5, ge=0, description="Downshift below upshift speed minus this [km/h].")


def typical_upshift_kmh(vehicle, hysteresis_kmh: float) -> list[float]:
    """The typical-driver upshift speeds for ``vehicle`` [km/h]."""
    speeds = []
    for k in range(vehicle.gear_count - 1):
        nominal = TYPICAL_DRIVER_KMH[min(k, len(TYPICAL_DRIVER_KMH) - 1)]
        lowest = vehicle.min_drive_speed_rad_s / vehicle.engine_speed_per_road_speed(k + 2) * KMH_PER_M_S
        u = max(nominal, np.ceil(lowest * 10) / 10)
        if speeds and u <= speeds[-1] + hysteresis_kmh:
            u = speeds[-1] + hysteresis_kmh + 0.1
        speeds.append(float(round(u, 1)))
    return speeds


@dataclass(frozen=True)
class TypicalSchedule:
    name: str
    upshift_kmh: tuple[float, ...]
    hysteresis_kmh: float

    def gears(self, cycle, context) -> GearSequence:
        declutched = _declutched(context, cycle)
        gear = threshold_gears(context.fields.speed_m_s, to_m_s(self.upshift_kmh), kmh_to_m_s(self.hysteresis_kmh),
                               declutched)[0]
        return GearSequence(gear=gear, declutched=declutched)

    def describe(self) -> dict:
        return {"strategy": "typical_driver", "upshift_kmh": list(self.upshift_kmh),
                "hysteresis_kmh": self.hysteresis_kmh,
                "rule": "15, 35, 50, 70, 90, 110, 130 km/h, each at least the lowest speed the gear can be driven at"}


def build_typical(params: TypicalParams, context) -> TypicalSchedule:
    return TypicalSchedule(params.name, tuple(typical_upshift_kmh(context.vehicle, params.hysteresis_kmh)),
                           params.hysteresis_kmh)


# --------------------------------------------------------------------- gtr15
class Gtr15Params(BaseModel):
    """UN GTR 15 Annex 2 gear shifts, computed for the vehicle on the cycle (the WLTP baseline)."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    name: str
    strategy: Literal["gtr15"] = "gtr15"


def gtr15_vehicle(section):
    """The :class:`~gsi_assess.gtr15.vehicle.Gtr15Vehicle` of a dossier vehicle section."""
    from gsi_assess.gtr15.vehicle import Gtr15Vehicle

    g = section.gtr15
    v = section.to_vehicle()
    ndv = g.ndv_rpm_per_kmh or [v.engine_speed_per_road_speed(k) * RPM_PER_RAD_S / KMH_PER_M_S
                                for k in range(1, v.gear_count + 1)]
    asm = None if g.full_load.asm_pct is None else tuple(a / 100.0 for a in g.full_load.asm_pct)
    return Gtr15Vehicle(
        p_rated_kw=g.rated_power_kW, n_rated_rpm=g.rated_speed_rpm, n_idle_rpm=section.engine.idle_rpm,
        ndv=tuple(ndv), full_load_n_rpm=tuple(g.full_load.speed_rpm), full_load_p_kw=tuple(g.full_load.power_kW),
        test_mass_kg=g.test_mass_kg or section.test_mass_kg,
        f0_n=section.road_load.f0_N if g.f0_N is None else g.f0_N,
        f1_n_per_kmh=section.road_load.f1_N_per_kmh if g.f1_N_per_kmh is None else g.f1_N_per_kmh,
        f2_n_per_kmh2=section.road_load.f2_N_per_kmh2 if g.f2_N_per_kmh2 is None else g.f2_N_per_kmh2,
        full_load_asm=asm, safety_margin=g.safety_margin, n_min_drive_set_rpm=g.n_min_drive_set_rpm,
        n_min_drive_up_rpm=g.n_min_drive_up_rpm, n_min_drive_down_rpm=g.n_min_drive_down_rpm,
        name=section.name,
    )


@dataclass(frozen=True)
class Gtr15Schedule:
    name: str
    vehicle: object
    last: dict

    def gears(self, cycle, context) -> GearSequence:
        from gsi_assess.gtr15.algorithm import calculate_gears

        native = context.load_cycle(cycle.name) if cycle.name != "csv" else cycle
        if abs(native.dt_s - 1.0) > 1e-9:
            native = native.resample(1.0)
        lengths = [int(round(p.end_s - p.start_s)) for p in native.phases]
        result = calculate_gears(self.vehicle, list(native.speed_kmh), lengths)
        per_second = np.asarray(result.gears, dtype=np.int16)
        if np.any(per_second < 0):
            t = int(np.flatnonzero(per_second < 0)[0])
            raise context.error(f"GTR 15 finds no possible gear at t = {t} s of {cycle.name}",
                                hint="check the vehicle's gtr15 data (n/v, full-load curve)")
        disengaged = np.asarray(result.clutch_disengaged, dtype=bool)
        hold = np.minimum(np.floor(cycle.time_s[:-1] + 1e-9).astype(int), len(per_second) - 1)
        gear = np.where(disengaged[hold], 0, per_second[hold]).astype(np.int8)
        declutched = (gear == 0) | context.fields.standstill
        gear[declutched] = 0
        self.last[cycle.name] = {"average_gear": result.average_gear, "n_min_drive_rpm": result.n_min_drive_rpm,
                                 "n_max_rpm": result.n_max_rpm, "v_max_vehicle_kmh": result.v_max_vehicle_kmh}
        return GearSequence(gear=gear, declutched=declutched)

    def describe(self) -> dict:
        return {"strategy": "gtr15", "rule": "UN GTR 15 Annex 2 (WLTP manual gearbox), computed per second",
                "per_cycle": self.last}


def build_gtr15(params: Gtr15Params, context) -> Gtr15Schedule:
    section = context.vehicle_section
    if section is None or section.gtr15 is None:
        raise context.error("the gtr15 strategy needs the vehicle's gtr15 data (rated power and speed, full-load "
                            "power curve)", field="vehicle", hint="add a `gtr15:` block to the vehicle section")
    return Gtr15Schedule(params.name, gtr15_vehicle(section), {})


# ----------------------------------------------------------------- GSI logic
class GsiLogicParams(BaseModel):
    """A gear shift indicator's rule: lowest estimated fuel among the gears that keep the limits."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    name: str
    strategy: Literal["gsi_logic"] = "gsi_logic"
    min_reserve_Nm: float = Field(20.0, ge=0, description="Torque reserve the recommended gear must leave [N·m].")
    min_upshift_rpm: float = Field(1100.0, gt=0, description="Lowest engine speed after a recommended upshift [rpm].")
    dwell_s: float = Field(2.0, ge=0, description="Minimum time between two recommendations [s].")


@dataclass(frozen=True)
class GsiLogicSchedule:
    name: str
    min_reserve_nm: float
    min_upshift_rpm: float
    dwell_s: float

    def gears(self, cycle, context) -> GearSequence:
        from gsi_assess.gsi_logic import gsi_gears

        declutched = _declutched(context, cycle)
        gear = gsi_gears(context.fields, declutched, min_reserve_nm=self.min_reserve_nm,
                         min_upshift_rpm=self.min_upshift_rpm, dwell_s=self.dwell_s)
        return GearSequence(gear=gear, declutched=declutched)

    def describe(self) -> dict:
        return {"strategy": "gsi_logic", "min_reserve_Nm": self.min_reserve_nm,
                "min_upshift_rpm": self.min_upshift_rpm, "dwell_s": self.dwell_s}


def build_gsi_logic(params: GsiLogicParams, context) -> GsiLogicSchedule:
    return GsiLogicSchedule(params.name, params.min_reserve_Nm, params.min_upshift_rpm, params.dwell_s)


@hookimpl
def gsi_assess_shift_strategies():
    return [
        ShiftStrategySpec("typical_driver", TypicalParams, build_typical,
                          "typical-driver upshift speeds of EU GSI type approval (15, 35, 50 … km/h)"),
        ShiftStrategySpec("gtr15", Gtr15Params, build_gtr15,
                          "UN GTR 15 Annex 2 (WLTP) gear-shift calculation; 125/125 reference cases"),
        ShiftStrategySpec("gsi_logic", GsiLogicParams, build_gsi_logic,
                          "rule-based GSI: lowest-fuel gear within speed and torque-reserve limits, dwell time"),
    ]
