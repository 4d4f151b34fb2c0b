"""``results.json``: the machine-readable results, byte-identical for identical inputs."""

from __future__ import annotations

import json
from pathlib import Path

from ..results import AssessmentResult

RESULTS_FILE = "results.json"


def results_json(result: AssessmentResult) -> str:
    """The canonical JSON text of ``result`` (stable key order as declared, 2-space indent)."""
    return json.dumps(result.model_dump(mode="json"), indent=2, ensure_ascii=False, allow_nan=False) + "\n"


def write_json(result: AssessmentResult, staging: Path, context: dict) -> list[str]:
    (staging / RESULTS_FILE).write_text(results_json(result), encoding="utf-8")
    return [RESULTS_FILE]
