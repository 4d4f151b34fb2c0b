"""The hook implementations gsi-assess finds through the ``gsi_assess`` entry point."""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

import yaml

from gsi_assess import hookimpl
from gsi_assess.specs import VehicleSpec

PACKAGE = "gsi_assess_caddy_tdi"
MODEL_FILE_FIELDS = ("file", "full_load_file", "cold_map_file")
"""Fields of model.yaml (and of its cold_start section) that name one of the plugin's data files."""


def resource(name: str) -> Path:
    """A file shipped in this package (e.g. ``data/fuel_map_hot.csv``) as a filesystem path."""
    return Path(str(files(PACKAGE).joinpath(name)))


def _read(name: str) -> dict:
    return yaml.safe_load(resource(name).read_text(encoding="utf-8"))


def load_caddy() -> dict:
    """Vehicle and model sections, in dossier format; the model's data files resolved inside the package."""
    model = _read("model.yaml")
    for section in (model, model.get("cold_start") or {}):
        for key in MODEL_FILE_FIELDS:
            if key in section:
                section[key] = str(resource(section[key]))
    return {"vehicle": _read("vehicle.yaml"), "model": model}


def truth_engine():
    """The measured engine as the virtual dynamometer's "truth": :mod:`gsi_assess_caddy_tdi.engine`.

    It offers what :attr:`gsi_assess.specs.VehicleSpec.truth_engine` asks for —
    ``fuel_rate_kg_s(omega, net_torque)``, ``full_load_net_torque_nm(omega)``,
    ``idle_fuel_rate_kg_s()`` and ``DISPLACEMENT_M3`` — straight from the measured hot map,
    so ``gsi-assess dyno simulate --vehicle caddy-tdi`` records ramp tests of the real engine.
    """
    from . import engine

    return engine


@hookimpl
def gsi_assess_vehicles():
    return [VehicleSpec(
        name="caddy-tdi",
        load=load_caddy,
        description="Caddy-class N1 van with the VW 1.9 TDI 66 kW; MEASURED fuel map (ORNL, hot and cold)",
        truth_engine=truth_engine,
    )]
