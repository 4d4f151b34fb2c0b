"""The hook implementations gsi-assess finds through the ``gsi_assess`` entry point."""

from __future__ import annotations

from pathlib import Path

import yaml

from gsi_assess import hookimpl
from gsi_assess.contract import VehicleSpec

HERE = Path(__file__).resolve().parent


def _read(name: str) -> dict:
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml where installed: the same data, faster
    return yaml.load((HERE / name).read_text(encoding="utf-8"), Loader=loader)


def load_berlingo() -> dict:
    """Vehicle and model sections, in dossier format."""
    return {"vehicle": _read("vehicle.yaml"), "model": _read("model.yaml")}


def truth_engine():
    """The engine the Berlingo's fuel map was generated from: the "truth" for the virtual dynamometer.

    Returns the :mod:`gsi_assess_berlingo.engine` module, which offers what
    :attr:`gsi_assess.contract.VehicleSpec.truth_engine` asks for:
    ``fuel_rate_kg_s(omega, net_torque)`` [kg/s] at engine speed [rad/s] and net engine torque
    [N·m], ``full_load_net_torque_nm(omega)`` [N·m] and ``idle_fuel_rate_kg_s()`` [kg/s]
    (and ``DISPLACEMENT_M3``, which the virtual dynamometer's exhaust-flow model uses).
    ``gsi-assess dyno simulate --vehicle berlingo`` generates ramp-test recordings from it.
    """
    from . import engine

    return engine


@hookimpl
def gsi_assess_vehicles():
    return [VehicleSpec(
        name="berlingo",
        load=load_berlingo,
        description="Citroen Berlingo 1.6 HDi 90 (study Table 2); SYNTHETIC Willans-based fuel map",
        truth_engine=truth_engine,
    )]
