"""What plugins contribute through the hooks in :mod:`gsi_assess.hookspecs`.

Each spec is a small frozen record: a registered name, a one-line description
and the callables that do the work. Parameters that come from a dossier are
validated by the spec's pydantic ``params_model`` before anything runs.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

from pydantic import BaseModel


@dataclass(frozen=True)
class CycleSpec:
    """A drive cycle. ``load()`` returns a :class:`~gsi_assess.cycle.DriveCycle` at its native rate."""

    name: str
    load: Callable[[], Any]
    description: str = ""


@dataclass(frozen=True)
class VehicleSpec:
    """A vehicle. ``load()`` returns ``{"vehicle": {...}, "model": {...}}`` in dossier format
    (``model`` optional)."""

    name: str
    load: Callable[[], dict]
    description: str = ""
    truth_engine: Callable[[], Any] | None = None
    """Optional: returns the engine the vehicle's data were generated from (for the virtual
    dynamometer and known-truth tests): an object with ``fuel_rate_kg_s(omega, torque)``,
    ``full_load_net_torque_nm(omega)`` and ``idle_fuel_rate_kg_s()``."""


@dataclass(frozen=True)
class ModelBackendSpec:
    """A vehicle-model backend: ``build(params, vehicle, base_dir) -> VehicleModel``."""

    name: str
    params_model: type[BaseModel]
    build: Callable[..., Any]
    description: str = ""


@dataclass(frozen=True)
class ShiftStrategySpec:
    """A shift strategy: ``build(params, context) -> schedule``."""

    name: str
    params_model: type[BaseModel]
    build: Callable[..., Any]
    description: str = ""


@dataclass(frozen=True)
class SearchStrategySpec:
    """A search strategy: ``run(problem, params, context) -> search result``."""

    name: str
    params_model: type[BaseModel]
    run: Callable[..., Any]
    description: str = ""


@dataclass(frozen=True)
class ReportWriterSpec:
    """A report writer: ``write(result, staging_dir, context) -> list of file names written``."""

    name: str
    write: Callable[..., list[str]]
    description: str = ""
    options: dict = field(default_factory=dict)
