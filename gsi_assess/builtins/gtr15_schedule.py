"""Built-in shift strategy ``gtr15``: the UN GTR 15 Annex 2 (WLTP) gear-shift calculation, the WLTC's baseline."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from gsi_assess import hookimpl
from gsi_assess.builtins import described
from gsi_assess.contract import ShiftStrategySpec
from gsi_assess.params import Name, ParamsModel
from gsi_assess.shifting import GearSequence
from gsi_assess.units import KMH_PER_M_S, RPM_PER_RAD_S

_DESCRIBED = described(__name__, "shift_strategy")


class Gtr15Params(ParamsModel):
    """UN GTR 15 Annex 2 gear shifts, computed for the vehicle on the cycle (the WLTP baseline)."""

    name: Name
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


@hookimpl
def gsi_assess_shift_strategies():
    return [ShiftStrategySpec("gtr15", Gtr15Params, build_gtr15, _DESCRIBED["gtr15"])]
