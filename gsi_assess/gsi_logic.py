"""A rule-based model of what a gear shift indicator does on the road.

At every moment the indicator recommends the gear whose estimated fuel rate
is lowest among the gears that keep the engine above its minimum drive speed
(and, for an upshift, above the minimum post-upshift speed) and leave at
least the required torque reserve under traction. A new recommendation is
shown only when the previous one is at least ``dwell_s`` old; the driver
follows it. When the gear engaged becomes impossible (over-speed, lugging,
not enough torque) the driver changes at once to the nearest allowed gear.

The estimate uses the vehicle model itself (a GSI with a perfect map); that
makes the result the saving an ideal GSI calibration could achieve under these
rules. Because the gear depends on load and on dwell time, this cannot use
the per-threshold decomposition of the speed-threshold search: it is
evaluated sample by sample (tens of milliseconds per cycle).
"""

from __future__ import annotations

import numpy as np

from .simulate import GearFields
from .units import rpm_to_rad_s


def gsi_gears(fields: GearFields, declutched: np.ndarray, *, min_reserve_nm: float, min_upshift_rpm: float,
              dwell_s: float) -> np.ndarray:
    """Gear per interval chosen by the GSI logic (0 where de-clutched)."""
    n, gears = fields.intervals, fields.gear_count
    vehicle = fields.vehicle
    geared = fields.geared_speed_rad_s[1:]
    reserve = np.nan_to_num(fields.reserve_nm[1:], nan=np.inf)
    allowed = ~fields.infeasible[1:] & ((geared >= vehicle.min_drive_speed_rad_s - 1e-9) | (np.arange(gears) == 0)[:, None])
    allowed &= ~(fields.traction[None, :] & (reserve < min_reserve_nm))
    upshift_ok = geared >= rpm_to_rad_s(min_upshift_rpm) - 1e-9
    fuel = fields.fuel_rate_kg_s[1:]
    dwell = max(1, int(round(dwell_s / fields.dt_s)))

    allowed_t = allowed.T.tolist()
    up_t = upshift_ok.T.tolist()
    fuel_t = fuel.T.tolist()
    forced = declutched.tolist()
    out = [0] * n
    current = 0  # 1-based gear engaged; 0 = none
    since = dwell
    for t in range(n):
        if forced[t]:
            current, since = 0, dwell
            continue
        ok = allowed_t[t]
        rates = fuel_t[t]
        best, best_rate = 0, float("inf")
        for g in range(gears):
            if ok[g] and (current == 0 or g + 1 <= current or up_t[t][g]) and rates[g] < best_rate:
                best, best_rate = g + 1, rates[g]
        if current == 0:
            current, since = (best or 1), 0
        elif not ok[current - 1]:
            # The engaged gear cannot go on: change now, to the nearest allowed gear.
            options = [g + 1 for g in range(gears) if ok[g]]
            if options:
                current = min(options, key=lambda g: (abs(g - current), g))
                since = 0
        elif best and best != current and since >= dwell:
            current, since = best, 0
        else:
            since += 1
        out[t] = current
    return np.asarray(out, dtype=np.int8)
