"""The light chart writer draws what matplotlib would: the same ticks, the same steps, exact lines, valid SVG."""

import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from gsi_assess.report import svgplot


@pytest.mark.parametrize(("low", "high", "length_pt", "axis", "size"), [
    (0.0, 1180.0, 453.6, "x", 9), (-9.75, 204.75, 453.6, "x", 9), (0.0, 126.0, 133.2, "y", 9),
    (716.3, 2315.8, 165.6, "y", 9), (418.0, 452.5, 453.6, "x", 9), (-0.13, 3.1, 130.0, "y", 9),
    (0.0, 92.0, 59.7, "y", 7)])
def test_automatic_ticks_are_the_ones_matplotlib_gives_the_same_view(low, high, length_pt, axis, size):
    from matplotlib.figure import Figure

    # Independent computation: a matplotlib axes of the same length [pt] and view, at the report's font size.
    import matplotlib

    matplotlib.rcParams.update({"font.size": 9, "xtick.labelsize": size, "ytick.labelsize": size})
    width_in, height_in = (length_pt / 72 + 1, 2.0) if axis == "x" else (3.0, length_pt / 72 + 1)
    fig = Figure(figsize=(width_in, height_in))
    ax = fig.add_axes((0.5 / width_in, 0.5 / height_in, length_pt / 72 / width_in if axis == "x" else 0.5,
                       0.5 if axis == "x" else length_pt / 72 / height_in))
    (ax.set_xlim if axis == "x" else ax.set_ylim)(low, high)
    expected = ax.get_xticks() if axis == "x" else ax.get_yticks()
    expected = expected[(expected >= low) & (expected <= high)]
    got = svgplot.auto_ticks(low, high, length_pt, 3.0 if axis == "x" else 2.0, size)
    assert np.allclose(got, expected)


def test_tick_labels_share_the_decimals_of_the_finest_and_use_a_true_minus():
    assert svgplot.tick_labels([0.0, 0.5, 1.0]) == ["0.0", "0.5", "1.0"]
    assert svgplot.tick_labels([-20.0, 0.0, 20.0]) == ["\u221220", "0", "20"]
    assert svgplot.tick_labels([0.25, 2.5]) == ["0.25", "2.50"]


def _path_points(svg: str, stroke: str) -> np.ndarray:
    d = re.search(rf'<path d="([^"]+)" fill="none" stroke="{stroke}"', svg).group(1)
    return np.array([[float(v) for v in pair.split()] for pair in d[1:].split("L")])


def _chart(draw) -> str:
    fig = svgplot.Figure(4.0, 2.0)
    ax = fig.add_axes(left=0.5, right=0.1, top=0.1, bottom=0.4)
    ax.xlim, ax.ylim = [0.0, 10.0], [0.0, 5.0]
    draw(ax)
    return fig.svg()


def test_a_step_line_holds_each_value_until_the_next_sample_and_draws_repeats_once():
    t = np.arange(11.0)
    gear = np.array([0, 1, 1, 1, 2, 2, 3, 3, 3, 3, 3], dtype=float)
    points = _path_points(_chart(lambda ax: ax.line(t, gear, step=True, color="#123456")), "#123456")
    # Axes: x 0..10 over 4.0 - 0.6 in = 244.8 pt from 36 pt; y 0..5 over 1.5 in = 108 pt up from 115.2 pt.
    x = 36.0 + t * 24.48
    y = 115.2 - gear * 21.6
    corners = [(x[0], y[0]), (x[1], y[0]), (x[1], y[1]), (x[4], y[1]), (x[4], y[4]), (x[6], y[4]), (x[6], y[6]),
               (x[10], y[6])]
    assert np.allclose(points, corners, atol=0.006)


def test_a_simplified_line_stays_within_its_tolerance_of_every_sample_and_keeps_both_ends():
    rng = np.random.default_rng(5)
    px = np.arange(3000) * 0.15
    py = np.cumsum(rng.normal(0, 0.05, px.size)) + np.where(px > 200, 30.0, 0.0)  # a wander and a jump
    sx, sy = svgplot.simplify(px, py)
    assert len(sx) < len(px) / 3 and (sx[0], sx[-1], sy[0], sy[-1]) == (px[0], px[-1], py[0], py[-1])
    segment = np.searchsorted(sx, px, side="right").clip(1, len(sx) - 1) - 1  # each sample's kept chord
    x0, y0, x1, y1 = sx[segment], sy[segment], sx[segment + 1], sy[segment + 1]
    distance = np.abs((px - x0) * (y1 - y0) - (py - y0) * (x1 - x0)) / np.hypot(x1 - x0, y1 - y0)
    assert distance.max() <= svgplot.SIMPLIFY_PT + 1e-12


def test_a_straight_run_is_drawn_as_its_two_ends():
    t = np.arange(8.0)
    v = np.array([1, 1, 1, 2, 3, 3, 3, 3], dtype=float)
    points = _path_points(_chart(lambda ax: ax.line(t, v, color="#123456")), "#123456")
    kept = [0, 2, 4, 7]
    assert np.allclose(points, np.column_stack([36.0 + t[kept] * 24.48, 115.2 - v[kept] * 21.6]), atol=0.006)


def test_automatic_limits_add_five_percent_of_the_data_range_on_each_side():
    fig = svgplot.Figure(4.0, 2.0)
    ax = fig.add_axes(left=0.5, right=0.1, top=0.1, bottom=0.4)
    ax.line([0.0, 100.0], [800.0, 2200.0])
    ax.ylim = [0, None]
    assert ax.limits("x") == pytest.approx((-5.0, 105.0)) and ax.limits("y") == pytest.approx((0.0, 2270.0))


def test_stacked_axes_share_the_x_range_of_all_their_data():
    fig = svgplot.Figure(4.0, 3.0)
    upper, lower = fig.stacked_axes(2, left=0.5, right=0.4, top=0.1, bottom=0.5)
    upper.line([0.0, 50.0], [0.0, 1.0])
    lower.twin().line([10.0, 150.0], [0.0, 40.0])
    assert upper.limits("x") == lower.limits("x") == pytest.approx((-7.5, 157.5))


def test_a_chart_is_well_formed_svg_whose_text_is_escaped_and_clean():
    svg = _chart(lambda ax: (ax.line([0, 10], [0, 5], label="A <&> B\u202e"), ax.legend(),
                             setattr(ax, "xlabel", "time [s]")))
    root = ET.fromstring(svg)
    texts = ["".join(t.itertext()) for t in root.iter("{http://www.w3.org/2000/svg}text")]
    assert "A <&> B" in texts and "time [s]" in texts and root.get("width") == "288pt"


def test_a_character_without_a_glyph_is_measured_as_an_average_letter():
    assert svgplot.text_width("\u4e2d", 10.0) == pytest.approx(10.0 * svgplot.MISSING_GLYPH_EM)
    assert svgplot.text_width("00", 10.0) == pytest.approx(2 * svgplot.text_width("0", 10.0))


def _data_points(svg: str, stroke: str) -> list[np.ndarray]:
    """Every subpath of the first path stroked ``stroke``, as data coordinates of :func:`_chart`'s axes."""
    d = re.search(rf'<path d="([^"]+)" fill="none" stroke="{stroke}"', svg).group(1)
    out = []
    for sub in d.split("M")[1:]:
        pts = np.array([[float(v) for v in pair.split()] for pair in sub.split("L")])
        out.append(np.column_stack([(pts[:, 0] - 36.0) / 24.48, (115.2 - pts[:, 1]) / 21.6]))
    return out


def test_contour_lines_lie_on_their_level_and_open_a_gap_for_their_label():
    x, y = np.meshgrid(np.linspace(0, 10, 41), np.linspace(0, 5, 21))
    svg = _chart(lambda ax: ax.contour(x, y, x + y, [7.5], color="#123456", label_format="%.1f"))
    pieces = _data_points(svg, "#123456")
    assert len(pieces) == 2  # the line, cut open around its label
    for p in pieces:
        assert np.allclose(p.sum(axis=1), 7.5, atol=0.01)  # z = x + y is linear: exact on the level, to 0.01 pt
    # Along the line, which falls to the right on the page (y down): turned clockwise by atan(21.6 / 24.48).
    assert re.search(r'<text[^>]*transform="rotate\(41\.42 [^"]*"[^>]*>7\.5</text>', svg)


def test_bars_stand_on_zero_and_reach_their_heights_with_the_hatch_matplotlib_draws():
    svg = _chart(lambda ax: ax.bars([2.0, 6.0], [1.0, 4.0], 1.0, color="0.75", hatch="//", value_format="%.1f"))
    rects = re.findall(r'<rect x="([\d.]+)" y="([\d.]+)" width="([\d.]+)" height="([\d.]+)" fill="url\(#h0\)"', svg)
    assert [tuple(round(float(v), 2) for v in r) for r in rects] == [
        (round(36 + 1.5 * 24.48, 2), round(115.2 - 21.6, 2), round(24.48, 2), 21.6),
        (round(36 + 5.5 * 24.48, 2), round(115.2 - 4 * 21.6, 2), round(24.48, 2), round(4 * 21.6, 2))]
    assert '<pattern id="h0"' in svg and ">1.0</text>" in svg and ">4.0</text>" in svg
    from matplotlib.hatch import get_path

    tile = re.search(r'<pattern id="h0".*?<path d="([^"]+)"', svg).group(1)
    assert tile.count("M") == int(np.sum(get_path("//", 6).codes == 1))  # one stroke per line of the hatch


def test_a_marker_repeated_is_drawn_once_where_it_was_drawn_last():
    svg = svgplot.markers("s", [1.0, 5.0, 1.0, 9.0], [2.0, 2.0, 2.0, 2.0], 2.0, face="#000000", edge="#000000")
    d = re.search(r'd="([^"]+)"', svg).group(1)
    assert [float(m.split()[0]) for m in d.split("M")[1:]] == [4.0, 0.0, 8.0]  # 5, then 1 (its last), then 9


def test_rasterised_clouds_are_one_image_with_each_marker_in_its_colour():
    import base64
    import io

    from PIL import Image

    def draw(ax):
        ax.points([2.0], [2.0], marker="o", markersize=6, face="#ff0000", edge="#ff0000", rasterized=True)
        ax.points([8.0], [4.0], marker="^", markersize=6, face="#0000ff", edge="#0000ff", rasterized=True)

    svg = _chart(draw)
    assert svg.count("<image") == 1
    x, y, w, h, data = re.search(r'<image x="([\d.]+)" y="([\d.]+)" width="([\d.]+)" height="([\d.]+)"[^>]*'
                                 r'base64,([^"]+)"', svg).groups()
    image = np.asarray(Image.open(io.BytesIO(base64.b64decode(data))).convert("RGBA"))
    scale = image.shape[1] / float(w)

    def pixel(px, py):
        return image[int((py - float(y)) * scale), int((px - float(x)) * scale)]

    assert tuple(pixel(36 + 2 * 24.48, 115.2 - 2 * 21.6)) == (255, 0, 0, 255)
    assert tuple(pixel(36 + 8 * 24.48, 115.2 - 4 * 21.6 + 1)) == (0, 0, 255, 255)


def test_a_line_is_broken_where_a_value_is_missing():
    t = np.arange(7.0)
    v = np.array([1.0, 2.0, np.nan, 3.0, 4.0, np.nan, 5.0])
    svg = _chart(lambda ax: ax.line(t, v, color="#123456"))
    pieces = _data_points(svg, "#123456")
    assert "nan" not in svg and len(pieces) == 2  # the lone last point draws no segment
    assert np.allclose(pieces[0], [[0, 1], [1, 2]], atol=0.001) and np.allclose(pieces[1], [[3, 3], [4, 4]], atol=0.001)


def test_artists_are_drawn_in_order_of_their_zorder_then_in_the_order_added():
    def draw(ax):
        ax.line([0, 10], [1, 1], color="#000003", zorder=3)
        ax.line([0, 10], [2, 2], color="#000001", zorder=1)
        ax.line([0, 10], [3, 3], color="#000002", zorder=1)

    svg = _chart(draw)
    assert svg.index('stroke="#000001"') < svg.index('stroke="#000002"') < svg.index('stroke="#000003"')


def test_a_translucent_rasterised_cloud_without_outline_keeps_its_opacity():
    import base64
    import io

    from PIL import Image

    svg = _chart(lambda ax: ax.points([5.0], [2.5], marker="o", markersize=8, face="#00ff00", edge="#ff0000",
                                      edge_width=0, alpha=0.5, rasterized=True))
    data = re.search(r'base64,([^"]+)"', svg).group(1)
    image = np.asarray(Image.open(io.BytesIO(base64.b64decode(data))).convert("RGBA"))
    centre = image[image.shape[0] // 2, image.shape[1] // 2]
    assert tuple(centre[:3]) == (0, 255, 0) and abs(int(centre[3]) - 128) <= 1
    assert not (image[..., 0] > 0).any()  # no red outline
