"""UN GTR 15 Annex 2: WLTP gear selection for manual gearboxes.

The regulation's reference gear calculation, conformant with the 125 official
reference cases (``tests/data/gtr15``). Rule ids R-… refer to
``shared/reference/gtr15-annex2-gearshift.md``.

Typical use::

    from gsi_assess.gtr15 import Gtr15Vehicle, Gtr15Settings, calculate_gears
    result = calculate_gears(vehicle, trace_kmh, phases=(589, 433, 455, 323))
    result.gears, result.average_gear
"""

from .algorithm import (
    Gtr15Result,
    Gtr15Settings,
    VehicleLimits,
    calculate_gears,
    limit_speed_by_available_power,
    n95_high,
    vehicle_limits,
)
from .annex1 import DOWNSCALE_WINDOWS, AppliedTrace, DownscaleWindow, apply_cycle_modifications, downscaling_factor
from .cases import Gtr15Case, load_cases
from .vehicle import Gtr15Vehicle, round_half_up

__all__ = [
    "AppliedTrace",
    "DOWNSCALE_WINDOWS",
    "DownscaleWindow",
    "Gtr15Case",
    "Gtr15Result",
    "Gtr15Settings",
    "Gtr15Vehicle",
    "VehicleLimits",
    "apply_cycle_modifications",
    "calculate_gears",
    "downscaling_factor",
    "limit_speed_by_available_power",
    "load_cases",
    "n95_high",
    "round_half_up",
    "vehicle_limits",
]
