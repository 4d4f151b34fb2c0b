"""A plain per-sample simulation: the reference the vectorised kernel is tested against.

Deliberately written as a scalar loop over intervals, straight from the
physics (ARCHITECTURE.md, "Physics in one paragraph"), sharing no code with
:mod:`gsi_assess.simulate` beyond the vehicle and model objects. Slow; use it
only to check the fast paths.
"""

from __future__ import annotations

import math

import numpy as np

from .cycle import DriveCycle


def simulate_per_sample(cycle: DriveCycle, vehicle, model, gears) -> dict:
    """Fuel [kg] per phase and the drivability figures of one gear sequence, one interval at a time."""
    dt = cycle.dt_s
    v_samples = cycle.speed_m_s
    phase_of = cycle.interval_phase_index()
    fuel = [0.0] * len(cycle.phases)
    below = above = over = 0
    reserves = []
    upshift_speeds = []
    last_engaged = 0
    for i in range(len(v_samples) - 1):
        v = 0.5 * (v_samples[i] + v_samples[i + 1])
        a = (v_samples[i + 1] - v_samples[i]) / dt
        force = vehicle.f0_n + vehicle.f1_n_per_m_s * v + vehicle.f2_n_per_m2_s2 * v * v + vehicle.inertia_mass_kg * a
        if cycle.grade_pct is not None:
            force += vehicle.test_mass_kg * 9.80665 * math.sin(math.atan(cycle.grade_pct[i] / 100.0))
        g = int(gears[i])
        standstill = v <= 1e-6
        traction = force > 0 and not standstill
        if standstill:
            last_engaged = 0
        if g == 0 or standstill:
            rate = model.idle_fuel_rate_kg_s
            if traction:
                above += 1
        else:
            ratio = vehicle.gear_ratios[g - 1] * vehicle.final_drive_ratio
            omega = v / vehicle.wheel_radius_m * ratio
            geared_omega = omega
            if g == 1 and omega < vehicle.min_drive_speed_rad_s:
                omega = vehicle.min_drive_speed_rad_s
            slipping = g > 1 and traction and omega < vehicle.min_drive_speed_rad_s - 1e-9
            if slipping:
                omega = vehicle.min_drive_speed_rad_s
            torque = force * vehicle.wheel_radius_m / ratio
            full = float(np.interp(omega, vehicle.full_load.speed_rad_s, vehicle.full_load.torque_nm,
                                   left=0.0, right=0.0))
            if traction:
                v_map = omega * vehicle.wheel_radius_m / ratio
                rate = max(float(model.fuel_rate_kg_s(g, np.array([v_map]), np.array([force]))[0]),
                           model.idle_fuel_rate_kg_s)
                reserves.append(full - torque)
                below += slipping
                above += torque > full
            else:
                rate = 0.0 if omega >= vehicle.cutoff_speed_rad_s else model.idle_fuel_rate_kg_s
            over += omega > vehicle.max_speed_rad_s + 1e-9
            if last_engaged and g > last_engaged:
                upshift_speeds.append(geared_omega)
            last_engaged = g
        fuel[phase_of[i]] += rate * dt
    return {
        "fuel_kg_by_phase": fuel,
        "below_min_speed": below,
        "above_full_load": above,
        "over_speed": over,
        "reserve_min_nm": min(reserves) if reserves else math.nan,
        "min_post_upshift_speed_rad_s": min(upshift_speeds) if upshift_speeds else math.nan,
    }
