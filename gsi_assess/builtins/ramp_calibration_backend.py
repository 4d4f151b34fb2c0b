"""Built-in vehicle-model backend ``ramp_calibration``.

The model is calibrated, when the dossier is resolved, from pedal-ramp chassis-dynamometer
recordings (:mod:`gsi_assess.calibration`); the result is a quadratic model whose
``describe()`` carries the calibration diagnostics.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import Field

from gsi_assess import hookimpl
from gsi_assess.builtins import described
from gsi_assess.calibration.fit import CalibrationRefused, FitSettings, calibrate
from gsi_assess.calibration.recording import all_tests, read_recording
from gsi_assess.calibration.selection import SelectionSettings
from gsi_assess.contract import ModelBackendSpec
from gsi_assess.errors import UserError
from gsi_assess.params import ParamsModel
from gsi_assess.units import G_PER_KG

_DESCRIBED = described(__name__, "vehicle_model")


class RampCalibrationParams(ParamsModel):
    """Quadratic surfaces per gear calibrated from pedal-ramp dynamometer recordings (study section 2.1)."""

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
    """(name relative to the dossier or the vehicle plugin's package, resolved path, field) of every recording."""
    out: list[tuple[str, Path, str]] = []
    for i, item in enumerate(params.recordings):
        field = f"{getattr(context, 'field', None) or 'model'}.recordings[{i}]"
        if any(ch in item for ch in "*?["):
            names = context.expand(item, field=field)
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
    return [ModelBackendSpec("ramp_calibration", RampCalibrationParams, build_ramp_calibration,
                             _DESCRIBED["ramp_calibration"])]
