"""The attachment manifest of a signed report: the list of embedded files with size and SHA-256.

Written by :func:`gsi_assess.signing.pdf.render_pdf` as :data:`MANIFEST_NAME` and checked by
:func:`gsi_assess.signing.verify.verify_pdf`; it belongs to neither, so each imports it from here.
"""

from __future__ import annotations

import hashlib
import json
import re
from collections.abc import Sequence

__all__ = ["MANIFEST_FORMAT", "MANIFEST_NAME", "MANIFEST_VERSION", "build_manifest", "check_attachment_name",
           "manifest_json", "parse_manifest"]

MANIFEST_NAME = "gsi-assess-manifest.json"
"""Name of the embedded attachment manifest."""

MANIFEST_FORMAT = "gsi-assess-attachment-manifest"
MANIFEST_VERSION = 1

_SAFE_NAME = re.compile(r"^[^\x00-\x1f\x7f\\:*?\"<>|]+$")
_SHA256_HEX = re.compile(r"^[0-9a-f]{64}$")



def check_attachment_name(name: str) -> str | None:
    """Why ``name`` is not acceptable as an attachment name, or ``None`` if it is.

    Names are relative POSIX paths (``dossier.yaml``, ``inputs/run1.csv``):
    no absolute paths, no ``..`` or empty segments, no backslashes, colons,
    control or shell-glob characters.
    """
    if not isinstance(name, str) or not name:
        return "attachment names must be non-empty strings"
    if not _SAFE_NAME.match(name):
        return f"attachment name {name!r} contains characters that are not allowed"
    if name.startswith("/") or any(part in ("", ".", "..") for part in name.split("/")):
        return f"attachment name {name!r} must be a relative path without '.', '..' or empty parts"
    return None


def build_manifest(attachments: Sequence[tuple[str, bytes, str]]) -> dict:
    """The attachment manifest for ``(name, data, description)`` triples.

    The same dictionary is embedded as :data:`MANIFEST_NAME`; the report's annex
    can render its hash table from it, so that the annex and the manifest
    cannot disagree.  Entries keep the given order.
    """
    entries = []
    seen: set[str] = set()
    for item in attachments:
        try:
            name, data, description = item
        except (TypeError, ValueError):
            raise TypeError("each attachment must be a (name, data, description) tuple") from None
        problem = check_attachment_name(name)
        if problem:
            raise ValueError(problem)
        if name == MANIFEST_NAME:
            raise ValueError(f"{MANIFEST_NAME!r} is reserved for the attachment manifest")
        if name in seen:
            raise ValueError(f"attachment name {name!r} is used twice")
        seen.add(name)
        if not isinstance(data, (bytes, bytearray, memoryview)):
            raise TypeError(f"attachment {name!r}: data must be bytes, not {type(data).__name__}")
        data = bytes(data)
        entries.append({
            "name": name,
            "size": len(data),
            "sha256": hashlib.sha256(data).hexdigest(),
            "description": description or "",
        })
    return {
        "format": MANIFEST_FORMAT,
        "version": MANIFEST_VERSION,
        "hash_algorithm": "sha256",
        "attachments": entries,
    }


def manifest_json(manifest: dict) -> bytes:
    """Canonical bytes of a manifest (sorted keys, 2-space indent, UTF-8, final newline)."""
    return (json.dumps(manifest, indent=2, sort_keys=True, ensure_ascii=False) + "\n").encode()


def parse_manifest(data: bytes) -> tuple[list[dict] | None, str | None]:
    """The entries of an embedded manifest, or None and why it cannot be used."""
    try:
        doc = json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        return None, f"the attachment manifest is not valid JSON ({exc})"
    if not isinstance(doc, dict) or doc.get("format") != MANIFEST_FORMAT:
        return None, "the attachment manifest has an unknown format"
    if doc.get("version") != MANIFEST_VERSION or doc.get("hash_algorithm") != "sha256":
        return None, (f"unsupported attachment manifest version {doc.get('version')!r} "
                      f"/ hash {doc.get('hash_algorithm')!r}")
    entries = doc.get("attachments")
    if not isinstance(entries, list):
        return None, "the attachment manifest has no attachment list"
    for e in entries:
        if not (isinstance(e, dict) and isinstance(e.get("name"), str)
                and isinstance(e.get("size"), int) and isinstance(e.get("sha256"), str)
                and _SHA256_HEX.match(e["sha256"])):
            return None, f"malformed attachment manifest entry {e!r}"
    return entries, None
