"""The measured VW 1.9 TDI as a "truth" engine, in net engine torque, for the virtual dynamometer.

The fuel rate is the ORNL hot map (``data/fuel_map_hot.csv``, brake torque) interpolated
linearly at brake torque = net torque / :data:`DRIVELINE_EFFICIENCY` — exactly what the
``lookup`` backend computes from the same file, so the lookup model of this vehicle *is* the
truth, and a model calibrated from ``gsi-assess dyno simulate --vehicle caddy-tdi`` recordings
can be compared with it. The full-load curve is the measured brake curve times the same
efficiency (as in ``vehicle.yaml``).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from gsi_assess.models.lookup import read_fuel_map, read_full_load
from gsi_assess.units import RPM_PER_RAD_S

from .plugin import resource

DISPLACEMENT_M3 = 1.896e-3
"""Swept volume [m³]: 1896 cm³ (the ADVISOR file: fc_disp = 1.9 l; VW's 1.9 TDI: 79.5 mm × 95.5 mm × 4)."""

DRIVELINE_EFFICIENCY = 0.92
"""Net (wheel-referred) torque / brake torque [-]; assumed, as in vehicle.yaml and model.yaml."""

IDLE_RPM = 900.0
"""Idle speed [rpm] (ORNL: '900 rpm ... is the idle speed')."""


@lru_cache(maxsize=1)
def hot_map():
    """The measured fully-warm fuel map (brake torque)."""
    return read_fuel_map(resource("data/fuel_map_hot.csv"))


@lru_cache(maxsize=1)
def cold_map():
    """The measured fuel map of the engine force-cooled to ~21 °C (brake torque)."""
    return read_fuel_map(resource("data/fuel_map_cold.csv"))


@lru_cache(maxsize=1)
def brake_full_load():
    """The measured full-load curve (brake torque)."""
    return read_full_load(resource("data/full_load.csv"))


def fuel_rate_kg_s(speed_rad_s, net_torque_nm) -> np.ndarray:
    """Fuel mass rate [kg/s] of the warm engine at engine speed [rad/s] and net engine torque [N·m] (≥ 0)."""
    return hot_map()(speed_rad_s, np.asarray(net_torque_nm, dtype=float) / DRIVELINE_EFFICIENCY)


def full_load_net_torque_nm(speed_rad_s) -> np.ndarray:
    """Maximum net engine torque [N·m] at engine speed [rad/s] (0 outside the measured curve)."""
    return brake_full_load()(speed_rad_s) * DRIVELINE_EFFICIENCY


def idle_fuel_rate_kg_s() -> float:
    """Fuel rate of the warm engine idling at 900 rpm, no load [kg/s]."""
    return float(hot_map()(IDLE_RPM / RPM_PER_RAD_S, 0.0))
