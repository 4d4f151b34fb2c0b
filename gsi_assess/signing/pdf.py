"""HTML to PDF with embedded attachments (WeasyPrint), and PAdES B-B signing (pyHanko).

:func:`render_pdf` turns the report HTML into PDF bytes and embeds the
attachments (dossier, input files) plus a machine-readable manifest,
:data:`MANIFEST_NAME`, that lists each attachment's name, size and SHA-256.
Rendering is deterministic: the same HTML, attachments and ``fixed_time`` give
the same bytes.

:func:`sign_pdf` adds one PAdES baseline B-B signature (``/SubFilter
/ETSI.CAdES.detached``) in an incremental update, with a visible signature
block.  The block is rendered by WeasyPrint as well (DejaVu fonts, embedded and
subset), not by pyHanko's text stamp: pyHanko's default stamp font is the
non-embedded Courier, and its embedded-TrueType path mis-scales 2048-unit
fonts such as DejaVu (see the PDF-signing design notes, pitfalls 6 and 7).
Signing with the same key, document and ``signing_time`` gives the same bytes
(deterministic ECDSA, a document ID derived from the inputs).

Page numbers in this module are 1-based (page 1 is the cover); coordinates are
PDF points (1/72 inch) from the bottom-left corner of the page.
"""

from __future__ import annotations

import datetime as dt
import hashlib
import html as html_lib
import io
import logging
import zlib
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from typing import TYPE_CHECKING

from gsi_assess.errors import UserError

from .manifest import MANIFEST_NAME, build_manifest, manifest_json

if TYPE_CHECKING:
    from .keys import ReportSigner

__all__ = [
    "DEFAULT_FIELD_NAME",
    "DEFAULT_SIGNATURE_BOX",
    "DEFAULT_STAMP_TEXT",
    "PdfRenderError",
    "prepare_signing",
    "render_pdf",
    "render_stamp",
    "sign_pdf",
]

DEFAULT_FIELD_NAME = "GsiAssessSignature"

DEFAULT_SIGNATURE_BOX: tuple[int, float, float, float, float] = (1, 56.7, 62.0, 311.8, 124.0)
"""(page, x1, y1, x2, y2) of the visible signature block: page 1, 2 cm from the
left edge, 9 x 2.2 cm, just above a 2 cm bottom margin.  The report's print style
(``@page :first`` in templates/report.html.j2) keeps this rectangle in page 1's bottom
margin, so no content lies under the block."""

DEFAULT_STAMP_TEXT = (
    "Digitally signed by %(signer)s\n"
    "Date: %(ts)s\n"
    "Reason: %(reason)s\n"
    "Location: %(location)s"
)
"""Text of the visible signature block.  Placeholders (``%(name)s``): ``signer``
(common name), ``subject`` (full subject), ``issuer``, ``ts`` (signing time,
UTC), ``reason``, ``location``, ``fingerprint`` (SHA-256 of the certificate).
For a test certificate a red "TEST KEY" line is always added."""

_TEST_KEY_LINE = "TEST KEY \u2014 not valid for real approvals"



class PdfRenderError(RuntimeError):
    """WeasyPrint could not render the report faithfully (missing image, stylesheet, ...)."""


# --------------------------------------------------------------------------
# Rendering
# --------------------------------------------------------------------------


def _utc_seconds(t: dt.datetime, what: str) -> dt.datetime:
    if not isinstance(t, dt.datetime):
        raise TypeError(f"{what} must be a datetime")
    if t.tzinfo is None or t.utcoffset() is None:
        raise ValueError(f"{what} must be timezone-aware (e.g. datetime(..., tzinfo=timezone.utc))")
    return t.astimezone(dt.timezone.utc).replace(microsecond=0)


class _CollectErrors(logging.Handler):
    def __init__(self) -> None:
        super().__init__(level=logging.ERROR)
        self.messages: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        try:
            self.messages.append(record.getMessage())
        except Exception:  # pragma: no cover - a broken log call must not hide the error
            self.messages.append(str(record.msg))


@contextmanager
def _weasyprint_errors_fatal() -> Iterator[_CollectErrors]:
    """Turn WeasyPrint's logged errors and fatal fetch errors into :class:`PdfRenderError`."""
    try:
        from weasyprint.urls import FatalURLFetchingError
    except ImportError:  # pragma: no cover - WeasyPrint < 68
        FatalURLFetchingError = ()  # noqa: N806
    logger = logging.getLogger("weasyprint")
    handler = _CollectErrors()
    logger.addHandler(handler)
    try:
        yield handler
    except FatalURLFetchingError as exc:  # a BaseException: must not escape `except Exception`
        cause = f" ({exc.__cause__})" if exc.__cause__ else ""
        raise PdfRenderError(f"a resource could not be loaded: {exc}{cause}") from None
    finally:
        logger.removeHandler(handler)
    if handler.messages:
        raise PdfRenderError("WeasyPrint reported errors while rendering: "
                             + "; ".join(handler.messages))


@contextmanager
def _collector_paused() -> Iterator[None]:
    """No cyclic garbage collection while WeasyPrint lays out and writes a report.

    The layout makes hundreds of thousands of short-lived objects, which keep setting off the collector's
    walks over every object of the process (a fifth of the layout's time on the example report); what it
    makes is freed by reference counting nearly all the same (a few MiB more at the peak), and the cycles
    that are left are collected as usual once the collector is on again.
    """
    import gc

    was_on = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_on:
            gc.enable()


@contextmanager
def _font_timestamps(when: dt.datetime) -> Iterator[None]:
    """Date every font subset WeasyPrint embeds at ``when``.

    Where HarfBuzz's subsetter is missing WeasyPrint subsets fonts with
    fontTools, which stamps each subset's ``head.modified`` with the current
    time unless ``SOURCE_DATE_EPOCH`` is set: without this the same report
    rendered a second later gives different bytes.
    """
    import os

    previous = os.environ.get("SOURCE_DATE_EPOCH")
    os.environ["SOURCE_DATE_EPOCH"] = str(int(when.timestamp()))
    try:
        yield
    finally:
        if previous is None:
            os.environ.pop("SOURCE_DATE_EPOCH", None)
        else:
            os.environ["SOURCE_DATE_EPOCH"] = previous


DEFLATE_LEVEL = 6
"""zlib level of the PDF's streams (page content, fonts, images, attachments). WeasyPrint's PDF writer,
pydyf, deflates every stream at level 9; on the example report level 6 takes half the time (0.19 s
instead of 0.37 s for its 2 MB of attachments) for a file 0.6 % larger."""


class _Deflate:
    """The ``zlib`` module as pydyf sees it, with every ``compressobj`` at :data:`DEFLATE_LEVEL`."""

    def __getattr__(self, name):
        return getattr(zlib, name)

    @staticmethod
    def compressobj(level: int = -1, *args, **kwargs):
        return zlib.compressobj(DEFLATE_LEVEL, *args, **kwargs)


@contextmanager
def _deflate_level() -> Iterator[None]:
    """Deflate the PDF's streams at :data:`DEFLATE_LEVEL` (pydyf has no setting for it). Where pydyf no
    longer holds ``zlib`` as a module attribute, its own level stays."""
    import pydyf

    if getattr(pydyf, "zlib", None) is not zlib:
        yield
        return
    pydyf.zlib = _Deflate()
    try:
        yield
    finally:
        pydyf.zlib = zlib


def _url_fetcher():
    """Offline fetcher: file: and data: URLs only, any failure stops rendering."""
    try:
        from weasyprint import URLFetcher
    except ImportError:  # WeasyPrint < 68: keep its default fetcher
        return None
    return URLFetcher(allowed_protocols={"file", "data"}, fail_on_errors=True)


def _w3c(t: dt.datetime) -> str:
    return t.strftime("%Y-%m-%dT%H:%M:%SZ")


def render_pdf(
    html: str,
    *,
    base_url: str,
    attachments: Sequence[tuple[str, bytes, str]],
    fixed_time: dt.datetime,
) -> bytes:
    """Render ``html`` to PDF with WeasyPrint and embed ``attachments``.

    :param base_url: base for relative URLs in the HTML (a directory path or a
        ``file:`` URL).  Only ``file:`` and ``data:`` resources are fetched; a
        resource that cannot be loaded is an error, not a silently missing
        figure.
    :param attachments: ``(name, data, description)`` triples, embedded as PDF
        file attachments.  :data:`MANIFEST_NAME` is added automatically.
    :param fixed_time: timezone-aware time used as the document's creation
        and modification date and for every attachment's dates, so that the
        output is byte-for-byte reproducible.
    :raises PdfRenderError: if WeasyPrint logs an error (e.g. an image or
        stylesheet that failed to load).
    """
    import weasyprint

    when = _utc_seconds(fixed_time, "fixed_time")
    manifest = build_manifest(attachments)
    items = [(name, bytes(data), description or "") for name, data, description in attachments]
    items.append((MANIFEST_NAME, manifest_json(manifest),
                  "gsi-assess attachment manifest: name, size and SHA-256 of every attachment"))
    # PDF name trees must be sorted by key (the UTF-8 file name).
    items.sort(key=lambda item: item[0].encode("utf-8"))

    fetcher = _url_fetcher()
    extra = {} if fetcher is None else {"url_fetcher": fetcher}
    with _weasyprint_errors_fatal(), _font_timestamps(when), _collector_paused():
        pdf_attachments = [
            weasyprint.Attachment(string=data, base_url=base_url, name=name,
                                  description=description, created=when, modified=when,
                                  relationship="Source" if name != MANIFEST_NAME else "Data",
                                  **extra)
            for name, data, description in items
        ]
        document = weasyprint.HTML(string=html, base_url=base_url, **extra).render()
        document.metadata.created = _w3c(when)
        document.metadata.modified = _w3c(when)
        # pdf_identifier=True: a trailer /ID derived from the content (stable, and kept by signing)
        with _deflate_level():
            pdf = document.write_pdf(attachments=pdf_attachments, pdf_identifier=True)
    return pdf


# --------------------------------------------------------------------------
# Signing
# --------------------------------------------------------------------------


def _stamp_html(lines: list[tuple[str, str]], width: float, height: float, font_pt: float) -> str:
    body = "".join(f'<div class="{cls}">{html_lib.escape(text)}</div>' for cls, text in lines)
    return f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><style>
@page {{ size: {width:.2f}pt {height:.2f}pt; margin: 0; padding: 2.5pt 4.5pt;
         border: 0.8pt solid #1f3a5f; background: #f3f6fa; }}
html, body {{ margin: 0; padding: 0; }}
body {{ font-family: "DejaVu Sans", sans-serif; font-size: {font_pt}pt; line-height: 1.22;
        color: #111; }}
div {{ white-space: pre-wrap; overflow-wrap: anywhere; }}
.first {{ font-weight: bold; color: #1f3a5f; }}
.test {{ font-weight: bold; color: #b00000; }}
</style></head><body>{body}</body></html>"""


def _render_stamp(text: str, width: float, height: float, is_test: bool, when: dt.datetime) -> bytes:
    """The signature block as a one-page PDF of exactly width x height points."""
    import weasyprint

    raw = text.split("\n")
    lines = [("first" if i == 0 else "line", s) for i, s in enumerate(raw)]
    if is_test:
        lines.append(("test", _TEST_KEY_LINE))
    fetcher = _url_fetcher()
    extra = {} if fetcher is None else {"url_fetcher": fetcher}
    size = 9.0
    while size >= 4.5:
        with _weasyprint_errors_fatal(), _font_timestamps(when):
            doc = weasyprint.HTML(string=_stamp_html(lines, width, height, size), **extra).render()
            if len(doc.pages) == 1:
                doc.metadata.created = doc.metadata.modified = None
                return doc.write_pdf()
        size -= 0.5
    raise UserError("the signature block text does not fit into the visible signature box",
                    hint="make the box larger or the stamp text shorter")


def _stamp_appearance(pdf_bytes: bytes):
    """pyHanko content drawing page 1 of ``pdf_bytes`` (the rendered stamp) as a form XObject.

    Like pyHanko's ImportedPdfPage, but from bytes and under a fixed resource
    name (ImportedPdfPage picks a random one, which would make signing
    non-deterministic).
    """
    from pyhanko.pdf_utils import content, layout
    from pyhanko.pdf_utils.reader import PdfFileReader

    resource = "/GsiStamp"

    class _StampPage(content.PdfContent):
        def render(self) -> bytes:
            writer = self._ensure_writer
            xobj = writer.import_page_as_xobject(PdfFileReader(io.BytesIO(pdf_bytes)), page_ix=0)
            self.resources.xobject[resource] = xobj
            x1, y1, x2, y2 = (float(v) for v in xobj.get_object()["/BBox"])
            self.box = layout.BoxConstraints(width=abs(x2 - x1), height=abs(y2 - y1))
            return resource.encode("ascii") + b" Do"

    return _StampPage()


def _page_media_box(page_obj) -> tuple[float, float, float, float]:
    node = page_obj
    for _ in range(64):
        if node is None:
            break
        if "/MediaBox" in node:
            x1, y1, x2, y2 = (float(v) for v in node["/MediaBox"])
            return min(x1, x2), min(y1, y2), max(x1, x2), max(y1, y2)
        node = node.get("/Parent")
        node = node.get_object() if node is not None else None
    raise ValueError("page without a /MediaBox")


def _pdf_signer_class():
    from pyhanko.sign import signers

    class _PinnedTimePdfSigner(signers.PdfSigner):
        """PdfSigner whose signing session uses a given time instead of 'now'."""

        def __init__(self, *args, system_time: dt.datetime, **kwargs):
            super().__init__(*args, **kwargs)
            self._gsi_system_time = system_time

        def init_signing_session(self, pdf_out, existing_fields_only=False):
            session = super().init_signing_session(pdf_out, existing_fields_only=existing_fields_only)
            session.system_time = self._gsi_system_time
            return session

    return _PinnedTimePdfSigner


def _pin_document_id(writer, seed: bytes) -> None:
    """Replace the random second part of the trailer /ID by one derived from ``seed``.

    pyHanko draws it from os.urandom; the first part (the document's permanent
    identifier) is kept as PDF requires.
    """
    from pyhanko.pdf_utils import generic

    current = getattr(writer, "_document_id", None)
    if current is None or len(current) != 2:  # pyHanko internals changed: stay random
        return
    id2 = hashlib.sha256(b"gsi-assess signed revision\x00" + seed).digest()[:16]
    writer._document_id = generic.ArrayObject([current[0], generic.ByteStringObject(id2)])


def _pin_modification_time(writer, when: dt.datetime) -> None:
    """Make pyHanko write ``when`` as the document's ModDate (Info and XMP) instead of 'now'.

    pyHanko resets ``document_meta.last_modified`` to the string 'now' just
    before writing and resolves it with the local clock and time zone; the
    signed revision was modified at the signing time, so that is what we record.
    """
    meta = writer.document_meta
    base = type(meta)

    class _PinnedMeta(base):  # type: ignore[misc, valid-type]
        def __setattr__(self, name, value):
            if name == "last_modified" and value == "now":
                value = when
            super().__setattr__(name, value)

    try:
        meta.__class__ = _PinnedMeta
    except TypeError:  # pyHanko internals changed: the date stays 'now'
        return
    meta.last_modified = when


def prepare_signing() -> None:
    """Import what :func:`sign_pdf` and its self-check use (pyHanko), so that it can be done while a PDF renders."""
    from ._pyhanko import import_pyhanko

    import_pyhanko()
    from pyhanko import stamp  # noqa: F401
    from pyhanko.pdf_utils import incremental_writer, layout  # noqa: F401
    from pyhanko.sign import fields, signers  # noqa: F401

    from . import verify  # noqa: F401


def _stamp(signer: "ReportSigner", when: dt.datetime, reason: str, location: str | None,
           box: tuple[float, float, float, float], stamp_text: str) -> bytes:
    values = {
        "signer": signer.common_name,
        "subject": signer.subject,
        "issuer": signer.issuer,
        "ts": when.strftime("%Y-%m-%d %H:%M:%S UTC"),
        "reason": reason or "",
        "location": location or "",
        "fingerprint": signer.fingerprint_sha256,
    }
    try:
        text = stamp_text % values
    except KeyError as exc:
        raise UserError(f"unknown placeholder %({exc.args[0]})s in the signature stamp text",
                        hint="known: " + ", ".join(sorted(values))) from None
    except (TypeError, ValueError) as exc:
        raise UserError(f"bad signature stamp text: {exc}",
                        hint="write a literal % as %%") from None
    x1, y1, x2, y2 = box
    return _render_stamp(text, x2 - x1, y2 - y1, signer.is_test, when)


def render_stamp(
    signer: "ReportSigner",
    *,
    reason: str,
    location: str | None,
    signing_time: dt.datetime,
    visible_box: tuple[int, float, float, float, float] | None = None,
    stamp_text: str = DEFAULT_STAMP_TEXT,
) -> bytes:
    """The visible signature block :func:`sign_pdf` draws for these arguments, as a one-page PDF.

    Rendered ahead (for example while the report itself renders) and passed to :func:`sign_pdf` as
    ``rendered_stamp``, it gives the same signed bytes as letting :func:`sign_pdf` render it.

    :raises UserError: an unknown placeholder in ``stamp_text``, or text too long for the box.
    """
    when = _utc_seconds(signing_time, "signing_time")
    _, x1, y1, x2, y2 = visible_box if visible_box is not None else DEFAULT_SIGNATURE_BOX
    return _stamp(signer, when, reason, location, (x1, y1, x2, y2), stamp_text)


def sign_pdf(
    pdf: bytes,
    signer: "ReportSigner",
    *,
    field_name: str = DEFAULT_FIELD_NAME,
    reason: str,
    location: str | None,
    signing_time: dt.datetime | None = None,
    visible_box: tuple[int, float, float, float, float] | None = None,
    stamp_text: str = DEFAULT_STAMP_TEXT,
    contact_info: str | None = None,
    self_check: bool = True,
    rendered_stamp: bytes | None = None,
) -> bytes:
    """Sign ``pdf`` with one PAdES baseline B-B signature and a visible signature block.

    :param signer: from :func:`gsi_assess.signing.keys.load_signer`.
    :param field_name: name of the new signature field (no dots).
    :param reason: ``/Reason`` of the signature, e.g. "Type-approval report".
    :param location: ``/Location``, e.g. "Ispra, IT"; may be ``None``.
    :param signing_time: timezone-aware time claimed by the signer (``/M`` and
        the stamp), truncated to seconds; default now.  The certificate must be
        valid at that time.  This is the signer's claim, not a trusted
        timestamp (that would be B-T, which needs a TSA).
    :param visible_box: ``(page, x1, y1, x2, y2)``, page 1-based, PDF points from
        the bottom-left corner; ``None`` means :data:`DEFAULT_SIGNATURE_BOX`.
    :param stamp_text: text of the block, see :data:`DEFAULT_STAMP_TEXT`.
    :param self_check: verify the result (integrity, coverage, manifest) before
        returning it, and raise ``RuntimeError`` if that fails.
    :param rendered_stamp: the signature block rendered ahead by :func:`render_stamp` with the
        same signer, time, reason, location, box and text; None renders it here.
    :returns: the signed PDF.
    :raises UserError: certificate not valid at ``signing_time``, a box outside
        the page or too small for the text, an unknown stamp placeholder.
    """
    from ._pyhanko import import_pyhanko, quiet_pyhanko

    import_pyhanko()
    from pyhanko import stamp
    from pyhanko.pdf_utils import layout
    from pyhanko.pdf_utils.incremental_writer import IncrementalPdfFileWriter
    from pyhanko.pdf_utils.misc import PdfError
    from pyhanko.sign import fields, signers

    if not field_name or "." in field_name:
        raise ValueError("field_name must be non-empty and contain no '.'")
    when = _utc_seconds(signing_time or dt.datetime.now(dt.timezone.utc), "signing_time")
    signer.check_valid_at(when)

    try:
        writer = IncrementalPdfFileWriter(io.BytesIO(pdf), strict=True)
    except (PdfError, ValueError) as exc:
        raise ValueError(f"cannot read the PDF to sign: {exc}") from exc
    if writer.prev.embedded_signatures:
        raise ValueError("the PDF is already signed; a report carries exactly one signature")

    page, x1, y1, x2, y2 = visible_box if visible_box is not None else DEFAULT_SIGNATURE_BOX
    n_pages = int(writer.root["/Pages"]["/Count"])
    if not isinstance(page, int) or not 1 <= page <= n_pages:
        raise UserError(f"signature box page {page} does not exist (the report has {n_pages} pages;"
                        " pages count from 1)")
    if not (x2 - x1 >= 72 and y2 - y1 >= 24):
        raise UserError(f"signature box {(x1, y1, x2, y2)} is too small or inverted "
                        "(need x1 < x2, y1 < y2, at least 72 x 24 points)")
    page_ref, _ = writer.find_page_for_modification(page - 1)
    mx1, my1, mx2, my2 = _page_media_box(page_ref.get_object())
    if x1 < mx1 or y1 < my1 or x2 > mx2 or y2 > my2:
        raise UserError(f"signature box {(x1, y1, x2, y2)} lies outside page {page} "
                        f"({mx1:g} {my1:g} {mx2:g} {my2:g})")

    stamp_pdf = rendered_stamp if rendered_stamp is not None else _stamp(
        signer, when, reason, location, (x1, y1, x2, y2), stamp_text)

    style = stamp.StaticStampStyle(
        background=_stamp_appearance(stamp_pdf),
        background_opacity=1.0,
        border_width=0,
        background_layout=layout.SimpleBoxLayoutRule(
            x_align=layout.AxisAlignment.ALIGN_MID,
            y_align=layout.AxisAlignment.ALIGN_MID,
            margins=layout.Margins.uniform(0)),
    )
    fields.append_signature_field(
        writer, fields.SigFieldSpec(sig_field_name=field_name, on_page=page - 1,
                                    box=(x1, y1, x2, y2)))
    _pin_modification_time(writer, when)
    _pin_document_id(writer, hashlib.sha256(pdf).digest() + when.isoformat().encode()
                     + bytes.fromhex(signer.fingerprint_sha256))
    meta = signers.PdfSignatureMetadata(
        field_name=field_name,
        subfilter=fields.SigSeedSubFilter.PADES,
        reason=reason or None,
        location=location or None,
        contact_info=contact_info or None,
    )
    pdf_signer = _pdf_signer_class()(meta, signer=signer.pyhanko_signer, stamp_style=style,
                                     system_time=when)
    out = io.BytesIO()
    with quiet_pyhanko():
        pdf_signer.sign_pdf(writer, output=out)
    signed = out.getvalue()

    if self_check:
        from .verify import _verify_bytes

        report = _verify_bytes(signed, trust_anchors=None, label="freshly signed report")
        if report.problems:
            raise RuntimeError("the freshly signed PDF does not verify: " + "; ".join(report.problems))
    return signed
