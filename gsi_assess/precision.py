"""The precision results.json writes its numbers with, chosen per unit.

The computation keeps full double precision; only serialisation rounds, so that
results.json diffs show changes of substance rather than binary noise such as
``120.00000000000001``. The unit of a number is read from its field name, which by
convention ends with its unit (``fuel_g``, ``co2_g_km``, ``min_post_upshift_rpm``,
``fuel_l_per_100km``); numbers inside a mapping or list take the unit of the nearest
enclosing field that names one (``fuel_g.part1``, ``upshift_kmh[2]``). A number whose unit
cannot be read keeps :data:`DEFAULT_SIGNIFICANT` significant digits, which removes the
noise and nothing else.

Each resolution is well below what the quantity can be measured or acted on with
(a repeat Type 1 test scatters by grams; a 0.01 % saving on the NEDC is about 45 mg), so
no conclusion read from results.json depends on it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

DEFAULT_SIGNIFICANT = 10
"""Significant digits of a number whose unit the field name does not give."""


@dataclass(frozen=True)
class Precision:
    """How one unit is written: ``decimals`` after the point, or ``significant`` digits."""

    unit: str
    """The unit as it ends field names, e.g. ``g_km``."""
    symbol: str
    """The unit as printed, e.g. ``g/km``."""
    decimals: int | None = None
    significant: int | None = None
    why: str = ""

    @property
    def resolution(self) -> str:
        if self.decimals is not None:
            return f"{10.0 ** -self.decimals:.{self.decimals}f} {self.symbol}".strip()
        return f"{self.significant} significant digits"

    def round(self, value: float) -> float:
        if self.decimals is not None:
            return round(value, self.decimals)
        return _round_significant(value, self.significant or DEFAULT_SIGNIFICANT)


PRECISIONS: tuple[Precision, ...] = (
    Precision("g", "g", 3, why="fuel and CO₂ masses; a repeat Type 1 test scatters by 1–3 g"),
    Precision("g_km", "g/km", 3, why="CO₂ per km; the regulation reports whole g/km"),
    Precision("g_s", "g/s", 6, why="fuel rates; idle is about 0.08 g/s"),
    Precision("kg", "kg", 3, why="masses"),
    Precision("kg_h", "kg/h", 5, why="fuel flows of the constant-speed table"),
    Precision("l_per_100km", "l/100 km", 4, why="fuel consumption; published to 0.1 l/100 km"),
    Precision("pct", "%", 3, why="savings, errors and shares; 0.001 % of an NEDC is 4 mg of fuel"),
    Precision("pct_s", "%/s", 3, why="pedal ramp rates"),
    Precision("kmh", "km/h", 3, why="road speeds; the fine search grid is 0.1 km/h"),
    Precision("km", "km", 6, why="distances (to 1 mm)"),
    Precision("m", "m", 6, why="lengths such as the wheel radius (to 1 µm)"),
    Precision("s", "s", 3, why="times; samples are at most 100 Hz"),
    Precision("seconds", "s", 3, why="times"),
    Precision("rpm", "rpm", 2, why="engine speeds; tachometers resolve 1 rpm"),
    Precision("Nm", "N·m", 3, why="torques"),
    Precision("N", "N", 3, why="forces"),
    Precision("N_per_kmh", "N/(km/h)", 6, why="road-load coefficient F1"),
    Precision("N_per_kmh2", "N/(km/h)²", 8, why="road-load coefficient F2 (about 0.03)"),
    Precision("kW", "kW", 3, why="powers (to 1 W)"),
    Precision("C", "°C", 3, why="engine and test-cell temperatures; a thermostat holds the coolant within a few K"),
    Precision("J", "J", 1, why="heat over a run (megajoules over a Type 1 test)"),
    Precision("p_value", "", significant=4, why="t-test p-values: four significant digits"),
)
"""Every unit results.json rounds by, keyed by how field names end."""

_BY_UNIT = {p.unit: p for p in PRECISIONS}
_WHOLE_NAMES = {"seconds", "p_value"}
"""Field names that are a unit (or a quantity of fixed precision) in themselves."""
_UNIT_TOKENS = {"g", "km", "s", "kg", "h", "l", "per", "100km", "pct", "kmh", "kmh2", "m", "rpm", "Nm", "N", "kW", "C",
                "J"}
"""Words that may form the unit at the end of a field name."""


def unit_of(name: str) -> Precision | None:
    """The precision of the unit ``name`` ends with, or None when it names no unit this module knows.

    The unit is the longest run of unit words ending the name (``fuel_l_per_100km`` → ``l_per_100km``,
    ``mean_g_s`` → ``g_s``); an unknown compound (say ``_kg_s``) is not mistaken for its last word.
    """
    if name in _WHOLE_NAMES:
        return _BY_UNIT[name]
    words = name.split("_")
    start = len(words)
    while start > 1 and words[start - 1] in _UNIT_TOKENS:
        start -= 1
    if start == len(words):
        return None
    return _BY_UNIT.get("_".join(words[start:]))


def _round_significant(value: float, digits: int) -> float:
    if value == 0 or not math.isfinite(value):
        return value
    return float(f"{value:.{digits - 1}e}")


def round_floats(data: Any, precision: Precision | None = None) -> Any:
    """A copy of the JSON-like ``data`` with every float rounded by the unit its field name gives.

    Integers, booleans and strings are returned unchanged; ``-0.0`` is written as ``0.0``.
    """
    if isinstance(data, dict):
        out = {}
        for key, value in data.items():
            own = unit_of(key) if isinstance(key, str) else None
            out[key] = round_floats(value, own or precision)
        return out
    if isinstance(data, list):
        return [round_floats(v, precision) for v in data]
    if isinstance(data, float):
        rounded = (precision.round(data) if precision is not None
                   else _round_significant(data, DEFAULT_SIGNIFICANT))
        return rounded + 0.0  # -0.0 → 0.0
    return data


def precision_reference() -> str:
    """The README's table of results.json precisions (generated, so it cannot drift)."""
    lines = ["| field names ending in | unit | written to | why |", "|---|---|---|---|"]
    for p in PRECISIONS:
        name = f"`{p.unit}`" if p.unit in _WHOLE_NAMES else f"`_{p.unit}`"
        lines.append(f"| {name} | {p.symbol} | {p.resolution} | {p.why} |")
    lines.append(f"| anything else | | {DEFAULT_SIGNIFICANT} significant digits | model coefficients, ratios, "
                 "fit statistics: binary noise removed, nothing else |")
    return "\n".join(lines) + "\n"
