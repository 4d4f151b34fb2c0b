"""Offline, strict verification of a signed gsi-assess report.

:func:`verify_pdf` accepts a report only when all of these hold:

* the file has exactly one signature, a PAdES one (``ETSI.CAdES.detached``);
* the signature is *intact* (the digest of the signed bytes matches) and
  *valid* (the signature value verifies with the signer's certificate);
* the signer's certificate chains to one of the given trust roots (offline:
  nothing is fetched; revocation is not checked);
* the signed byte range covers the whole file: it starts at byte 0, its only
  gap is exactly the ``<...>`` signature value, it ends at the last byte of the
  file, there is no incremental update after the signed revision, and the
  unused padding of the signature value is all zeros.  pyHanko accepts
  appended junk and some later updates (metadata, DSS) as harmless; we do not;
* every embedded attachment is listed in the embedded manifest
  (``gsi-assess-manifest.json``) with the same size and SHA-256, and nothing
  is embedded that the manifest does not list.
* the CMS container is exactly what gsi-assess writes: one signer info, no
  unsigned attributes, no CRLs, a certificate set that is exactly the signer's
  certificate and its issuers up to (not including) a root, canonical DER
  (re-encoding gives the same bytes), written in upper-case hex; these parts
  are not covered by the signature value, so a validator that ignores them
  would accept them altered;
* the signer's certificate may sign documents: key usage digitalSignature or
  nonRepudiation, and an extended key usage, where it has one, that allows
  signing documents (:data:`~gsi_assess.signing.keys.DOCUMENT_SIGNING_EKUS`;
  a TLS server certificate is refused).  pyHanko's key-usage settings are set
  to the same policy.

Not checked (stated in every report's notes and in the README): revocation
(offline: no CRL or OCSP is fetched), and the signing time, which is the
signer's claim (PAdES B-B has no trusted timestamp); certificates are checked
for validity *now*, so an expired signer fails with that diagnosis.

Every failed condition adds one plain-language line to
:attr:`VerificationReport.problems`.
"""

from __future__ import annotations

import datetime as dt
import hashlib
import io
import os
import re
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

from gsi_assess.errors import UserError

from .manifest import MANIFEST_NAME, check_attachment_name, parse_manifest

__all__ = [
    "AttachmentCheck",
    "VerificationReport",
    "extract_attachments",
    "load_trust_roots",
    "verify_pdf",
]

_PADES_SUBFILTER = "/ETSI.CAdES.detached"
_HEX = re.compile(rb"^[0-9A-Fa-f]*$")


@dataclass
class AttachmentCheck:
    """One embedded file compared with its manifest entry."""

    name: str
    ok: bool
    size: int | None = None
    """Actual size in bytes (``None`` if the file is missing or unreadable)."""
    sha256: str | None = None
    """Actual SHA-256, hex."""
    expected_size: int | None = None
    expected_sha256: str | None = None
    description: str = ""
    problem: str | None = None


@dataclass
class VerificationReport:
    """What :func:`verify_pdf` found.  :attr:`ok` is the verdict."""

    file: str | None = None
    file_size: int = 0
    signature_field: str | None = None
    signer_subject: str | None = None
    signer_issuer: str | None = None
    signer_fingerprint_sha256: str | None = None
    signing_time: dt.datetime | None = None
    """Time claimed by the signer (``/M``); not a trusted timestamp."""
    reason: str | None = None
    location: str | None = None
    trust_root_subject: str | None = None
    test_key: bool = False
    """The signer's certificate is gsi-assess TEST material."""
    intact: bool = False
    valid: bool = False
    trusted: bool = False
    covers_whole_file: bool = False
    attachments_ok: bool = False
    attachments: list[AttachmentCheck] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    """Facts worth knowing that do not fail verification."""

    @property
    def ok(self) -> bool:
        """True only if every check passed."""
        return (self.intact and self.valid and self.trusted and self.covers_whole_file
                and self.attachments_ok and not self.problems)

    def to_dict(self) -> dict:
        """JSON-ready dictionary (times as ISO 8601 strings)."""
        d = asdict(self)
        d["signing_time"] = self.signing_time.isoformat() if self.signing_time else None
        d["ok"] = self.ok
        return d


# --------------------------------------------------------------------------
# Inputs
# --------------------------------------------------------------------------


def _read_input(data_or_path) -> tuple[bytes, str | None]:
    if isinstance(data_or_path, (bytes, bytearray, memoryview)):
        return bytes(data_or_path), None
    path = Path(data_or_path)
    try:
        return path.read_bytes(), str(path)
    except FileNotFoundError:
        raise UserError("file not found", file=path) from None
    except IsADirectoryError:
        raise UserError("is a directory, not a PDF file", file=path) from None
    except OSError as exc:
        raise UserError(f"cannot read the file: {exc.strerror}", file=path) from exc


def load_trust_roots(paths: Sequence[str | os.PathLike[str]]) -> list:
    """Load trust-root certificates (PEM, possibly several per file, or DER) as asn1crypto objects.

    :raises UserError: missing file, or a file with no certificate in it.
    """
    from asn1crypto import pem as asn1_pem
    from asn1crypto import x509 as asn1_x509

    roots = []
    for p in paths:
        path = Path(p)
        try:
            data = path.read_bytes()
        except FileNotFoundError:
            raise UserError("trust root file not found", file=path) from None
        except OSError as exc:
            raise UserError(f"cannot read the trust root file: {exc.strerror}", file=path) from exc
        try:
            if asn1_pem.detect(data):
                ders = [der for kind, _, der in asn1_pem.unarmor(data, multiple=True)
                        if kind in ("CERTIFICATE", "TRUSTED CERTIFICATE")]
            else:
                ders = [data]
            certs = [asn1_x509.Certificate.load(der) for der in ders]
            for c in certs:
                c.native  # parse fully now, so that garbage fails here
        except Exception:
            raise UserError("not a certificate file (PEM or DER)", file=path) from None
        if not certs:
            raise UserError("no certificate in the trust root file", file=path)
        roots.extend(certs)
    return roots


# --------------------------------------------------------------------------
# Verification
# --------------------------------------------------------------------------


def verify_pdf(data_or_path, *, trust_roots: Sequence[str | os.PathLike[str]]) -> VerificationReport:
    """Verify a signed report offline and strictly (see the module docstring).

    :param data_or_path: the PDF as bytes, or its path.
    :param trust_roots: certificate files of the roots the signer must chain
        to.  With none, the report cannot be ``ok``.
    :raises UserError: the report or a trust-root file cannot be read.  Every
        problem *with the report's content* is a line in ``problems`` instead.
    """
    data, label = _read_input(data_or_path)
    anchors = load_trust_roots(trust_roots)
    return _verify_bytes(data, trust_anchors=anchors, label=label)


def _verify_bytes(data: bytes, *, trust_anchors: list | None, label: str | None) -> VerificationReport:
    """Core of :func:`verify_pdf`.  ``trust_anchors=None`` skips the trust check (self-check)."""
    from ._pyhanko import import_pyhanko, quiet_pyhanko

    import_pyhanko()
    from pyhanko.pdf_utils.reader import PdfFileReader

    rep = VerificationReport(file=label, file_size=len(data))
    problems = rep.problems
    if not data.startswith(b"%PDF-"):
        problems.append("not a PDF file (it does not start with %PDF-)")
        return rep
    try:
        with quiet_pyhanko():
            reader = PdfFileReader(io.BytesIO(data), strict=True)
            sigs = list(reader.embedded_signatures)
    except Exception as exc:
        problems.append(f"the file is damaged: it cannot be read as a PDF ({_short(exc)})")
        return rep

    if not sigs:
        problems.append("the file is not signed")
    else:
        if len(sigs) > 1:
            problems.append(f"the file has {len(sigs)} signatures; a gsi-assess report has exactly one "
                            "(a later signature or timestamp was added)")
        _check_signature(reader, sigs[0], data, trust_anchors, rep)

    try:
        with quiet_pyhanko():
            _check_attachments(reader, rep)
    except Exception as exc:
        rep.attachments_ok = False
        problems.append(f"the embedded files cannot be read ({_short(exc)})")
    return rep


def _short(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__


def _check_signature(reader, sig, data: bytes, trust_anchors, rep: VerificationReport) -> None:
    from cryptography import x509 as pyca_x509
    from pyhanko.sign.validation import validate_pdf_signature
    from pyhanko.sign.validation.settings import KeyUsageConstraints
    from pyhanko.sign.validation.status import ModificationLevel, SignatureCoverageLevel
    from pyhanko_certvalidator import ValidationContext

    from ._pyhanko import quiet_pyhanko
    from .keys import is_test_certificate

    problems = rep.problems
    rep.signature_field = sig.field_name
    sig_obj = sig.sig_object
    rep.reason = _opt_str(sig_obj.get("/Reason"))
    rep.location = _opt_str(sig_obj.get("/Location"))
    try:
        rep.signing_time = sig.self_reported_timestamp
    except Exception:
        rep.signing_time = None

    if sig.sig_object_type != "/Sig":
        problems.append(f"the signature is a {sig.sig_object_type} (e.g. a document timestamp), "
                        "not a signature by the authority")
    subfilter = str(sig_obj.get("/SubFilter", ""))
    if subfilter != _PADES_SUBFILTER:
        problems.append(f"not a PAdES signature (SubFilter {subfilter or 'missing'}, "
                        f"expected {_PADES_SUBFILTER})")

    # Signer identity, even if validation fails below.
    cert = None
    try:
        cert = pyca_x509.load_der_x509_certificate(sig.signer_cert.dump())
        rep.signer_subject = cert.subject.rfc4514_string()
        rep.signer_issuer = cert.issuer.rfc4514_string()
        rep.signer_fingerprint_sha256 = hashlib.sha256(sig.signer_cert.dump()).hexdigest()
        rep.test_key = is_test_certificate(cert)
    except Exception as exc:
        problems.append(f"the signer's certificate cannot be read ({_short(exc)})")

    rep.covers_whole_file = _check_byte_range(data, sig, problems)

    total = reader.xrefs.total_revisions
    later = total - 1 - sig.signed_revision
    if later > 0:
        problems.append(f"the file was changed after signing: {later} incremental update(s) "
                        "follow the signed revision")
        rep.covers_whole_file = False

    anchors = list(trust_anchors or [])
    vc = ValidationContext(trust_roots=anchors, allow_fetching=False, revocation_mode="soft-fail")
    from .keys import DOCUMENT_SIGNING_EKUS, document_signing_problem

    # pyHanko's own key-usage policy, set to ours: digitalSignature or nonRepudiation, and an extended key
    # usage (where the certificate has one) that allows signing documents.
    kuc = KeyUsageConstraints(key_usage={"digital_signature", "non_repudiation"}, match_all_key_usages=False,
                              extd_key_usage={_asn1_purpose(oid) for oid in DOCUMENT_SIGNING_EKUS},
                              explicit_extd_key_usage_required=False)
    usage_problem = document_signing_problem(cert) if cert is not None else None
    if usage_problem is not None:
        problems.append(f"the signer's certificate may not sign documents: {usage_problem}")
    try:
        with quiet_pyhanko():
            status = validate_pdf_signature(sig, vc, key_usage_settings=kuc)
    except Exception as exc:
        problems.append(f"the signature is damaged or malformed and cannot be validated ({_short(exc)})")
        rep.covers_whole_file = False
        return

    rep.intact = bool(status.intact)
    rep.valid = bool(status.valid)
    rep.trusted = bool(status.trusted) and bool(anchors)
    if not status.intact:
        problems.append("the signed content was changed: the digest of the signed bytes does not "
                        "match the one in the signature")
    elif not status.valid:
        problems.append("the signature value does not verify with the signer's certificate")

    if trust_anchors is not None and not (status.intact and status.valid):
        problems.append("the signer's certificate chain was not evaluated, because the signature "
                        "itself is broken")
    elif trust_anchors is not None:
        if not anchors:
            problems.append("no trust root given: the signer's certificate chain was not checked "
                            "(give the root certificate with --trust ROOT.pem)")
        elif not status.trusted:
            why = status.trust_problem_indic
            roots = "; ".join(_subject_of(a) for a in anchors)
            reasons = _trust_reasons(sig, cert, anchors, rep.signing_time)
            if usage_problem is not None and not reasons:
                reasons = ["pyHanko's key-usage policy refused it for the reason above"]
            text = ("the signer's certificate does not chain to the trust root"
                    f"{'s' if len(anchors) > 1 else ''} ({roots})")
            if reasons:
                text += ": " + "; ".join(reasons)
            if why is not None:
                text += f" [{why.name}]"
            problems.append(text)
        else:
            rep.trust_root_subject = _trust_root_subject(status)

    if status.coverage != SignatureCoverageLevel.ENTIRE_FILE:
        if rep.covers_whole_file:  # our own check passed, pyHanko's did not: report both
            problems.append(f"pyHanko does not consider the whole file signed "
                            f"(coverage {getattr(status.coverage, 'name', status.coverage)})")
        rep.covers_whole_file = False
    level = status.modification_level
    if level is not None and level != ModificationLevel.NONE:
        problems.append(f"the file was modified after signing (modification level {level.name})")
    if status.docmdp_ok is False:
        problems.append("the changes after signing violate the document's modification policy")
    rep.notes.append("revocation was not checked (offline verification)")
    rep.notes.append("the signing time is the signer's claim, not a trusted timestamp")
    if rep.test_key:
        rep.notes.append("signed with gsi-assess TEST key material: not an approval by anybody")


def _asn1_purpose(dotted: str) -> str:
    """The name asn1crypto (and so pyHanko) gives an extended key usage, or its dotted OID."""
    from asn1crypto import x509 as asn1_x509

    return asn1_x509.KeyPurposeId._map.get(dotted, dotted)


def _trust_reasons(sig, cert, anchors, claimed: dt.datetime | None) -> list[str]:
    """Why a signer whose signature is sound is not trusted: validity periods first, then the issuer."""
    from cryptography import x509 as pyca_x509

    if cert is None:
        return []
    now = dt.datetime.now(dt.timezone.utc)
    reasons = []
    chain = [cert]
    try:
        chain += [pyca_x509.load_der_x509_certificate(c.dump()) for c in sig.signed_data["certificates"]
                  if c.name == "certificate" and c.chosen.dump() != sig.signer_cert.dump()]
    except Exception:  # noqa: BLE001 - a damaged set is reported by the structure check
        pass
    for c in chain:
        who = "the signer's certificate" if c is cert else f"the chain certificate {c.subject.rfc4514_string()}"
        start, end = c.not_valid_before_utc, c.not_valid_after_utc
        if now > end:
            reasons.append(f"{who} expired on {end:%Y-%m-%d %H:%M:%S} UTC (verified now, "
                           f"{now:%Y-%m-%d}; a B-B signature carries no trusted time that could show it was "
                           "made while the certificate was valid)")
        elif now < start:
            reasons.append(f"{who} is not valid yet: valid from {start:%Y-%m-%d %H:%M:%S} UTC")
        if claimed is not None and not (start <= claimed <= end):
            reasons.append(f"{who} was not valid at the claimed signing time {claimed:%Y-%m-%d %H:%M:%S %Z}")
    if reasons:
        return reasons
    issuer = chain[-1]
    same_name = [a for a in anchors if _subject_of(a) == issuer.issuer.rfc4514_string()]
    for anchor in same_name:
        try:
            issuer.verify_directly_issued_by(pyca_x509.load_der_x509_certificate(anchor.dump()))
        except Exception:  # noqa: BLE001 - the anchor's key did not sign it
            reasons.append("the trust root has the name of the signer's issuer but a different key, so it is "
                           "a different CA")
            break
    return reasons


def _subject_of(asn1_cert) -> str:
    from cryptography import x509 as pyca_x509

    try:
        return pyca_x509.load_der_x509_certificate(asn1_cert.dump()).subject.rfc4514_string()
    except Exception:
        return asn1_cert.subject.human_friendly


def _opt_str(v) -> str | None:
    return None if v is None else str(v)


def _trust_root_subject(status) -> str | None:
    from cryptography import x509 as pyca_x509

    try:
        first = status.validation_path.first
        return pyca_x509.load_der_x509_certificate(first.dump()).subject.rfc4514_string()
    except Exception:
        return None


def _der_total_length(raw: bytes) -> int | None:
    """Length of the DER element at the start of ``raw`` (tag + length + content)."""
    if len(raw) < 2:
        return None
    first = raw[1]
    if first < 0x80:
        return 2 + first
    n = first & 0x7F
    if n == 0 or n > 4 or len(raw) < 2 + n:
        return None
    return 2 + n + int.from_bytes(raw[2:2 + n], "big")


def _check_byte_range(data: bytes, sig, problems: list[str]) -> bool:
    """Our own whole-file coverage check.  True if the signature covers every byte but its value."""
    try:
        br = [int(v) for v in sig.byte_range]
    except Exception:
        problems.append("the signature's /ByteRange cannot be read")
        return False
    if len(br) != 4 or br[0] != 0 or min(br) < 0:
        problems.append(f"unusual signed byte range {br}: it must be [0 a b c]")
        return False
    _, len1, start2, len2 = br
    end = start2 + len2
    gap = data[len1:start2]
    if not (0 < len1 < start2 <= len(data)) or len(gap) < 2 or gap[:1] != b"<" or gap[-1:] != b">" \
            or not _HEX.match(gap[1:-1]) or len(gap) % 2:
        problems.append(f"the unsigned gap of the byte range {br} is not exactly the signature value")
        return False
    ok = True
    if end > len(data):
        problems.append(f"the signed byte range ends at byte {end}, beyond the end of the file "
                        f"({len(data)} bytes): the file was truncated")
        ok = False
    elif end < len(data):
        problems.append(f"{len(data) - end} byte(s) follow the signed range (from byte {end} on): "
                        "data was appended after signing")
        ok = False
    if re.search(rb"[a-f]", gap[1:-1]):
        problems.append("the signature value is written in lower-case hex; gsi-assess writes upper case, so "
                        "the unsigned /Contents string was rewritten")
        ok = False
    raw = bytes.fromhex(gap[1:-1].decode("ascii"))
    used = _der_total_length(raw)
    if used is None or used > len(raw):
        problems.append("the signature value is not a well-formed DER structure")
        return False
    if raw[used:].strip(b"\x00"):
        problems.append("the unused padding of the signature value is not all zeros: "
                        "unsigned data was placed there")
        ok = False
    return _check_cms_structure(raw[:used], problems) and ok


def _check_cms_structure(der: bytes, problems: list[str]) -> bool:
    """Reject a CMS container whose *unsigned* parts were altered.

    Only the signed attributes are covered by the signature value; pyHanko
    never looks at some other fields (the SignedData digestAlgorithms set, the
    version numbers) and parses others lazily, so a changed byte there would go
    unnoticed.  We parse everything and check those fields for consistency.
    (Found by flipping every byte of the container in turn: with these checks
    no single-byte change anywhere in it is accepted.)
    """
    from asn1crypto import cms

    try:
        info = cms.ContentInfo.load(der, strict=True)
        info.native  # force parsing of every nested field: a damaged one raises here
        if info["content_type"].native != "signed_data":
            problems.append("the signature container is not CMS SignedData")
            return False
        sd = info["content"]
        signer_infos = list(sd["signer_infos"])
        if len(signer_infos) != 1:
            problems.append(f"the signature container has {len(signer_infos)} signer infos, not 1")
            return False
        si = signer_infos[0]
        want_si = "v1" if si["sid"].name == "issuer_and_serial_number" else "v3"
        has_other = any(c.name != "certificate" for c in (sd["certificates"] or []))
        want_sd = {"v3", "v4", "v5"} if has_other else ({"v1"} if want_si == "v1" else {"v3"})
        problems_here = []
        if si["version"].native != want_si:
            problems_here.append(f"signer info version {si['version'].native} (expected {want_si})")
        if sd["version"].native not in want_sd:
            problems_here.append(f"SignedData version {sd['version'].native}")
        if [a.dump() for a in sd["digest_algorithms"]] != [si["digest_algorithm"].dump()]:
            problems_here.append("digest algorithm list differs from the signer's digest algorithm")
        if si["unsigned_attrs"].native:
            names = ", ".join(str(a["type"].native) for a in si["unsigned_attrs"])
            problems_here.append(f"it carries unsigned attributes ({names}), which gsi-assess never writes")
        if sd["crls"].native:
            problems_here.append("it carries revocation data (crls), which gsi-assess never writes")
        problems_here += _certificate_set_problems(sd, si)
        if info.dump(force=True) != der:
            problems_here.append("it is not in canonical DER encoding (re-encoding it gives other bytes)")
        if problems_here:
            problems.append("the signature container is not what gsi-assess writes: " + "; ".join(problems_here))
            return False
    except Exception as exc:
        problems.append(f"the signature container is malformed ({_short(exc)})")
        return False
    return True


def _certificate_set_problems(sd, si) -> list[str]:
    """The CMS certificate set must be exactly the signer's certificate and its issuers up to (not
    including) a root, each once: what gsi-assess embeds. Anything else is unsigned and alterable."""
    entries = list(sd["certificates"] or [])
    if any(c.name != "certificate" for c in entries):
        return ["its certificate set holds something other than X.509 certificates"]
    certs = [c.chosen for c in entries]
    dumps = [c.dump() for c in certs]
    if len(set(dumps)) != len(dumps):
        return ["its certificate set holds a certificate twice"]
    sid = si["sid"]
    if sid.name == "issuer_and_serial_number":
        leaf = [c for c in certs if c.issuer == sid.chosen["issuer"] and c.serial_number == sid.chosen["serial_number"].native]
    else:
        leaf = [c for c in certs if c.key_identifier == sid.chosen.native]
    if len(leaf) != 1:
        return ["its certificate set does not hold the signer's certificate exactly once"]
    chain, current = [leaf[0]], leaf[0]
    while current.issuer != current.subject:
        issuers = [c for c in certs if c.subject == current.issuer and c not in chain]
        if not issuers:
            break
        current = issuers[0]
        chain.append(current)
    problems = []
    if current.issuer == current.subject and len(chain) > 1:
        problems.append("its certificate set holds a root certificate (gsi-assess embeds none: the verifier "
                        "brings its own)")
    foreign = [c for c in certs if c not in chain]
    if foreign:
        problems.append(f"its certificate set holds {len(foreign)} certificate(s) outside the signer's chain ("
                        + "; ".join(c.subject.human_friendly for c in foreign) + ")")
    return problems


# --------------------------------------------------------------------------
# Attachments
# --------------------------------------------------------------------------


@dataclass
class _Embedded:
    name: str
    where: str
    data: bytes | None
    error: str | None
    description: str = ""


def _iter_name_tree(node, depth: int = 0, budget: list[int] | None = None):
    """(key, value) pairs of a PDF name tree; bounded against deep or cyclic trees."""
    budget = [10_000] if budget is None else budget
    budget[0] -= 1
    if depth > 32 or budget[0] < 0:
        raise ValueError("the embedded-files name tree is too deep or too large (cyclic?)")
    node = node.get_object()
    names = node.get("/Names")
    if names is not None:
        names = names.get_object()
        for i in range(0, len(names) - 1, 2):
            yield str(names[i]), names[i + 1].get_object()
    kids = node.get("/Kids")
    if kids is not None:
        for kid in kids.get_object():
            yield from _iter_name_tree(kid, depth + 1, budget)


def _filespec_entry(key: str, spec, where: str) -> _Embedded:
    name = spec.get("/UF") or spec.get("/F") or key
    name = str(name)
    desc = _opt_str(spec.get("/Desc")) or ""
    try:
        stream = spec["/EF"]["/F"].get_object()
        return _Embedded(name=name, where=where, data=bytes(stream.data), error=None,
                         description=desc)
    except Exception as exc:
        return _Embedded(name=name, where=where, data=None, error=_short(exc), description=desc)


def _collect_embedded(reader) -> list[_Embedded]:
    found: list[_Embedded] = []
    root = reader.root
    names = root.get("/Names")
    tree = names.get_object().get("/EmbeddedFiles") if names is not None else None
    if tree is not None:
        for key, spec in _iter_name_tree(tree):
            found.append(_filespec_entry(key, spec, "document"))
    pages = root["/Pages"].get_object()
    count = int(pages.get("/Count", 0))
    for i in range(count):
        page_ref, _ = reader.find_page_for_modification(i)
        annots = page_ref.get_object().get("/Annots")
        if annots is None:
            continue
        for annot in annots.get_object():
            annot = annot.get_object()
            if str(annot.get("/Subtype", "")) == "/FileAttachment" and "/FS" in annot:
                found.append(_filespec_entry("", annot["/FS"].get_object(), f"page {i + 1}"))
    return found


def _check_attachments(reader, rep: VerificationReport) -> None:
    problems = rep.problems
    embedded = _collect_embedded(reader)
    ok = True

    for e in embedded:
        if e.where != "document":
            problems.append(f"a file attachment annotation on {e.where} ({e.name!r}) embeds a file; "
                            "a gsi-assess report embeds files only at document level")
            ok = False
    doc_files = [e for e in embedded if e.where == "document"]
    by_name: dict[str, list[_Embedded]] = {}
    for e in doc_files:
        by_name.setdefault(e.name, []).append(e)
    for name, items in by_name.items():
        if len(items) > 1:
            problems.append(f"{len(items)} embedded files are named {name!r}")
            ok = False
        why = check_attachment_name(name) if name != MANIFEST_NAME else None
        if why:
            problems.append(f"embedded file: {why}")
            ok = False

    manifests = by_name.get(MANIFEST_NAME, [])
    entries: list[dict] | None = None
    if not manifests:
        problems.append(f"no attachment manifest ({MANIFEST_NAME}) is embedded")
    elif manifests[0].data is None:
        problems.append(f"the attachment manifest cannot be read ({manifests[0].error})")
    else:
        entries, why = parse_manifest(manifests[0].data)
        if why:
            problems.append(why)
    if entries is None:
        ok = False
        for e in doc_files:
            if e.name != MANIFEST_NAME:
                rep.attachments.append(_actual(e, ok=False, problem="cannot be checked: no usable manifest"))
        rep.attachments_ok = False
        return

    listed: set[str] = set()
    for entry in entries:
        name = entry["name"]
        if name in listed:
            problems.append(f"the attachment manifest lists {name!r} twice")
            ok = False
            continue
        listed.add(name)
        items = by_name.get(name)
        check = AttachmentCheck(name=name, ok=False, expected_size=entry["size"],
                                expected_sha256=entry["sha256"],
                                description=str(entry.get("description", "")))
        if not items:
            check.problem = "listed in the manifest but not embedded"
        elif items[0].data is None:
            check.problem = f"cannot be read: {items[0].error}"
        else:
            data = items[0].data
            check.size = len(data)
            check.sha256 = hashlib.sha256(data).hexdigest()
            if check.sha256 != check.expected_sha256:
                check.problem = "SHA-256 differs from the manifest"
            elif check.size != check.expected_size:
                check.problem = "size differs from the manifest"
            else:
                check.ok = True
        if not check.ok:
            problems.append(f"attachment {name!r}: {check.problem}")
            ok = False
        rep.attachments.append(check)

    for e in doc_files:
        if e.name != MANIFEST_NAME and e.name not in listed:
            rep.attachments.append(_actual(e, ok=False, problem="embedded but not listed in the manifest"))
            problems.append(f"attachment {e.name!r} is embedded but not listed in the manifest")
            ok = False
    rep.attachments_ok = ok


def _actual(e: _Embedded, *, ok: bool, problem: str) -> AttachmentCheck:
    return AttachmentCheck(
        name=e.name, ok=ok, problem=problem, description=e.description,
        size=None if e.data is None else len(e.data),
        sha256=None if e.data is None else hashlib.sha256(e.data).hexdigest())


def extract_attachments(pdf, *, include_manifest: bool = False) -> dict[str, bytes]:
    """The files embedded in a report, by name (the inputs to ``verify --rerun``).

    This does not verify anything; call :func:`verify_pdf` first.

    :param pdf: the PDF as bytes, or its path.
    :param include_manifest: also return :data:`MANIFEST_NAME`.
    :raises UserError: the file cannot be read as a PDF, an embedded file
        cannot be decoded, has an unsafe name, or two share a name.
    """
    from ._pyhanko import import_pyhanko, quiet_pyhanko

    import_pyhanko()
    from pyhanko.pdf_utils.reader import PdfFileReader

    data, label = _read_input(pdf)
    try:
        with quiet_pyhanko():
            reader = PdfFileReader(io.BytesIO(data), strict=True)
            embedded = [e for e in _collect_embedded(reader) if e.where == "document"]
    except Exception as exc:
        raise UserError(f"cannot read the embedded files: {_short(exc)}", file=label) from None
    out: dict[str, bytes] = {}
    for e in embedded:
        if e.name == MANIFEST_NAME and not include_manifest:
            continue
        if e.data is None:
            raise UserError(f"embedded file {e.name!r} cannot be read: {e.error}", file=label)
        why = check_attachment_name(e.name) if e.name != MANIFEST_NAME else None
        if why:
            raise UserError(f"embedded file: {why}", file=label)
        if e.name in out:
            raise UserError(f"two embedded files are named {e.name!r}", file=label)
        out[e.name] = e.data
    return out
