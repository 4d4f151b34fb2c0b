"""``fleet-report.html``: what a fleet's gear shift indicators add to its CO2, from ``templates/fleet.html.j2``.

:func:`render_fleet_html` returns the report as one self-contained HTML text (inline CSS and SVG
figures), deterministic for identical summaries; ``for_pdf=True`` keeps the foot of the first page
free for a visible signature block, so the text can go straight to
:func:`gsi_assess.signing.pdf.render_pdf` and :func:`~gsi_assess.signing.pdf.sign_pdf`.
"""

from __future__ import annotations

import numpy as np
from markupsafe import Markup
from matplotlib.ticker import MaxNLocator

from ..report import figures
from ..report.html_report import environment
from ..resources import data_dir
from .summary import FleetSummary

REPORT_FILE = "fleet-report.html"
TEMPLATE = "fleet.html.j2"
MAX_BINS = 20


def _bins(values: np.ndarray) -> np.ndarray:
    lo, hi = float(values.min()), float(values.max())
    if hi - lo < 1e-9:
        return np.array([lo - 0.25, hi + 0.25])
    count = int(min(MAX_BINS, max(5, round(np.sqrt(len(values))))))
    return np.linspace(lo, hi, count + 1)


def savings_figure(summary: FleetSummary, cycle: str) -> str:
    """Histogram of the GSI CO2 saving per variant on ``cycle``: variants (left) and registrations (right)."""
    rows = [r for r in summary.rows if r["status"] == "ok" and r["cycle"] == cycle]
    saving = np.array([r["co2_saving_g_km"] if r["gsi_schedule"] is not None else 0.0 for r in rows])
    weights = np.array([float(r["registrations"]) if summary.weighted else 1.0 for r in rows])
    stats = next(s for s in summary.stats if s.cycle == cycle)
    bins = _bins(saving)
    panels = 2 if summary.weighted else 1
    fig, axes = figures.subplots(1, panels, figsize=(7.2, 2.7), squeeze=False)
    specs = [("variants", None, "0.55")]
    if summary.weighted:
        specs.append(("registrations", weights, "#1f5fa8"))
    for ax, (label, w, colour) in zip(axes[0], specs):
        ax.hist(saving, bins=bins, weights=w, color=colour, edgecolor="black", linewidth=0.5)
        if stats.weighted_co2_saving_g_km is not None:
            ax.axvline(stats.weighted_co2_saving_g_km, color="#c0392b", linestyle="--", linewidth=1.2,
                       label=f"weighted mean {stats.weighted_co2_saving_g_km:.2f} g/km")
        ax.set_xlabel("GSI CO₂ saving [g/km]")
        ax.set_ylabel(label)
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
        if stats.weighted_co2_saving_g_km is not None:
            ax.legend(fontsize=7, loc="lower left", bbox_to_anchor=(0.0, 1.0), frameon=False, borderaxespad=0.2)
    fig.tight_layout()
    return figures.to_svg(fig)


def target_figure(summary: FleetSummary) -> str:
    """The weighted mean saving of each cycle against the complementary-measures target."""
    target = summary.target_g_co2_km
    cycles = [s for s in summary.stats if s.weighted_co2_saving_g_km is not None]
    fig, ax = figures.subplots(figsize=(7.2, 0.9 + 0.45 * len(cycles)))
    y = np.arange(len(cycles))
    covered = np.array([max(0.0, min(target, s.weighted_co2_saving_g_km)) for s in cycles])
    ax.barh(y, covered, color="#1f5fa8", edgecolor="black", linewidth=0.5, label="GSI (weighted mean)")
    ax.barh(y, target - covered, left=covered, color="0.9", edgecolor="black", linewidth=0.5, hatch="//",
            label="left to other measures")
    for k, s in enumerate(cycles):
        ax.text(covered[k] + 0.1, y[k], f"{s.weighted_co2_saving_g_km:.2f} g/km = {s.share_of_target_pct:.1f} %",
                va="center", fontsize=8)
    ax.set_yticks(y, [s.cycle for s in cycles])
    ax.set_xlim(0, target)
    ax.set_xlabel(f"CO₂ [g/km] of the {target:g} g/km complementary-measures target")
    ax.legend(fontsize=7, loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=2, frameon=False)
    fig.tight_layout()
    return figures.to_svg(fig)


def render_fleet_html(summary: FleetSummary, *, for_pdf: bool = False) -> str:
    """The fleet report as self-contained HTML text.

    :param for_pdf: leave the foot of page 1 free for the visible signature block of a signed PDF
        (:data:`gsi_assess.signing.pdf.DEFAULT_SIGNATURE_BOX`).
    """
    template = environment().get_template(TEMPLATE)
    css = (data_dir("templates") / "report.css").read_text(encoding="utf-8")
    figs = {s.cycle: Markup(savings_figure(summary, s.cycle)) for s in summary.stats if s.variants}
    target = Markup(target_figure(summary)) if any(s.weighted_co2_saving_g_km is not None
                                                   for s in summary.stats) else None
    from ..report.uncertainty_figures import fleet_figure

    real_world = fleet_figure(summary)
    return template.render(
        f=summary,
        css=Markup(css),
        figures=figs,
        target_figure=target,
        real_world_figure=None if real_world is None else Markup(real_world),
        for_pdf=for_pdf,
        rows=[r for r in summary.rows if r["status"] == "ok"],
    )


def write_fleet_html(summary: FleetSummary, directory) -> list[str]:
    (directory / REPORT_FILE).write_text(render_fleet_html(summary), encoding="utf-8")
    return [REPORT_FILE]
