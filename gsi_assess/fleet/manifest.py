"""The per-dossier manifest that lets a batch skip what is already up to date.

After a dossier's outputs are in place the worker writes ``fleet-manifest.json`` into the dossier's
output folder. It records the tool version, the SHA-256 of the dossier and of every input file the
assessment read (the ``inputs`` of its results.json), the versions of the plugin distributions
that supplied the assessment, the SHA-256 of every output file, and the fleet summary rows of the
dossier. A later batch skips the dossier when all of that still holds (:func:`up_to_date`).
"""

from __future__ import annotations

import json
import os
import tempfile
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

from .. import __version__
from ..publish import sha256_file

MANIFEST_FILE = "fleet-manifest.json"
MANIFEST_FORMAT = "gsi-assess-fleet-manifest"
MANIFEST_VERSION = 1


def input_path(dossier: Path, given: str) -> Path:
    """Where an input recorded in results.json (path as given, relative to the dossier) is."""
    p = Path(given)
    return p if p.is_absolute() else dossier.parent / p


def distribution_version(name: str) -> str:
    try:
        return version(name)
    except PackageNotFoundError:
        return "not installed"


def build_manifest(*, dossier: Path, result: dict, outdir: Path, files: list[Path], identity: dict,
                   rows: list[dict]) -> dict:
    """The manifest of a successful assessment of ``dossier`` whose outputs are ``files`` in ``outdir``."""
    inputs = []
    for item in result.get("inputs", []):
        path = dossier if item.get("role") == "dossier" else input_path(dossier, item["path"])
        inputs.append({"role": item.get("role"), "path": item["path"], "resolved": str(path),
                       "sha256": item["sha256"]})
    plugins = sorted({p["distribution"] for p in result.get("plugins", []) if p.get("distribution")})
    return {
        "format": MANIFEST_FORMAT,
        "format_version": MANIFEST_VERSION,
        "tool_version": __version__,
        "dossier": str(dossier),
        "dossier_sha256": result["dossier_sha256"],
        "inputs": inputs,
        "distributions": {name: distribution_version(name) for name in plugins},
        "outputs": {str(f.relative_to(outdir)): sha256_file(f) for f in files},
        "identity": identity,
        "rows": rows,
    }


def write_manifest(outdir: Path, manifest: dict) -> Path:
    """Write the manifest atomically (temporary file, then rename)."""
    target = outdir / MANIFEST_FILE
    fd, tmp = tempfile.mkstemp(prefix=".fleet-manifest-", suffix=".tmp", dir=outdir)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump(manifest, fh, indent=2, ensure_ascii=False, allow_nan=False)
            fh.write("\n")
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return target


def remove_manifest(outdir: Path) -> None:
    (outdir / MANIFEST_FILE).unlink(missing_ok=True)


def read_manifest(outdir: Path) -> dict | None:
    path = outdir / MANIFEST_FILE
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or data.get("format") != MANIFEST_FORMAT \
            or data.get("format_version") != MANIFEST_VERSION:
        return None
    return data


def why_stale(dossier: Path, outdir: Path) -> str | None:
    """None if the outputs in ``outdir`` are up to date for ``dossier``, else the reason they are not."""
    m = read_manifest(outdir)
    if m is None:
        return "no manifest from an earlier run"
    try:
        if m["tool_version"] != __version__:
            return f"gsi-assess {m['tool_version']} made them, this is {__version__}"
        if m["dossier"] != str(dossier):
            return "they belong to another dossier file"
        if not dossier.is_file() or sha256_file(dossier) != m["dossier_sha256"]:
            return "the dossier changed"
        for item in m["inputs"]:
            if item.get("role") == "dossier":
                continue
            path = Path(item["resolved"])
            if not path.is_file() or sha256_file(path) != item["sha256"]:
                return f"input {item['path']} changed"
        for name, recorded in m["distributions"].items():
            if distribution_version(name) != recorded:
                return f"plugin distribution {name} changed version"
        for name, digest in m["outputs"].items():
            path = outdir / name
            if not path.is_file() or sha256_file(path) != digest:
                return f"output {name} is missing or changed"
        if not isinstance(m["rows"], list):
            return "the manifest has no summary rows"
    except (KeyError, TypeError, OSError):
        return "the manifest is incomplete"
    return None


def up_to_date(dossier: Path, outdir: Path) -> dict | None:
    """The manifest, if the outputs in ``outdir`` are up to date for ``dossier``; else None."""
    return read_manifest(outdir) if why_stale(dossier, outdir) is None else None
