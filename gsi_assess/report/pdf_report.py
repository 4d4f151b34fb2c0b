"""``report.pdf``: the HTML report rendered by WeasyPrint, every input embedded, signed (PAdES B-B).

The PDF fails closed: if the key cannot be loaded, the rendering fails or the
signature does not verify, nothing is written (the pipeline's staging
directory is discarded).
"""

from __future__ import annotations

import datetime as dt
import hashlib
from pathlib import Path

from .json_report import RESULTS_FILE, results_json

REPORT_FILE = "report.pdf"


def attachment_name(given: str, resolved: Path, base_dir: Path, package: str | None = None) -> str:
    """Name of an input inside the PDF: its path relative to the dossier where possible; a plugin's
    resource as ``plugins/PACKAGE/PATH``; a file from a folder the authority allowed as
    ``external/FOLDER-ID/NAME``, where FOLDER-ID (8 hex digits of the SHA-256 of the file's resolved
    folder) keeps two files of one name from two folders apart without publishing where they lie."""
    if package is not None:
        return f"plugins/{package}/{given}"
    real = resolved.resolve()
    try:
        return real.relative_to(base_dir.resolve()).as_posix()
    except ValueError:
        folder_id = hashlib.sha256(str(real.parent).encode("utf-8", "surrogateescape")).hexdigest()[:8]
        return f"external/{folder_id}/{real.name}"


def attachments_for(report) -> list[tuple[str, bytes, str]]:
    """(name, bytes, description) of the dossier, every input file and results.json of ``report``
    (a :class:`~gsi_assess.contract.ReportInput`).

    :raises UserError: if any of them holds key material (a private key, a PKCS#12 bundle).
    """
    from ..signing.authority import refuse_key_material

    loaded = report.dossier
    items = [(loaded.path.name, loaded.path.read_bytes(), "dossier")]
    seen = {loaded.path.name: loaded.path.resolve()}
    for source in report.inputs:
        name = attachment_name(source.given, source.path, loaded.base_dir, source.package)
        real = source.path.resolve()
        if name in seen:
            if seen[name] != real:  # one name, two files: the report would carry only one of them
                raise report.error(f"two inputs would be embedded as {name!r} ({seen[name]} and {real})",
                                   hint="rename one of the files")
            continue
        seen[name] = real
        items.append((name, source.path.read_bytes(), f"input {source.given}, named by {source.role}"))
    items.append((RESULTS_FILE, results_json(report.result).encode("utf-8"), "results of this assessment"))
    for name, data, _ in items:
        refuse_key_material(name, data, file=str(loaded.path))
    return items


def render_and_sign(html: str, attachments, signer, signing, *, fixed_time, location: str | None,
                    progress=None) -> bytes:
    """Render ``html`` with its attachments and sign it (the same path for dossier and fleet reports).

    A helper process (:class:`~gsi_assess.report.background.Background`) renders the report and the
    signature block with WeasyPrint while this one loads pyHanko, the signing code.
    """
    from ..progress import SILENT
    from ..signing.pdf import prepare_signing, render_pdf, render_stamp, sign_pdf
    from .background import Background

    progress = progress or SILENT
    when = dt.datetime.now(dt.timezone.utc).replace(microsecond=0)
    location = signing.location or location or None

    def render() -> tuple[bytes, bytes | None]:
        pdf = render_pdf(html, base_url=".", attachments=attachments, fixed_time=fixed_time)
        try:
            stamp = render_stamp(signer, reason=signing.reason, location=location, signing_time=when)
        except Exception:  # noqa: BLE001 - sign_pdf renders the block itself and says what is wrong with it
            stamp = None
        return pdf, stamp

    with progress.step("render PDF"):
        rendering = Background(render)
        try:
            prepare_signing()
        except BaseException:
            rendering.close()
            raise
        pdf, stamp = rendering.result()
    with progress.step("sign PDF"):
        return sign_pdf(pdf, signer, reason=signing.reason, location=location, signing_time=when,
                        rendered_stamp=stamp)


def write_pdf(report, staging: Path) -> list[str]:
    """Write the signed report.pdf, signed with the authority's key (``report.signer``)."""
    from ..signing.manifest import build_manifest
    from .html_report import render_html

    d = report.dossier.dossier
    signer, signing = report.signer, report.signing
    if signer is None or signing is None:
        raise report.error("the pdf writer signs its report, but no signing key is configured",
                           field="outputs.writers",
                           hint="the authority gives its key with --settings FILE or a TEST key with --test-pki DIR")
    attachments = attachments_for(report)
    manifest = build_manifest(attachments)
    html = render_html(report, for_pdf=True, manifest=manifest, signer=signer)
    report_day = dt.datetime.combine(d.assessment.report_date, dt.time(12, 0), tzinfo=dt.timezone.utc)
    signed = render_and_sign(html, attachments, signer, signing, fixed_time=report_day,
                             location=d.assessment.place, progress=report.progress)
    (staging / REPORT_FILE).write_bytes(signed)
    return [REPORT_FILE]
