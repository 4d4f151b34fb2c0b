"""``report.html``: the assessment for an engineer, from the Jinja2 templates in ``templates/``."""

from __future__ import annotations

import functools
import shlex
from decimal import ROUND_HALF_UP, Decimal
from pathlib import Path

import jinja2
from markupsafe import Markup, escape

from ..errors import clean_text
from ..resources import data_dir
from ..results import AssessmentResult
from . import figures
from ..units import rad_s_to_rpm
from .figures import svg_img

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


def _render_safe(value):
    """Every ``{{ … }}`` of the templates: text (dossier content included) without control or bidi
    characters; markup built by the code (figures) and non-text values unchanged."""
    if isinstance(value, str) and not isinstance(value, Markup):
        return clean_text(value, allow_newlines=True)
    return value


@functools.lru_cache(maxsize=1)
def environment() -> jinja2.Environment:
    """The templates' environment, one per process: Jinja2 compiles each template once and keeps it
    (a fleet worker renders hundreds of reports)."""
    env = jinja2.Environment(
        finalize=_render_safe,
        loader=jinja2.FileSystemLoader(str(data_dir("templates"))),
        autoescape=jinja2.select_autoescape(["html", "j2"]),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
    )
    env.filters["fmt"] = fmt
    env.filters["hash"] = hash_text
    return env


def hash_text(digest: str) -> Markup:
    """A hex digest with a line-break opportunity every 8 characters (``<wbr>``): it wraps in a narrow
    column like ``word-break: break-all`` would, at a fraction of the PDF layout's cost (break-all makes
    every character a break candidate), and copies out of the PDF without any inserted character."""
    text = str(escape(digest))
    return Markup("<wbr>".join(text[i:i + 8] for i in range(0, len(text), 8)))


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
            "pareto": svg_img(figures.pareto_figure(searches, cycle_result.schedules), "Pareto front")
            if any(getattr(sr, "pareto", None) for sr in searches) else None,
            "bsfc": svg_img(figures.bsfc_figure(plan.model, plan.vehicle, compare), "engine operating points"),
            "cycle": svg_img(figures.cycle_figure(cycle), "speed trace"),
            "gears": svg_img(figures.gear_figure(art["traces"], window), "gears per schedule"),
            "engine_speed": svg_img(figures.engine_speed_figure(art["traces"], window, rad_s_to_rpm(plan.vehicle.idle_speed_rad_s)),
                                    "engine speed per schedule"),
            "fuel": svg_img(figures.fuel_bar_figure(cycle_result.schedules, cycle.phases), "fuel per phase"),
            "window": window,
        }
        if cycle_result.cold_start is not None and cycle_result.cold_start.temperature_trace:
            from .cold_start_figures import temperature_figure

            shown = [n for n in compare if n in cycle_result.cold_start.temperature_trace["temperature_C"]]
            out[key]["temperature"] = svg_img(temperature_figure(cycle_result.cold_start, cycle.phases, shown),
                                              "engine temperature")
    if len(result.cycles) > 1:
        out["_cross"] = {"figure": svg_img(figures.cross_cycle_figure(result.cycles, cross_cycle_names(result)),
                                        "savings per cycle")}
    if result.validation and result.validation.get("starts"):
        key = result.measurements_cycle
        art = artefacts[key]
        cycle = art["cycle"]
        base = result.baseline
        start = result.validation["starts"][0]
        measured = result.measurements[start]
        bags, running = [], 0.0
        for phase in cycle.phases:
            if phase.name in measured and base in measured[phase.name]:
                running += measured[phase.name][base].mean_g
                bags.append((phase.end_s, running))
        out[key]["validation"] = svg_img(figures.validation_figure(result.validation), "simulated against measured")
        out[key]["cumulative"] = svg_img(figures.cumulative_figure(art["traces"][base], cycle.dt_s, bags, base),
                                      "cumulative fuel")
    return out


def _calibration_figures(context: dict) -> dict:
    """The calibration figures (study Figures 2–4), drawn once per run; empty for uncalibrated models."""
    if "calibration_figures" not in context:
        from . import calibration_figures

        plan = context["plan"]
        with _progress(context).step("calibration figures"):
            context["calibration_figures"] = calibration_figures.figure_set(plan.model, plan.vehicle)
    return context["calibration_figures"]


def _uncertainty_figures(result: AssessmentResult, context: dict) -> dict:
    """The figures of the uncertainty and driver-response sections, drawn once per run."""
    if "uncertainty_figures" not in context:
        from . import uncertainty_figures

        context["uncertainty_figures"] = uncertainty_figures.figure_set(result)
    return context["uncertainty_figures"]


def cross_cycle_names(result: AssessmentResult) -> list[str]:
    """Schedules compared across cycles: every candidate (not a baseline of any cycle) present on two or more."""
    baselines = {c.baseline for c in result.cycles.values()}
    names: list[str] = []
    for c in result.cycles.values():
        for name in c.schedules:
            if name not in baselines and name not in names:
                names.append(name)
    return [n for n in names if sum(n in c.schedules for c in result.cycles.values()) >= 2]


def _figures(result: AssessmentResult, context: dict) -> dict:
    """The figures, drawn once per run and shared by the HTML and PDF writers."""
    if "figures" not in context:
        with _progress(context).step("figures"):
            context["figures"] = figure_set(result, context["artefacts"], context["plan"])
    return context["figures"]


def _progress(context: dict):
    from ..progress import SILENT

    return context.get("progress", SILENT)


def reproduce_command(plan) -> str:
    return "gsi-assess " + shlex.quote(plan.loaded.path.name)


def render_html(result: AssessmentResult, context: dict, *, for_pdf: bool = False, manifest: dict | None = None,
                signer=None) -> str:
    plan = context["plan"]
    template = environment().get_template("report.html.j2")
    css = (data_dir("templates") / "report.css").read_text(encoding="utf-8")
    return template.render(
        r=result,
        css=Markup(css),
        figures=_figures(result, context),
        cross_names=cross_cycle_names(result),
        calibration_figures=_calibration_figures(context),
        unc_figures=_uncertainty_figures(result, context),
        command=reproduce_command(plan),
        for_pdf=for_pdf,
        manifest=manifest,
        signer=None if signer is None else {"subject": signer.common_name, "test": signer.is_test},
        signing="pdf" in plan.loaded.dossier.outputs.writers,
        gear_count=plan.vehicle.gear_count,
    )


def write_html(result: AssessmentResult, staging: Path, context: dict) -> list[str]:
    (staging / REPORT_FILE).write_text(render_html(result, context), encoding="utf-8")
    return [REPORT_FILE]
