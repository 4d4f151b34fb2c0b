"""Figures for the reports, as deterministic SVG text.

Colours and line styles are chosen to survive black-and-white printing.

Charts on linear axes (speed trace, gears, engine speed, fuel per phase, BSFC map, Pareto front,
validation, cumulative fuel, saving against compliance, and the calibration's fuel against force and
fuel at constant speed) are written directly by :mod:`.svgplot`, in the report's style and with
matplotlib's tick placement, at a small fraction of matplotlib's cost per axes and tick; the others
(the calibration's BSFC map, cross-cycle and interval figures) are drawn by matplotlib.

What a matplotlib figure costs is mostly matplotlib's work per artist and the PDF renderer's work
per SVG element, so those figures are kept lean: each is drawn once per run (the writers share
them), in one pass (margins are set per figure instead of a second, measuring
``bbox_inches="tight"`` pass), on a figure pyplot does not manage (nothing to clear or close
afterwards: clearing a figure re-creates every axis it had), traces longer than the figure can
show are thinned to the extremes of each display column (:func:`display_trace`), dense point
clouds are rasterised, lines and text stay vector, and the SVG is written with the same drawing in
fewer, simpler elements (:func:`lean_svg`)."""

from __future__ import annotations

import base64
import hashlib
import io
import re

import numpy as np
from markupsafe import Markup, escape

from ..errors import clean_text
from ..units import m_s_to_kmh, rad_s_to_rpm

DISPLAY_COLUMNS = 2000
"""Columns a full-width trace is thinned to (:func:`display_trace`): 0.09 mm each across the
report's 180 mm text width, finer than print or screen resolves at that size."""

MARGINS_IN = {"left": 0.75, "right": 0.15, "bottom": 0.5, "top": 0.15}
"""Default space around the plot area [in] for tick labels and axis labels."""

STYLES = [
    {"color": "#000000", "linestyle": "-"},
    {"color": "#1f5fa8", "linestyle": "--"},
    {"color": "#c0392b", "linestyle": "-."},
    {"color": "#2e8b57", "linestyle": ":"},
    {"color": "#7f4fa0", "linestyle": (0, (5, 1, 1, 1))},
    {"color": "#8c6d1f", "linestyle": (0, (1, 1))},
]


STYLE = {
    "svg.hashsalt": "gsi-assess",  # stable element ids → byte-identical SVG
    "svg.fonttype": "none",  # text as <text>: far fewer nodes for renderers than glyph paths
    "font.size": 9,
    "font.family": "DejaVu Sans",
    "axes.grid": True,
    "grid.alpha": 0.3,
    "text.parse_math": False,  # labels carry user names: a '$' must never start mathtext
}
"""matplotlib settings of every report figure."""


def subplots(nrows: int = 1, ncols: int = 1, *, figsize: tuple[float, float], **kwargs):
    """A new figure [in] and its axes (as ``Figure.subplots`` returns them), in the report's :data:`STYLE`.

    The figure is not registered with pyplot: nothing keeps it alive once its SVG is written, and
    it shares no state with a user's own pyplot figures.
    """
    import matplotlib
    from matplotlib.figure import Figure

    matplotlib.rcParams.update(STYLE)
    fig = Figure(figsize=figsize)
    return fig, fig.subplots(nrows, ncols, **kwargs)


def margins(fig, **inches: float) -> None:
    """Place the plot area with the given space [in] around it (defaults: :data:`MARGINS_IN`)."""
    m = {**MARGINS_IN, **inches}
    width, height = fig.get_size_inches()
    fig.subplots_adjust(left=m["left"] / width, right=1 - m["right"] / width, bottom=m["bottom"] / height,
                        top=1 - m["top"] / height)


def to_svg(fig) -> str:
    """The figure as lean SVG text (:func:`lean_svg`), without the XML prolog (drawn in one pass: see
    :func:`margins`)."""
    buffer = io.StringIO()
    # Dense scatter layers are rasterised (rasterized=True on the artist) at this resolution;
    # lines, axes and text stay vector.
    fig.savefig(buffer, format="svg", metadata={"Date": None, "Creator": None}, dpi=200)
    return lean_svg(buffer.getvalue())


_SVG = "{http://www.w3.org/2000/svg}"
_MATPLOTLIB_RULE = "*{stroke-linejoin: round; stroke-linecap: butt}"
"""The one style sheet matplotlib's SVG carries: a rule for every element."""
_RULE_PROPERTIES = {"stroke-linejoin": "round", "stroke-linecap": "butt"}
_PRESENTATION = frozenset((
    "fill", "fill-opacity", "fill-rule", "clip-rule", "stroke", "stroke-width", "stroke-opacity", "stroke-linecap",
    "stroke-linejoin", "stroke-miterlimit", "stroke-dasharray", "stroke-dashoffset", "opacity", "font-size",
    "font-family", "font-style", "font-weight", "text-anchor"))
"""Style properties that SVG also takes as presentation attributes (the ones matplotlib writes)."""
_CONTAINERS = frozenset(_SVG + tag for tag in ("svg", "g", "defs", "clipPath", "style"))


def lean_svg(text: str) -> str:
    """matplotlib's SVG ``text`` with the same drawing in fewer, simpler elements (no XML prolog).

    A renderer that walks the element tree itself (WeasyPrint draws every element of an SVG image
    in Python) pays per element and per parsed style declaration, and matplotlib writes a ``<g>``
    around every artist and a ``style`` attribute on every shape. Here

    * a ``<g>`` with no attribute but an ``id`` nothing refers to is replaced by its children
      (a group without attributes draws exactly as its children do), and ``<metadata>`` is dropped;
    * every ``style`` attribute becomes presentation attributes (``style="fill: none"`` →
      ``fill="none"``), and matplotlib's one style rule, ``*{stroke-linejoin: round; stroke-linecap:
      butt}``, becomes those two attributes on every element that does not set them itself: the
      same values on the same elements (a rule for ``*`` applies to each element, like an attribute
      of its own; CSS would let the rule win over presentation attributes, so it cannot stay).

    If the SVG carries any other style sheet, or a style declaration that has no presentation
    attribute, the styles are left as they are (groups are still flattened).
    """
    import xml.etree.ElementTree as ET

    # The conventional prefixes (ElementTree would write ns0:, ns1:); attributes without a namespace rule out
    # tostring's default_namespace.
    ET.register_namespace("", _SVG[1:-1])
    ET.register_namespace("xlink", "http://www.w3.org/1999/xlink")
    root = ET.fromstring(text)
    referenced = set(re.findall(r'url\(#([^)]+)\)|href="#([^"]+)"', text))
    referenced = {a or b for a, b in referenced}
    _flatten(root, referenced)
    styles = [el for el in root.iter(_SVG + "style")]
    if all((el.text or "").strip() == _MATPLOTLIB_RULE for el in styles) and _styles_convertible(root):
        for el in root.iter():
            declarations = _declarations(el.attrib.pop("style", ""))
            el.attrib.update(declarations)
            if styles and el.tag not in _CONTAINERS:
                for name, value in _RULE_PROPERTIES.items():
                    el.attrib.setdefault(name, value)
        for parent in root.iter():
            parent[:] = [el for el in parent if el.tag != _SVG + "style"]
        for parent in root.iter():  # a <defs> left empty by the removed rule
            parent[:] = [el for el in parent if not (el.tag == _SVG + "defs" and len(el) == 0)]
    return ET.tostring(root, encoding="unicode")


def _flatten(element, referenced: set[str]) -> None:
    children = []
    for child in element:
        _flatten(child, referenced)
        if child.tag == _SVG + "metadata":
            continue
        if child.tag == _SVG + "g" and set(child.attrib) <= {"id"} and child.get("id") not in referenced:
            children.extend(child)
        else:
            children.append(child)
    element[:] = children


def _declarations(style: str) -> dict[str, str]:
    out = {}
    for declaration in style.split(";"):
        if declaration.strip():
            name, _, value = declaration.partition(":")
            out[name.strip()] = value.strip()
    return out


def _styles_convertible(root) -> bool:
    return all(name in _PRESENTATION for el in root.iter() for name in _declarations(el.get("style", "")))


def svg_img(svg: str, alt: str) -> Markup:
    """An SVG figure as an <img> with a data: URI: renderers treat it as one image, not as thousands of
    styled DOM nodes (WeasyPrint styles inline SVG through the whole HTML cascade, which is slow)."""
    data = base64.b64encode(svg.encode("utf-8")).decode("ascii")
    return Markup(f'<img class="figure" alt="{escape(clean_text(alt))}" src="data:image/svg+xml;base64,{data}">')


def display_trace(x: np.ndarray, *ys: np.ndarray, columns: int = DISPLAY_COLUMNS) -> tuple[np.ndarray, ...]:
    """``x`` and ``ys`` thinned to what a figure ``columns`` wide can show, keeping every extreme.

    ``x`` rises (time). The x range is cut into ``columns`` equal columns; of each column the first
    and last sample and, for every y, the samples of its minimum and maximum are kept, in order
    (the "M4" rule: a line through them covers the same pixels as the line through all samples).
    Traces with at most four samples per column are returned unchanged.
    """
    x = np.asarray(x)
    n = len(x)
    if n <= 4 * columns or n < 2:
        return (x, *ys)
    span = float(x[-1] - x[0]) or 1.0
    col = np.minimum(((x - x[0]) / span * columns).astype(np.int64), columns - 1)
    starts = np.flatnonzero(np.r_[True, col[1:] != col[:-1]])
    keep = [starts, np.r_[starts[1:] - 1, n - 1]]
    for y in ys:
        y = np.asarray(y, dtype=float)
        keep.append(starts + _segment_arg(y, starts, np.fmin))
        keep.append(starts + _segment_arg(y, starts, np.fmax))
    index = np.unique(np.concatenate(keep))
    return (x[index], *(np.asarray(y)[index] for y in ys))


def _segment_arg(y: np.ndarray, starts: np.ndarray, op) -> np.ndarray:
    """Offset of the first sample equal to each segment's ``op`` (min or max), segments from ``starts``."""
    extreme = op.reduceat(y, starts)
    lengths = np.diff(np.r_[starts, len(y)])
    hit = np.flatnonzero(y == np.repeat(extreme, lengths))
    seg = np.searchsorted(starts, hit, side="right") - 1
    segments, first_hit = np.unique(seg, return_index=True)  # hits are in order: the first of each segment
    first = starts.copy()
    first[segments] = hit[first_hit]
    return first - starts


_CYCLE_FIGURES: dict[str, str] = {}
"""Speed-trace figures drawn in this process, by a digest of what they show (a fleet draws the same
cycle for every vehicle)."""


def cycle_figure(cycle) -> str:
    """Speed trace with its phases (the study's Figure 1)."""
    digest = hashlib.sha256(np.ascontiguousarray(cycle.time_s, dtype=float).tobytes()
                            + np.ascontiguousarray(cycle.speed_m_s, dtype=float).tobytes()
                            + repr([(p.start_s, p.end_s, p.label or p.name) for p in cycle.phases]).encode()
                            ).hexdigest()
    if digest not in _CYCLE_FIGURES:
        if len(_CYCLE_FIGURES) >= 16:
            _CYCLE_FIGURES.clear()
        _CYCLE_FIGURES[digest] = _draw_cycle(cycle)
    return _CYCLE_FIGURES[digest]


def _draw_cycle(cycle) -> str:
    from . import svgplot

    fig = svgplot.Figure(7.2, 2.6)
    ax = fig.add_axes(**{**MARGINS_IN, "left": 0.6, "top": 0.3})
    for k, phase in enumerate(cycle.phases):
        if k % 2 == 1:
            ax.vspan(phase.start_s, phase.end_s, color="0.9")
        ax.text((phase.start_s + phase.end_s) / 2, 1.02, phase.label or phase.name, ha="center", va="bottom",
                y_axes=True, size=8)
    ax.line(*display_trace(cycle.time_s, m_s_to_kmh(cycle.speed_m_s)), color="black", linewidth=0.8)
    ax.xlabel, ax.ylabel = "time [s]", "speed [km/h]"
    ax.xlim = [0, cycle.duration_s]
    ax.ylim = [0, None]
    return fig.svg()


def _line_style(k: int) -> dict:
    """The ``k``-th of :data:`STYLES` as :meth:`svgplot.Axes.line` arguments."""
    style = STYLES[k % len(STYLES)]
    return {"color": style["color"], "linestyle": style["linestyle"]}


def gear_figure(traces: dict, window_s: tuple[float, float]) -> str:
    """Gear engaged per schedule over a time window (the study's Figure 5), with the road speed in grey."""
    from . import svgplot

    names = list(traces)
    fig = svgplot.Figure(7.2, 1.0 + 0.9 * len(names))
    panels = fig.stacked_axes(len(names), **{**MARGINS_IN, "left": 0.35 + 0.075 * max(map(len, names)),
                                             "right": 0.4, "top": 0.1})
    for k, (ax, name) in enumerate(zip(panels, names)):
        tr = traces[name]
        t = tr["time_s"]
        mask = (t >= window_s[0]) & (t < window_s[1])
        ax.line(*display_trace(t[mask], tr["gear"][mask]), step=True, linewidth=1.0, **_line_style(k))
        ax.ylabel, ax.ylabel_horizontal = name, True
        top = int(np.max(tr["gear"])) if len(tr["gear"]) else 1
        ax.yticks = (range(0, top + 1), None)
        ax.ylim = [-0.3, top + 0.3]
        speed_ax = ax.twin()
        speed_ax.line(*display_trace(t[mask], m_s_to_kmh(tr["speed_m_s"][mask])), color="0.6", linewidth=0.6)
        speed_ax.ylim = [0, None]
        speed_ax.tick_size, speed_ax.tick_color = 7, svgplot.grey("0.4")
    panels[-1].xlabel = "time [s]  (grey: speed [km/h], right axis; gear 0 = no gear engaged)"
    return fig.svg()


def engine_speed_figure(traces: dict, window_s: tuple[float, float], idle_rpm: float | None = None) -> str:
    """Engine speed of every schedule over a time window (the study's Figure 9), as the simulation runs it.

    Under traction the trace already holds the slipping clutch's minimum drive speed. Coasting in
    gear at a road speed that would turn the engine below ``idle_rpm``, a driver has the clutch
    open and the engine idles (the simulation counts idle fuel there): it is drawn at idle, so
    that no line shows an engine turning below its idle speed.
    """
    from . import svgplot

    fig = svgplot.Figure(7.2, 2.8)
    ax = fig.add_axes(**MARGINS_IN)
    for k, (name, tr) in enumerate(traces.items()):
        t = tr["time_s"]
        mask = (t >= window_s[0]) & (t < window_s[1])
        rpm = rad_s_to_rpm(tr["engine_speed_rad_s"][mask])
        if idle_rpm is not None:
            rpm = np.maximum(rpm, idle_rpm)
        ax.line(*display_trace(t[mask], rpm), linewidth=1.0, label=name, **_line_style(k))
    ax.xlabel, ax.ylabel = "time [s]", "engine speed [rpm]"
    ax.legend(ncol=len(traces), fontsize=8, loc="upper left")
    return fig.svg()


def fuel_bar_figure(schedules: dict, phases: list) -> str:
    """Fuel per phase for every schedule."""
    from . import svgplot

    names = list(schedules)
    fig = svgplot.Figure(7.2, 2.6)
    ax = fig.add_axes(**{**MARGINS_IN, "left": 0.6, "bottom": 0.35})
    width = 0.8 / max(len(phases), 1)
    hatches = ["", "//", "..", "xx"]
    x = np.arange(len(names))
    highest = 0.0
    for j, phase in enumerate(phases):
        values = [schedules[n].fuel_g[phase.name] for n in names]
        highest = max(highest, *values)
        ax.bars(x + (j - (len(phases) - 1) / 2) * width, values, width, label=phase.label or phase.name,
                color=["0.35", "0.75", "0.55", "0.9"][j % 4], hatch=hatches[j % 4], value_format="%.1f")
    ax.xticks = (x, names)
    # Bars stand on 0; 5 % above the highest, then a quarter more: room for the legend above the bars.
    ax.ylim = [0, highest * 1.05 * 1.25]
    ax.ylabel = "fuel [g]"
    ax.legend(fontsize=8, loc="upper center", ncol=len(phases))
    return fig.svg()


def pareto_figure(fronts: list[tuple[str, list]], schedules: dict) -> str:
    """Fuel against drivability: the searches' Pareto fronts and the assessed schedules (study Figure 11).

    :param fronts: (strategy name, its Pareto points: objects with ``fuel_g`` [g] and ``mean_reserve_Nm`` [N·m]).
    """
    from . import svgplot

    fig = svgplot.Figure(7.2, 3.4)
    ax = fig.add_axes(**{**MARGINS_IN, "left": 0.7})
    markers = {"grid": ("-", "o", "0.2"), "genetic": ("--", "^", "#1f5fa8")}
    for strategy, pareto in fronts:
        if pareto:
            line, marker, colour = markers.get(strategy, ("-", "o", "0.5"))
            ax.line([p.fuel_g["total"] for p in pareto], [p.mean_reserve_Nm for p in pareto], linestyle=line,
                    marker=marker, markersize=2.5, linewidth=0.8, color=colour, label=f"Pareto front ({strategy})")
    flagged = False
    for name, s in schedules.items():
        if s.torque_reserve.mean_Nm is None:
            continue
        # A schedule that misses the constraints (infeasible samples, too low a post-upshift speed) is
        # drawn in red with a cross, and named so in the legend: it is not a candidate.
        fails = not s.meets_constraints
        x, y = s.fuel_g["total"], s.torque_reserve.mean_Nm
        ax.points(x, y, marker="X" if fails else ("s" if s.origin == "search" else "D"),
                  markersize=7 if fails else 6, face="#c0392b" if fails else "white",
                  edge="#c0392b" if fails else "black",
                  label="misses the constraints" if fails and not flagged else None)
        flagged = flagged or fails
        # Labels sit below and right of their marker: every assessed schedule lies on or below the front
        # (which rises to the right), so that side is clear of it and of the marker.
        ax.annotate(x, y, name + (" (misses constraints)" if fails else ""), dx_pt=6, dy_pt=-6, ha="left", va="top",
                    size=8, color="#c0392b" if fails else "black")
    ax.margins = (0.05, 0.14)  # room below the lowest marker for its label
    ax.xlabel = "fuel over the cycle [g]"
    ax.ylabel = "mean torque reserve under traction [N·m]"
    ax.legend(fontsize=8, loc="lower right")
    return fig.svg()


def bsfc_figure(model, vehicle, traces: dict, gear: int = 3, every: int = 5) -> str:
    """BSFC map in engine speed × net torque from one gear's surface, full-load curve, and the
    operating points of some schedules (the study's Figures 3 and 10)."""
    omega = np.linspace(vehicle.min_drive_speed_rad_s, vehicle.max_speed_rad_s, 120)
    top = float(np.max(vehicle.full_load.torque_nm))
    torque = np.linspace(top * 0.03, top, 100)
    om, tq = np.meshgrid(omega, torque)
    k = vehicle.engine_speed_per_road_speed(gear)
    force = tq * vehicle.overall_ratio(gear) / vehicle.wheel_radius_m
    fuel = model.fuel_rate_kg_s(gear, om / k, force)
    bsfc = fuel * 3.6e9 / (om * tq)
    bsfc = np.where(tq <= vehicle.full_load(om), bsfc, np.nan)
    from . import svgplot

    fig = svgplot.Figure(7.2, 3.8)
    ax = fig.add_axes(**MARGINS_IN)
    levels = np.unique(np.round(np.nanpercentile(bsfc, [2, 10, 25, 40, 55, 70, 85, 95]), -1))
    ax.contour(rad_s_to_rpm(om), tq, bsfc, levels, color="0.45", linewidth=0.7, label_format="%.0f", label_size=7)
    full_rpm = rad_s_to_rpm(vehicle.full_load.speed_rad_s)
    ax.line(full_rpm, vehicle.full_load.torque_nm, color="black", linewidth=1.2, label="full load")
    styles = [dict(marker="o", face="black", edge="black"), dict(marker="o", face="white", edge="#c0392b"),
              dict(marker="^", face="white", edge="#1f5fa8")]
    for i, (name, tr) in enumerate(traces.items()):
        mask = (tr["gear"] > 0) & (tr["torque_nm"] > 0)
        ax.points(rad_s_to_rpm(tr["engine_speed_rad_s"][mask][::every]), tr["torque_nm"][mask][::every],
                  markersize=2.2, label=name, rasterized=True, **styles[i % len(styles)])
    ax.xlabel, ax.ylabel = "engine speed [rpm]", "net engine torque [N·m]"
    # 5 % of the range beyond the data, except where the map's grid is the data's end: the map fills the
    # axes to its edge (the margin matplotlib keeps around contours).
    grid_low, grid_high = float(rad_s_to_rpm(omega[0])), float(rad_s_to_rpm(omega[-1]))
    low, high = min(grid_low, float(full_rpm.min())), max(grid_high, float(full_rpm.max()))
    pad = svgplot.MARGIN * (high - low)
    ax.xlim = [low if grid_low == low else low - pad, high if grid_high == high else high + pad]
    ax.ylim = [0, top * 1.05]
    ax.legend(fontsize=8, loc="upper right")
    return fig.svg()


def validation_figure(validation: dict) -> str:
    """Measured against simulated total fuel with ±SEM bars and the trendline (study Figure 6)."""
    from . import svgplot

    fig = svgplot.Figure(5.6, 3.6)
    ax = fig.add_axes(**MARGINS_IN)
    start = validation["starts"][0]
    rows = [(name, v["total"]) for name, v in validation["errors"][start].items() if "total" in v]
    xs = [r["simulated_g"] for _, r in rows]
    for name, r in rows:
        sem = r["measured_sem_g"]
        ax.errorbar(r["simulated_g"], r["measured_g"], r["measured_g"] - sem, r["measured_g"] + sem, color="black",
                    marker="D", markersize=4, face="white", capsize=3, linewidth=0.8)
        ax.annotate(r["simulated_g"], r["measured_g"], name, dx_pt=5, dy_pt=-10, ha="left", va="baseline", size=8)
    line = validation.get("trendline")
    if line:
        span = np.linspace(min(xs) - 2, max(xs) + 2, 10)
        ax.line(span, line["a"] * span + line["b"], color="#1f5fa8", linewidth=0.9, linestyle="--",
                label=f"y = {line['a']:.3f}x + {line['b']:.1f} (R² = {line['r2']:.3f})")
        ax.legend(fontsize=8, loc="upper left")
    ax.xlabel, ax.ylabel = "simulated fuel [g]", "measured fuel [g]"
    return fig.svg()


def cumulative_figure(trace: dict, dt_s: float, bags: list[tuple[float, float]], name: str) -> str:
    """Cumulative simulated fuel over the cycle and the measured bag values at the end of each part (Figure 8)."""
    from . import svgplot

    fig = svgplot.Figure(7.2, 2.8)
    ax = fig.add_axes(**{**MARGINS_IN, "left": 0.65})
    cumulative = np.cumsum(trace["fuel_rate_kg_s"]) * dt_s * 1000.0
    ax.line(*display_trace(trace["time_s"] + dt_s, cumulative), color="black", linewidth=1.0,
            label=f"simulated, {name}")
    ax.points([t for t, _ in bags], [g for _, g in bags], marker="o", markersize=6, face="white", edge="#c0392b",
              label=f"measured bags (mean), {name}")
    ax.xlabel, ax.ylabel = "time [s]", "cumulative fuel [g]"
    ax.legend(fontsize=8, loc="upper left")
    return fig.svg()


def cross_cycle_figure(cycles: dict, names: list[str]) -> str:
    """Saving against each cycle's baseline, per cycle and schedule."""
    keys = list(cycles)
    fig, ax = subplots(figsize=(7.2, 3.0))
    margins(fig, left=0.65, bottom=0.75)
    width = 0.8 / max(len(names), 1)
    x = np.arange(len(keys))
    shades = ["0.2", "0.5", "0.75", "0.9", "0.35", "0.6"]
    hatches = ["", "//", "..", "xx", "\\\\", "--"]
    for j, name in enumerate(names):
        values = [cycles[k].schedules[name].saving_pct["total"] if name in cycles[k].schedules else np.nan
                  for k in keys]
        ax.bar(x + (j - (len(names) - 1) / 2) * width, values, width, label=name, color=shades[j % 6],
               hatch=hatches[j % 6], edgecolor="black", linewidth=0.5)
    ax.axhline(0, color="black", linewidth=0.6)
    ax.set_xticks(x, keys, rotation=15, fontsize=8)
    ax.set_ylabel("saving vs the cycle's baseline [%]")
    ax.legend(fontsize=8, ncol=min(len(names), 4))
    return to_svg(fig)
