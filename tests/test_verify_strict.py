"""Strict verification: the CMS container exactly as gsi-assess writes it, signers that may sign documents,
and the right diagnosis for expired and not-yet-valid signers. Each tampering keeps the signature value
valid (it changes only unsigned bytes), so only the strict checks can catch it."""

from __future__ import annotations

import datetime as dt
import re

import pytest
from asn1crypto import cms
from asn1crypto import x509 as asn1_x509
from cryptography import x509
from cryptography.hazmat.primitives import hashes, serialization
from cryptography.hazmat.primitives.asymmetric import ec
from cryptography.x509.oid import ExtendedKeyUsageOID, NameOID

from gsi_assess.errors import UserError
from gsi_assess.signing.keys import TEST_PASSPHRASE, ReportSigner, _make_pyhanko_signer, create_test_pki, load_signer
from gsi_assess.signing.pdf import render_pdf, sign_pdf
from gsi_assess.signing.verify import verify_pdf

FIXED = dt.datetime(2026, 1, 1, tzinfo=dt.timezone.utc)
HTML = "<html><body style='margin-bottom:6cm'><h1>Strict verification</h1></body></html>"


@pytest.fixture(scope="module")
def pki(tmp_path_factory):
    return create_test_pki(tmp_path_factory.mktemp("pki"))


@pytest.fixture(scope="module")
def unsigned_pdf():
    return render_pdf(HTML, base_url=".", attachments=[("input.csv", b"a,b\n1,2\n", "input")], fixed_time=FIXED)


@pytest.fixture(scope="module")
def signed(pki, unsigned_pdf):
    signer = load_signer(pkcs12_file=pki.pkcs12, passphrase=TEST_PASSPHRASE)
    return sign_pdf(unsigned_pdf, signer, reason="test", location="here", signing_time=FIXED)


def _contents(pdf: bytes) -> tuple[int, int, bytes]:
    m = re.search(rb"/Contents <([0-9A-Fa-f]+)>", pdf)
    return m.start(1), m.end(1), m.group(1)


def _cms(pdf: bytes) -> cms.ContentInfo:
    _, _, hexed = _contents(pdf)
    raw = bytes.fromhex(hexed.decode())
    n = raw[1] & 0x7F
    return cms.ContentInfo.load(raw[:2 + n + int.from_bytes(raw[2:2 + n], "big")])


def _replace_cms(pdf: bytes, der: bytes) -> bytes:
    start, end, hexed = _contents(pdf)
    new = der.hex().upper().encode()
    assert len(new) <= len(hexed)
    return pdf[:start] + new + b"0" * (len(hexed) - len(new)) + pdf[end:]


def _problems(pdf: bytes, root) -> list[str]:
    report = verify_pdf(pdf, trust_roots=[root])
    assert not report.ok
    return report.problems


def test_the_untampered_report_verifies(signed, pki):
    report = verify_pdf(signed, trust_roots=[pki.root_cert])
    assert report.ok, report.problems


def test_an_added_unsigned_attribute_is_rejected(signed, pki):
    info = _cms(signed)
    si = info["content"]["signer_infos"][0]
    si["unsigned_attrs"] = cms.CMSAttributes([cms.CMSAttribute({
        "type": "1.2.840.113549.1.9.2", "values": [cms.SetOfAny.load(b"\x31\x05\x0c\x03hi!")[0]]})])
    problems = _problems(_replace_cms(signed, info.dump(force=True)), pki.root_cert)
    assert any("unsigned attributes" in p for p in problems), problems


def test_a_foreign_certificate_in_the_set_is_rejected(signed, pki):
    key = ec.generate_private_key(ec.SECP256R1())
    name = x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, "x")])
    small = (x509.CertificateBuilder().subject_name(name).issuer_name(name).public_key(key.public_key())
             .serial_number(1).not_valid_before(FIXED).not_valid_after(FIXED + dt.timedelta(days=1))
             .sign(key, hashes.SHA256()))  # small enough to fit into the reserved signature space
    info = _cms(signed)
    foreign = asn1_x509.Certificate.load(small.public_bytes(serialization.Encoding.DER))
    info["content"]["certificates"] = list(info["content"]["certificates"]) + [cms.CertificateChoices(
        name="certificate", value=foreign)]
    problems = _problems(_replace_cms(signed, info.dump(force=True)), pki.root_cert)
    assert any("outside the signer's chain" in p for p in problems), problems


def test_an_embedded_root_certificate_is_rejected(signed, pki):
    info = _cms(signed)
    root = asn1_x509.Certificate.load(x509.load_pem_x509_certificate(pki.root_cert.read_bytes())
                                      .public_bytes(serialization.Encoding.DER))
    info["content"]["certificates"] = list(info["content"]["certificates"]) + [cms.CertificateChoices(
        name="certificate", value=root)]
    problems = _problems(_replace_cms(signed, info.dump(force=True)), pki.root_cert)
    assert any("holds a root certificate" in p for p in problems), problems


def test_a_missing_signer_certificate_is_rejected(signed, pki):
    info = _cms(signed)
    info["content"]["certificates"] = []
    problems = _problems(_replace_cms(signed, info.dump(force=True)), pki.root_cert)
    assert problems  # pyHanko cannot even find the signer; the report names a reason


def test_lower_case_hex_in_contents_is_rejected(signed, pki):
    start, end, hexed = _contents(signed)
    problems = _problems(signed[:start] + hexed.lower() + signed[end:], pki.root_cert)
    assert any("lower-case hex" in p for p in problems), problems


def test_a_non_canonical_encoding_is_rejected(signed, pki):
    der = _cms(signed).dump()
    n = der[1] & 0x7F
    length = int.from_bytes(der[2:2 + n], "big")
    longer = der[:1] + bytes([0x80 | (n + 1), 0]) + length.to_bytes(n, "big") + der[2 + n:]  # non-minimal length
    problems = _problems(_replace_cms(signed, longer), pki.root_cert)
    assert any("canonical DER" in p or "malformed" in p for p in problems), problems


# ------------------------------------------------------------------ signer certificates
def _ca_and_leaf(tmp_path, *, eku=None, not_before=None, not_after=None):
    """A root and a leaf issued by it, with the leaf's extended key usage and validity as given."""
    root_key, leaf_key = ec.generate_private_key(ec.SECP256R1()), ec.generate_private_key(ec.SECP256R1())
    root_name = x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, "strict test root")])
    ku = dict(content_commitment=False, key_encipherment=False, data_encipherment=False, key_agreement=False,
              encipher_only=False, decipher_only=False)
    root = (x509.CertificateBuilder().subject_name(root_name).issuer_name(root_name)
            .public_key(root_key.public_key()).serial_number(x509.random_serial_number())
            .not_valid_before(dt.datetime(2019, 1, 1, tzinfo=dt.timezone.utc))
            .not_valid_after(dt.datetime(2060, 1, 1, tzinfo=dt.timezone.utc))
            .add_extension(x509.BasicConstraints(ca=True, path_length=0), critical=True)
            .add_extension(x509.KeyUsage(digital_signature=False, key_cert_sign=True, crl_sign=True, **ku),
                           critical=True)
            .sign(root_key, hashes.SHA256()))
    builder = (x509.CertificateBuilder()
               .subject_name(x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, "strict test signer")]))
               .issuer_name(root_name).public_key(leaf_key.public_key()).serial_number(x509.random_serial_number())
               .not_valid_before(not_before or dt.datetime(2020, 1, 1, tzinfo=dt.timezone.utc))
               .not_valid_after(not_after or dt.datetime(2050, 1, 1, tzinfo=dt.timezone.utc))
               .add_extension(x509.BasicConstraints(ca=False, path_length=None), critical=True)
               .add_extension(x509.KeyUsage(digital_signature=True, key_cert_sign=False, crl_sign=False, **ku),
                              critical=True))
    if eku is not None:
        builder = builder.add_extension(x509.ExtendedKeyUsage(eku), critical=False)
    leaf = builder.sign(root_key, hashes.SHA256())
    root_path = tmp_path / "root.pem"
    root_path.write_bytes(root.public_bytes(serialization.Encoding.PEM))
    key_path, cert_path = tmp_path / "leaf.key.pem", tmp_path / "leaf.pem"
    key_path.write_bytes(leaf_key.private_bytes(serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8,
                                                serialization.NoEncryption()))
    cert_path.write_bytes(leaf.public_bytes(serialization.Encoding.PEM))
    # A signer that skips load_signer's own checks: what a forged or careless signing tool would produce.
    unchecked = _UncheckedSigner(certificate=leaf, chain=(), source="test",
                                 make_pyhanko_signer=lambda: _make_pyhanko_signer(leaf_key, leaf, []))
    return root_path, key_path, cert_path, unchecked


class _UncheckedSigner(ReportSigner):
    def check_valid_at(self, when):  # signs whatever the certificate's validity
        return None


def _sign_unchecked(unsigned_pdf, signer, when):
    return sign_pdf(unsigned_pdf, signer, reason="test", location=None, signing_time=when, self_check=False)


def test_a_tls_server_certificate_is_rejected_as_a_document_signer(unsigned_pdf, tmp_path):
    root, key, cert, unchecked = _ca_and_leaf(tmp_path, eku=[ExtendedKeyUsageOID.SERVER_AUTH])
    with pytest.raises(UserError, match="does not allow signing documents"):
        load_signer(key_file=key, cert_file=cert)  # gsi-assess itself refuses to sign with it
    problems = _problems(_sign_unchecked(unsigned_pdf, unchecked, FIXED), root)
    assert any("may not sign documents" in p and "serverAuth" in p for p in problems), problems


def test_a_document_signing_certificate_from_another_ca_verifies(unsigned_pdf, tmp_path):
    root, key, cert, _ = _ca_and_leaf(tmp_path, eku=[x509.ObjectIdentifier("1.3.6.1.5.5.7.3.36")])
    pdf = sign_pdf(unsigned_pdf, load_signer(key_file=key, cert_file=cert), reason="t", location=None,
                   signing_time=FIXED)
    report = verify_pdf(pdf, trust_roots=[root])
    assert report.ok, report.problems


def test_an_expired_signer_is_diagnosed_as_expired(unsigned_pdf, tmp_path):
    root, _, _, unchecked = _ca_and_leaf(tmp_path, not_after=dt.datetime(2021, 1, 1, tzinfo=dt.timezone.utc))
    pdf = _sign_unchecked(unsigned_pdf, unchecked, dt.datetime(2020, 6, 1, tzinfo=dt.timezone.utc))
    text = " ".join(_problems(pdf, root))
    assert "expired on 2021-01-01" in text and "different CA" not in text


def test_a_not_yet_valid_signer_is_diagnosed_as_not_yet_valid(unsigned_pdf, tmp_path):
    later = dt.datetime.now(dt.timezone.utc).replace(microsecond=0) + dt.timedelta(days=400)
    root, _, _, unchecked = _ca_and_leaf(tmp_path, not_before=later, not_after=later + dt.timedelta(days=400))
    pdf = _sign_unchecked(unsigned_pdf, unchecked, later + dt.timedelta(days=1))
    text = " ".join(_problems(pdf, root))
    assert "not valid yet" in text and "different CA" not in text


def test_a_root_with_the_issuers_name_but_another_key_is_called_a_different_ca(signed, tmp_path, pki):
    from gsi_assess.signing.keys import create_test_pki as make

    other = make(tmp_path / "same-name")  # same subject names as every test PKI, other keys
    text = " ".join(_problems(signed, other.root_cert))
    assert "different key, so it is a different CA" in text


def test_verify_help_shows_trust_as_required(capsys):
    from gsi_assess.cli import main

    with pytest.raises(SystemExit):
        main(["verify", "--help"])
    usage = capsys.readouterr().out
    assert "--trust ROOT.pem" in usage.split("\n\n")[0] and "[--trust" not in usage.split("\n\n")[0]
