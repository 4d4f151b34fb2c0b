"""``results.json``: the machine-readable results, byte-identical for identical inputs."""

from __future__ import annotations

import json
from pathlib import Path

from ..precision import round_floats
from ..results import AssessmentResult

RESULTS_FILE = "results.json"


def results_json(result: AssessmentResult) -> str:
    """The canonical JSON text of ``result`` (stable key order as declared, 2-space indent).

    Numbers are written to the precision of their unit (:mod:`gsi_assess.precision`); ``result``
    itself keeps full precision.
    """
    data = round_floats(result.model_dump(mode="json"))
    return json.dumps(data, indent=2, ensure_ascii=False, allow_nan=False) + "\n"


def write_json(report, staging: Path) -> list[str]:
    """Write results.json of ``report`` (a :class:`~gsi_assess.contract.ReportInput`) into ``staging``."""
    (staging / RESULTS_FILE).write_text(results_json(report.result), encoding="utf-8")
    return [RESULTS_FILE]
