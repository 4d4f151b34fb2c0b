"""Figures of the report's uncertainty and driver-response sections, as deterministic SVG."""

from __future__ import annotations

import numpy as np

from . import figures


def savings_interval_figure(cycle_result) -> str | None:
    """Each candidate's modelled saving with its interval (error bars), on one cycle; None without intervals."""
    rows = [(name, s) for name, s in cycle_result.schedules.items()
            if name != cycle_result.baseline and s.uncertainty is not None]
    if not rows:
        return None
    fig, ax = figures.subplots(figsize=(7.2, 0.8 + 0.35 * len(rows)))
    y = np.arange(len(rows))[::-1]
    value = np.array([s.saving_pct["total"] for _, s in rows])
    low = np.array([s.uncertainty.saving_pct["total"].low for _, s in rows])
    high = np.array([s.uncertainty.saving_pct["total"].high for _, s in rows])
    ax.errorbar(value, y, xerr=[value - low, high - value], fmt="o", color="black", ecolor="#1f5fa8", capsize=4,
                linewidth=1.2, markersize=4)
    ax.axvline(0.0, color="#c0392b", linewidth=0.8, linestyle="--")
    ax.set_yticks(y, [name for name, _ in rows])
    ax.set_xlabel(f"modelled saving against {cycle_result.baseline} [%] with its interval")
    figures.margins(fig, left=0.3 + 0.075 * max(len(name) for name, _ in rows), bottom=0.45)
    return figures.to_svg(fig)


def compliance_figure(driver_cycle, default_compliance: float | None) -> str:
    """The real-world saving against compliance: mean and 5th–95th percentile band of the simulated drivers."""
    from . import svgplot

    fig = svgplot.Figure(7.2, 2.8)
    ax = fig.add_axes(**{**figures.MARGINS_IN, "left": 0.6, "bottom": 0.45})
    curve = driver_cycle.compliance_curve
    x = np.array([p.compliance for p in curve]) * 100.0
    mean = np.array([p.saving_pct.mean for p in curve])
    ax.band(x, [p.saving_pct.p5 for p in curve], [p.saving_pct.p95 for p in curve], color="#1f5fa8", alpha=0.2,
            label="5th–95th percentile of drivers")
    ax.line(x, mean, color="#1f5fa8", linewidth=1.5, label="mean")
    ax.hline(driver_cycle.deterministic_saving_pct, color="black", linestyle="--", linewidth=0.8,
             label=f"every advice followed at once ({driver_cycle.deterministic_saving_pct:.2f} %)")
    if default_compliance is not None:
        s = driver_cycle.saving_pct["total"]
        ax.errorbar(default_compliance * 100.0, s.mean, s.p5, s.p95, color="#c0392b", marker="s", capsize=4,
                    markersize=5, label=f"assessed drivers ({s.mean:.2f} %)")
    ax.xlim = [0, 100]
    ax.xlabel = "compliance: share of advice followed [%]"
    ax.ylabel = f"saving against {driver_cycle.fallback} [%]"
    ax.legend(fontsize=7, loc="lower right", frameon=False)
    return fig.svg()


def figure_set(result) -> dict:
    """Every figure of these sections: ``{"savings": {cycle: svg}, "compliance": {cycle: svg}}``."""
    from .figures import svg_img as _img

    savings = {}
    for key, c in result.cycles.items():
        svg = savings_interval_figure(c)
        if svg is not None:
            savings[key] = _img(svg, f"modelled savings with their intervals on {key}")
    compliance = {}
    d = result.driver_response
    if d is not None and d.status == "computed":
        for key, dc in d.cycles.items():
            compliance[key] = _img(compliance_figure(dc, d.compliance), f"saving against compliance on {key}")
    return {"savings": savings, "compliance": compliance}


def fleet_figure(summary) -> str | None:
    """Per cycle: the weighted modelled CO2 saving and the real-world one, each with its interval, against the
    complementary-measures target; None when no cycle has a weighted saving."""
    stats = [s for s in summary.stats if s.weighted_co2_saving_g_km is not None]
    if not stats:
        return None
    fig, ax = figures.subplots(figsize=(7.2, 0.9 + 0.7 * len(stats)))
    labels, y = [], []
    for k, s in enumerate(stats):
        base = 2 * (len(stats) - 1 - k)
        rows = [("modelled (follows every advice)", s.weighted_co2_saving_g_km, s.weighted_co2_saving_low_g_km,
                 s.weighted_co2_saving_high_g_km, "#1f5fa8")]
        if s.real_world_co2_saving_g_km is not None:
            rows.append(("real-world (assumed drivers)", s.real_world_co2_saving_g_km,
                         s.real_world_co2_saving_low_g_km, s.real_world_co2_saving_high_g_km, "#2e8b57"))
        for j, (label, value, lo, hi, colour) in enumerate(rows):
            pos = base + 0.8 - 0.8 * j
            ax.barh(pos, value, height=0.7, color=colour, edgecolor="black", linewidth=0.5)
            ax.errorbar([value], [pos], xerr=[[value - lo], [hi - value]], color="black", capsize=3, linewidth=1)
            ax.text(hi + 0.1, pos, f"{value:.2f} g/km ({lo:.2f}–{hi:.2f})", va="center", fontsize=7)
            labels.append(f"{s.cycle}: {label}")
            y.append(pos)
    ax.axvline(summary.target_g_co2_km, color="#c0392b", linestyle="--", linewidth=1.0,
               label=f"target {summary.target_g_co2_km:g} g/km")
    ax.set_yticks(y, labels, fontsize=7)
    ax.set_xlim(0, summary.target_g_co2_km * 1.05)
    ax.set_xlabel("registration-weighted CO₂ saving [g/km] with its interval" if summary.weighted
                  else "mean CO₂ saving [g/km] with its interval")
    ax.legend(fontsize=7, loc="lower right", frameon=False)
    figures.margins(fig, left=0.3 + 0.045 * max(len(label) for label in labels), right=0.2, bottom=0.45)
    return figures.to_svg(fig)
