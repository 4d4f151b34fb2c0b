"""Charts on linear axes (lines, steps, bands, markers, bars, contour lines), written as SVG text directly.

matplotlib builds a Python object for every artist, tick, tick label and grid line of a figure and
then walks them to write its SVG; for a chart of a few lines that fixed cost (tens of milliseconds
per axes) is nearly all a figure costs, and a fleet draws several such charts per vehicle. This
module writes the same kind of chart in one pass over the data: the report's look
(:data:`~gsi_assess.report.figures.STYLE`: DejaVu Sans 9 pt, light grid, black frame, matplotlib's
tick placement, dash patterns, legend layout), as lean SVG (presentation attributes, no groups
but the clipped plot area), text as ``<text>``.

Units: the figure's size and the axes' margins are given in inches [in], everything drawn — line
widths, marker and font sizes, tick lengths, positions on the page — in points [pt] (72 per inch), the
SVG's y axis pointing down as in matplotlib's SVG; data are in the units of the axes they are drawn on.
Axes are placed by their margins [in] like :func:`~gsi_assess.report.figures.margins`; their limits are
the data's range with 5 % added on each side (matplotlib's default margins) unless set; ticks come from
:class:`matplotlib.ticker.MaxNLocator` with the steps and tick density of matplotlib's default locator,
so they are the ticks the same data gets from matplotlib.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np
from markupsafe import escape

from ..errors import clean_text

PT_PER_IN = 72.0
FONT = "DejaVu Sans"
FONT_SIZE = 9.0
TICK_PT = 3.5
"""Length of a tick mark [pt]; tick labels sit as far again beyond it (matplotlib's defaults)."""
LABEL_PAD_PT = 4.0
"""Space between the tick labels and the axis label [pt]."""
CAP_WIDTH_PT = 1.0
"""Line width of an error bar's caps [pt] (matplotlib's, its markers' edge width, whatever the bar's)."""
TITLE_PAD_PT = 6.0
"""Space between the plot area and its title's baseline [pt] (matplotlib's title pad)."""
ASCENT_EM = 0.76
"""Height of a label's digits and capitals above its baseline [em] (DejaVu Sans)."""
DESCENT_EM = 0.24
"""Depth of a label's descenders below its baseline [em] (DejaVu Sans)."""
CENTER_EM = 0.365
"""Offset from a line of digits' vertical centre to its baseline [em]."""
GRID = {"stroke": "#b0b0b0", "stroke-opacity": "0.3", "stroke-width": "0.8", "stroke-linecap": "square"}
DASHES = {"-": None, "--": (3.7, 1.6), "-.": (6.4, 1.6, 1.0, 1.6), ":": (1.0, 1.65)}
"""Dash patterns in units of the line width (matplotlib's, which scales them with the width)."""
MARGIN = 0.05
"""Fraction of the data range added on each side of automatic limits."""
SIMPLIFY_PT = 0.05
"""Largest distance [pt] a drawn line may deviate from the line through all its points (:func:`simplify`):
0.018 mm, below what print (0.04 mm a dot at 600 dpi) or a screen at the page's size can show."""


def grey(level: str | float) -> str:
    """A matplotlib grey level (``"0.6"``: 0 black … 1 white) as an SVG colour; other colours unchanged."""
    try:
        value = float(level)
    except ValueError:
        return str(level)
    return "#{0:02x}{0:02x}{0:02x}".format(round(value * 255))


MISSING_GLYPH_EM = 0.6
"""Width assumed for a character the font has no glyph for [em] (about an average letter's)."""


@functools.lru_cache(maxsize=1024)
def _advance_em(char: str) -> float:
    from matplotlib import font_manager, ft2font

    font = font_manager.get_font(font_manager.findfont(FONT))
    if font.get_char_index(ord(char)) == 0:
        return MISSING_GLYPH_EM
    font.set_size(100.0, 72)
    # matplotlib 3.10 made the load flags an enum (LoadFlags); 3.8 and 3.9 have the plain constant
    no_hinting = ft2font.LoadFlags.NO_HINTING if hasattr(ft2font, "LoadFlags") else ft2font.LOAD_NO_HINTING
    return font.load_char(ord(char), flags=no_hinting).linearHoriAdvance / 65536 / 100.0


def text_width(text: str, size: float) -> float:
    """Width [pt] of ``text`` set in DejaVu Sans at ``size`` [pt] (sum of the glyphs' advances)."""
    return size * sum(_advance_em(c) for c in text)


def _num(value: float) -> str:
    text = f"{value:.2f}".rstrip("0").rstrip(".")
    return "0" if text == "-0" else text


def _attrs(attributes: dict) -> str:
    return "".join(f' {k}="{escape(str(v))}"' for k, v in attributes.items() if v is not None)


def _dash(style, width: float) -> str | None:
    pattern = DASHES[style] if isinstance(style, str) else style[1]
    if pattern is None:
        return None
    return ",".join(_num(d * width) for d in pattern)


def tick_labels(values) -> list[str]:
    """Tick values as labels with as many decimals as the finest of them needs (matplotlib's plain
    format: 0.0, 0.5, 1.0; minus as U+2212)."""
    values = [float(v) for v in values]
    decimals = 0
    while decimals < 6 and any(abs(v - round(v, decimals)) > 1e-9 * max(1.0, abs(v)) for v in values):
        decimals += 1
    out = []
    for v in values:
        text = f"{v:.{decimals}f}"
        if float(text) == 0:
            text = text.lstrip("-")
        out.append(text.replace("-", "\u2212"))
    return out


def auto_ticks(low: float, high: float, length_pt: float, spacing_em: float, size: float = FONT_SIZE) -> np.ndarray:
    """matplotlib's default ticks of a view [low, high] on an axis ``length_pt`` long: as many as fit one
    per ``spacing_em`` tick-label heights (3 along x, 2 along y) of labels ``size`` [pt], at most 9, on steps
    of 1, 2, 2.5 or 5."""
    from matplotlib.ticker import MaxNLocator

    bins = int(np.clip(math.floor(length_pt / (size * spacing_em)), 1, 9))
    ticks = MaxNLocator(nbins=bins, steps=[1, 2, 2.5, 5, 10], min_n_ticks=2).tick_values(low, high)
    tolerance = 1e-10 * (high - low)
    return ticks[(ticks >= low - tolerance) & (ticks <= high + tolerance)]


@dataclass
class _Artist:
    kind: str
    x: np.ndarray
    y: np.ndarray
    style: dict
    label: str | None = None
    extra: dict = field(default_factory=dict)
    zorder: float = 0.0
    """Artists are drawn in order of ``zorder``, those of equal ``zorder`` in the order they were added."""


class Axes:
    """One plot area of a :class:`Figure`: artists in data coordinates, drawn when the figure is written."""

    def __init__(self, figure: "Figure", left: float, top: float, right: float, bottom: float) -> None:
        self.figure = figure
        self.left, self.top, self.right, self.bottom = left, top, right, bottom  # [pt], y down
        self.artists: list[_Artist] = []
        self.xlim: list[float | None] = [None, None]
        self.ylim: list[float | None] = [None, None]
        self.xticks: tuple | None = None
        self.yticks: tuple | None = None
        self.xlabel = self.ylabel = None
        self.ylabel_horizontal = False
        self.grid = True
        self.show_xticklabels = True
        self.side = "left"
        self.tick_size = FONT_SIZE
        self.tick_color = "#000000"
        self.legend_spec: dict | None = None
        self.title: tuple[str, float] | None = None
        """Text centred above the plot area and its size [pt]."""
        self.texts: list[tuple] = []
        self.twins: list[Axes] = []
        self.margins = (MARGIN, MARGIN)
        """Fraction of the data range added on each side of automatic x and y limits."""
        self.sharex: Axes | None = None
        self.shared: list[Axes] = [self]
        """Axes whose x range is this one's (this one first); their data sets it together."""

    # ------------------------------------------------------------------ artists
    def line(self, x, y, *, color="#000000", linewidth=1.0, linestyle="-", label=None, step=False,
             marker=None, markersize=6.0, zorder=0.0) -> None:
        """A line through the points (``step``: holds each value until the next x, matplotlib's ``where="post"``),
        with a ``marker`` (see :func:`marker`) of ``markersize`` [pt] on every point if given."""
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        if marker is not None:
            self.points(x, y, marker=marker, markersize=markersize, face=color, edge=color, zorder=zorder)
            self.artists[-1].kind = "line-points"
        if step and len(x) > 1:
            changes = np.r_[True, y[1:] != y[:-1]]  # a step holds its value: repeats draw nothing
            changes[-1] = True
            x, y = x[changes], y[changes]
            x, y = np.repeat(x, 2)[1:], np.repeat(y, 2)[:-1]
        points = self.artists[-1] if marker is not None else None
        self.artists.insert(len(self.artists) - (points is not None),
                            _Artist("line", x, y, {"color": grey(color), "width": linewidth, "dash": linestyle},
                                    label, {"points": points}, zorder))

    def points(self, x, y, *, marker="o", markersize=6.0, face="#000000", edge="#000000", label=None,
               rasterized=False, edge_width=1.0, alpha=1.0, zorder=0.0) -> None:
        """A marker (see :func:`marker`) of ``markersize`` [pt] at every point, no line, its outline
        ``edge_width`` [pt] wide (0: none), ``alpha`` its opacity; ``rasterized``: drawn as one image at
        :data:`RASTER_DPI` (a dense cloud, whose markers as vectors only cost the renderer)."""
        x, y = np.atleast_1d(np.asarray(x, dtype=float)), np.atleast_1d(np.asarray(y, dtype=float))
        shown = np.isfinite(x) & np.isfinite(y)  # a point without a value is not drawn
        self.artists.append(_Artist("points", x[shown], y[shown],
                                    {"marker": marker, "size": markersize, "face": grey(face), "edge": grey(edge),
                                     "raster": rasterized, "edge_width": edge_width, "alpha": alpha}, label,
                                    zorder=zorder))

    def bars(self, x, heights, width: float, *, color, hatch="", label=None, edgecolor="#000000",
             linewidth=0.5, value_format: str | None = None, value_size=7.0) -> None:
        """Vertical bars from 0 to ``heights``, ``width`` wide in data units, centred on ``x``, filled with
        ``color`` and matplotlib's ``hatch`` pattern in ``edgecolor``; ``value_format`` (``"%.1f"``): each
        bar's value written above it, ``value_size`` [pt]."""
        x = np.atleast_1d(np.asarray(x, dtype=float))
        heights = np.atleast_1d(np.asarray(heights, dtype=float))
        pattern = self.figure.hatch(hatch, grey(color), grey(edgecolor)) if hatch else None
        self.artists.append(_Artist("bars", np.r_[x - width / 2, x + width / 2], np.r_[np.zeros_like(heights), heights],
                                    {"color": grey(color), "edge": grey(edgecolor), "width": linewidth,
                                     "pattern": pattern, "bar_width": width}, label,
                                    {"x": x, "heights": heights, "format": value_format, "size": value_size}))

    def contour(self, x: np.ndarray, y: np.ndarray, z: np.ndarray, levels, *, color="0.45", linewidth=0.7,
                label_format: str | None = "%.0f", label_size=7.0) -> None:
        """Contour lines of ``z`` over the grid ``x`` × ``y`` (2-D, as :func:`numpy.meshgrid` gives them; NaN:
        no value there) at ``levels``, computed by contourpy (matplotlib's contouring), each level labelled
        once per line long enough to hold its label, in a gap of the line (see :func:`_place_label`)."""
        import contourpy

        generator = contourpy.contour_generator(np.asarray(x, dtype=float), np.asarray(y, dtype=float),
                                                np.ma.masked_invalid(np.asarray(z, dtype=float)),
                                                line_type=contourpy.LineType.Separate)
        lines = [(float(level), [ln for ln in generator.lines(level) if len(ln) >= 2]) for level in levels]
        allx = [ln[:, 0] for _, group in lines for ln in group]
        ally = [ln[:, 1] for _, group in lines for ln in group]
        self.artists.append(_Artist("contour", np.concatenate(allx) if allx else np.array([]),
                                    np.concatenate(ally) if ally else np.array([]),
                                    {"color": grey(color), "width": linewidth, "format": label_format,
                                     "size": label_size}, None, {"lines": lines}))

    def annotate(self, x: float, y: float, text: str, *, dx_pt=0.0, dy_pt=0.0, ha="left", va="baseline",
                 size=FONT_SIZE, color="#000000") -> None:
        """Text at (x, y) in data coordinates moved by (dx_pt, dy_pt) [pt] (dy up, as in matplotlib)."""
        self.texts.append((x, y, text, ha, va, size, grey(color), False, False, dx_pt, -dy_pt))

    def band(self, x, low, high, *, color, alpha=1.0, label=None) -> None:
        """The area between two curves over ``x`` (``fill_between``)."""
        x, low, high = (np.asarray(v, dtype=float) for v in (x, low, high))
        shown = np.isfinite(x) & np.isfinite(low) & np.isfinite(high)  # columns without a value are left out
        x, low, high = x[shown], low[shown], high[shown]
        self.artists.append(_Artist("band", np.r_[x, x[::-1]], np.r_[low, high[::-1]],
                                    {"color": grey(color), "alpha": alpha}, label))

    def vspan(self, x0: float, x1: float, *, color) -> None:
        """A full-height stripe from ``x0`` to ``x1`` behind everything else."""
        self.artists.insert(0, _Artist("vspan", np.array([x0, x1], dtype=float), np.array([]),
                                       {"color": grey(color)}))

    def hline(self, y: float, *, color="#000000", linewidth=1.0, linestyle="-", label=None) -> None:
        """A horizontal line across the whole plot area."""
        self.artists.append(_Artist("hline", np.array([]), np.array([float(y)]),
                                    {"color": grey(color), "width": linewidth, "dash": linestyle}, label))

    def errorbar(self, x: float, y: float, low: float, high: float, *, color, marker="s", markersize=5.0,
                 capsize=4.0, linewidth=1.5, label=None, face=None) -> None:
        """A marker at (x, y) with a vertical bar from ``low`` to ``high`` and caps ``capsize`` [pt] wide, in
        ``color`` (the marker filled with ``face`` if given)."""
        self.artists.append(_Artist("errorbar", np.array([x, x], dtype=float), np.array([low, high], dtype=float),
                                    {"color": grey(color), "width": linewidth, "marker": marker,
                                     "size": markersize, "cap": capsize, "face": grey(face or color)}, label,
                                    {"y": float(y)}))

    def text(self, x: float, y: float, text: str, *, ha="center", va="bottom", size=FONT_SIZE, color="#000000",
             x_axes=False, y_axes=False) -> None:
        """Text at (x, y) in data coordinates (``y_axes``/``x_axes``: that coordinate as a fraction of the axes)."""
        self.texts.append((x, y, text, ha, va, size, grey(color), x_axes, y_axes, 0.0, 0.0))

    def legend(self, *, loc="upper left", fontsize=8.0, ncol=1, frameon=True) -> None:
        self.legend_spec = {"loc": loc, "size": fontsize, "ncol": ncol, "frame": frameon}

    def twin(self) -> "Axes":
        """A second y axis on the right over the same plot area and x range (``twinx``): no grid of its own."""
        other = Axes(self.figure, self.left, self.top, self.right, self.bottom)
        other.side, other.grid = "right", False
        self.twins.append(other)
        self._share_x(other)
        return other

    def _share_x(self, other: "Axes") -> None:
        root = self.sharex or self
        other.sharex = root
        root.shared.append(other)

    # ------------------------------------------------------------------ limits and mapping
    def _data_range(self, axis: str) -> tuple[float, float] | None:
        values = []
        members = self.shared if axis == "x" else [self]
        for a in (a for ax in members for a in ax.artists):
            if a.kind == "vspan":
                continue
            if a.kind == "hline":
                if axis == "y":
                    values.append(a.y)
                continue
            data = a.x if axis == "x" else a.y
            if a.kind == "errorbar" and axis == "y":
                data = np.r_[data, a.extra["y"]]
            values.append(data[np.isfinite(data)])
        values = [v for v in values if len(v)]
        if not values:
            return None
        data = np.concatenate(values)
        return float(data.min()), float(data.max())

    def limits(self, axis: str) -> tuple[float, float]:
        if axis == "x" and self.sharex is not None:
            return self.sharex.limits("x")
        fixed = self.xlim if axis == "x" else self.ylim
        if fixed[0] is not None and fixed[1] is not None:
            return float(fixed[0]), float(fixed[1])
        data = self._data_range(axis) or (0.0, 1.0)
        low, high = data
        span = high - low
        if span == 0:
            span = abs(low) * 0.1 or 1.0  # a flat line: matplotlib widens the view around it
            low, high = low - span / 2, high + span / 2
            span = high - low
        margin = self.margins[0 if axis == "x" else 1]
        low, high = low - margin * span, high + margin * span
        return (low if fixed[0] is None else float(fixed[0]), high if fixed[1] is None else float(fixed[1]))

    def _mappers(self):
        x0, x1 = self.limits("x")
        y0, y1 = self.limits("y")
        sx = (self.right - self.left) / (x1 - x0)
        sy = (self.bottom - self.top) / (y1 - y0)
        return (lambda x: self.left + (np.asarray(x, dtype=float) - x0) * sx,
                lambda y: self.bottom - (np.asarray(y, dtype=float) - y0) * sy)

    def ticks(self, axis: str) -> tuple[np.ndarray, list[str]]:
        given = self.xticks if axis == "x" else self.yticks
        if axis == "x" and self.sharex is not None:
            return self.sharex.ticks("x")
        if given is not None:
            values = np.asarray(given[0], dtype=float)
            return values, list(given[1]) if given[1] is not None else tick_labels(values)
        low, high = self.limits(axis)
        length = self.right - self.left if axis == "x" else self.bottom - self.top
        values = auto_ticks(low, high, length, 3.0 if axis == "x" else 2.0, self.tick_size)
        return values, tick_labels(values)

    # ------------------------------------------------------------------ writing
    def _write(self, out: list[str], clip_id: str) -> None:
        fx, fy = self._mappers()
        xt, xl = self.ticks("x")
        yt, yl = self.ticks("y")
        x0, x1 = self.limits("x")
        y0, y1 = self.limits("y")
        xt_in = [(float(fx(v)), s) for v, s in zip(xt, xl) if _within(v, x0, x1)]
        yt_in = [(float(fy(v)), s) for v, s in zip(yt, yl) if _within(v, y0, y1)]
        if self.side == "left":
            out.append(f'<path d="M {_num(self.left)} {_num(self.bottom)} H {_num(self.right)} V {_num(self.top)} '
                       f'H {_num(self.left)} Z" fill="#ffffff"/>')
        if self.grid:
            for px, _ in xt_in:
                out.append(f'<path d="M {_num(px)} {_num(self.bottom)} V {_num(self.top)}" fill="none"'
                           f'{_attrs(GRID)}/>')
            for py, _ in yt_in:
                out.append(f'<path d="M {_num(self.left)} {_num(py)} H {_num(self.right)}" fill="none"'
                           f'{_attrs(GRID)}/>')
        out.append(f'<g clip-path="url(#{clip_id})">')
        raster: list[tuple] = []  # consecutive rasterised clouds share one image
        for a in sorted(self.artists, key=lambda a: a.zorder):
            if a.kind == "points" and a.style["raster"]:
                s = a.style
                raster.append((s["marker"], fx(a.x), fy(a.y), s["size"], s["face"], s["edge"], s["edge_width"],
                               s["alpha"]))
                continue
            if raster:
                out.append(raster_markers(raster, (self.left, self.top, self.right, self.bottom)))
                raster = []
            out.append(self._artist(a, fx, fy))
        if raster:
            out.append(raster_markers(raster, (self.left, self.top, self.right, self.bottom)))
        out.append("</g>")
        self._frame(out)
        self._tick_marks(out, xt_in, yt_in)
        for (x, y, text, ha, va, size, color, x_axes, y_axes, dx, dy) in self.texts:
            px = (self.left + x * (self.right - self.left) if x_axes else float(fx(x))) + dx
            py = (self.bottom - y * (self.bottom - self.top) if y_axes else float(fy(y))) + dy
            out.append(_text(px, py, text, ha=ha, va=va, size=size, color=color))
        if self.title is not None:
            out.append(_text((self.left + self.right) / 2, self.top - TITLE_PAD_PT, self.title[0], ha="center",
                             va="baseline", size=self.title[1]))
        if self.legend_spec is not None:
            self._legend(out)

    def _artist(self, a: _Artist, fx, fy) -> str:
        s = a.style
        if a.kind == "line":
            return _polyline(fx(a.x), fy(a.y), s["color"], s["width"], s["dash"])
        if a.kind in ("points", "line-points"):
            return markers(s["marker"], fx(a.x), fy(a.y), s["size"], face=s["face"], edge=s["edge"],
                           edge_width=s["edge_width"], alpha=s["alpha"])
        if a.kind == "bars":
            out = []
            for x, h in zip(a.extra["x"], a.extra["heights"]):
                left, right = (float(v) for v in fx([x - s["bar_width"] / 2, x + s["bar_width"] / 2]))
                top, base = (float(v) for v in fy([h, 0.0]))
                out.append(_bar(left, min(top, base), right - left, abs(base - top), s))
                if a.extra["format"]:
                    out.append(_text((left + right) / 2, min(top, base), a.extra["format"] % h, ha="center",
                                     va="bottom", size=a.extra["size"]))
            return "".join(out)
        if a.kind == "contour":
            return self._contour(a, fx, fy)
        if a.kind == "band":
            d = path_data(fx(a.x), fy(a.y), close=True)
            return f'<path d="{d}" fill="{s["color"]}" fill-opacity="{_num(s["alpha"])}" stroke="none"/>'
        if a.kind == "vspan":
            left, right = fx(a.x)
            return (f'<path d="M {_num(left)} {_num(self.bottom)} H {_num(right)} V {_num(self.top)} '
                    f'H {_num(left)} Z" fill="{s["color"]}"/>')
        if a.kind == "hline":
            py = float(fy(a.y[0]))
            return _polyline(np.array([self.left, self.right]), np.array([py, py]), s["color"], s["width"], s["dash"])
        if a.kind == "errorbar":
            px = float(fx(a.x[0]))
            lo, hi = (float(v) for v in fy(a.y))
            half = s["cap"] / 2
            bar = (f'<path d="M {_num(px)} {_num(lo)} V {_num(hi)}" fill="none" stroke="{s["color"]}" '
                   f'stroke-width="{_num(s["width"])}"/>'
                   f'<path d="M {_num(px - half)} {_num(lo)} H {_num(px + half)} M {_num(px - half)} {_num(hi)} '
                   f'H {_num(px + half)}" fill="none" stroke="{s["color"]}" stroke-width="{_num(CAP_WIDTH_PT)}"/>')
            return bar + marker(s["marker"], px, float(fy(a.extra["y"])), s["size"], face=s["face"], edge=s["color"])
        raise ValueError(f"unknown artist {a.kind!r}")

    def _contour(self, a: _Artist, fx, fy) -> str:
        s = a.style
        out, placed = [], []
        for level, group in a.extra["lines"]:
            label = s["format"] % level if s["format"] else None
            width = text_width(label, s["size"]) if label else 0.0
            pieces = []
            for line in group:
                px, py = fx(line[:, 0]), fy(line[:, 1])
                spot = _place_label(px, py, width, placed, (self.left, self.top, self.right, self.bottom)) \
                    if label else None
                if spot is None:
                    pieces.append((px, py))
                    continue
                (x, y, angle), kept = spot
                placed.append((x, y, width))
                pieces += kept
                out.append(_text(x, y, label, ha="center", va="center", size=s["size"], color=s["color"],
                                 angle=angle))
            paths = [path_data(*simplify(px, py)) for px, py in pieces if len(px) >= 2]
            if paths:
                out.insert(0, f'<path d="{"".join(paths)}" fill="none" stroke="{s["color"]}" '
                              f'stroke-width="{_num(s["width"])}" stroke-linejoin="round" stroke-linecap="butt"/>')
        return "".join(out)

    def _frame(self, out: list[str]) -> None:
        if self.side == "left":
            out.append(f'<path d="M {_num(self.left)} {_num(self.bottom)} H {_num(self.right)} V {_num(self.top)} '
                       f'H {_num(self.left)} Z" fill="none" stroke="#000000" stroke-width="0.8" '
                       f'stroke-linejoin="miter" stroke-linecap="square"/>')

    def _tick_marks(self, out: list[str], xt_in, yt_in) -> None:
        marks = []
        if self.side == "left":
            marks += [f"M {_num(px)} {_num(self.bottom)} v {_num(TICK_PT)}" for px, _ in xt_in]
            marks += [f"M {_num(self.left)} {_num(py)} h {_num(-TICK_PT)}" for py, _ in yt_in]
        else:
            marks += [f"M {_num(self.right)} {_num(py)} h {_num(TICK_PT)}" for py, _ in yt_in]
        if marks:
            out.append(f'<path d="{" ".join(marks)}" fill="none" stroke="{self.tick_color}" stroke-width="0.8"/>')
        size = self.tick_size
        if self.side == "left" and self.show_xticklabels:
            for px, label in xt_in:
                out.append(_text(px, self.bottom + 2 * TICK_PT, label, ha="center", va="top", size=size,
                                 color=self.tick_color))
        y_label_x = self.left - 2 * TICK_PT if self.side == "left" else self.right + 2 * TICK_PT
        for py, label in yt_in:
            out.append(_text(y_label_x, py, label, ha="right" if self.side == "left" else "left", va="center",
                             size=size, color=self.tick_color))
        widest = max((text_width(label, size) for _, label in yt_in), default=0.0)
        if self.xlabel and self.side == "left":
            top = self.bottom + 2 * TICK_PT + (ASCENT_EM + DESCENT_EM) * size * self.show_xticklabels + LABEL_PAD_PT
            out.append(_text((self.left + self.right) / 2, top, self.xlabel, ha="center", va="top"))
        if self.ylabel:
            if self.ylabel_horizontal:
                out.append(_text(self.left - 2 * TICK_PT - widest - LABEL_PAD_PT, (self.top + self.bottom) / 2,
                                 self.ylabel, ha="right", va="center"))
            else:
                x = self.left - 2 * TICK_PT - widest - LABEL_PAD_PT - DESCENT_EM * FONT_SIZE
                out.append(_text(x, (self.top + self.bottom) / 2, self.ylabel, ha="center", va="baseline",
                                 rotate=True))

    def _legend(self, out: list[str]) -> None:
        spec = self.legend_spec
        entries = [a for a in self.artists if a.label]
        if not entries:
            return
        em = spec["size"]
        ncol = max(1, min(spec["ncol"], len(entries)))
        rows = math.ceil(len(entries) / ncol)
        columns = [entries[c * rows:(c + 1) * rows] for c in range(ncol)]
        handle = 2.0 * em
        row_h = (ASCENT_EM + DESCENT_EM) * em
        widths = [handle + 0.8 * em + max(text_width(a.label, em) for a in col) for col in columns]
        width = sum(widths) + 2.0 * em * (ncol - 1) + 2 * 0.4 * em
        height = rows * row_h + (rows - 1) * 0.5 * em + 2 * 0.4 * em
        pad = 0.5 * em
        vertical, _, horizontal = spec["loc"].partition(" ")
        if not horizontal:
            vertical, horizontal = "center", vertical
        left = {"left": self.left + pad, "right": self.right - pad - width,
                "center": (self.left + self.right - width) / 2}[horizontal]
        top = {"upper": self.top + pad, "lower": self.bottom - pad - height,
               "center": (self.top + self.bottom - height) / 2}[vertical]
        if spec["frame"]:
            out.append(f'<rect x="{_num(left)}" y="{_num(top)}" width="{_num(width)}" height="{_num(height)}" '
                       f'rx="{_num(0.2 * em)}" fill="#ffffff" fill-opacity="0.8" stroke="#cccccc" '
                       f'stroke-opacity="0.8" stroke-width="1"/>')
        x = left + 0.4 * em
        for col, col_width in zip(columns, widths):
            y = top + 0.4 * em
            for a in col:
                middle = y + row_h / 2
                out.append(_legend_handle(a, x, middle, handle, em))
                if a.kind == "line" and a.extra.get("points") is not None:
                    out.append(_legend_handle(a.extra["points"], x, middle, handle, em))
                out.append(_text(x + handle + 0.8 * em, middle, a.label, ha="left", va="center", size=em))
                y += row_h + 0.5 * em
            x += col_width + 2.0 * em


def _within(value: float, low: float, high: float) -> bool:
    """Whether a tick at ``value`` lies in the view [low, high] (its ends within rounding)."""
    return low <= value <= high or math.isclose(value, low) or math.isclose(value, high)


def _legend_handle(a: _Artist, x: float, middle: float, length: float, em: float, line: _Artist | None = None) -> str:
    s = a.style
    if a.kind == "bars":
        return _bar(x, middle - 0.35 * em, length, 0.7 * em, s)
    if a.kind in ("points", "line-points"):
        return marker(s["marker"], x + length / 2, middle, s["size"], face=s["face"], edge=s["edge"],
                      edge_width=s["edge_width"], alpha=s["alpha"])
    if a.kind in ("line", "hline"):
        return _polyline(np.array([x, x + length]), np.array([middle, middle]), s["color"], s["width"], s["dash"])
    if a.kind == "band":
        return (f'<rect x="{_num(x)}" y="{_num(middle - 0.35 * em)}" width="{_num(length)}" height="{_num(0.7 * em)}" '
                f'fill="{s["color"]}" fill-opacity="{_num(s["alpha"])}"/>')
    if a.kind == "errorbar":
        c = x + length / 2
        half = s["cap"] / 2
        return (f'<path d="M {_num(c)} {_num(middle - 0.35 * em)} V {_num(middle + 0.35 * em)} '
                f'M {_num(c - half)} {_num(middle - 0.35 * em)} H {_num(c + half)} '
                f'M {_num(c - half)} {_num(middle + 0.35 * em)} H {_num(c + half)}" fill="none" '
                f'stroke="{s["color"]}" stroke-width="{_num(s["width"])}"/>'
                + marker(s["marker"], c, middle, s["size"], face=s["face"], edge=s["color"]))
    return ""


def simplify(px: np.ndarray, py: np.ndarray, tolerance: float = SIMPLIFY_PT) -> tuple[np.ndarray, np.ndarray]:
    """The polyline through (px, py) [pt] with the points it can do without: none of the left-out points lies
    farther than ``tolerance`` [pt] from the line through the kept ones (Ramer–Douglas–Peucker: a chord is
    split at its farthest point until every point is within the tolerance of its chord)."""
    n = len(px)
    if n < 3:
        return px, py
    keep = np.zeros(n, dtype=bool)
    keep[[0, n - 1]] = True
    stack = [(0, n - 1)]
    while stack:
        i, j = stack.pop()
        if j - i < 2:
            continue
        dx, dy = px[j] - px[i], py[j] - py[i]
        length = math.hypot(dx, dy)
        x, y = px[i + 1:j] - px[i], py[i + 1:j] - py[i]
        if length > 0:
            distance = np.abs(x * dy - y * dx) / length
        else:
            distance = np.hypot(x, y)
        k = int(np.argmax(distance))
        if distance[k] > tolerance:
            keep[i + 1 + k] = True
            stack += [(i, i + 1 + k), (i + 1 + k, j)]
    return px[keep], py[keep]


def path_data(px: np.ndarray, py: np.ndarray, close: bool = False) -> str:
    """SVG path data through the points [pt], to 0.01 pt."""
    coords = np.column_stack([px, py]).ravel().tolist()
    return "M" + ("%.2f %.2fL" * len(px) % tuple(coords))[:-1] + ("Z" if close else "")


LABEL_GAP_PT = 5.0
"""Space left free on each side of a contour label along its line [pt]."""


def _place_label(px: np.ndarray, py: np.ndarray, width: float, placed: list, box: tuple[float, float, float, float]):
    """Where a contour line [pt] holds a label ``width`` [pt] wide: ((x, y, angle [deg]), the line's pieces
    left beside the gap), or None if it is too short for one.

    The label sits at the centre of the straightest stretch of the line one label (plus its gaps) long,
    inside the plot area ``box`` (left, top, right, bottom) and at least one label width plus a gap from every
    label ``placed`` so far (the straightest stretch if none is that far); the line is cut open around it.
    """
    step = np.hypot(np.diff(px), np.diff(py))
    arc = np.r_[0.0, np.cumsum(step)]
    span = width + 2 * LABEL_GAP_PT
    if arc[-1] < 1.2 * span or width <= 0:
        return None
    centres = np.arange(span / 2, arc[-1] - span / 2 + 1e-9, max(span / 4, 1.0))
    cx, cy = np.interp(centres, arc, px), np.interp(centres, arc, py)
    ax0, ay0 = np.interp(centres - span / 2, arc, px), np.interp(centres - span / 2, arc, py)
    ax1, ay1 = np.interp(centres + span / 2, arc, px), np.interp(centres + span / 2, arc, py)
    # Straightness: how far the middle of the stretch lies from its chord, relative to the chord's length.
    chord = np.hypot(ax1 - ax0, ay1 - ay0)
    bend = np.abs((cx - ax0) * (ay1 - ay0) - (cy - ay0) * (ax1 - ax0)) / np.maximum(chord, 1e-9) ** 2
    left, top, right, bottom = box
    inside = (np.minimum(ax0, ax1) >= left) & (np.maximum(ax0, ax1) <= right) & \
             (np.minimum(ay0, ay1) >= top) & (np.maximum(ay0, ay1) <= bottom)
    clear = np.ones(len(centres), dtype=bool)
    for x, y, w in placed:
        clear &= np.hypot(cx - x, cy - y) >= (w + width) / 2 + LABEL_GAP_PT
    if not inside.any():
        return None
    order = np.lexsort((bend, ~(inside & clear)))  # clear and inside first, then the straightest
    k = int(order[0])
    angle = math.degrees(math.atan2(ay1[k] - ay0[k], ax1[k] - ax0[k]))
    if angle > 90:
        angle -= 180
    elif angle <= -90:
        angle += 180
    start, end = centres[k] - span / 2, centres[k] + span / 2
    before = arc < start
    after = arc > end
    kept = []
    if before.any():
        kept.append((np.r_[px[before], ax0[k]], np.r_[py[before], ay0[k]]))
    if after.any():
        kept.append((np.r_[ax1[k], px[after]], np.r_[ay1[k], py[after]]))
    return (float(cx[k]), float(cy[k]), angle), kept


def _bar(x: float, y: float, width: float, height: float, style: dict) -> str:
    box = f'x="{_num(x)}" y="{_num(y)}" width="{_num(width)}" height="{_num(height)}"'
    fill = f"url(#{style['pattern']})" if style["pattern"] else style["color"]
    return f'<rect {box} fill="{fill}" stroke="{style["edge"]}" stroke-width="{_num(style["width"])}"/>'


def _hatch_tile(hatch: str, face: str, edge: str, pattern_id: str) -> str:
    """An SVG pattern of matplotlib's ``hatch`` (its own path, :func:`matplotlib.hatch.get_path`, at the
    density matplotlib draws: a 72 pt tile) in ``edge`` over ``face``."""
    from matplotlib.hatch import get_path
    from matplotlib.path import Path

    letters = {Path.MOVETO: "M", Path.LINETO: "L", Path.CURVE3: "Q", Path.CURVE4: "C", Path.CLOSEPOLY: "Z"}
    d = []
    for vertices, code in get_path(hatch, 6).iter_segments(simplify=False, curves=True):
        if code == Path.CLOSEPOLY:
            d.append("Z")
            continue
        points = np.asarray(vertices, dtype=float).reshape(-1, 2)
        d.append(letters[code] + " ".join(f"{x * PT_PER_IN:.2f} {(1 - y) * PT_PER_IN:.2f}" for x, y in points))
    tile = _num(PT_PER_IN)
    return (f'<pattern id="{pattern_id}" patternUnits="userSpaceOnUse" x="0" y="0" width="{tile}" height="{tile}">'
            f'<rect x="0" y="0" width="{_num(PT_PER_IN + 1)}" height="{_num(PT_PER_IN + 1)}" fill="{face}"/>'
            f'<path d="{"".join(d)}" fill="{edge}" stroke="{edge}" stroke-width="1" stroke-linecap="butt" '
            f'stroke-linejoin="miter"/></pattern>')


def _polyline(px: np.ndarray, py: np.ndarray, color: str, width: float, style) -> str:
    """The line through the points [pt], broken where a point is not finite (as matplotlib breaks it at NaN)."""
    px, py = np.asarray(px, dtype=float), np.asarray(py, dtype=float)
    finite = np.isfinite(px) & np.isfinite(py)
    edges = np.flatnonzero(np.diff(np.r_[False, finite, False].astype(np.int8)))
    d = "".join(path_data(*simplify(px[a:b], py[a:b])) for a, b in zip(edges[::2], edges[1::2]) if b - a >= 2)
    if not d:
        return ""
    dash = _dash(style, width)
    return (f'<path d="{d}" fill="none" stroke="{color}" stroke-width="{_num(width)}"'
            f'{_attrs({"stroke-dasharray": dash})} stroke-linejoin="round" stroke-linecap="butt"/>')


_X = ((0.25, 0), (0.5, 0.25), (0.75, 0), (1, 0.25), (0.75, 0.5), (1, 0.75), (0.75, 1), (0.5, 0.75), (0.25, 1),
      (0, 0.75), (0.25, 0.5), (0, 0.25))
"""matplotlib's filled ``X`` marker in a unit square."""
_SHAPES = {
    "s": ((-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)),
    "D": ((0, -math.sqrt(0.5)), (math.sqrt(0.5), 0), (0, math.sqrt(0.5)), (-math.sqrt(0.5), 0)),
    "^": ((0, -0.5), (0.5, 0.5), (-0.5, 0.5)),
    "X": tuple((a - 0.5, b - 0.5) for a, b in _X),
}
"""Marker outlines per unit of marker size, y down (``o``, a circle of diameter 1, is drawn as arcs)."""


def _marker_outline(kind: str, x: float, y: float, size: float) -> str:
    if kind == "o":
        r = size / 2
        return (f"M{x - r:.2f} {y:.2f}a{r:.2f} {r:.2f} 0 1 0 {2 * r:.2f} 0"
                f"a{r:.2f} {r:.2f} 0 1 0 {-2 * r:.2f} 0Z")
    return "M" + "L".join(f"{x + dx * size:.2f} {y + dy * size:.2f}" for dx, dy in _SHAPES[kind]) + "Z"


def markers(kind: str, px, py, size: float, *, face: str, edge: str, edge_width: float = 1.0,
            alpha: float = 1.0) -> str:
    """Markers of matplotlib's ``kind`` (``o``, ``s``, ``D``, ``^``, ``X``) and ``size`` [pt] centred at the
    points [pt], as one path element; a point repeated (to the 0.01 pt written) is drawn once."""
    centres = np.column_stack([np.atleast_1d(px), np.atleast_1d(py)]).round(2)  # as written: to 0.01 pt
    if len(centres) > 1:
        # A marker drawn again where it already is changes nothing but the order: each position is drawn once,
        # in the place of its last drawing, so every pixel shows the marker drawn last over it, as before.
        _, last = np.unique(centres[::-1], axis=0, return_index=True)
        centres = centres[np.sort(len(centres) - 1 - last)]
    d = "".join(_marker_outline(kind, float(x), float(y), size) for x, y in centres)
    if not d:
        return ""
    stroke = f'stroke="{edge}" stroke-width="{_num(edge_width)}"' if edge_width > 0 else 'stroke="none"'
    opacity = f' fill-opacity="{_num(alpha)}" stroke-opacity="{_num(alpha)}"' if alpha < 1.0 else ""
    return f'<path d="{d}" fill="{face}" {stroke}{opacity} stroke-linejoin="miter"/>'


RASTER_DPI = 200
"""Resolution of rasterised marker clouds [dots per inch] (matplotlib's for the report figures)."""
_SUPERSAMPLE = 8


@functools.lru_cache(maxsize=32)
def _stamp(kind: str, size: float, face: str, edge: str, edge_width: float, alpha: float):
    """One antialiased marker as an RGBA image at :data:`RASTER_DPI`, centred in its square tile, ``alpha``
    its opacity."""
    from PIL import Image, ImageColor, ImageDraw

    scale = RASTER_DPI / PT_PER_IN * _SUPERSAMPLE
    tile = 2 * math.ceil((size + edge_width) * RASTER_DPI / PT_PER_IN / 2 + 1)
    image = Image.new("RGBA", (tile * _SUPERSAMPLE, tile * _SUPERSAMPLE), (0, 0, 0, 0))
    draw = ImageDraw.Draw(image)
    centre = tile * _SUPERSAMPLE / 2
    line = max(1, round(edge_width * scale))
    fill, outline = ImageColor.getrgb(face), ImageColor.getrgb(edge) if edge_width > 0 else None
    if edge_width <= 0:
        line = 0
    if kind == "o":
        r = (size / 2 + edge_width / 2) * scale
        draw.ellipse((centre - r, centre - r, centre + r, centre + r), fill=fill, outline=outline, width=line)
    else:
        grow = 1 + edge_width / size  # the outline's outer edge, as a vector stroke centred on the path has it
        points = [(centre + dx * size * scale * grow, centre + dy * size * scale * grow) for dx, dy in _SHAPES[kind]]
        draw.polygon(points, fill=fill, outline=outline, width=line)
    stamp = image.reduce(_SUPERSAMPLE)
    if alpha < 1.0:
        stamp.putalpha(stamp.getchannel("A").point(lambda v: round(v * alpha)))
    return stamp


def raster_markers(clouds: list[tuple], box: tuple[float, float, float, float]) -> str:
    """Marker clouds ``(kind, px, py, size, face, edge, edge_width, alpha)`` as :func:`markers` draws them, painted in order into
    one PNG image at :data:`RASTER_DPI` (each marker on its nearest pixel; one painted again on the same pixel
    only once, last), cut to what they cover of the plot area ``box`` (left, top, right, bottom [pt]), as an
    ``<image>``."""
    import base64
    import io

    from PIL import Image

    left, top, right, bottom = box
    scale = RASTER_DPI / PT_PER_IN
    placed = []
    for kind, px, py, size, face, edge, edge_width, alpha in clouds:
        stamp = _stamp(kind, size, face, edge, edge_width, alpha)
        n = stamp.size[0]
        corners = np.column_stack([np.rint((np.atleast_1d(px) - left) * scale),
                                   np.rint((np.atleast_1d(py) - top) * scale)]).astype(int) - n // 2
        if len(corners) > 1:
            _, last = np.unique(corners[::-1], axis=0, return_index=True)
            corners = corners[np.sort(len(corners) - 1 - last)]
        placed.append((stamp, corners))
    width, height = math.ceil((right - left) * scale), math.ceil((bottom - top) * scale)
    every = np.concatenate([c for _, c in placed]) if placed else np.empty((0, 2), dtype=int)
    if len(every) == 0:
        return ""
    pad = max(stamp.size[0] for stamp, _ in placed)
    x0, y0 = max(int(every[:, 0].min()), 0), max(int(every[:, 1].min()), 0)
    x1, y1 = min(int(every[:, 0].max()) + pad, width), min(int(every[:, 1].max()) + pad, height)
    if x0 >= x1 or y0 >= y1:
        return ""
    canvas = Image.new("RGBA", (x1 - x0, y1 - y0), (0, 0, 0, 0))
    for stamp, corners in placed:
        n = stamp.size[0]
        for c, r in (corners - (x0, y0)).tolist():
            sx, sy = max(-c, 0), max(-r, 0)  # the part of the stamp outside the canvas is cut off
            if sx >= n or sy >= n or c >= canvas.width or r >= canvas.height:
                continue
            canvas.alpha_composite(stamp, dest=(c + sx, r + sy), source=(sx, sy))
    buffer = io.BytesIO()
    canvas.save(buffer, format="PNG", compress_level=1)
    data = base64.b64encode(buffer.getvalue()).decode("ascii")
    return (f'<image x="{_num(left + x0 / scale)}" y="{_num(top + y0 / scale)}" width="{_num((x1 - x0) / scale)}" '
            f'height="{_num((y1 - y0) / scale)}" preserveAspectRatio="none" '
            f'xlink:href="data:image/png;base64,{data}"/>')


def marker(kind: str, x: float, y: float, size: float, *, face: str, edge: str, edge_width: float = 1.0,
           alpha: float = 1.0) -> str:
    """One marker (see :func:`markers`) centred at (x, y) [pt]."""
    return markers(kind, [x], [y], size, face=face, edge=edge, edge_width=edge_width, alpha=alpha)


def _text(x: float, y: float, text: str, *, ha="center", va="baseline", size=FONT_SIZE, color="#000000",
          rotate=False, angle: float = 0.0) -> str:
    """Text anchored at (x, y) [pt]; ``rotate``: reads upwards; ``angle`` [deg, clockwise on the page]: turned
    about its anchor."""
    shift = {"baseline": 0.0, "top": ASCENT_EM, "center": CENTER_EM, "bottom": -DESCENT_EM}[va] * size
    anchor = {"left": "start", "center": "middle", "right": "end"}[ha]
    if rotate:  # reads upwards: "down" the page is +x of the glyphs' frame
        x, transform = x + shift, f' transform="rotate(-90 {_num(x + shift)} {_num(y)})"'
    elif angle:
        transform = f' transform="rotate({angle:.2f} {_num(x)} {_num(y)})"'
        y = y + shift
    else:
        y, transform = y + shift, ""
    fill = "" if color == "#000000" else f' fill="{color}"'
    return (f'<text x="{_num(x)}" y="{_num(y)}"{transform} font-size="{_num(size)}px" '
            f'font-family="\'{FONT}\'" text-anchor="{anchor}"{fill}>{escape(clean_text(text))}</text>')


class Figure:
    """A figure ``width_in`` × ``height_in`` [in] holding :class:`Axes`; :meth:`svg` writes it."""

    def __init__(self, width_in: float, height_in: float) -> None:
        self.width, self.height = width_in * PT_PER_IN, height_in * PT_PER_IN
        self.axes: list[Axes] = []
        self.patterns: dict[tuple[str, str, str], str] = {}
        """Hatch patterns used, by (hatch, face colour, edge colour): their ids."""

    def hatch(self, hatch: str, face: str, edge: str) -> str:
        """The id of this figure's pattern for ``hatch`` in ``edge`` over ``face``."""
        return self.patterns.setdefault((hatch, face, edge), f"h{len(self.patterns)}")

    def add_axes(self, *, left: float, right: float, top: float, bottom: float) -> Axes:
        """Axes with the given margins [in] to the figure's edges."""
        ax = Axes(self, left * PT_PER_IN, top * PT_PER_IN, self.width - right * PT_PER_IN,
                  self.height - bottom * PT_PER_IN)
        self.axes.append(ax)
        return ax

    def stacked_axes(self, rows: int, *, left: float, right: float, top: float, bottom: float,
                     hspace: float = 0.2) -> list[Axes]:
        """``rows`` axes one above the other sharing x, ``hspace`` of an axes' height between them
        (matplotlib's ``subplots(rows, 1, sharex=True)`` layout); only the lowest shows x tick labels."""
        top_pt, bottom_pt = top * PT_PER_IN, self.height - bottom * PT_PER_IN
        h = (bottom_pt - top_pt) / (rows + (rows - 1) * hspace)
        out = []
        for k in range(rows):
            y = top_pt + k * h * (1 + hspace)
            ax = Axes(self, left * PT_PER_IN, y, self.width - right * PT_PER_IN, y + h)
            if out:
                out[0]._share_x(ax)
            ax.show_xticklabels = k == rows - 1
            out.append(ax)
        self.axes.extend(out)
        return out

    def svg(self) -> str:
        body: list[str] = []
        defs: list[str] = []
        for k, ax in enumerate(self.axes):
            for j, a in enumerate([ax, *ax.twins]):
                clip = f"c{k}_{j}"
                defs.append(f'<clipPath id="{clip}"><rect x="{_num(a.left)}" y="{_num(a.top)}" '
                            f'width="{_num(a.right - a.left)}" height="{_num(a.bottom - a.top)}"/></clipPath>')
                a._write(body, clip)
        defs += [_hatch_tile(*key, pattern_id) for key, pattern_id in self.patterns.items()]
        w, h = _num(self.width), _num(self.height)
        return (f'<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" '
                f'width="{w}pt" height="{h}pt" viewBox="0 0 {w} {h}" version="1.1"><defs>{"".join(defs)}</defs>'
                f'<path d="M 0 0 H {w} V {h} H 0 Z" fill="#ffffff"/>{"".join(body)}</svg>')
