"""The protocol every vehicle-model backend implements."""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class VehicleModel(Protocol):
    """Fuel rate of a vehicle in a given gear, vectorised over samples.

    The simulation kernel asks a model only about *traction* samples (positive
    tractive force, clutch closed); idling, de-clutched and overrun samples are
    handled by the kernel from :attr:`idle_fuel_rate_kg_s` and the vehicle's
    cut-off speed, so every backend behaves the same there.
    """

    backend: str
    """Name of the backend that built the model, e.g. ``quadratic``."""

    idle_fuel_rate_kg_s: float
    """Fuel rate with the engine idling and no load [kg/s]."""

    def fuel_rate_kg_s(self, gear: int, speed_m_s: np.ndarray, force_n: np.ndarray) -> np.ndarray:
        """Fuel rate [kg/s] in ``gear`` (1-based) at road speed ``speed_m_s`` [m/s]
        with tractive force ``force_n`` [N] at the wheels (both arrays of one shape)."""
        ...

    def describe(self) -> dict:
        """JSON-ready description of the model for results and reports."""
        ...


def road_to_engine(overall_ratio: float, wheel_radius_m: float, speed_m_s, force_n) -> tuple[np.ndarray, np.ndarray]:
    """(engine speed [rad/s], net engine torque [N·m]) from road speed [m/s] and tractive force [N] in a
    gear of ``overall_ratio`` (engine / wheel speed), at 100 % driveline efficiency (net torque)."""
    return (np.asarray(speed_m_s, dtype=float) * overall_ratio / wheel_radius_m,
            np.asarray(force_n, dtype=float) * wheel_radius_m / overall_ratio)
