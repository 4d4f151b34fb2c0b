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


def figure_set(report) -> dict[str, dict[str, Markup]]:
    """Every figure of every cycle of ``report`` (a :class:`~gsi_assess.contract.ReportInput`) as inline SVG."""
    result = report.result
    out = {}
    for key, cycle_result in result.cycles.items():
        data = report.cycles[key]
        cycle, traces = data.cycle, data.traces
        window = FIRST_ECE_S if cycle.name.startswith("nedc") else (0.0, min(cycle.duration_s, 400.0))
        fronts = [(sr.strategy, sr.result.pareto) for sr in report.searches
                  if sr.cycle == key and getattr(sr.result, "pareto", None)]
        chosen = [s.name for s in cycle_result.schedules.values() if s.origin == "search"]
        compare = {n: traces[n] for n in [cycle_result.baseline, result.gsi_schedule, *chosen] if n and n in traces}
        out[key] = {
            "pareto": svg_img(figures.pareto_figure(fronts, cycle_result.schedules), "Pareto front")
            if fronts else None,
            "bsfc": svg_img(figures.bsfc_figure(report.model, report.vehicle, compare), "engine operating points"),
            "cycle": svg_img(figures.cycle_figure(cycle), "speed trace"),
            "gears": svg_img(figures.gear_figure(traces, window), "gears per schedule"),
            "engine_speed": svg_img(figures.engine_speed_figure(traces, window,
                                                                rad_s_to_rpm(report.vehicle.idle_speed_rad_s)),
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
        data = report.cycles[key]
        cycle = data.cycle
        base = result.baseline
        start = result.validation["starts"][0]
        measured = result.measurements[start]
        bags, running = [], 0.0
        for phase in cycle.phases:
            if phase.name in measured and base in measured[phase.name]:
                running += measured[phase.name][base].mean_g
                bags.append((phase.end_s, running))
        out[key]["validation"] = svg_img(figures.validation_figure(result.validation), "simulated against measured")
        out[key]["cumulative"] = svg_img(figures.cumulative_figure(data.traces[base], cycle.dt_s, bags, base),
                                      "cumulative fuel")
    return out


_FIGURES = ("html_report", "figures")
_CALIBRATION_FIGURES = ("html_report", "calibration_figures")
_UNCERTAINTY_FIGURES = ("html_report", "uncertainty_figures")
"""Keys of the run cache (``report.cache``) under which the writers share the figures."""


def _calibration_figures(report) -> dict:
    """The calibration figures (study Figures 2–4), drawn once per run; empty for uncalibrated models."""
    def draw():
        with report.progress.step("calibration figures"):
            return _draw_calibration_figures(report)

    return report.cache.get(_CALIBRATION_FIGURES, draw)


def _draw_calibration_figures(report) -> dict:
    from . import calibration_figures

    return calibration_figures.figure_set(report.model, report.vehicle)


def _uncertainty_figures(report) -> dict:
    """The figures of the uncertainty and driver-response sections, drawn once per run."""
    return report.cache.get(_UNCERTAINTY_FIGURES, lambda: _draw_uncertainty_figures(report))


def _draw_uncertainty_figures(report) -> dict:
    from . import uncertainty_figures

    return uncertainty_figures.figure_set(report.result)


def draw_figures(report) -> None:
    """Draw every figure of the run not drawn yet, on two cores where there are two.

    A helper process (:class:`~gsi_assess.report.background.Background`) draws the calibration
    figures while this one draws the cycles' and the uncertainty figures and compiles the templates
    (about as long): the same SVG text either way, cached for every writer of the run.
    """
    from .background import Background

    cache = report.cache
    if _FIGURES in cache:
        return
    wanted = [(key, draw) for key, draw in ((_CALIBRATION_FIGURES, _draw_calibration_figures),) if key not in cache]
    import matplotlib.figure  # noqa: F401 - imported once, before the fork, for both processes

    helper = Background(lambda: [draw(report) for _, draw in wanted])
    if not helper.forked:
        _figures(report)
        return
    try:
        _figures(report)
        _uncertainty_figures(report)
        compile_templates()
    except BaseException:
        helper.close()
        raise
    for (key, _), value in zip(wanted, helper.result()):
        cache.get(key, lambda value=value: value)


def compile_templates() -> None:
    """Have Jinja2 compile every template now (it keeps them for the process), not when a report first
    includes it: while a helper process still draws figures."""
    env = environment()
    for name in env.list_templates(extensions=["j2"]):
        env.get_template(name)


def cross_cycle_names(result: AssessmentResult) -> list[str]:
    """Schedules compared across cycles: every candidate (not a baseline of any cycle) present on two or more."""
    baselines = {c.baseline for c in result.cycles.values()}
    names: list[str] = []
    for c in result.cycles.values():
        for name in c.schedules:
            if name not in baselines and name not in names:
                names.append(name)
    return [n for n in names if sum(n in c.schedules for c in result.cycles.values()) >= 2]


def _figures(report) -> dict:
    """The figures, drawn once per run and shared by the HTML and PDF writers."""
    def draw():
        with report.progress.step("figures"):
            return figure_set(report)

    return report.cache.get(_FIGURES, draw)


def reproduce_command(report) -> str:
    return "gsi-assess " + shlex.quote(report.dossier.path.name)


def render_html(report, *, for_pdf: bool = False, manifest: dict | None = None, signer=None) -> str:
    """The report as HTML text; ``report`` is a :class:`~gsi_assess.contract.ReportInput`."""
    result = report.result
    draw_figures(report)  # first: the templates are compiled while its helper draws
    template = environment().get_template("report.html.j2")
    css = (data_dir("templates") / "report.css").read_text(encoding="utf-8")
    return template.render(
        r=result,
        css=Markup(css),
        figures=_figures(report),
        cross_names=cross_cycle_names(result),
        calibration_figures=_calibration_figures(report),
        unc_figures=_uncertainty_figures(report),
        command=reproduce_command(report),
        for_pdf=for_pdf,
        manifest=manifest,
        signer=None if signer is None else {"subject": signer.common_name, "test": signer.is_test},
        signing=report.signer is not None,
        gear_count=report.vehicle.gear_count,
    )


def write_html(report, staging: Path) -> list[str]:
    (staging / REPORT_FILE).write_text(render_html(report), encoding="utf-8")
    return [REPORT_FILE]
