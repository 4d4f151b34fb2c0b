"""Figures of the calibration section (study Figures 2, 3 and 4), as deterministic SVG.

* :func:`fuel_vs_force_figure` — Figure 2: fuel rate against tractive force at every speed
  set-point of one mapped gear: the samples used (coloured), the rest of the ramps (grey)
  and the fitted surface at each set-point;
* :func:`bsfc_figure` — Figure 3: brake-specific fuel consumption [g/kWh] of one gear's
  surface in engine speed × net engine torque, over the region the data cover, with the
  declared full-load curve and the full-load points found in the saturated data;
* :func:`constant_speed_figure` — Figure 4: fuel consumption at constant speed in every gear.

:func:`figure_set` returns all of them for the report template (``calibration_figures``).
Data points are drawn as embedded raster images (``rasterized``), so the SVG stays small; the
figures go into the report as ``<img>`` elements, like the others.
"""

from __future__ import annotations

import numpy as np
from markupsafe import Markup

from ..units import G_PER_KG, KMH_PER_M_S, RPM_PER_RAD_S
from .figures import MARGINS_IN, STYLES, margins, subplots, svg_img, to_svg

MAX_POINTS_PER_SETPOINT = 400
"""Samples drawn per speed set-point in Figure 2 (evenly thinned)."""
BSFC_LEVELS_G_KWH = (205, 210, 215, 220, 230, 240, 250, 260, 280, 300, 330, 370, 420, 500, 600, 800)


def _thin(n: int, limit: int) -> np.ndarray:
    return np.arange(n) if n <= limit else np.linspace(0, n - 1, limit).round().astype(int)


def fuel_vs_force_figure(calibration, gear: int) -> str:
    """Study Figure 2 for ``gear`` (a mapped gear)."""
    from . import svgplot

    fit = calibration.gears[gear]
    fig = svgplot.Figure(7.2, 3.8)
    ax = fig.add_axes(**{**MARGINS_IN, "top": 0.3})
    dot = float(np.sqrt(2.0))  # matplotlib's scatter size s=2 is the marker's area [pt²]: 1.4 pt across
    for k, sp in enumerate(fit.setpoints_m_s):
        style = STYLES[k % len(STYLES)]
        for sel in calibration.selections:
            t = sel.test
            if t.gear != gear or abs(t.setpoint_m_s - sp) > 1e-6:
                continue
            rest = ~sel.usable & (t.force_n > 0) & np.isfinite(sel.fuel_kg_s)
            idx = np.flatnonzero(rest)[_thin(int(rest.sum()), MAX_POINTS_PER_SETPOINT // 2)]
            ax.points(t.force_n[idx], sel.fuel_kg_s[idx] * G_PER_KG, markersize=dot, face="0.8", edge="0.8",
                      edge_width=0, rasterized=True, zorder=1)
        mask = np.isclose(fit.sample_setpoint_m_s, sp)
        idx = np.flatnonzero(mask)[_thin(int(mask.sum()), MAX_POINTS_PER_SETPOINT)]
        ax.points(fit.sample_force_n[idx], fit.sample_fuel_kg_s[idx] * G_PER_KG, markersize=dot, face=style["color"],
                  edge=style["color"], edge_width=0, alpha=0.5, rasterized=True, zorder=2)
        if mask.any():
            force = np.linspace(fit.sample_force_n[mask].min(), fit.sample_force_n[mask].max(), 60)
            fuel = fit.fuel_rate_kg_s(np.full_like(force, sp), force) * G_PER_KG
            ax.line(force, fuel, linewidth=1.2, zorder=3, label=f"{sp * KMH_PER_M_S:g} km/h", color=style["color"],
                    linestyle=style["linestyle"])
    ax.xlabel, ax.ylabel = "tractive force at the wheels [N]", "fuel rate [g/s]"
    ax.xlim, ax.ylim = [0, None], [0, None]
    ax.title = (f"gear {gear}: samples used (colour), rest of the ramps (grey), fitted surface (lines)", 8)
    ax.legend(fontsize=7, loc="upper left", ncol=2)
    return fig.svg()


def bsfc_figure(calibration, gear: int) -> str:
    """Study Figure 3 from ``gear``'s surface, over the engine speeds its data cover."""
    vehicle = calibration.vehicle
    fit = calibration.gears[gear]
    k = vehicle.engine_speed_per_road_speed(gear)
    lo, hi = fit.sample_speed_m_s.min() * k, fit.sample_speed_m_s.max() * k
    omega = np.linspace(lo, hi, 120)
    top = float(np.max(vehicle.full_load.torque_nm))
    torque = np.linspace(top * 0.03, top, 100)
    om, tq = np.meshgrid(omega, torque)
    force = tq * vehicle.overall_ratio(gear) / vehicle.wheel_radius_m
    fuel = fit.fuel_rate_kg_s(om / k, force)
    with np.errstate(divide="ignore", invalid="ignore"):
        bsfc = fuel * G_PER_KG * 3600.0 / (om * tq / 1000.0)
    bsfc = np.where((tq <= vehicle.full_load(om)) & (bsfc > 0), bsfc, np.nan)
    fig, ax = subplots(figsize=(7.2, 3.8))
    margins(fig, top=0.3, bottom=0.75)
    rpm = om * RPM_PER_RAD_S
    if np.isfinite(bsfc).any():
        finite = bsfc[np.isfinite(bsfc)]
        levels = [lv for lv in BSFC_LEVELS_G_KWH if finite.min() < lv < finite.max()]
        if len(levels) >= 2:
            cs = ax.contour(rpm, tq, bsfc, levels=levels, colors="0.35", linewidths=0.7)
            ax.clabel(cs, fmt="%.0f", fontsize=7)
    used_omega = fit.sample_speed_m_s * k
    used_torque = fit.sample_force_n * vehicle.wheel_radius_m / vehicle.overall_ratio(gear)
    idx = _thin(len(used_omega), 1500)
    ax.scatter(used_omega[idx] * RPM_PER_RAD_S, used_torque[idx], s=1.5, color="#1f5fa8", alpha=0.35, linewidths=0,
               rasterized=True, label="samples used")
    fl = vehicle.full_load
    ax.plot(fl.speed_rad_s * RPM_PER_RAD_S, fl.torque_nm, color="black", linewidth=1.2,
            label="full load (vehicle, declared)")
    pts = calibration.full_load
    if len(pts.speed_rad_s):
        ax.plot(pts.speed_rad_s * RPM_PER_RAD_S, pts.torque_nm, linestyle="none", marker="D", markersize=3.5,
                markerfacecolor="white", markeredgecolor="#c0392b", label="full load found in the saturated data")
    ax.set_xlabel("engine speed [rpm]")
    ax.set_ylabel("net engine torque [N·m]")
    ax.set_xlim(min(lo, fl.speed_rad_s[0]) * RPM_PER_RAD_S, max(hi, fl.speed_rad_s[-1]) * RPM_PER_RAD_S)
    ax.set_ylim(0, top * 1.08)
    ax.set_title(f"BSFC [g/kWh] of the gear {gear} surface", fontsize=8)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=3, frameon=False)
    return to_svg(fig)


def constant_speed_figure(model, vehicle) -> str:
    """Study Figure 4: fuel consumption [kg/h] at constant speed in every gear (where the gear can drive)."""
    from ..calibration.export import constant_speed_table
    from . import svgplot

    speeds = np.arange(1.0, 200.0, 1.0)
    table = constant_speed_table(model, vehicle, speeds)
    last = np.flatnonzero(np.isfinite(table.fuel_kg_h).any(axis=1))
    fig = svgplot.Figure(7.2, 3.4)
    ax = fig.add_axes(**MARGINS_IN)
    for g in range(1, table.gear_count + 1):
        style = STYLES[(g - 1) % len(STYLES)]
        ax.line(table.speed_kmh, table.fuel_kg_h[:, g - 1], linewidth=1.1, label=f"gear {g}", color=style["color"],
                linestyle=style["linestyle"])
    ax.xlabel, ax.ylabel = "road speed [km/h]", "fuel consumption [kg/h]"
    ax.xlim = [0, float(table.speed_kmh[last[-1]]) + 2 if len(last) else 200]
    ax.ylim = [0, None]
    ax.legend(fontsize=8, loc="upper left")
    return fig.svg()


def figure_set(model, vehicle=None) -> dict[str, Markup]:
    """Every calibration figure as an SVG ``<img>`` (:func:`~gsi_assess.report.figures.svg_img`):
    ``fuel_vs_force_g{G}`` for each mapped gear G, ``bsfc``, ``constant_speed``. ``model`` is a calibrated
    model (it has ``calibration``); empty dict otherwise."""
    cal = getattr(model, "calibration", None)
    if cal is None:
        return {}
    vehicle = vehicle or cal.vehicle
    out = {f"fuel_vs_force_g{g}": svg_img(fuel_vs_force_figure(cal, g), f"fuel rate against force, gear {g}")
           for g in cal.mapped_gears}
    out["bsfc"] = svg_img(bsfc_figure(cal, cal.figure_gears["bsfc"]), "brake-specific fuel consumption")
    out["constant_speed"] = svg_img(constant_speed_figure(model, vehicle), "fuel at constant speed")
    return out
