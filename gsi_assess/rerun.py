"""``gsi-assess verify --rerun``: re-run an assessment from the files embedded in its signed report."""

from __future__ import annotations

import tempfile
from pathlib import Path

from .errors import UserError
from .yamlsource import parse_yaml
from .report.json_report import RESULTS_FILE, results_json


def _find_dossier(files: dict[str, bytes]) -> str | None:
    for name, data in files.items():
        if name.endswith((".yaml", ".yml")) and "/" not in name:
            try:
                doc = parse_yaml(data.decode("utf-8"), path=name).data
            except (UnicodeDecodeError, UserError):
                continue
            if isinstance(doc, dict) and doc.get("format") == "gsi-assess-dossier":
                return name
    return None


def rerun_from_attachments(files: dict[str, bytes], progress=None) -> tuple[bool, str]:
    """Write the embedded files to a scratch folder, re-run the dossier and compare results.json byte for byte.

    :param progress: where the re-run reports its steps (:mod:`gsi_assess.progress`).
    """
    from .progress import SILENT

    from .pipeline import run_assessment

    dossier = _find_dossier(files)
    if dossier is None:
        return False, "no embedded dossier found"
    if RESULTS_FILE not in files:
        return False, f"no embedded {RESULTS_FILE} to compare with"
    if any(name.startswith("external/") for name in files):
        return False, "inputs from outside the dossier's folder cannot be placed back for a re-run"
    with tempfile.TemporaryDirectory(prefix="gsi-rerun-") as scratch:
        root = Path(scratch)
        for name, data in files.items():
            target = root / name
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(data)
        try:
            outcome = run_assessment(root / dossier, write=False, progress=progress or SILENT)
        except UserError as exc:
            return False, f"the embedded dossier no longer runs: {exc}"
    again = results_json(outcome.result).encode("utf-8")
    if again == files[RESULTS_FILE]:
        return True, f"re-ran {dossier}: results.json identical ({len(again)} bytes)"
    return False, f"re-ran {dossier}: results.json differs from the embedded one"
