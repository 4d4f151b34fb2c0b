"""Signed reports: test PKI, key loading, rendering with attachments, signing, strict verification."""

from __future__ import annotations

import datetime as dt
import io
import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest
from cryptography import x509
from cryptography.hazmat.primitives import hashes, serialization
from cryptography.hazmat.primitives.asymmetric import ec
from cryptography.x509.oid import NameOID

from gsi_assess.errors import UserError
from gsi_assess.signing import pdf as pdf_mod
from gsi_assess.signing.keys import (
    TEST_PASSPHRASE,
    TestPki,
    create_test_pki,
    load_signer,
)
from gsi_assess.signing.pdf import (
    MANIFEST_NAME,
    PdfRenderError,
    render_pdf,
    sign_pdf,
)
from gsi_assess.signing.verify import extract_attachments, verify_pdf

FIXED = dt.datetime(2026, 1, 1, 9, 30, tzinfo=dt.timezone.utc)

HTML = """<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>GSI report TEST-1</title>
<style>
@page { size: A4; margin: 2cm; @bottom-center { content: "Page " counter(page) " of " counter(pages) } }
h1 { font-size: 20pt; }
</style></head>
<body>
<h1>Type-approval report TEST-1</h1>
<p>Predicted CO&#8322; saving: 2.1 % &plusmn; 0.3 % (&mu;, &le;, &ge;).</p>
<h2 style="page-break-before: always">Annex</h2>
<table><tr><th>file</th><th>SHA-256</th></tr><tr><td>dossier.yaml</td><td>...</td></tr></table>
</body></html>
"""

ATTACHMENTS = [
    ("dossier.yaml", b"report_number: TEST-1\nvehicle: {mass_kg: 1350}\n", "The dossier"),
    ("inputs/measurements.csv", b"t_s,v_kmh\n" + b"".join(b"%d,%d\n" % (i, i % 50) for i in range(400)),
     "Chassis-dynamometer measurements"),
]


# --------------------------------------------------------------------------
# fixtures
# --------------------------------------------------------------------------


@pytest.fixture(scope="module")
def pki(tmp_path_factory) -> TestPki:
    return create_test_pki(tmp_path_factory.mktemp("pki"))


@pytest.fixture(scope="module")
def other_pki(tmp_path_factory) -> TestPki:
    return create_test_pki(tmp_path_factory.mktemp("other-pki"))


@pytest.fixture(scope="module")
def signer(pki):
    return load_signer(key_file=pki.signer_key, cert_file=pki.chain, passphrase=TEST_PASSPHRASE)


@pytest.fixture(scope="module")
def unsigned_pdf(tmp_path_factory) -> bytes:
    base = tmp_path_factory.mktemp("html")
    return render_pdf(HTML, base_url=str(base), attachments=ATTACHMENTS, fixed_time=FIXED)


def _sign(pdf: bytes, signer, **kw) -> bytes:
    kw.setdefault("reason", "Type-approval report (test)")
    kw.setdefault("location", "Ispra, IT")
    kw.setdefault("signing_time", FIXED)
    return sign_pdf(pdf, signer, **kw)


@pytest.fixture(scope="module")
def signed_pdf(unsigned_pdf, signer) -> bytes:
    return _sign(unsigned_pdf, signer)


@pytest.fixture(scope="module")
def byte_range(signed_pdf) -> list[int]:
    m = re.search(rb"/ByteRange\s*\[\s*(\d+)\s+(\d+)\s+(\d+)\s+(\d+)\s*\]", signed_pdf)
    assert m, "no /ByteRange in the signed file"
    return [int(g) for g in m.groups()]


def _verify(data: bytes, pki: TestPki):
    return verify_pdf(data, trust_roots=[pki.root_cert])


def _flip(data: bytes, pos: int) -> bytes:
    out = bytearray(data)
    out[pos] ^= 0x01
    return bytes(out)


def _self_signed(tmp_path: Path, *, not_before: dt.datetime, not_after: dt.datetime,
                 digital_signature: bool = True) -> tuple[Path, Path]:
    key = ec.generate_private_key(ec.SECP256R1())
    name = x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, "test cert")])
    cert = (
        x509.CertificateBuilder().subject_name(name).issuer_name(name)
        .public_key(key.public_key()).serial_number(x509.random_serial_number())
        .not_valid_before(not_before).not_valid_after(not_after)
        .add_extension(x509.KeyUsage(digital_signature=digital_signature, content_commitment=digital_signature,
                                     key_encipherment=not digital_signature, data_encipherment=False,
                                     key_agreement=False, key_cert_sign=False, crl_sign=False,
                                     encipher_only=False, decipher_only=False), critical=True)
        .sign(key, hashes.SHA256())
    )
    key_path, cert_path = tmp_path / "k.pem", tmp_path / "c.pem"
    key_path.write_bytes(key.private_bytes(serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8,
                                           serialization.BestAvailableEncryption(b"pw")))
    cert_path.write_bytes(cert.public_bytes(serialization.Encoding.PEM))
    return key_path, cert_path


def _embedded_file_stream_span(pdf: bytes, occurrence: int = 0) -> tuple[int, int]:
    """(start, end) of the raw data of an /EmbeddedFile stream in ``pdf``."""
    starts = [m.end() for m in re.finditer(rb"/Type\s*/EmbeddedFile\b", pdf)]
    assert starts, "no embedded file stream found"
    head = starts[occurrence]
    m = re.compile(rb"stream\r?\n").search(pdf, head)
    end = pdf.index(b"endstream", m.end())
    return m.end(), end


# --------------------------------------------------------------------------
# test PKI and key loading
# --------------------------------------------------------------------------


def test_test_pki_writes_every_file_marked_as_test_material(pki):
    assert pki.exists()
    root = x509.load_pem_x509_certificate(pki.root_cert.read_bytes())
    leaf = x509.load_pem_x509_certificate(pki.signer_cert.read_bytes())
    for cert in (root, leaf):
        org = cert.subject.get_attributes_for_oid(NameOID.ORGANIZATION_NAME)[0].value
        assert "TEST" in org and "not for real approvals" in org
    assert leaf.issuer == root.subject
    assert b"ENCRYPTED PRIVATE KEY" in pki.signer_key.read_bytes()
    assert pki.passphrase_file.read_text().splitlines()[0] == TEST_PASSPHRASE
    assert len(x509.load_pem_x509_certificates(pki.chain.read_bytes())) == 2


def test_create_test_pki_refuses_to_overwrite(pki):
    with pytest.raises(UserError, match="refusing to overwrite"):
        create_test_pki(pki.outdir)


def test_load_signer_reads_pkcs12(pki, signer):
    s = load_signer(pkcs12_file=pki.pkcs12, passphrase=TEST_PASSPHRASE)
    assert s.subject == signer.subject
    assert s.is_test
    assert [c.subject for c in s.chain] == [c.subject for c in signer.chain]


def test_a_loaded_key_makes_its_pyhanko_signer_when_first_used_and_only_once(pki, monkeypatch):
    from gsi_assess.signing import keys

    made = []
    real = keys._make_pyhanko_signer
    monkeypatch.setattr(keys, "_make_pyhanko_signer", lambda *args: made.append(args) or real(*args))
    s = load_signer(key_file=pki.signer_key, cert_file=pki.chain, passphrase=TEST_PASSPHRASE)
    assert made == []  # loading the key, before a run computes, waits for no pyHanko import
    assert s.pyhanko_signer is s.pyhanko_signer and len(made) == 1


def test_wrong_passphrase_for_pem_key_is_user_error(pki):
    with pytest.raises(UserError, match="wrong passphrase"):
        load_signer(key_file=pki.signer_key, cert_file=pki.signer_cert, passphrase="not it")


def test_wrong_passphrase_for_pkcs12_is_user_error(pki):
    with pytest.raises(UserError, match="wrong passphrase"):
        load_signer(pkcs12_file=pki.pkcs12, passphrase="not it")


def test_missing_passphrase_for_encrypted_key_is_user_error(pki):
    with pytest.raises(UserError, match="no passphrase"):
        load_signer(key_file=pki.signer_key, cert_file=pki.signer_cert, passphrase=None)


def test_missing_key_file_is_user_error(tmp_path, pki):
    with pytest.raises(UserError, match="not found"):
        load_signer(key_file=tmp_path / "absent.pem", cert_file=pki.signer_cert, passphrase="x")


def test_expired_certificate_is_user_error(tmp_path):
    key, cert = _self_signed(tmp_path, not_before=dt.datetime(2019, 1, 1, tzinfo=dt.timezone.utc),
                             not_after=dt.datetime(2020, 1, 1, tzinfo=dt.timezone.utc))
    with pytest.raises(UserError, match="expired"):
        load_signer(key_file=key, cert_file=cert, passphrase="pw")


def test_not_yet_valid_certificate_is_user_error(tmp_path):
    soon = dt.datetime.now(dt.timezone.utc) + dt.timedelta(days=30)
    key, cert = _self_signed(tmp_path, not_before=soon, not_after=soon + dt.timedelta(days=365))
    with pytest.raises(UserError, match="not valid yet"):
        load_signer(key_file=key, cert_file=cert, passphrase="pw")


def test_certificate_without_digital_signature_or_non_repudiation_usage_is_user_error(tmp_path):
    now = dt.datetime.now(dt.timezone.utc)
    key, cert = _self_signed(tmp_path, not_before=now - dt.timedelta(days=1),
                             not_after=now + dt.timedelta(days=30), digital_signature=False)
    with pytest.raises(UserError, match="neither digitalSignature nor nonRepudiation"):
        load_signer(key_file=key, cert_file=cert, passphrase="pw")


# --------------------------------------------------------------------------
# rendering
# --------------------------------------------------------------------------


def test_rendered_pdf_embeds_attachments_and_manifest(unsigned_pdf):
    files = extract_attachments(unsigned_pdf, include_manifest=True)
    assert set(files) == {name for name, _, _ in ATTACHMENTS} | {MANIFEST_NAME}
    for name, data, _ in ATTACHMENTS:
        assert files[name] == data
    manifest = json.loads(files[MANIFEST_NAME])
    assert [e["name"] for e in manifest["attachments"]] == [n for n, _, _ in ATTACHMENTS]
    import hashlib
    for entry, (_, data, description) in zip(manifest["attachments"], ATTACHMENTS):
        assert entry["sha256"] == hashlib.sha256(data).hexdigest()
        assert entry["size"] == len(data)
        assert entry["description"] == description


def test_render_twice_gives_identical_bytes(unsigned_pdf, tmp_path):
    again = render_pdf(HTML, base_url=str(tmp_path), attachments=ATTACHMENTS, fixed_time=FIXED)
    assert again == unsigned_pdf


def test_render_fails_closed_on_missing_image(tmp_path):
    with pytest.raises(PdfRenderError, match="missing.png"):
        render_pdf('<p><img src="missing.png"></p>', base_url=str(tmp_path), attachments=[],
                   fixed_time=FIXED)


@pytest.mark.parametrize("collector_on", [True, False])
def test_rendering_leaves_the_cyclic_collector_as_it_found_it(tmp_path, collector_on):
    import gc

    seen = []
    was_on = gc.isenabled()
    (gc.enable if collector_on else gc.disable)()
    try:
        with pytest.MonkeyPatch.context() as patch:
            import weasyprint

            real = weasyprint.HTML.render
            patch.setattr(weasyprint.HTML, "render", lambda self, *a, **k: seen.append(gc.isenabled()) or
                          real(self, *a, **k))
            render_pdf("<p>x</p>", base_url=str(tmp_path), attachments=[], fixed_time=FIXED)
        with pytest.raises(PdfRenderError):
            render_pdf('<p><img src="missing.png"></p>', base_url=str(tmp_path), attachments=[], fixed_time=FIXED)
        assert seen == [False] and gc.isenabled() == collector_on  # paused for the layout, then as before
    finally:
        (gc.enable if was_on else gc.disable)()


def test_render_rejects_unsafe_attachment_name(tmp_path):
    with pytest.raises(ValueError, match="relative path"):
        render_pdf("<p>x</p>", base_url=str(tmp_path), attachments=[("../evil", b"", "")],
                   fixed_time=FIXED)


# --------------------------------------------------------------------------
# signing
# --------------------------------------------------------------------------


def test_good_report_verifies(signed_pdf, pki, signer):
    report = _verify(signed_pdf, pki)
    assert report.problems == []
    assert report.ok
    assert (report.intact, report.valid, report.trusted, report.covers_whole_file,
            report.attachments_ok) == (True, True, True, True, True)
    assert report.signer_subject == signer.subject
    assert report.signing_time == FIXED
    assert report.test_key
    assert sorted(a.name for a in report.attachments) == sorted(n for n, _, _ in ATTACHMENTS)
    assert all(a.ok for a in report.attachments)


def test_signed_report_keeps_its_attachments(signed_pdf):
    assert extract_attachments(signed_pdf) == {name: data for name, data, _ in ATTACHMENTS}


def test_pdfsig_reports_signature_valid(signed_pdf, tmp_path):
    pdfsig = shutil.which("pdfsig")
    if pdfsig is None:
        pytest.skip("poppler's pdfsig is not installed (apt-get install poppler-utils)")
    path = tmp_path / "report.pdf"
    path.write_bytes(signed_pdf)
    out = subprocess.run([pdfsig, str(path)], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert "Signature is Valid" in out.stdout
    assert "Total document signed" in out.stdout
    assert "ETSI.CAdES.detached" in out.stdout


def test_signature_block_is_visible_on_page_one(signed_pdf):
    from pyhanko.pdf_utils.reader import PdfFileReader

    reader = PdfFileReader(io.BytesIO(signed_pdf))
    page_ref, _ = reader.find_page_for_modification(0)
    widgets = [a.get_object() for a in page_ref.get_object()["/Annots"]
               if a.get_object().get("/FT") == "/Sig"]
    assert len(widgets) == 1
    x1, y1, x2, y2 = (float(v) for v in widgets[0]["/Rect"])
    _, bx1, by1, bx2, by2 = pdf_mod.DEFAULT_SIGNATURE_BOX
    assert (x1, y1, x2, y2) == pytest.approx((bx1, by1, bx2, by2), abs=0.01)
    appearance = widgets[0]["/AP"]["/N"]
    assert appearance.data  # a drawn appearance, not an empty one


def test_signing_twice_with_same_time_gives_identical_bytes(unsigned_pdf, signer, signed_pdf):
    assert _sign(unsigned_pdf, signer) == signed_pdf


def test_signing_time_outside_certificate_validity_is_user_error(unsigned_pdf, signer):
    with pytest.raises(UserError, match="not valid yet"):
        _sign(unsigned_pdf, signer, signing_time=dt.datetime(2019, 6, 1, tzinfo=dt.timezone.utc))


def test_signature_box_outside_page_is_user_error(unsigned_pdf, signer):
    with pytest.raises(UserError, match="outside page 1"):
        _sign(unsigned_pdf, signer, visible_box=(1, 500, 60, 800, 120))


# --------------------------------------------------------------------------
# tampering: each must be rejected, with the reason
# --------------------------------------------------------------------------


@pytest.mark.parametrize("where", ["header", "first quarter", "middle of first range",
                                   "three quarters", "last byte before signature value",
                                   "first byte after signature value", "middle of second range",
                                   "last byte of file"])
def test_flipped_byte_in_signed_range_is_rejected(signed_pdf, byte_range, pki, where):
    _, len1, start2, len2 = byte_range
    pos = {
        "header": 5,
        "first quarter": len1 // 4,
        "middle of first range": len1 // 2,
        "three quarters": 3 * len1 // 4,
        "last byte before signature value": len1 - 1,
        "first byte after signature value": start2,
        "middle of second range": start2 + len2 // 2,
        "last byte of file": start2 + len2 - 1,
    }[where]
    assert start2 + len2 == len(signed_pdf)
    report = _verify(_flip(signed_pdf, pos), pki)
    assert not report.ok
    assert report.problems
    assert not report.intact or not report.covers_whole_file
    assert any(("changed" in p or "damaged" in p or "cannot" in p) for p in report.problems), \
        report.problems


def test_flipped_byte_inside_attachment_stream_is_rejected(signed_pdf, byte_range, pki):
    start, end = _embedded_file_stream_span(signed_pdf)
    assert 0 < start < end <= byte_range[1], "the attachment stream should lie in the signed range"
    report = _verify(_flip(signed_pdf, (start + end) // 2), pki)
    assert not report.ok
    assert not report.intact
    assert any("digest of the signed bytes does not match" in p for p in report.problems)


def _cms_positions(signed_pdf: bytes, byte_range: list[int]) -> list[int]:
    """Byte offsets (into the DER) worth flipping: the fields pyHanko does not check itself
    (versions, digest algorithm lists) and an even spread over the whole CMS container."""
    from asn1crypto import cms

    raw = bytes.fromhex(signed_pdf[byte_range[1] + 1:byte_range[2] - 1].decode())
    info = cms.ContentInfo.load(raw)
    der_len = len(info.dump())
    sd = info["content"]
    si = sd["signer_infos"][0]
    si_at = raw.index(si.dump())
    picks = set(range(0, 48))  # ContentInfo/SignedData headers and version, digestAlgorithms
    picks |= set(range(si_at, si_at + 8))  # SignerInfo header and version
    alg = si["digest_algorithm"].dump()
    alg_at = raw.index(alg, si_at)
    picks |= set(range(alg_at, alg_at + len(alg)))  # signer's digest algorithm (NULL params)
    picks |= set(range(0, der_len, max(1, der_len // 24)))
    return sorted(p for p in picks if p < der_len)


def test_flipped_byte_in_signature_container_is_rejected(signed_pdf, byte_range, pki):
    # Outside the signed range by design, but altering it must still be noticed.
    rejected_for = []
    for off in _cms_positions(signed_pdf, byte_range):
        pos = byte_range[1] + 1 + 2 * off + 1  # low hex digit of byte `off`
        data = bytearray(signed_pdf)
        data[pos] = ord("%X" % (int(chr(data[pos]), 16) ^ 1))
        report = _verify(bytes(data), pki)
        assert not report.ok, f"flip of CMS byte {off} was accepted"
        assert report.problems
        rejected_for.append(off)
    assert len(rejected_for) > 60


def test_nonzero_padding_of_signature_value_is_rejected(signed_pdf, byte_range, pki):
    pos = byte_range[2] - 1 - 10  # inside the zero padding just before the closing '>'
    assert signed_pdf[pos:pos + 1] == b"0"
    data = bytearray(signed_pdf)
    data[pos] = ord("7")
    report = _verify(bytes(data), pki)
    assert not report.ok
    assert any("padding" in p for p in report.problems)


@pytest.mark.parametrize("junk", [b"\n", b" ", b"%junk after the end\n", b"\x00" * 16])
def test_bytes_appended_after_eof_are_rejected(signed_pdf, pki, junk):
    report = _verify(signed_pdf + junk, pki)
    assert not report.ok
    assert not report.covers_whole_file
    assert any(f"{len(junk)} byte(s) follow the signed range" in p for p in report.problems)


def _incremental(signed: bytes, change) -> bytes:
    from pyhanko.pdf_utils.incremental_writer import IncrementalPdfFileWriter

    writer = IncrementalPdfFileWriter(io.BytesIO(signed))
    change(writer)
    out = io.BytesIO()
    writer.write(out)
    return out.getvalue()


def test_incremental_metadata_update_is_rejected(signed_pdf, pki):
    from pyhanko.pdf_utils import generic

    def retitle(w):
        info_ref = w.trailer.raw_get("/Info")
        info_ref.get_object()[generic.pdf_name("/Title")] = generic.TextStringObject("Forged title")
        w.mark_update(info_ref)

    updated = _incremental(signed_pdf, retitle)
    assert updated.startswith(signed_pdf) and len(updated) > len(signed_pdf)
    report = _verify(updated, pki)
    assert not report.ok
    assert not report.covers_whole_file
    assert any("incremental update" in p for p in report.problems)


def test_incremental_annotation_update_is_rejected(signed_pdf, pki):
    from pyhanko.pdf_utils import generic

    def annotate(w):
        page_ref, _ = w.find_page_for_modification(0)
        page = page_ref.get_object()
        note = w.add_object(generic.DictionaryObject({
            generic.pdf_name("/Type"): generic.pdf_name("/Annot"),
            generic.pdf_name("/Subtype"): generic.pdf_name("/Text"),
            generic.pdf_name("/Rect"): generic.ArrayObject([generic.FloatObject(v) for v in (300, 700, 320, 720)]),
            generic.pdf_name("/Contents"): generic.TextStringObject("Saving is really 9 %"),
        }))
        annots = page.raw_get("/Annots")
        if isinstance(annots, generic.IndirectObject):
            annots.get_object().append(note)
            w.mark_update(annots)
        else:
            annots.append(note)
            w.mark_update(page_ref)

    updated = _incremental(signed_pdf, annotate)
    assert len(updated) > len(signed_pdf)
    report = _verify(updated, pki)
    assert not report.ok
    assert any("incremental update" in p for p in report.problems)


def test_different_trust_root_is_rejected(signed_pdf, other_pki):
    report = verify_pdf(signed_pdf, trust_roots=[other_pki.root_cert])
    assert report.intact and report.valid
    assert not report.trusted
    assert not report.ok
    assert any("does not chain to the trust root" in p for p in report.problems)


def test_no_trust_root_is_rejected(signed_pdf):
    report = verify_pdf(signed_pdf, trust_roots=[])
    assert not report.ok
    assert any("no trust root given" in p for p in report.problems)


def test_unsigned_pdf_is_rejected(unsigned_pdf, pki):
    report = _verify(unsigned_pdf, pki)
    assert not report.ok
    assert "the file is not signed" in report.problems


def test_not_a_pdf_is_rejected(pki):
    report = _verify(b"hello, I am not a PDF\n", pki)
    assert not report.ok
    assert any("not a PDF" in p for p in report.problems)


def test_attachment_missing_from_manifest_is_rejected(signer, pki, tmp_path):
    html = HTML.replace("</head>", '<link rel="attachment" href="data:text/plain,smuggled"></head>')
    pdf = render_pdf(html, base_url=str(tmp_path), attachments=ATTACHMENTS, fixed_time=FIXED)
    signed = _sign(pdf, signer, self_check=False)
    report = _verify(signed, pki)
    assert report.intact and report.valid and report.trusted and report.covers_whole_file
    assert not report.attachments_ok
    assert not report.ok
    assert any("not listed in the manifest" in p for p in report.problems)


def _render_with_wrong_manifest(monkeypatch, tmp_path) -> bytes:
    real = pdf_mod.build_manifest

    def wrong(attachments):
        manifest = real(attachments)
        manifest["attachments"][0]["sha256"] = "0" * 64
        return manifest

    monkeypatch.setattr(pdf_mod, "build_manifest", wrong)
    return render_pdf(HTML, base_url=str(tmp_path), attachments=ATTACHMENTS, fixed_time=FIXED)


def test_attachment_hash_differing_from_manifest_is_rejected(signer, pki, tmp_path, monkeypatch):
    signed = _sign(_render_with_wrong_manifest(monkeypatch, tmp_path), signer, self_check=False)
    report = _verify(signed, pki)
    assert report.intact and report.valid and report.trusted
    assert not report.attachments_ok
    assert not report.ok
    bad = [a for a in report.attachments if not a.ok]
    assert [a.name for a in bad] == ["dossier.yaml"]
    assert bad[0].problem == "SHA-256 differs from the manifest"


def test_sign_pdf_self_check_refuses_inconsistent_manifest(signer, tmp_path, monkeypatch):
    pdf = _render_with_wrong_manifest(monkeypatch, tmp_path)
    with pytest.raises(RuntimeError, match="SHA-256 differs"):
        _sign(pdf, signer)


def test_a_signature_block_rendered_ahead_gives_the_same_signed_bytes(unsigned_pdf, signer, signed_pdf):
    from gsi_assess.signing.pdf import render_stamp

    stamp = render_stamp(signer, reason="Type-approval report (test)", location="Ispra, IT", signing_time=FIXED)
    assert _sign(unsigned_pdf, signer, rendered_stamp=stamp) == signed_pdf


def test_rendered_streams_are_deflated_at_the_chosen_level(unsigned_pdf):
    import zlib

    import pydyf

    name, data, _ = max(ATTACHMENTS, key=lambda item: len(item[1]))
    deflate = zlib.compressobj(pdf_mod.DEFLATE_LEVEL)
    assert deflate.compress(data) + deflate.flush() in unsigned_pdf, name
    assert pydyf.zlib is zlib  # pydyf's own module again once the PDF is written
