"""The authority's signer, loaded from its settings before any computation.

The signing key belongs to the authority that runs gsi-assess: :func:`load_authority_signer`
takes it from :class:`~gsi_assess.settings.SigningSettings` (``--settings FILE`` or
``--test-pki DIR``), never from a dossier, so key files are never inputs of an assessment and
never embedded in a report. Loading happens before the assessment is computed: a missing
passphrase, a wrong one, an expired certificate or a certificate that may not sign documents
stops the run at once, not after minutes of work.

:func:`refuse_key_material` is the last line of defence at embedding time: no attachment of a
report may hold a private key or a PKCS#12 bundle, whoever named the file.
"""

from __future__ import annotations

import re
import sys
from typing import TextIO

from gsi_assess.errors import UserError
from gsi_assess.settings import SigningSettings

from .keys import TEST_PASSPHRASE, ReportSigner, TestPki, create_test_pki, load_signer, resolve_passphrase

__all__ = ["contains_key_material", "load_authority_signer", "refuse_key_material"]

_PEM_PRIVATE_KEY = re.compile(rb"-----BEGIN (?:[A-Z0-9]+ )*PRIVATE KEY-----")


def load_authority_signer(signing: SigningSettings, *, prompt: bool = True,
                          say: TextIO | None | str = "stderr") -> ReportSigner:
    """Load the signer ``signing`` names (paths absolute, as :func:`~gsi_assess.settings.load_settings` makes them).

    A test PKI that does not exist yet is created in its folder (the authority asked for it by
    name) and ``say`` (default: the current stderr) is told so. The passphrase of a real key comes from the environment
    variable ``signing.passphrase_env`` or, with ``prompt`` and a terminal, a prompt.

    :raises UserError: missing key files, a missing or wrong passphrase (naming the variable
        configured), a certificate that is not valid now or may not sign documents.
    """
    if signing.test_pki:
        pki = TestPki.at(signing.test_pki)
        if not pki.exists():
            pki = create_test_pki(pki.outdir)
            stream = sys.stderr if say == "stderr" else say
            if stream is not None:
                print(f"gsi-assess: created a TEST PKI in {pki.outdir} (trust root {pki.root_cert})", file=stream)
        return load_signer(pkcs12_file=pki.pkcs12, passphrase=TEST_PASSPHRASE)
    passphrase = resolve_passphrase(signing.passphrase_env, prompt=prompt, what="signing key")
    if signing.pkcs12:
        return load_signer(pkcs12_file=signing.pkcs12, chain_files=signing.chain, passphrase=passphrase,
                           passphrase_env=signing.passphrase_env)
    return load_signer(key_file=signing.key, cert_file=signing.certificate, chain_files=signing.chain,
                       passphrase=passphrase, passphrase_env=signing.passphrase_env)


def contains_key_material(data: bytes) -> str | None:
    """What kind of key material ``data`` holds (a PEM private key, a PKCS#12 bundle, a DER private
    key), or None."""
    if _PEM_PRIVATE_KEY.search(data):
        return "a PEM private key"
    if data[:1] != b"\x30":  # every DER structure of interest is a SEQUENCE
        return None
    from asn1crypto import keys as asn1_keys
    from asn1crypto import pkcs12 as asn1_pkcs12

    for kind, spec in (("a PKCS#12 key bundle", asn1_pkcs12.Pfx),
                       ("a DER private key", asn1_keys.PrivateKeyInfo),
                       ("an encrypted DER private key", asn1_keys.EncryptedPrivateKeyInfo)):
        try:
            parsed = spec.load(data, strict=True)
            parsed.native
        except Exception:  # noqa: BLE001 - not that structure
            continue
        return kind
    return None


def refuse_key_material(name: str, data: bytes, *, file: str | None = None) -> None:
    """Raise :class:`UserError` if the attachment ``name`` holds key material.

    :raises UserError: naming the attachment and the kind of material, never its content.
    """
    kind = contains_key_material(data)
    if kind is not None:
        raise UserError(f"input {name!r} holds {kind}; key material is never embedded in a report",
                        file=file, hint="a signing key belongs in the authority's settings "
                                        "(--settings FILE), never among a dossier's inputs")
