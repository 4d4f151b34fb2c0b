"""The cold-start figure: engine temperature over a cold Type 1 test, per schedule, with the hot map and the thermostat."""

from __future__ import annotations

from .figures import STYLES, margins, subplots, to_svg


def temperature_figure(cold_start, phases, names: list[str]) -> str:
    """Engine temperature [°C] against time [s] for ``names`` (schedules), from ``cold_start.temperature_trace``."""
    fig, ax = subplots(figsize=(7.2, 2.8))
    margins(fig, left=0.6, top=0.3, right=1.3)
    trace = cold_start.temperature_trace
    model = cold_start.model
    for k, name in enumerate(names):
        ax.plot(trace["time_s"], trace["temperature_C"][name], linewidth=1.1, label=name, **STYLES[k % len(STYLES)])
    end = trace["time_s"][-1]
    for value, label in ((model.get("hot_map_temperature_C"), "hot map"),
                         (model.get("thermal", {}).get("thermostat_C"), "thermostat"),
                         (model.get("cold_map", {}).get("temperature_C"), "cold map")):
        if value is not None:
            ax.axhline(value, color="0.45", linewidth=0.7, linestyle=(0, (2, 2)))
            ax.text(end * 1.01, value, f"{label} {value:g} °C", va="center", fontsize=7, color="0.3")
    for k, phase in enumerate(phases):
        if k % 2 == 1:
            ax.axvspan(phase.start_s, phase.end_s, color="0.93", zorder=0)
        ax.text((phase.start_s + phase.end_s) / 2, 1.02, phase.label or phase.name, ha="center", va="bottom",
                transform=ax.get_xaxis_transform(), fontsize=8)
    ax.set_xlim(0, end)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("engine temperature [°C]")
    ax.legend(loc="lower right", fontsize=7, frameon=False)
    return to_svg(fig)
