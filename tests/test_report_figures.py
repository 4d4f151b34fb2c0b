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
