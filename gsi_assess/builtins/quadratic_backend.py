"""Built-in vehicle-model backend ``quadratic``: the study's fuel surfaces, one per gear."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from gsi_assess import hookimpl
from gsi_assess.builtins import described
from gsi_assess.contract import ModelBackendSpec
from gsi_assess.models.quadratic import QuadraticModel, coefficients_to_si
from gsi_assess.models.validity import ValiditySection, surface_domain
from gsi_assess.params import ParamsModel
from gsi_assess.units import G_PER_KG
from gsi_assess.validation import validate
from gsi_assess.yamlsource import read_yaml

_DESCRIBED = described(__name__, "vehicle_model")


class Surface(ParamsModel):
    gear: int = Field(ge=1, description="Gear the surface belongs to (1 = first).")
    c0: float = Field(description="Constant term [g/s].")
    c_v: float = Field(description="Road-speed term [g/s per km/h].")
    c_f: float = Field(description="Tractive-force term [g/s per N].")
    c_vv: float = Field(description="Road-speed squared term [g/s per (km/h)²].")
    c_vf: float = Field(description="Cross term [g/s per (km/h·N)].")
    c_ff: float = Field(description="Tractive-force squared term [g/s per N²].")


class QuadraticSurfaces(ParamsModel):
    idle_fuel_g_s: float = Field(gt=0, description="Fuel rate at idle [g/s].")
    surfaces: list[Surface] = Field(min_length=1, description="One surface per gear.")
    source: str = Field("", description="Where the coefficients come from.")
    calibration: dict | None = Field(None, description="Diagnostics of the calibration that produced the surfaces "
                                                       "(gsi-assess calibrate); informative, not used by the model.")
    validity: ValiditySection | None = Field(None, description="Where the surfaces hold, per gear (written by "
                                                               "gsi-assess calibrate from the recordings).")

    @model_validator(mode="after")
    def _unique(self):
        gears = [s.gear for s in self.surfaces]
        if len(set(gears)) != len(gears):
            raise ValueError("each gear may have only one surface")
        return self


class QuadraticParams(ParamsModel):
    """Fuel rate [g/s] = c0 + c_v·v + c_f·F + c_vv·v² + c_vf·v·F + c_ff·F², v [km/h], F [N], per gear.

    Give the coefficients inline (``idle_fuel_g_s`` and ``surfaces``) or in a YAML
    file with the same fields (``file``, relative to the dossier).
    """

    backend: Literal["quadratic"] = "quadratic"
    file: str | None = Field(None, description="YAML file with idle_fuel_g_s, surfaces and source.")
    idle_fuel_g_s: float | None = Field(None, gt=0, description="Fuel rate at idle [g/s].")
    surfaces: list[Surface] | None = Field(None, description="One surface per gear.")
    source: str = Field("", description="Where the coefficients come from.")
    validity: ValiditySection | None = Field(None, description="Where inline coefficients hold: per gear the road "
                                                               "speed and tractive force they were fitted to; "
                                                               "without it the validity domain is unknown.")

    @model_validator(mode="after")
    def _one_source(self):
        inline = self.surfaces is not None or self.idle_fuel_g_s is not None
        if self.file and inline:
            raise ValueError("give either `file` or inline `idle_fuel_g_s` and `surfaces`, not both")
        if self.file and self.validity is not None:
            raise ValueError("`validity` goes with inline coefficients; a model file carries its own")
        if not self.file and (self.surfaces is None or self.idle_fuel_g_s is None):
            raise ValueError("give `idle_fuel_g_s` and `surfaces` inline, or a `file` holding them")
        return self


def build_quadratic(params: QuadraticParams, vehicle, context) -> QuadraticModel:
    if params.file:
        path = context.resolve_path(params.file, field=f"{getattr(context, 'field', None) or 'model'}.file")
        doc = read_yaml(path, what="model coefficient file")
        data = validate(QuadraticSurfaces, doc.data, doc=doc)
        surfaces, idle, source, field = data.surfaces, data.idle_fuel_g_s, data.source or str(params.file), "surfaces"
        validity, unknown = data.validity, f"the model file {params.file} declares no validity range"
    else:
        where = getattr(context, "field", None) or "model"
        surfaces, idle, source, field = params.surfaces, params.idle_fuel_g_s, params.source, f"{where}.surfaces"
        validity, unknown = params.validity, f"the coefficients declare no validity range ({where}.validity)"
    by_gear = {s.gear: s for s in surfaces}
    missing = [g for g in range(1, vehicle.gear_count + 1) if g not in by_gear]
    if missing:
        raise context.error(f"no fuel surface for gear(s) {', '.join(map(str, missing))} of this "
                            f"{vehicle.gear_count}-speed vehicle", field=field,
                            hint="give one surface per gear")
    extra = [g for g in by_gear if g > vehicle.gear_count]
    if extra:
        raise context.error(f"fuel surface for gear {extra[0]}, but the vehicle has {vehicle.gear_count} gears",
                            field=field)
    coefficients = {g: coefficients_to_si(s.model_dump()) for g, s in by_gear.items()}
    return QuadraticModel(coefficients_si=coefficients, idle_fuel_rate_kg_s=idle / G_PER_KG, source=source,
                          validity_domain=surface_domain(validity, default_reason=unknown))


@hookimpl
def gsi_assess_vehicle_models():
    return [ModelBackendSpec("quadratic", QuadraticParams, build_quadratic, _DESCRIBED["quadratic"])]
