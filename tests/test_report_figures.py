"""Figures are thinned for display without losing what the eye would see."""

import numpy as np

from gsi_assess.report.figures import display_trace


def test_a_long_trace_is_thinned_to_at_most_four_points_per_column():
    t = np.arange(360_000) / 10.0  # 10 hours at 10 Hz
    v = 50 + 40 * np.sin(t / 300.0) + np.random.default_rng(1).normal(0, 2, t.size)
    x, y = display_trace(t, v, columns=1000)
    assert len(x) <= 4 * 1000 and np.all(np.diff(x) > 0)


def test_thinning_keeps_every_columns_extremes_and_the_end_points():
    rng = np.random.default_rng(7)
    t = np.arange(50_000, dtype=float)
    v = rng.normal(size=t.size)
    v[12_345] = 9.0  # a spike the figure must still show
    x, y = display_trace(t, v, columns=500)
    assert x[0] == t[0] and x[-1] == t[-1]
    assert y.max() == 9.0 and y.min() == v.min()
    col = np.minimum((t / (t[-1] - t[0]) * 500).astype(int), 499)
    kept_col = np.minimum((x / (t[-1] - t[0]) * 500).astype(int), 499)
    for c in (0, 123, 499):
        assert y[kept_col == c].max() == v[col == c].max() and y[kept_col == c].min() == v[col == c].min()


def test_thinning_keeps_the_extremes_of_every_series():
    t = np.arange(20_000, dtype=float)
    a, b = np.sin(t / 50.0), np.cos(t / 7.0)
    x, ya, yb = display_trace(t, a, b, columns=100)
    assert ya.max() == a.max() and yb.min() == b.min() and len(x) == len(ya) == len(yb)


def test_a_short_trace_is_drawn_sample_for_sample():
    t = np.arange(1180, dtype=float)
    v = np.sin(t)
    x, y = display_trace(t, v, columns=2000)
    assert x is t and y is v


def test_digests_wrap_at_break_opportunities_and_keep_their_characters():
    from gsi_assess.report.html_report import hash_text

    digest = "0123456789abcdef" * 4
    html = str(hash_text(digest))
    assert html.replace("<wbr>", "") == digest and html.count("<wbr>") == 7


def _sample_figure():
    """A figure with what the report's figures hold: grid lines (their own line cap), tick markers, a
    dashed line, markers, a rasterised cloud, a bar with a hatch, clipped artists, text and a legend."""
    from gsi_assess.report import figures

    fig, ax = figures.subplots(figsize=(4.0, 2.6))
    figures.margins(fig)
    t = np.linspace(0, 10, 200)
    ax.plot(t, np.sin(t), label="sine", **figures.STYLES[1])
    ax.plot(t[::20], np.cos(t[::20]), "o", markerfacecolor="white", label="cosine")
    cloud = np.random.default_rng(3).normal(5, 1, (2, 500))
    ax.plot(cloud[0], cloud[1] / 4, ".", markersize=2, rasterized=True)
    ax.bar([2, 4], [0.5, -0.5], width=0.8, hatch="//", color="0.8", edgecolor="black")
    ax.annotate("label", (5, 0.5))
    ax.set_xlabel("time [s]")
    ax.legend(loc="lower left")
    return fig


def _raw_svg(fig) -> str:
    import io

    buffer = io.StringIO()
    fig.savefig(buffer, format="svg", metadata={"Date": None, "Creator": None}, dpi=200)
    return buffer.getvalue()


def _pixels(svg: str, folder):
    """The SVG as an image drawn by WeasyPrint (the PDF renderer of the report), rasterised by pdftoppm."""
    import base64
    import shutil
    import subprocess

    import weasyprint
    from PIL import Image

    if shutil.which("pdftoppm") is None:
        import pytest

        pytest.skip("pdftoppm (poppler-utils, see the README's system packages) is not installed")
    data = base64.b64encode(svg.encode()).decode()
    pdf = folder / "figure.pdf"
    weasyprint.HTML(string=f'<img style="width:180mm" src="data:image/svg+xml;base64,{data}">').write_pdf(pdf)
    subprocess.run(["pdftoppm", "-r", "150", "-png", "-singlefile", str(pdf), str(folder / "page")], check=True)
    return np.asarray(Image.open(folder / "page.png").convert("RGB"))


def test_a_lean_svg_draws_the_same_pixels_as_matplotlibs_in_fewer_elements(tmp_path):
    from gsi_assess.report.figures import lean_svg

    raw = _raw_svg(_sample_figure())
    lean = lean_svg(raw)
    assert lean.count("<") < 0.6 * raw.count("<") and "style=" not in lean and "<g id=" not in lean
    (tmp_path / "raw").mkdir()
    (tmp_path / "lean").mkdir()
    assert np.array_equal(_pixels(raw, tmp_path / "raw"), _pixels(lean, tmp_path / "lean"))


def test_a_group_something_refers_to_is_kept():
    from gsi_assess.report.figures import lean_svg

    svg = ('<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink">'
           '<g id="kept"><path d="M 0 0 L 1 1"/></g><g id="gone"><path d="M 1 1 L 2 2"/></g>'
           '<use xlink:href="#kept"/></svg>')
    lean = lean_svg(svg)
    assert '<g id="kept">' in lean and 'id="gone"' not in lean and lean.count("<path") == 2


def test_styles_stay_as_they_are_beside_a_style_sheet_it_does_not_know():
    from gsi_assess.report.figures import lean_svg

    svg = ('<svg xmlns="http://www.w3.org/2000/svg"><defs><style type="text/css">path {stroke: red}</style></defs>'
           '<path d="M 0 0 L 1 1" style="stroke-width: 2"/></svg>')
    lean = lean_svg(svg)
    assert 'style="stroke-width: 2"' in lean and "path {stroke: red}" in lean
