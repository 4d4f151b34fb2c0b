"""Built-in vehicle-model backend ``lookup``: a fuel map on an engine-speed × net-engine-torque grid
(:mod:`gsi_assess.models.lookup`), interpolated linearly."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from gsi_assess import hookimpl
from gsi_assess.builtins import described
from gsi_assess.cold_start import ColdStartSection
from gsi_assess.contract import ModelBackendSpec
from gsi_assess.params import ParamsModel
from gsi_assess.units import G_PER_KG

_DESCRIBED = described(__name__, "vehicle_model")


class LookupParams(ParamsModel):
    """Fuel map on an engine-speed × net-engine-torque grid (CSV speed_rpm, torque_Nm, fuel_g_s), interpolated linearly."""

    backend: Literal["lookup"] = "lookup"
    file: str = Field(description="Fuel-map CSV, relative to the dossier: columns speed_rpm, torque_Nm, fuel_g_s; "
                                  "a complete grid; '#' lines for provenance.")
    map_torque: Literal["net", "brake"] = Field("net", description="What the map's torque_Nm is: 'net' engine "
                                                "torque (at the wheels, referred to the engine; the study's) or "
                                                "'brake' torque at the crankshaft (an engine-dynamometer map), "
                                                "looked up at net torque / driveline_efficiency.")
    driveline_efficiency: float | None = Field(None, gt=0, le=1, description="Net / brake torque [-] of the "
                                               "gearbox and final drive; required when map_torque is 'brake'.")
    full_load_file: str | None = Field(None, description="Full-load CSV (speed_rpm, torque_Nm, on the map's torque "
                                                         "basis), relative to the dossier; default: the vehicle's "
                                                         "full-load curve.")
    idle_fuel_g_s: float | None = Field(None, gt=0, description="Fuel rate at idle [g/s]; default: the map at idle "
                                                                "speed and zero torque.")
    source: str = Field("", description="Where the map comes from (default: its first '#' line).")
    cold_start: ColdStartSection | None = Field(None, description="A measured map of the cold engine and a thermal "
                                                "model, for start: cold (gsi_assess/thermal.py); without it the "
                                                "model is of a warm engine only.")

    @model_validator(mode="after")
    def _efficiency_with_brake_maps(self):
        if self.map_torque == "brake" and self.driveline_efficiency is None:
            raise ValueError("a map in brake torque needs driveline_efficiency (net / brake torque), e.g. 0.92")
        if self.map_torque == "net" and self.driveline_efficiency is not None:
            raise ValueError("driveline_efficiency applies only to a map in brake torque (map_torque: brake)")
        return self


def build_lookup(params: LookupParams, vehicle, context):
    from gsi_assess.models.lookup import (  # scipy: only when used
        LookupModel,
        check_map_covers,
        read_fuel_map,
        read_full_load,
    )
    from gsi_assess.units import RPM_PER_RAD_S

    where = getattr(context, "field", None) or "model"
    map_path = context.resolve_path(params.file, field=f"{where}.file")
    fuel_map = read_fuel_map(map_path)
    check_map_covers(fuel_map, vehicle, idle_from_map=params.idle_fuel_g_s is None, source=str(map_path))
    full_load = None
    if params.full_load_file:
        span = (vehicle.min_drive_speed_rad_s * RPM_PER_RAD_S, vehicle.max_speed_rad_s * RPM_PER_RAD_S)
        full_load = read_full_load(context.resolve_path(params.full_load_file, field=f"{where}.full_load_file"),
                                   span_rpm=span)
    idle = None if params.idle_fuel_g_s is None else params.idle_fuel_g_s / G_PER_KG
    source = params.source or (fuel_map.provenance[0] if fuel_map.provenance else f"fuel map {params.file}")
    cold = None
    if params.cold_start is not None:
        from gsi_assess.cold_start import build_map_cold_start

        def cold_model(cold_map, path):
            # The cold engine idles on its own map's idle fuelling.
            check_map_covers(cold_map, vehicle, idle_from_map=True, source=str(path))
            return LookupModel.for_vehicle(cold_map, vehicle, full_load=full_load, source=str(path),
                                           driveline_efficiency=params.driveline_efficiency,
                                           map_file=params.cold_start.cold_map_file)

        cold = build_map_cold_start(params.cold_start, vehicle, context, where=where, read_map=read_fuel_map,
                                    make_model=cold_model, driveline_efficiency=params.driveline_efficiency)
    return LookupModel.for_vehicle(fuel_map, vehicle, idle_fuel_rate_kg_s=idle, full_load=full_load, source=source,
                                   driveline_efficiency=params.driveline_efficiency, map_file=params.file,
                                   cold_start=cold)


@hookimpl
def gsi_assess_vehicle_models():
    return [ModelBackendSpec("lookup", LookupParams, build_lookup, _DESCRIBED["lookup"])]
