"""Signed reports: render to PDF with embedded inputs, sign (PAdES B-B), verify offline.

Modules (each imports WeasyPrint / pyHanko only when used):

* :mod:`.keys` -- :func:`~.keys.create_test_pki`, :func:`~.keys.load_signer`,
  :func:`~.keys.resolve_passphrase`.
* :mod:`.pdf` -- :func:`~.pdf.render_pdf`, :func:`~.pdf.sign_pdf`,
  :func:`~.pdf.build_manifest`.
* :mod:`.verify` -- :func:`~.verify.verify_pdf`, :func:`~.verify.extract_attachments`.
* :mod:`.cli` -- :func:`~.cli.register_cli` adds ``keygen`` and ``verify``.
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "TestPki": "keys", "ReportSigner": "keys", "create_test_pki": "keys", "load_signer": "keys",
    "resolve_passphrase": "keys", "TEST_PASSPHRASE": "keys", "DEFAULT_PASSPHRASE_ENV": "keys",
    "render_pdf": "pdf", "sign_pdf": "pdf", "build_manifest": "pdf", "MANIFEST_NAME": "pdf",
    "DEFAULT_SIGNATURE_BOX": "pdf", "DEFAULT_STAMP_TEXT": "pdf", "PdfRenderError": "pdf",
    "verify_pdf": "verify", "extract_attachments": "verify", "VerificationReport": "verify",
    "AttachmentCheck": "verify",
    "register_cli": "cli", "set_rerun_callback": "cli",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value
