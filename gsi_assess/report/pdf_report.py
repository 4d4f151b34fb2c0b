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


class SignedRendering:
    """A signed report begun ahead: a helper process (:class:`~gsi_assess.report.background.Background`)
    imports WeasyPrint while this one builds the report's HTML and attachments, then renders the
    report and its signature block while this one loads pyHanko, the signing code; :meth:`finish`
    signs what it rendered. Without a helper the same happens here, one step after the other.
    """

    def __init__(self, signer, signing, *, fixed_time, location: str | None) -> None:
        from .background import Background

        self.signer, self.signing, self.fixed_time = signer, signing, fixed_time
        self.location = signing.location or location or None
        self.when = dt.datetime.now(dt.timezone.utc).replace(microsecond=0)
        self._sent = False
        self._job = Background(self._render, takes_input=True, warm_up=_import_weasyprint)

    def _render(self, job) -> tuple[bytes, bytes | None]:
        from ..signing.pdf import render_pdf, render_stamp

        html, attachments = job
        pdf = render_pdf(html, base_url=".", attachments=attachments, fixed_time=self.fixed_time)
        try:
            stamp = render_stamp(self.signer, reason=self.signing.reason, location=self.location,
                                 signing_time=self.when)
        except Exception:  # noqa: BLE001 - sign_pdf renders the block itself and says what is wrong with it
            stamp = None
        return pdf, stamp

    def send(self, html: str, attachments) -> None:
        """Give the helper what to render; it lays out the PDF while this process goes on with other work."""
        self._job.send((html, attachments))
        self._sent = True

    def finish(self, html: str, attachments, progress=None) -> bytes:
        """The signed PDF of ``html`` with ``attachments`` (those given to :meth:`send`, if it was called)."""
        from ..progress import SILENT
        from ..signing.pdf import prepare_signing, sign_pdf

        progress = progress or SILENT
        with progress.step("render PDF"):
            if not self._sent:
                self.send(html, attachments)
            try:
                prepare_signing()
            except BaseException:
                self.close()
                raise
            pdf, stamp = self._job.result()
        with progress.step("sign PDF"):
            return sign_pdf(pdf, self.signer, reason=self.signing.reason, location=self.location,
                            signing_time=self.when, rendered_stamp=stamp)

    def close(self) -> None:
        """Stop the helper (the report is not wanted after all)."""
        self._job.close()


def _import_weasyprint() -> None:
    import weasyprint  # noqa: F401


def render_and_sign(html: str, attachments, signer, signing, *, fixed_time, location: str | None,
                    progress=None) -> bytes:
    """Render ``html`` with its attachments and sign it (the same path for dossier and fleet reports)."""
    return SignedRendering(signer, signing, fixed_time=fixed_time, location=location).finish(
        html, attachments, progress)


_STARTED = ("pdf_report", "started")
"""Key of the run cache (``report.cache``) under which :func:`start_pdf` leaves the rendering it began."""


def _signed_inputs(report):
    """The key and settings the report is signed with (:class:`UserError` naming the writer if none)."""
    signer, signing = report.signer, report.signing
    if signer is None or signing is None:
        raise report.error("the pdf writer signs its report, but no signing key is configured",
                           field="outputs.writers",
                           hint="the authority gives its key with --settings FILE or a TEST key with --test-pki DIR")
    return signer, signing


def _rendering_for(report, signer, signing) -> SignedRendering:
    d = report.dossier.dossier
    report_day = dt.datetime.combine(d.assessment.report_date, dt.time(12, 0), tzinfo=dt.timezone.utc)
    return SignedRendering(signer, signing, fixed_time=report_day, location=d.assessment.place)


def _document(report, signer) -> tuple[str, list]:
    """The PDF's HTML and its attachments."""
    from ..signing.manifest import build_manifest
    from .html_report import render_html

    attachments = attachments_for(report)
    return render_html(report, for_pdf=True, manifest=build_manifest(attachments), signer=signer), attachments


def start_pdf(report) -> None:
    """Begin the signed report before the other writers write: its HTML and attachments are built now
    and handed to the helper that lays out the PDF (:class:`SignedRendering`), which then works while
    the other writers write (report.html, results.json). Whatever goes wrong here is left to
    :func:`write_pdf`, which does the same work again and reports it."""
    try:
        signer, signing = _signed_inputs(report)
    except Exception:  # noqa: BLE001 - write_pdf refuses the run with this message
        return
    rendering = _rendering_for(report, signer, signing)
    report.cache.on_close(rendering.close)
    try:
        html, attachments = _document(report, signer)
    except Exception:  # noqa: BLE001 - write_pdf builds the document again and raises this error there
        rendering.close()
        return
    rendering.send(html, attachments)
    report.cache.get(_STARTED, lambda: (rendering, html, attachments))


def write_pdf(report, staging: Path) -> list[str]:
    """Write the signed report.pdf, signed with the authority's key (``report.signer``)."""
    signer, signing = _signed_inputs(report)
    started = report.cache.get(_STARTED, lambda: None)
    if started is not None:
        rendering, html, attachments = started
    else:
        rendering = _rendering_for(report, signer, signing)
        try:
            html, attachments = _document(report, signer)
        except BaseException:
            rendering.close()
            raise
    (staging / REPORT_FILE).write_bytes(rendering.finish(html, attachments, report.progress))
    return [REPORT_FILE]
