"""UN GTR 15 Annex 2: WLTP gear selection for manual gearboxes.

The regulation's reference gear calculation, conformant with the 125 official
reference cases (``tests/data/gtr15``). Rule ids R-… refer to
``shared/reference/gtr15-annex2-gearshift.md``.

Typical use::

    from gsi_assess.gtr15 import Gtr15Vehicle, Gtr15Settings, calculate_gears
    result = calculate_gears(vehicle, trace_kmh, phases=(589, 433, 455, 323))
    result.gears, result.average_gear

Names are imported on first use, so the command line registers ``gtr15`` without numpy.
"""

from __future__ import annotations

from gsi_assess.lazy import lazy_exports

_EXPORTS = {
    "Gtr15Result": "algorithm", "Gtr15Settings": "algorithm", "VehicleLimits": "algorithm",
    "calculate_gears": "algorithm", "limit_speed_by_available_power": "algorithm", "n95_high": "algorithm",
    "vehicle_limits": "algorithm",
    "DOWNSCALE_WINDOWS": "annex1", "AppliedTrace": "annex1", "DownscaleWindow": "annex1",
    "apply_cycle_modifications": "annex1", "downscaling_factor": "annex1",
    "Gtr15Case": "cases", "load_cases": "cases",
    "Gtr15Vehicle": "vehicle", "round_half_up": "vehicle",
}

__all__ = sorted(_EXPORTS)

__getattr__ = lazy_exports(__name__, _EXPORTS)
