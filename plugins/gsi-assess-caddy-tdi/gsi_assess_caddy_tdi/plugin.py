"""The hook implementations gsi-assess finds through the ``gsi_assess`` entry point."""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

import yaml

from gsi_assess import hookimpl
from gsi_assess.contract import VehicleSpec

PACKAGE = "gsi_assess_caddy_tdi"


def resource(name: str) -> Path:
    """A file shipped in this package (e.g. ``data/fuel_map_hot.csv``) as a filesystem path."""
    return Path(str(files(PACKAGE).joinpath(name)))


def _read(name: str) -> dict:
    return yaml.safe_load(resource(name).read_text(encoding="utf-8"))


def load_caddy() -> dict:
    """Vehicle and model sections, in dossier format. The model's file names (``data/...``) stay relative:
    gsi-assess reads them as resources of this package and records them by package and path."""
    return {"vehicle": _read("vehicle.yaml"), "model": _read("model.yaml")}


def truth_engine():
    """The measured engine as the virtual dynamometer's "truth": :mod:`gsi_assess_caddy_tdi.engine`.

    It offers what :attr:`gsi_assess.contract.VehicleSpec.truth_engine` asks for —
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
