"""Signing keys: a throw-away test PKI, and loading the authority's signing key.

Two jobs:

* :func:`create_test_pki` makes a test root CA and a signing certificate issued
  by it, so that anyone can try the whole sign-and-verify flow.  Every
  certificate says ``TEST`` in its subject (:data:`TEST_ORGANIZATION`), the
  private key is protected by the fixed, published :data:`TEST_PASSPHRASE`, and
  the root's private key is thrown away after issuing the one signing
  certificate.
* :func:`load_signer` loads a real (or test) signing key from a PKCS#12 file or
  from a PEM/DER private key plus certificate chain.  The passphrase is always
  handed in by the caller: from the environment variable the authority's
  settings name, or a prompt (:func:`resolve_passphrase`), never from a dossier.

Anything the user can get wrong (missing file, wrong passphrase, certificate
expired or not yet valid, a certificate that may not sign) raises
:class:`gsi_assess.errors.UserError`.
"""

from __future__ import annotations

import datetime as dt
import functools
import getpass
import os
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from cryptography import x509
from cryptography.hazmat.primitives import hashes, serialization
from cryptography.hazmat.primitives.asymmetric import ec, rsa
from cryptography.hazmat.primitives.serialization import pkcs12
from cryptography.x509.oid import ExtendedKeyUsageOID, NameOID, ObjectIdentifier

from gsi_assess.errors import UserError
from gsi_assess.settings import DEFAULT_PASSPHRASE_ENV as _SETTINGS_PASSPHRASE_ENV

__all__ = [
    "DEFAULT_PASSPHRASE_ENV",
    "TEST_ORGANIZATION",
    "TEST_PASSPHRASE",
    "ReportSigner",
    "TestPki",
    "create_test_pki",
    "is_test_certificate",
    "load_signer",
    "resolve_passphrase",
]

TEST_PASSPHRASE = "gsi-assess-TEST-ONLY"
"""Fixed passphrase of every test key made by :func:`create_test_pki`.

It is published on purpose: test keys protect nothing.  Real keys must never
use it.
"""

TEST_ORGANIZATION = "gsi-assess TEST PKI \u2014 not for real approvals"
"""Organisation (O=) in the subject of every test certificate.

:func:`is_test_certificate` looks for it, so reports signed with a test key
can be flagged as such.
"""

DEFAULT_PASSPHRASE_ENV = _SETTINGS_PASSPHRASE_ENV
"""Environment variable that holds the key passphrase unless the authority's settings name another."""

_TEST_MARKER = "gsi-assess TEST PKI"
_ID_KP_DOCUMENT_SIGNING = ObjectIdentifier("1.3.6.1.5.5.7.3.36")  # RFC 9336

# Test certificates start on a fixed date in the past, so that reports with a
# fixed, historic signing time (reproducible example runs) fall inside their
# validity period.
_TEST_NOT_BEFORE = dt.datetime(2020, 1, 1, tzinfo=dt.timezone.utc)
_TEST_ROOT_YEARS = 30
_TEST_SIGNER_YEARS = 20

_PASSPHRASE_FILE_TEXT = """\
{passphrase}

# ^ The first line is the passphrase of signer.key.pem and signer.p12.
#
# TEST MATERIAL ONLY.  This key pair was made by `gsi-assess keygen`.  Its
# passphrase is fixed and published with gsi-assess, so the key protects
# nothing.  A report signed with it proves only that the file was not changed
# after signing; it is not an approval by anybody.  The root CA's private key
# was discarded after issuing the signing certificate.
#
# Files:
#   root.pem        test root CA certificate (give it to `verify --trust`)
#   signer.key.pem  signing key, PKCS#8 PEM encrypted with the passphrase
#   signer.crt.pem  signing certificate, issued by the root
#   chain.pem       signing certificate followed by the root (leaf first)
#   signer.p12      PKCS#12 with key, certificate and root (same passphrase)
"""


# --------------------------------------------------------------------------
# Test PKI
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class TestPki:
    """Where the files of a test PKI live (see :func:`create_test_pki`)."""

    __test__ = False  # not a pytest test class

    outdir: Path
    root_cert: Path
    signer_key: Path
    signer_cert: Path
    chain: Path
    pkcs12: Path
    passphrase_file: Path
    passphrase: str = TEST_PASSPHRASE

    @classmethod
    def at(cls, outdir: str | os.PathLike[str]) -> "TestPki":
        """The file layout of a test PKI in ``outdir``, whether or not it exists yet."""
        d = Path(outdir)
        return cls(
            outdir=d,
            root_cert=d / "root.pem",
            signer_key=d / "signer.key.pem",
            signer_cert=d / "signer.crt.pem",
            chain=d / "chain.pem",
            pkcs12=d / "signer.p12",
            passphrase_file=d / "PASSPHRASE-TEST-ONLY.txt",
        )

    @property
    def files(self) -> tuple[Path, ...]:
        return (self.root_cert, self.signer_key, self.signer_cert, self.chain,
                self.pkcs12, self.passphrase_file)

    def exists(self) -> bool:
        """True when every file of the test PKI is present."""
        return all(p.is_file() for p in self.files)


def create_test_pki(outdir: Path, *, overwrite: bool = False) -> TestPki:
    """Create a test root CA and a signing certificate issued by it in ``outdir``.

    Written files (see :class:`TestPki`): ``root.pem``, ``signer.key.pem``
    (PKCS#8, encrypted with :data:`TEST_PASSPHRASE`), ``signer.crt.pem``,
    ``chain.pem`` (signer then root), ``signer.p12`` and
    ``PASSPHRASE-TEST-ONLY.txt``.  Keys are EC P-384 (root) and P-256 (signer).
    The signing certificate has key usage digitalSignature + nonRepudiation and
    extended key usage emailProtection + documentSigning (accepted by pyHanko
    and by poppler/NSS).

    :raises UserError: if ``outdir`` already holds any of these files and
        ``overwrite`` is false, or cannot be written.
    """
    pki = TestPki.at(outdir)
    existing = [p.name for p in pki.files if p.exists()]
    if existing and not overwrite:
        raise UserError(
            f"the directory already contains {', '.join(existing)}; refusing to overwrite",
            file=outdir, hint="choose an empty directory, or pass --force")
    now = dt.datetime.now(dt.timezone.utc).replace(microsecond=0)
    root_key = ec.generate_private_key(ec.SECP384R1())
    signer_key = ec.generate_private_key(ec.SECP256R1())

    root_name = x509.Name([
        x509.NameAttribute(NameOID.COUNTRY_NAME, "EU"),
        x509.NameAttribute(NameOID.ORGANIZATION_NAME, TEST_ORGANIZATION),
        x509.NameAttribute(NameOID.COMMON_NAME, "gsi-assess TEST root CA"),
    ])
    signer_name = x509.Name([
        x509.NameAttribute(NameOID.COUNTRY_NAME, "EU"),
        x509.NameAttribute(NameOID.ORGANIZATION_NAME, TEST_ORGANIZATION),
        x509.NameAttribute(NameOID.ORGANIZATIONAL_UNIT_NAME, "TEST technical service"),
        x509.NameAttribute(NameOID.COMMON_NAME, "gsi-assess TEST signer"),
    ])
    root_ski = x509.SubjectKeyIdentifier.from_public_key(root_key.public_key())
    root_cert = (
        x509.CertificateBuilder()
        .subject_name(root_name)
        .issuer_name(root_name)
        .public_key(root_key.public_key())
        .serial_number(x509.random_serial_number())
        .not_valid_before(_TEST_NOT_BEFORE)
        .not_valid_after(now.replace(year=now.year + _TEST_ROOT_YEARS))
        .add_extension(x509.BasicConstraints(ca=True, path_length=0), critical=True)
        .add_extension(_key_usage(key_cert_sign=True, crl_sign=True), critical=True)
        .add_extension(root_ski, critical=False)
        .sign(root_key, hashes.SHA384())
    )
    signer_cert = (
        x509.CertificateBuilder()
        .subject_name(signer_name)
        .issuer_name(root_name)
        .public_key(signer_key.public_key())
        .serial_number(x509.random_serial_number())
        .not_valid_before(_TEST_NOT_BEFORE)
        .not_valid_after(now.replace(year=now.year + _TEST_SIGNER_YEARS))
        .add_extension(x509.BasicConstraints(ca=False, path_length=None), critical=True)
        .add_extension(_key_usage(digital_signature=True, content_commitment=True), critical=True)
        .add_extension(x509.ExtendedKeyUsage(
            [ExtendedKeyUsageOID.EMAIL_PROTECTION, _ID_KP_DOCUMENT_SIGNING]), critical=False)
        .add_extension(x509.SubjectKeyIdentifier.from_public_key(signer_key.public_key()),
                       critical=False)
        .add_extension(x509.AuthorityKeyIdentifier.from_issuer_subject_key_identifier(root_ski),
                       critical=False)
        .sign(root_key, hashes.SHA384())
    )
    del root_key  # never written anywhere: nobody can issue more certificates under this root

    pem = serialization.Encoding.PEM
    password = TEST_PASSPHRASE.encode()
    root_pem = root_cert.public_bytes(pem)
    signer_pem = signer_cert.public_bytes(pem)
    key_pem = signer_key.private_bytes(
        pem, serialization.PrivateFormat.PKCS8,
        serialization.BestAvailableEncryption(password))
    p12 = pkcs12.serialize_key_and_certificates(
        name=b"gsi-assess TEST signer", key=signer_key, cert=signer_cert, cas=[root_cert],
        encryption_algorithm=serialization.BestAvailableEncryption(password))

    outputs = [
        (pki.root_cert, root_pem),
        (pki.signer_cert, signer_pem),
        (pki.chain, signer_pem + root_pem),
        (pki.signer_key, key_pem),
        (pki.pkcs12, p12),
        (pki.passphrase_file, _PASSPHRASE_FILE_TEXT.format(passphrase=TEST_PASSPHRASE).encode()),
    ]
    from gsi_assess.publish import publishing

    # All six files appear together or not at all; the folder may hold other files (no folder manifest).
    with publishing(pki.outdir, what="test PKI", manifest=False) as stage:
        for path, data in outputs:
            (stage.path / path.name).write_bytes(data)
    return pki


def _key_usage(**asserted: bool) -> x509.KeyUsage:
    names = ("digital_signature", "content_commitment", "key_encipherment", "data_encipherment",
             "key_agreement", "key_cert_sign", "crl_sign", "encipher_only", "decipher_only")
    return x509.KeyUsage(**{n: asserted.get(n, False) for n in names})


def is_test_certificate(cert: x509.Certificate) -> bool:
    """True if ``cert`` (or its issuer) is marked as gsi-assess TEST material."""
    for name in (cert.subject, cert.issuer):
        for attr in name.get_attributes_for_oid(NameOID.ORGANIZATION_NAME):
            if _TEST_MARKER in str(attr.value):
                return True
    return False


# --------------------------------------------------------------------------
# Passphrases
# --------------------------------------------------------------------------


def resolve_passphrase(env_var: str | None = DEFAULT_PASSPHRASE_ENV, *,
                       prompt: bool = True, what: str = "signing key") -> str | None:
    """The key passphrase from environment variable ``env_var``, else a prompt.

    The prompt (no echo) is used only when ``prompt`` is true and stdin is a
    terminal.  Returns ``None`` when neither gives a passphrase, so that an
    unencrypted key still loads and an encrypted one fails with a clear
    message from :func:`load_signer`.
    """
    if env_var:
        value = os.environ.get(env_var)
        if value:
            return value
    if prompt and sys.stdin is not None and sys.stdin.isatty():
        where = f" (or set {env_var})" if env_var else ""
        value = getpass.getpass(f"Passphrase for the {what}{where}: ")
        return value or None
    return None


# --------------------------------------------------------------------------
# Loading a signer
# --------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class ReportSigner:
    """A loaded signing key with its certificate chain, ready for :func:`~gsi_assess.signing.pdf.sign_pdf`.

    Made by :func:`load_signer`.  :attr:`pyhanko_signer` is a pyHanko
    ``SimpleSigner`` whose ECDSA signatures are deterministic (RFC 6979), so
    signing the same document at the same time gives the same bytes; it is made
    by ``make_pyhanko_signer()`` when first used, so that loading a key (before a
    run computes anything) does not wait for pyHanko's import (some 0.4 s), which
    a signed report does while its PDF is laid out.
    """

    certificate: x509.Certificate
    chain: tuple[x509.Certificate, ...]
    make_pyhanko_signer: Callable[[], Any] = field(repr=False)
    source: str = ""

    @functools.cached_property
    def pyhanko_signer(self) -> Any:
        """The pyHanko signer of this key (made once)."""
        return self.make_pyhanko_signer()

    @property
    def subject(self) -> str:
        """The signer's subject as an RFC 4514 string."""
        return self.certificate.subject.rfc4514_string()

    @property
    def common_name(self) -> str:
        """The signer's common name (or organisation, or the full subject)."""
        for oid in (NameOID.COMMON_NAME, NameOID.ORGANIZATION_NAME):
            attrs = self.certificate.subject.get_attributes_for_oid(oid)
            if attrs:
                return str(attrs[0].value)
        return self.subject

    @property
    def issuer(self) -> str:
        return self.certificate.issuer.rfc4514_string()

    @property
    def fingerprint_sha256(self) -> str:
        return self.certificate.fingerprint(hashes.SHA256()).hex()

    @property
    def is_test(self) -> bool:
        """True for certificates made by :func:`create_test_pki`."""
        return is_test_certificate(self.certificate)

    @property
    def not_valid_before(self) -> dt.datetime:
        return self.certificate.not_valid_before_utc

    @property
    def not_valid_after(self) -> dt.datetime:
        return self.certificate.not_valid_after_utc

    def check_valid_at(self, when: dt.datetime) -> None:
        """Raise :class:`UserError` unless the certificate is valid at ``when``."""
        _check_validity(self.certificate, when, self.source)


def load_signer(
    *,
    pkcs12_file: str | os.PathLike[str] | None = None,
    key_file: str | os.PathLike[str] | None = None,
    cert_file: str | os.PathLike[str] | None = None,
    chain_files: Sequence[str | os.PathLike[str]] = (),
    passphrase: str | bytes | None = None,
    at: dt.datetime | None = None,
    passphrase_env: str = DEFAULT_PASSPHRASE_ENV,
) -> ReportSigner:
    """Load the signing key and certificate chain.

    Give either ``pkcs12_file`` (key, certificate and usually the CA chain in
    one file), or ``key_file`` (PEM or DER private key, PKCS#8 or traditional,
    possibly encrypted) together with ``cert_file`` (PEM with one or more
    certificates, or DER).  The signing certificate is the one whose public key
    matches the private key; every other certificate, plus those in
    ``chain_files``, is kept as the chain and embedded in the signature.

    :param passphrase: the key's passphrase, from the caller (environment
        variable or prompt, see :func:`resolve_passphrase`).  ``None`` or ``""``
        for an unencrypted key.
    :param at: the time at which the certificate must be valid (default: now).
    :param passphrase_env: the environment variable the passphrase was looked
        for in; messages about a missing or wrong passphrase name it.
    :raises UserError: missing or unreadable file, missing or wrong passphrase,
        key and certificate that do not match, certificate expired or not yet
        valid at ``at``, a CA certificate, a certificate whose key usage does
        not include digitalSignature, or an unsupported key type.
    """
    if isinstance(passphrase, str):
        passphrase = passphrase.encode("utf-8")
    if not passphrase:
        passphrase = None

    if pkcs12_file is not None:
        if key_file is not None or cert_file is not None:
            raise UserError("give either a PKCS#12 file or a key and certificate file, not both")
        private_key, certs, source = _load_pkcs12(Path(pkcs12_file), passphrase, passphrase_env)
    elif key_file is not None and cert_file is not None:
        private_key = _load_private_key(Path(key_file), passphrase, passphrase_env)
        certs = _load_cert_file(Path(cert_file))
        source = str(key_file)
    else:
        raise UserError("no signing key given",
                        hint="give a PKCS#12 file, or a private key file and a certificate file")

    for extra in chain_files:
        certs.extend(_load_cert_file(Path(extra)))

    _check_key_type(private_key, source)
    public_der = _public_der(private_key.public_key())
    leaf = next((c for c in certs if _public_der(c.public_key()) == public_der), None)
    if leaf is None:
        raise UserError("no certificate matches the private key", file=source,
                        hint="give the certificate that was issued for this key")
    chain: list[x509.Certificate] = []
    seen = {leaf.fingerprint(hashes.SHA256())}
    for c in certs:
        fp = c.fingerprint(hashes.SHA256())
        if fp not in seen:
            seen.add(fp)
            chain.append(c)

    _check_signing_certificate(leaf, source)
    _check_validity(leaf, at or dt.datetime.now(dt.timezone.utc), source)
    return ReportSigner(certificate=leaf, chain=tuple(chain),
                        make_pyhanko_signer=functools.partial(_make_pyhanko_signer, private_key, leaf, chain),
                        source=source)


def _read(path: Path, what: str) -> bytes:
    try:
        return path.read_bytes()
    except FileNotFoundError:
        raise UserError(f"{what} not found", file=path) from None
    except IsADirectoryError:
        raise UserError(f"{what} is a directory, not a file", file=path) from None
    except OSError as exc:
        raise UserError(f"cannot read the {what}: {exc.strerror}", file=path) from exc


def _passphrase_hint(env_var: str) -> str:
    return (f"set the environment variable {env_var} (the settings' signing.passphrase_env) to the "
            "passphrase, or run on a terminal to be prompted")


def _load_pkcs12(path: Path, passphrase: bytes | None, env_var: str):
    data = _read(path, "PKCS#12 file")
    try:
        key, cert, extra = pkcs12.load_key_and_certificates(data, passphrase)
    except ValueError:
        # Either the passphrase is wrong or missing, or the file is not PKCS#12.
        # Loading without a passphrase tells them apart for unencrypted files only.
        if passphrase is None:
            raise UserError("cannot open the PKCS#12 file without a passphrase", file=path,
                            hint=_passphrase_hint(env_var)) from None
        raise UserError("wrong passphrase for the PKCS#12 file (or the file is not PKCS#12)",
                        file=path, hint=_passphrase_hint(env_var)) from None
    if key is None:
        raise UserError("the PKCS#12 file holds no private key", file=path)
    certs = ([cert] if cert is not None else []) + list(extra)
    if not certs:
        raise UserError("the PKCS#12 file holds no certificate", file=path)
    return key, certs, str(path)


def _load_private_key(path: Path, passphrase: bytes | None, env_var: str):
    data = _read(path, "private key file")
    is_pem = b"-----BEGIN" in data
    load = serialization.load_pem_private_key if is_pem else serialization.load_der_private_key
    try:
        return load(data, passphrase)
    except TypeError as exc:
        if "not encrypted" in str(exc):  # a passphrase was given for an unencrypted key
            return load(data, None)
        raise UserError("the private key is encrypted but no passphrase was given", file=path,
                        hint=_passphrase_hint(env_var)) from None
    except ValueError:
        if passphrase is not None and (b"ENCRYPTED" in data or not is_pem):
            raise UserError("wrong passphrase for the private key", file=path,
                            hint=_passphrase_hint(env_var)) from None
        raise UserError("not a private key (PEM or DER) that can be read", file=path) from None
    except Exception as exc:  # unsupported algorithm and the like
        raise UserError(f"cannot load the private key: {exc}", file=path) from None


def _load_cert_file(path: Path) -> list[x509.Certificate]:
    data = _read(path, "certificate file")
    try:
        if b"-----BEGIN" in data:
            return list(x509.load_pem_x509_certificates(data))
        return [x509.load_der_x509_certificate(data)]
    except ValueError:
        raise UserError("not an X.509 certificate file (PEM or DER)", file=path) from None


def _public_der(public_key) -> bytes:
    return public_key.public_bytes(serialization.Encoding.DER,
                                   serialization.PublicFormat.SubjectPublicKeyInfo)


def _check_key_type(private_key, source: str) -> None:
    if isinstance(private_key, rsa.RSAPrivateKey):
        if private_key.key_size < 2048:
            raise UserError(f"the RSA key has only {private_key.key_size} bits", file=source,
                            hint="use an RSA key of at least 2048 bits, or an EC key")
    elif not isinstance(private_key, ec.EllipticCurvePrivateKey):
        raise UserError(f"unsupported key type {type(private_key).__name__}", file=source,
                        hint="PAdES signatures here use RSA or EC (ECDSA) keys")


DOCUMENT_SIGNING_EKUS = {
    "1.3.6.1.5.5.7.3.36": "documentSigning (RFC 9336)",
    "1.3.6.1.5.5.7.3.4": "emailProtection (S/MIME, what most personal signing certificates carry)",
    "1.2.840.113583.1.1.5": "Adobe Authentic Documents Trust",
    "1.3.6.1.4.1.311.10.3.12": "Microsoft document signing",
    "2.5.29.37.0": "anyExtendedKeyUsage",
}
"""Extended key usages that allow signing documents. A certificate without the extension is not
restricted (RFC 5280, 4.2.1.12) and is accepted; one whose extension lists none of these (a TLS server
certificate: serverAuth only) is refused, at signing and at verification."""


def document_signing_problem(cert: x509.Certificate) -> str | None:
    """Why ``cert`` may not sign documents, or None: key usage digitalSignature or nonRepudiation
    (contentCommitment) required; an extended key usage, if present, must include one of
    :data:`DOCUMENT_SIGNING_EKUS`."""
    try:
        ku = cert.extensions.get_extension_for_class(x509.KeyUsage).value
    except x509.ExtensionNotFound:
        return "it has no key usage extension (digitalSignature or nonRepudiation is required)"
    if not (ku.digital_signature or ku.content_commitment):
        return "its key usage allows neither digitalSignature nor nonRepudiation"
    try:
        eku = cert.extensions.get_extension_for_class(x509.ExtendedKeyUsage).value
    except x509.ExtensionNotFound:
        return None
    listed = [oid.dotted_string for oid in eku]
    if not any(oid in DOCUMENT_SIGNING_EKUS for oid in listed):
        names = ", ".join(getattr(oid, "_name", oid.dotted_string) for oid in eku)
        return (f"its extended key usage ({names}) does not allow signing documents (needs one of "
                "documentSigning, emailProtection, Adobe Authentic Documents Trust, Microsoft document "
                "signing or anyExtendedKeyUsage)")
    return None


def _check_signing_certificate(cert: x509.Certificate, source: str) -> None:
    subject = cert.subject.rfc4514_string()
    problem = document_signing_problem(cert)
    if problem is not None:
        raise UserError(f"the certificate {subject} may not sign documents: {problem}", file=source,
                        hint="use a certificate issued for signing documents")
    try:
        bc = cert.extensions.get_extension_for_class(x509.BasicConstraints).value
    except x509.ExtensionNotFound:
        bc = None
    if bc is not None and bc.ca:
        raise UserError(f"the certificate {subject} is a CA certificate", file=source,
                        hint="sign with an end-entity certificate issued by the CA")


def _check_validity(cert: x509.Certificate, when: dt.datetime, source: str) -> None:
    if when.tzinfo is None:
        raise ValueError("the time to check a certificate at must be timezone-aware")
    subject = cert.subject.rfc4514_string()
    start, end = cert.not_valid_before_utc, cert.not_valid_after_utc
    if when < start:
        raise UserError(f"the certificate {subject} is not valid yet at {_fmt(when)}: "
                        f"it is valid from {_fmt(start)} to {_fmt(end)}", file=source or None)
    if when > end:
        raise UserError(f"the certificate {subject} expired on {_fmt(end)} "
                        f"(checked at {_fmt(when)})", file=source or None,
                        hint="renew the certificate")


def _fmt(t: dt.datetime) -> str:
    return t.astimezone(dt.timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC")


def _make_pyhanko_signer(private_key, leaf: x509.Certificate, chain: Sequence[x509.Certificate]):
    from asn1crypto import keys as asn1_keys
    from asn1crypto import x509 as asn1_x509

    from ._pyhanko import import_pyhanko

    import_pyhanko()
    from pyhanko.sign.signers import SimpleSigner
    from pyhanko_certvalidator.registry import SimpleCertificateStore

    class _DeterministicSigner(SimpleSigner):
        """SimpleSigner with RFC 6979 deterministic ECDSA (same input, same signature).

        RSA signatures use PKCS#1 v1.5 (pyHanko's default), which is
        deterministic already.
        """

        _pyca_key = private_key

        def sign_raw(self, data: bytes, digest_algorithm: str) -> bytes:
            if isinstance(self._pyca_key, ec.EllipticCurvePrivateKey):
                mech = self.get_signature_mechanism_for_digest(digest_algorithm)
                if mech.signature_algo == "ecdsa":
                    algo = getattr(hashes, digest_algorithm.upper().replace("-", "_"))()
                    try:
                        return self._pyca_key.sign(data, ec.ECDSA(algo, deterministic_signing=True))
                    except Exception:  # OpenSSL < 3.2: fall back to randomised ECDSA
                        pass
            return super().sign_raw(data, digest_algorithm)

    der_key = private_key.private_bytes(serialization.Encoding.DER,
                                        serialization.PrivateFormat.PKCS8,
                                        serialization.NoEncryption())
    to_asn1 = lambda c: asn1_x509.Certificate.load(c.public_bytes(serialization.Encoding.DER))  # noqa: E731
    store = SimpleCertificateStore()
    for c in chain:  # registration order = order in the signature's certificate set
        store.register(to_asn1(c))
    return _DeterministicSigner(signing_cert=to_asn1(leaf),
                                signing_key=asn1_keys.PrivateKeyInfo.load(der_key),
                                cert_registry=store,
                                # Verifiers use their own trust anchors; an embedded root copy
                                # would only be unsigned, ignorable (and so alterable) bytes.
                                embed_roots=False)

