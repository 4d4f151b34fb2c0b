"""The hook implementations gsi-assess finds through the ``gsi_assess`` entry point."""

from __future__ import annotations

from pathlib import Path

import yaml

from gsi_assess import hookimpl
from gsi_assess.specs import VehicleSpec

HERE = Path(__file__).resolve().parent


def _read(name: str) -> dict:
    return yaml.safe_load((HERE / name).read_text(encoding="utf-8"))


def load_berlingo() -> dict:
    """Vehicle and model sections, in dossier format."""
    return {"vehicle": _read("vehicle.yaml"), "model": _read("model.yaml")}


@hookimpl
def gsi_assess_vehicles():
    return [VehicleSpec(
        name="berlingo",
        load=load_berlingo,
        description="Citroen Berlingo 1.6 HDi 90 (study Table 2); SYNTHETIC Willans-based fuel map",
    )]
