"""Checks of a resolved model against its vehicle that no single dossier field can make.

A fuel model is a function the simulation evaluates wherever the vehicle can
drive: every gear, from the minimum drive speed to the maximum engine speed,
from no load to full load. A negative fuel rate there is a broken model (a
quadratic surface fitted or typed wrong), not a saving: the kernel would
clip it to idle fuelling and report a silently wrong number. It is refused
when the dossier is resolved, naming where it happens.
"""

from __future__ import annotations

import numpy as np

from .units import G_PER_KG, KMH_PER_M_S

ENVELOPE_POINTS = 25
"""Engine speeds × loads per gear at which the model is evaluated."""


def check_fuel_rates(model, vehicle, *, error) -> None:
    """Refuse a model whose fuel rate is negative anywhere in the vehicle's drivable envelope.

    :param error: ``error(message, hint=...) -> UserError`` locating the model (its dossier field).
    """
    low = max(vehicle.min_drive_speed_rad_s, vehicle.idle_speed_rad_s)
    omega = np.linspace(low, vehicle.max_speed_rad_s, ENVELOPE_POINTS)
    load = np.linspace(0.0, 1.0, ENVELOPE_POINTS)
    for gear in range(1, vehicle.gear_count + 1):
        per_road = vehicle.engine_speed_per_road_speed(gear)
        full_force = vehicle.full_load(omega) * per_road  # net torque at the wheels [N]
        speed = np.repeat(omega / per_road, ENVELOPE_POINTS)
        force = np.outer(full_force, load).ravel()
        rate = np.asarray(model.fuel_rate_kg_s(gear, speed, force), dtype=float)
        bad = ~np.isfinite(rate) | (rate < 0)
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            value = "not a number" if not np.isfinite(rate[k]) else f"{rate[k] * G_PER_KG:.4g} g/s"
            raise error(f"the fuel model gives {value} in gear {gear} at {speed[k] * KMH_PER_M_S:.1f} km/h and "
                        f"{force[k]:.0f} N, inside the range the vehicle can drive",
                        hint="fuel rates must be positive wherever the engine pulls: check the model's "
                             "coefficients for this gear")
