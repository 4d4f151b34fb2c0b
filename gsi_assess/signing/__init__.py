"""Signed reports: render to PDF with embedded inputs, sign (PAdES B-B), verify offline.

Modules (each imports WeasyPrint / pyHanko only when used):

* :mod:`.keys` -- :func:`~.keys.create_test_pki`, :func:`~.keys.load_signer`,
  :func:`~.keys.resolve_passphrase`.
* :mod:`.pdf` -- :func:`~.pdf.render_pdf`, :func:`~.pdf.sign_pdf`.
* :mod:`.manifest` -- :func:`~.manifest.build_manifest`: the embedded attachment manifest.
* :mod:`.authority` -- :func:`~.authority.load_authority_signer`: the authority's key from its settings.
* :mod:`.verify` -- :func:`~.verify.verify_pdf`, :func:`~.verify.extract_attachments`.
* :mod:`.cli` -- :func:`~.cli.register_cli` adds ``keygen`` and ``verify``.
"""

from __future__ import annotations

from gsi_assess.lazy import lazy_exports

_EXPORTS = {
    "TestPki": "keys", "ReportSigner": "keys", "create_test_pki": "keys", "load_signer": "keys",
    "resolve_passphrase": "keys", "TEST_PASSPHRASE": "keys", "DEFAULT_PASSPHRASE_ENV": "keys",
    "render_pdf": "pdf", "sign_pdf": "pdf", "build_manifest": "manifest", "MANIFEST_NAME": "manifest",
    "DEFAULT_SIGNATURE_BOX": "pdf", "DEFAULT_STAMP_TEXT": "pdf", "PdfRenderError": "pdf",
    "verify_pdf": "verify", "extract_attachments": "verify", "VerificationReport": "verify",
    "AttachmentCheck": "verify",
    "register_cli": "cli",
}

__all__ = sorted(_EXPORTS)

__getattr__ = lazy_exports(__name__, _EXPORTS)
