"""Built-in report writers ``json``, ``html`` and ``pdf``."""

from __future__ import annotations

from gsi_assess import hookimpl
from gsi_assess.builtins import described
from gsi_assess.contract import ReportWriterSpec

_DESCRIBED = described(__name__, "report_writer")


def _write_json(report, staging):
    from gsi_assess.report.json_report import write_json

    return write_json(report, staging)


def _write_html(report, staging):
    from gsi_assess.report.html_report import write_html

    return write_html(report, staging)


def _start_pdf(report):
    from gsi_assess.report.pdf_report import start_pdf

    start_pdf(report)


def _write_pdf(report, staging):
    from gsi_assess.report.pdf_report import write_pdf

    return write_pdf(report, staging)


@hookimpl
def gsi_assess_report_writers():
    return [
        ReportWriterSpec("json", _write_json, _DESCRIBED["json"]),
        ReportWriterSpec("html", _write_html, _DESCRIBED["html"]),
        ReportWriterSpec("pdf", _write_pdf, _DESCRIBED["pdf"], signs=True, start=_start_pdf),
    ]
