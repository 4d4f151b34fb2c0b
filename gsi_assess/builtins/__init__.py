"""The built-in plugins, one module per family of items, each registered by
:func:`gsi_assess.plugins.build_registry` exactly as a third-party plugin would be
(:data:`gsi_assess.plugins.BUILTIN_PLUGINS` lists them in registration order).

What each module offers is declared here, in :func:`offers`: names and one-line descriptions,
cheap to read. The registry lists the built-in items from this table (``gsi-assess plugins``,
``cycle --list``, a dossier's names) and imports a module, calling its hooks through pluggy, only
when one of its items is used, so that the small commands import neither numpy nor the
computation. Each module takes its descriptions from here (:func:`described`), and the registry
refuses a module whose hooks return other items than declared.
"""

from __future__ import annotations

import functools

CSV_CYCLES = (
    "cadc_urban",
    "cadc_rural_road",
    "cadc_motorway_130",
    "cadc_motorway_150",
    "wltc_class1",
    "wltc_class2",
    "wltc_class3a",
    "wltc_class3b",
)
"""Cycles kept as data (``cycles/NAME.csv`` and ``NAME.yaml``), registered by ``cadc_wltc_cycles``;
their descriptions are the metadata files' ``description``."""

_OFFERS: dict[str, dict[str, dict[str, str]]] = {
    "gsi_assess.builtins.nedc_cycles": {"cycle": {
        "nedc_manual": "NEDC (UN/ECE R83 Annex 4a), manual-gearbox trace with prescribed gears; 1180 s",
        "nedc_automatic": "NEDC (UN/ECE R83 Annex 4a), automatic-transmission trace; 1180 s; STD = R83 shift times",
    }},
    "gsi_assess.builtins.cadc_wltc_cycles": {"cycle": {}},  # from the cycles' metadata files (CSV_CYCLES)
    "gsi_assess.builtins.recorded_trips": {"cycle": {
        "csv": "a recorded trip from a CSV file (time, speed, optional grade), validated and resampled",
    }},
    "gsi_assess.builtins.quadratic_backend": {"vehicle_model": {
        "quadratic": "one quadratic fuel-rate surface per gear in road speed and tractive force (the study's)",
    }},
    "gsi_assess.builtins.lookup_backend": {"vehicle_model": {
        "lookup": "fuel map on an engine-speed × net-engine-torque grid (CSV), interpolated linearly",
    }},
    "gsi_assess.builtins.ramp_calibration_backend": {"vehicle_model": {
        "ramp_calibration": "quadratic surfaces per gear calibrated from pedal-ramp chassis-dynamometer recordings",
    }},
    "gsi_assess.builtins.r83_schedule": {"shift_strategy": {
        "r83": "standard schedule: R83 manual-NEDC gear-change times applied to the trace driven",
    }},
    "gsi_assess.builtins.threshold_schedules": {"shift_strategy": {
        "speed_thresholds": "upshift speed per gear, downshift 0.5 km/h lower, de-clutch points kept",
        "typical_driver": "typical-driver upshift speeds of EU GSI type approval (15, 35, 50 … km/h)",
    }},
    "gsi_assess.builtins.gtr15_schedule": {"shift_strategy": {
        "gtr15": "UN GTR 15 Annex 2 (WLTP) gear-shift calculation; 125/125 reference cases",
    }},
    "gsi_assess.builtins.gsi_logic_schedule": {"shift_strategy": {
        "gsi_logic": "rule-based GSI: lowest-fuel gear within speed and torque-reserve limits, dwell time",
    }},
    "gsi_assess.builtins.searches": {"search_strategy": {
        "grid": "exhaustive grid of upshift points (the study's), plus the exact optimum of a fine grid",
        "genetic": "multi-objective NSGA-II (pymoo) over continuous upshift speeds",
        "dp": "dynamic-programming lower bound on fuel over all gear sequences",
        "gsi_logic": "grid over the GSI logic's parameters: outputs a GSI calibration",
    }},
    "gsi_assess.builtins.report_writers": {"report_writer": {
        "json": "results.json: every computed figure, machine-readable",
        "html": "report.html: the engineer's report with tables and figures",
        "pdf": "report.pdf: the same report, inputs embedded, signed (PAdES B-B)",
    }},
    "gsi_assess.builtins.driver_models": {"driver_model": {
        "advice_follower": "each advice followed with a probability, after a reaction delay; else the fallback",
        "follower_share": "a share of the drivers follows every advice after a reaction delay; the others never",
    }},
}

MODULES = tuple(_OFFERS)
"""Modules of the built-in plugins, in registration order."""


def offers(module: str) -> dict[str, dict[str, str]]:
    """What the built-in ``module`` offers: kind key → item name → description, in its hooks' order."""
    if module == "gsi_assess.builtins.cadc_wltc_cycles":
        return {"cycle": _csv_cycle_descriptions()}
    return _OFFERS[module]


@functools.lru_cache(maxsize=1)
def _csv_cycle_descriptions() -> dict[str, str]:
    from gsi_assess.cycle_metadata import read_cycle_metadata

    return {name: read_cycle_metadata(name)["description"] for name in CSV_CYCLES}


def described(module: str, kind_key: str) -> dict[str, str]:
    """The descriptions of the items of one kind that ``module`` offers, by name (for its hooks)."""
    return offers(module)[kind_key]
