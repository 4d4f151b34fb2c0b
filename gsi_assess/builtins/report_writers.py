"""Built-in report writers ``json``, ``html`` and ``pdf``."""

from __future__ import annotations

from gsi_assess import hookimpl
from gsi_assess.contract import ReportWriterSpec


def _write_json(report, staging):
    from gsi_assess.report.json_report import write_json

    return write_json(report, staging)


def _write_html(report, staging):
    from gsi_assess.report.html_report import write_html

    return write_html(report, staging)


def _write_pdf(report, staging):
    from gsi_assess.report.pdf_report import write_pdf

    return write_pdf(report, staging)


@hookimpl
def gsi_assess_report_writers():
    return [
        ReportWriterSpec("json", _write_json, "results.json: every computed figure, machine-readable"),
        ReportWriterSpec("html", _write_html, "report.html: the engineer's report with tables and figures"),
        ReportWriterSpec("pdf", _write_pdf, "report.pdf: the same report, inputs embedded, signed (PAdES B-B)",
                         signs=True),
    ]
