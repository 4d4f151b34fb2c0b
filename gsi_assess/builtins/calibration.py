"""Built-in vehicle-model backends ``lookup`` and ``ramp_calibration``.

``lookup``: a fuel map on an engine-speed × net-engine-torque grid (:mod:`gsi_assess.models.lookup`).

``ramp_calibration``: the model is calibrated, when the dossier is resolved, from pedal-ramp
chassis-dynamometer recordings (:mod:`gsi_assess.calibration`); the result is a quadratic
model whose ``describe()`` carries the calibration diagnostics.
"""

from __future__ import annotations

import glob
import os
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from gsi_assess import hookimpl
from gsi_assess.calibration.fit import CalibrationRefused, FitSettings, calibrate
from gsi_assess.calibration.recording import all_tests, read_recording
from gsi_assess.calibration.selection import SelectionSettings
from gsi_assess.cold_start import ColdStartSection
from gsi_assess.errors import UserError
from gsi_assess.specs import ModelBackendSpec
from gsi_assess.units import G_PER_KG


class LookupParams(BaseModel):
    """Fuel map on an engine-speed × net-engine-torque grid (CSV speed_rpm, torque_Nm, fuel_g_s), interpolated linearly."""

    model_config = ConfigDict(extra="forbid", frozen=True)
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


class RampCalibrationParams(BaseModel):
    """Quadratic surfaces per gear calibrated from pedal-ramp dynamometer recordings (study section 2.1)."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    backend: Literal["ramp_calibration"] = "ramp_calibration"
    recordings: list[str] = Field(min_length=1, description="Recording CSV files (format: "
                                  "gsi_assess/calibration/FORMAT.md), relative to the dossier; glob patterns such "
                                  "as dyno/*.csv are expanded. Include an idle recording (gear 0) or give "
                                  "idle_fuel_g_s.")
    extrapolate: list[int] = Field(default_factory=list, description="Gears without recordings, extrapolated from "
                                   "the mapped gears through engine speed × net engine torque (assumption: fuel "
                                   "rate depends on these alone, the same in every gear).")
    idle_fuel_g_s: float | None = Field(None, gt=0, description="Fuel rate at idle [g/s]; default: the mean of the "
                                        "idle recordings.")
    selection: SelectionSettings = Field(default_factory=SelectionSettings, description="Which samples are used.")
    fit: FitSettings = Field(default_factory=FitSettings, description="When a gear has enough data to be fitted.")
    source: str = Field("", description="Where the recordings come from (shown in reports).")


def _expand(params: RampCalibrationParams, context) -> list[tuple[str, Path, str]]:
    """(name relative to the dossier, resolved path, field) of every recording."""
    base = context.loaded.base_dir
    out: list[tuple[str, Path, str]] = []
    for i, item in enumerate(params.recordings):
        field = f"{getattr(context, 'field', None) or 'model'}.recordings[{i}]"
        if any(ch in item for ch in "*?["):
            matches = sorted(p for p in glob.glob(str(base / item)) if os.path.isfile(p))
            if not matches:
                raise context.error(f"{item!r} matches no file", field=field, hint="paths are relative to the dossier")
            names = [Path(os.path.relpath(p, base)).as_posix() for p in matches]
        else:
            names = [item]
        for name in names:
            path = context.resolve_path(name, field=field)
            if any(path == p for _, p, _ in out):
                raise context.error(f"recording {name!r} is listed twice", field=field)
            out.append((name, path, field))
    return out


def build_ramp_calibration(params: RampCalibrationParams, vehicle, context):
    tests = []
    files = _expand(params, context)
    with context.progress.step("read ramp recordings", total=len(files), unit="files") as task:
        for name, path, _ in files:
            try:
                recording = read_recording(path, carbon_mass_fraction=vehicle.fuel.carbon_mass_fraction, name=name)
            except UserError as exc:  # name the file by its full path in the message
                raise UserError(exc.message, file=str(path), line=exc.line, field=exc.field, hint=exc.hint) from None
            tests.extend(all_tests([recording]))
            task.advance()
    idle = None if params.idle_fuel_g_s is None else params.idle_fuel_g_s / G_PER_KG
    try:
        with context.progress.step(f"calibrate from {len(tests)} ramp tests"):
            calibration = calibrate(tests, vehicle, selection=params.selection, fit=params.fit,
                                    extrapolate=params.extrapolate, idle_fuel_kg_s=idle)
    except CalibrationRefused as exc:
        where = getattr(context, "field", None) or "model"
        raise context.error(exc.message, field=f"{where}.{exc.field}" if exc.field else where, hint=exc.hint) from None
    source = params.source or calibration.describe_source()
    return calibration.model(source)


@hookimpl
def gsi_assess_vehicle_models():
    return [
        ModelBackendSpec("lookup", LookupParams, build_lookup,
                         "fuel map on an engine-speed × net-engine-torque grid (CSV), interpolated linearly"),
        ModelBackendSpec("ramp_calibration", RampCalibrationParams, build_ramp_calibration,
                         "quadratic surfaces per gear calibrated from pedal-ramp chassis-dynamometer recordings"),
    ]
