"""Writing a calibration: the model file and the constant-speed fuel-consumption table.

The model file is what the ``quadratic`` backend reads with ``model: {backend: quadratic,
file: ...}``: ``source``, ``idle_fuel_g_s`` and ``surfaces`` (coefficients in g/s with v in
km/h and F in N), a ``validity`` block (per gear, the region of road speed × tractive force its
fit points cover, by leverage: :mod:`gsi_assess.models.validity`), and a ``calibration`` block
holding the diagnostics (informative; the backend does not use it).

The constant-speed table is fuel consumption [kg/h] at steady road speeds in every gear, at
v = 2.5, 7.5, 12.5 … km/h: the table the EU gear-shift-indicator procedure asks manufacturers
for. A gear that cannot drive a speed (engine below its minimum drive speed or above its
maximum, or road load above full load) has an empty cell.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from ..models.quadratic import coefficients_from_si
from ..units import G_PER_KG, KMH_PER_M_S

MODEL_FILE_HEADER = """\
# Calibrated vehicle model written by `gsi-assess calibrate` (gsi_assess/calibration).
# Read it with  model: {backend: quadratic, file: THIS_FILE}  in a dossier.
# Fuel rate [g/s] = c0 + c_v v + c_f F + c_vv v^2 + c_vf v F + c_ff F^2, v road speed [km/h],
# F tractive force at the wheels [N], one surface per gear. `validity` is where each surface holds
# (the region of its fit points, by leverage); `calibration` holds the diagnostics.
"""

EU_TABLE_FIRST_KMH = 2.5
EU_TABLE_STEP_KMH = 5.0
SECONDS_PER_HOUR = 3600.0


def model_document(calibration, source: str | None = None) -> dict:
    """The model file's content as a mapping (see module docstring)."""
    surfaces = []
    for gear, coef in sorted(calibration.coefficients_si.items()):
        surfaces.append({"gear": gear, **{k: float(f"{v:.10g}") for k, v in coefficients_from_si(coef).items()}})
    return {
        "source": source or calibration.describe_source(),
        "idle_fuel_g_s": float(f"{calibration.idle_fuel_kg_s * G_PER_KG:.10g}"),
        "surfaces": surfaces,
        "validity": calibration.validity_document(),
        "calibration": calibration.diagnostics(),
    }


def save_model(path: str | Path, calibration, source: str | None = None) -> Path:
    """Write the calibrated model file (YAML)."""
    path = Path(path)
    text = MODEL_FILE_HEADER + yaml.safe_dump(model_document(calibration, source), sort_keys=False, width=110,
                                              allow_unicode=True)
    path.write_text(text, encoding="utf-8")
    return path


@dataclass(frozen=True, eq=False)
class ConstantSpeedTable:
    """Steady-speed fuel consumption per gear."""

    speed_kmh: np.ndarray
    fuel_kg_h: np.ndarray
    """(speeds, gears); NaN where the gear cannot drive that speed."""

    @property
    def gear_count(self) -> int:
        return self.fuel_kg_h.shape[1]


def eu_table_speeds_kmh(upto_kmh: float = 250.0) -> np.ndarray:
    """2.5, 7.5, 12.5 … km/h up to ``upto_kmh``."""
    return np.arange(EU_TABLE_FIRST_KMH, upto_kmh + 1e-9, EU_TABLE_STEP_KMH)


def constant_speed_table(model, vehicle, speeds_kmh=None) -> ConstantSpeedTable:
    """Fuel consumption [kg/h] of ``model`` at steady road speeds in every gear of ``vehicle``.

    The force at a steady speed is the road load; the fuel rate is the model's (never below idle
    fuelling). Without ``speeds_kmh``: the EU table's speeds, up to the last at which some gear
    can drive.
    """
    trim = speeds_kmh is None
    speeds = eu_table_speeds_kmh() if trim else np.asarray(speeds_kmh, dtype=float)
    v = speeds / KMH_PER_M_S
    force = vehicle.road_load_n(v)
    out = np.full((len(speeds), vehicle.gear_count), np.nan)
    for g in range(1, vehicle.gear_count + 1):
        omega = v * vehicle.engine_speed_per_road_speed(g)
        torque = force * vehicle.wheel_radius_m / vehicle.overall_ratio(g)
        ok = (omega >= vehicle.min_drive_speed_rad_s - 1e-9) & (omega <= vehicle.max_speed_rad_s + 1e-9) \
            & (torque <= vehicle.full_load(omega))
        rate = np.maximum(model.fuel_rate_kg_s(g, v, force), model.idle_fuel_rate_kg_s)
        out[:, g - 1] = np.where(ok, rate * SECONDS_PER_HOUR, np.nan)
    if trim:
        rows = np.flatnonzero(np.isfinite(out).any(axis=1))
        last = rows[-1] + 1 if len(rows) else 0
        speeds, out = speeds[:last], out[:last]
    return ConstantSpeedTable(speed_kmh=speeds, fuel_kg_h=out)


def write_constant_speed_csv(path: str | Path, table: ConstantSpeedTable, provenance: list[str] = ()) -> Path:
    """Write the table as CSV: ``speed_kmh,gear_1_kg_h,…``; an empty cell = the gear cannot drive that speed."""
    path = Path(path)
    lines = [f"# {p}" for p in provenance]
    lines.append("# Fuel consumption at constant speed [kg/h] per gear; empty: the gear cannot drive that speed "
                 "(engine speed outside minimum drive-maximum, or road load above full load).")
    lines.append(",".join(["speed_kmh"] + [f"gear_{g}_kg_h" for g in range(1, table.gear_count + 1)]))
    for v, row in zip(table.speed_kmh, table.fuel_kg_h):
        cells = [f"{v:g}"] + ["" if not np.isfinite(x) else f"{x:.4f}" for x in row]
        lines.append(",".join(cells))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path
