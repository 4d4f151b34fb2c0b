"""Text from users' files is never echoed wholesale and never carries control or bidi characters out."""

from __future__ import annotations

from gsi_assess.errors import UserError, clean_text, excerpt, excerpt_list
from gsi_assess.report.html_report import environment

ANSI = "\x1b[2J\x1b[31mSTD"
BIDI = "A\u202eDTS\u202c"


def test_clean_text_removes_control_bidi_and_zero_width_characters():
    assert clean_text(ANSI) == "[2J[31mSTD"
    assert clean_text(BIDI) == "ADTS"
    assert clean_text("a\u200bb\u2066c\u2069\u2028d") == "abcd"
    assert clean_text("line 1\nline 2\ttab\r") == "line 1line 2tab"
    assert clean_text("line 1\nline 2\ttab", allow_newlines=True) == "line 1\nline 2\ttab"


def test_clean_text_keeps_ordinary_text():
    text = "Citroën Berlingo 1.6 HDi — CO₂ 118 g/km, 50 °C, 日本語, a$b$"
    assert clean_text(text) == text


def test_excerpt_quotes_briefly_and_escapes():
    assert excerpt("speed") == "'speed'"
    long = "PATH=/usr/bin\x00HOME=/root\x00" * 1000
    shown = excerpt(long)
    assert len(shown) < 100 and str(len(long)) in shown and "\x00" not in shown
    assert "\\x1b" in excerpt(ANSI) and "\x1b" not in excerpt(ANSI)


def test_excerpt_list_shows_a_few_and_counts_the_rest():
    assert excerpt_list([]) == "none"
    assert excerpt_list(["a", "b"]) == "'a', 'b'"
    shown = excerpt_list([f"c{i}" for i in range(100)])
    assert "'c7'" in shown and "'c8'" not in shown and "100 in all" in shown


def test_error_messages_are_clean_and_bounded():
    error = UserError("bad " + ANSI + "x" * 5000, file="d\u202e.yaml", field="schedules[0].name", hint=BIDI)
    text = str(error)
    assert "\x1b" not in text and "\u202e" not in text
    assert len(text) < 2000 and "characters left out" in text


def test_html_rendering_strips_control_and_bidi_characters():
    template = environment().from_string("<p>{{ name }}</p><p>{{ remark }}</p>")
    html = template.render(name=BIDI + ANSI, remark="two\nlines <b>")
    assert "\u202e" not in html and "\x1b" not in html
    assert "two\nlines &lt;b&gt;" in html  # newlines kept in free text, markup still escaped


def test_a_dollar_in_a_figure_label_is_text_not_mathtext():
    from gsi_assess.report import figures

    fig, ax = figures.subplots(figsize=(4.0, 3.0))
    ax.plot([0, 1], [0, 1], label="T$\\frac{1}{$x^{")  # unbalanced mathtext: a parse error if parsed
    ax.legend()
    svg = figures.to_svg(fig)
    assert "frac" in svg  # drawn as the characters it is
