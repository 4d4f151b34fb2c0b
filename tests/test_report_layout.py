"""The report as printed: what a machine can check of its layout.

The example report is laid out by WeasyPrint once per module and checked for: tables with no rows,
a section heading as the last thing on a page (its content on the next), figures without a
caption or without units on their axes. Each check is also shown to catch a deliberately broken
report, so that none of them can pass by looking at nothing.
"""

from __future__ import annotations

import base64
import re
from html.parser import HTMLParser
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
HEADINGS = ("h1", "h2", "h3", "h4")
UNIT = re.compile(r"\[[^\[\]]{1,30}\]")


class _Report(HTMLParser):
    """Tables (header text, data rows) and figures (caption text, SVG text) of an HTML report."""

    def __init__(self):
        super().__init__()
        self.tables: list[dict] = []
        self.figures: list[dict] = []
        self._table: list[dict] = []
        self._figure: dict | None = None
        self._caption = False
        self._heading = ""
        self._in_heading = False
        self._in_td = False

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag in HEADINGS:
            self._in_heading, self._heading = True, ""
        elif tag == "table":
            self._table.append({"after": self._heading.strip(), "rows": 0})
        elif tag == "td" and self._table:
            self._in_td = True
        elif tag == "tr" and self._table:
            self._table[-1]["row_open"] = True
        elif tag == "figure":
            self._figure = {"after": self._heading.strip(), "caption": "", "svg": ""}
        elif tag == "figcaption" and self._figure is not None:
            self._caption = True
        elif tag == "img" and self._figure is not None:
            src = attrs.get("src", "")
            if src.startswith("data:image/svg+xml;base64,"):
                self._figure["svg"] += base64.b64decode(src.split(",", 1)[1]).decode("utf-8")
        elif tag == "svg" and self._figure is not None:
            self._figure["svg"] += "<svg>"

    def handle_endtag(self, tag):
        if tag in HEADINGS:
            self._in_heading = False
        elif tag == "td" and self._table and self._in_td:
            self._in_td = False
            if self._table[-1].pop("row_open", False):
                self._table[-1]["rows"] += 1
        elif tag == "table" and self._table:
            self.tables.append(self._table.pop())
        elif tag == "figcaption":
            self._caption = False
        elif tag == "figure" and self._figure is not None:
            self.figures.append(self._figure)
            self._figure = None

    def handle_data(self, data):
        if self._in_heading:
            self._heading += data
        if self._caption and self._figure is not None:
            self._figure["caption"] += data
        if self._figure is not None and not self._caption and "<svg>" in self._figure["svg"]:
            self._figure["svg"] += data  # inline SVG text


def table_problems(html: str) -> list[str]:
    report = _Report()
    report.feed(html)
    return [f"a table after the heading {t['after']!r} has no rows" for t in report.tables if t["rows"] == 0]


def figure_problems(html: str) -> list[str]:
    report = _Report()
    report.feed(html)
    problems = []
    for f in report.figures:
        if not f["caption"].strip():
            problems.append(f"a figure after the heading {f['after']!r} has no caption")
        svg_text = " ".join(re.findall(r"<text[^>]*>(.*?)</text>", f["svg"], flags=re.S)) if "<text" in f["svg"] else f["svg"]
        if not (UNIT.search(svg_text) or UNIT.search(f["caption"])):
            problems.append(f"figure {f['caption'][:40]!r} names no unit on its axes or in its caption")
    return problems


def _page_blocks(page) -> list:
    """The top-level blocks laid out on ``page``, sections opened (the cover is a <section>)."""
    html_box = page._page_box.children[0]
    body = next(b for b in html_box.children if getattr(b, "element_tag", None) == "body")
    blocks = []
    for box in body.children:
        if getattr(box, "element_tag", None) in ("section", "div") and box.children and \
                getattr(box.children[0], "element_tag", None) not in (None,):
            if getattr(box, "element_tag", None) == "section":
                blocks.extend(box.children)
                continue
        blocks.append(box)
    return [b for b in blocks if getattr(b, "element_tag", None)]


def _text(box) -> str:
    return "".join(t.text for t in box.descendants() if hasattr(t, "text"))


def _body_rows(table_block) -> int:
    """Data rows of a table laid out on this page (header rows not counted)."""
    return sum(1 for b in table_block.descendants()
               if getattr(b, "element_tag", None) == "tr" and type(b).__name__ == "TableRowBox"
               and not getattr(b, "is_header", False)) - _header_rows(table_block)


def _header_rows(table_block) -> int:
    return sum(1 for group in table_block.descendants() if getattr(group, "element_tag", None) == "thead"
               for row in group.children if type(row).__name__ == "TableRowBox")


def page_problems(document) -> list[str]:
    """Headings left at the foot of a page: as its last element, or with only a row of their table."""
    problems = []
    for number, page in enumerate(document.pages, start=1):
        if number == len(document.pages):
            break
        blocks = _page_blocks(page)
        heads = [k for k, b in enumerate(blocks) if b.element_tag in HEADINGS]
        if not heads:
            continue
        after = blocks[heads[-1] + 1:]
        title = _text(blocks[heads[-1]])
        if not after:
            problems.append(f"page {number} ends with the heading {title!r}: its content starts on the next page")
        elif after[-1].element_tag == "table" and all(b.element_tag == "p" for b in after[:-1]) \
                and _body_rows(after[-1]) < 2:
            problems.append(f"page {number} ends with the heading {title!r} and only {_body_rows(after[-1])} row(s) "
                            "of its table: the rest is on the next page")
    return problems


@pytest.fixture(scope="module")
def example_html(example_outcome):
    """The example's report, as the PDF writer renders it (for_pdf=True), from what the writers receive."""
    from gsi_assess.report.html_report import render_html

    return render_html(example_outcome.report, for_pdf=True)


@pytest.fixture(scope="module")
def example_document(example_html):
    from weasyprint import HTML

    return HTML(string=example_html, base_url=str(REPO)).render()


def test_example_report_has_no_empty_table(example_html):
    assert table_problems(example_html) == []


def test_example_report_has_every_figure_captioned_with_units(example_html):
    assert figure_problems(example_html) == []
    assert len(_parsed(example_html).figures) >= 10  # the check looked at the figures


def test_no_page_of_the_example_report_ends_with_a_heading(example_document):
    assert len(example_document.pages) > 10
    assert page_problems(example_document) == []


def test_the_empty_table_check_fails_on_a_report_with_an_empty_table(example_html):
    broken = example_html.replace("<h2>Annex C – Glossary</h2>",
                                  "<h2>Annex C – Glossary</h2><table><thead><tr><th>step</th></tr></thead>"
                                  "<tbody></tbody></table>", 1)
    assert table_problems(broken) == ["a table after the heading 'Annex C – Glossary' has no rows"]


def test_the_figure_check_fails_on_a_figure_without_caption_or_units(example_html):
    broken = example_html.replace("</body>", "<h2>Extra</h2><figure><svg><text>speed</text></svg></figure></body>")
    assert figure_problems(broken) == ["a figure after the heading 'Extra' has no caption",
                                       "figure '' names no unit on its axes or in its caption"]


def test_the_heading_check_fails_on_a_heading_stranded_at_the_foot_of_a_page():
    from weasyprint import HTML

    filler = "<p>filler</p>" * 44
    stranded = HTML(string=f"<html><head><style>h2 {{ break-after: auto; }} table {{ break-inside: avoid; }}</style>"
                           f"</head><body>{filler}<h2>Stranded</h2><table>"
                           + "<tr><td>row</td></tr>" * 30 + "</table></body></html>").render()
    [problem] = page_problems(stranded)
    assert re.fullmatch(r"page \d+ ends with the heading 'Stranded': its content starts on the next page", problem)


def test_report_css_keeps_headings_with_their_content():
    from weasyprint import HTML

    css = (REPO / "templates" / "report.css").read_text(encoding="utf-8")
    filler = "<p>filler</p>" * 44
    kept = HTML(string=f"<html><head><style>{css}</style></head><body>{filler}<h2>Kept</h2><p class='finding'>intro</p>"
                       "<table>" + "<tr><td>row</td></tr>" * 30 + "</table></body></html>").render()
    assert page_problems(kept) == []


def _parsed(html: str) -> _Report:
    report = _Report()
    report.feed(html)
    return report
