"""``report.html``: the assessment for an engineer, from the Jinja2 templates in ``templates/``."""

from __future__ import annotations

import shlex
from decimal import ROUND_HALF_UP, Decimal
from pathlib import Path

import jinja2
from markupsafe import Markup

from ..resources import data_dir
from ..results import AssessmentResult
from . import figures

REPORT_FILE = "report.html"
FIRST_ECE_S = (0.0, 195.0)
"""Window of the gear and engine-speed figures: the first elementary urban cycle (study Figures 5 and 9)."""


def fmt(value, digits: int = 1, signed: bool = False) -> str:
    """A number rounded half up to ``digits`` decimals (declared values are rounded that way); '–' for None."""
    if value is None:
        return "–"
    quantum = Decimal(1).scaleb(-digits)
    text = str(Decimal(repr(float(value))).quantize(quantum, rounding=ROUND_HALF_UP))
    if text.startswith("-") and Decimal(text) == 0:
        text = text[1:]
    if signed and not text.startswith("-") and Decimal(text) != 0:
        text = "+" + text
    return text


def environment() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(data_dir("templates"))),
        autoescape=jinja2.select_autoescape(["html", "j2"]),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
    )
    env.filters["fmt"] = fmt
    return env


def figure_set(result: AssessmentResult, artefacts: dict, plan) -> dict[str, dict[str, Markup]]:
    """Every figure of every cycle as inline SVG."""
    out = {}
    for key, cycle_result in result.cycles.items():
        art = artefacts[key]
        cycle = art["cycle"]
        window = FIRST_ECE_S if cycle.name.startswith("nedc") else (0.0, min(cycle.duration_s, 400.0))
        searches = [sr for sr in result.search if sr.cycle == cycle.name]
        chosen = [s.name for s in cycle_result.schedules.values() if s.origin == "search"]
        compare = {n: art["traces"][n] for n in [cycle_result.baseline, result.gsi_schedule, *chosen]
                   if n and n in art["traces"]}
        out[key] = {
            "pareto": Markup(figures.pareto_figure(searches, cycle_result.schedules))
            if any(getattr(sr, "pareto", None) for sr in searches) else None,
            "bsfc": Markup(figures.bsfc_figure(plan.model, plan.vehicle, compare)),
            "cycle": Markup(figures.cycle_figure(cycle)),
            "gears": Markup(figures.gear_figure(art["traces"], window)),
            "engine_speed": Markup(figures.engine_speed_figure(art["traces"], window)),
            "fuel": Markup(figures.fuel_bar_figure(cycle_result.schedules, cycle.phases)),
            "window": window,
        }
    return out


def reproduce_command(plan) -> str:
    return "gsi-assess " + shlex.quote(plan.loaded.path.name)


def render_html(result: AssessmentResult, context: dict, *, for_pdf: bool = False) -> str:
    plan = context["plan"]
    template = environment().get_template("report.html.j2")
    css = (data_dir("templates") / "report.css").read_text(encoding="utf-8")
    return template.render(
        r=result,
        css=Markup(css),
        figures=figure_set(result, context["artefacts"], plan),
        command=reproduce_command(plan),
        for_pdf=for_pdf,
        gear_count=plan.vehicle.gear_count,
    )


def write_html(result: AssessmentResult, staging: Path, context: dict) -> list[str]:
    (staging / REPORT_FILE).write_text(render_html(result, context), encoding="utf-8")
    return [REPORT_FILE]
