"""Subcommands ``keygen OUTDIR`` and ``verify REPORT.pdf``.

The main command line calls :func:`register_cli` with its ``add_subparsers()``
object; each subcommand sets ``handler`` (``handler(args) -> int``).  User
errors are raised as :class:`gsi_assess.errors.UserError`.

``verify`` exits with 0 only when every check holds, and with
:data:`EXIT_VERIFICATION_FAILED` (3) otherwise, listing the reasons.
``verify --rerun`` additionally hands the embedded files to the ``rerun``
callback given to :func:`register_cli`, which re-runs the assessment and says
whether the results are identical (signing itself knows nothing of assessments).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from pathlib import Path


__all__ = [
    "EXIT_OK",
    "EXIT_VERIFICATION_FAILED",
    "RerunCallback",
    "register_cli",
]

EXIT_OK = 0
EXIT_VERIFICATION_FAILED = 3

RerunCallback = Callable[..., tuple[bool, str]]
"""``fn(attachments, progress=None) -> (identical, message)``: re-run the assessment
from the embedded files (name -> bytes, manifest excluded) and compare with the
results recorded in them, reporting its steps to ``progress``
(:mod:`gsi_assess.progress`).  ``message`` is one or a few lines for the user."""


def register_cli(subparsers, *, rerun: RerunCallback | None = None) -> None:
    """Add the ``keygen`` and ``verify`` subcommands to ``subparsers``; ``rerun`` is behind ``verify --rerun``."""
    if rerun is not None and not callable(rerun):
        raise TypeError("the re-run callback must be callable")
    p = subparsers.add_parser(
        "keygen",
        help="create a TEST root CA and signing key to try signed reports",
        description=(
            "Create a test root CA and a signing certificate issued by it in OUTDIR: "
            "root.pem, signer.key.pem (encrypted), signer.crt.pem, chain.pem, signer.p12 and "
            "PASSPHRASE-TEST-ONLY.txt.  The certificates are marked as TEST material and the "
            "passphrase is fixed and public: a report signed with them is not an approval."),
    )
    p.add_argument("outdir", metavar="OUTDIR", type=Path, help="directory to write the files to")
    p.add_argument("--force", action="store_true", help="overwrite an existing test PKI in OUTDIR")
    p.set_defaults(handler=cmd_keygen)

    p = subparsers.add_parser(
        "verify",
        help="verify a signed report offline",
        description=(
            "Check, offline, that REPORT.pdf carries one intact and valid PAdES signature by a "
            "certificate that chains to a trust root, that the signature covers the whole file "
            "(nothing appended, no later update) and that every embedded file matches the "
            "embedded manifest.  Exit status 0 only if all of this holds, 3 if not."),
    )
    p.add_argument("report", metavar="REPORT.pdf", type=Path)
    p.add_argument("--trust", metavar="ROOT.pem", type=Path, action="append", required=True,
                   help="trust-root certificate (PEM or DER) the signer must chain to; required (a signature "
                        "proves nothing without a root you trust); may be repeated")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--rerun", action="store_true",
                   help="also re-run the assessment from the embedded inputs and compare results")
    p.set_defaults(handler=cmd_verify, rerun_callback=rerun)


def cmd_keygen(args: argparse.Namespace) -> int:
    from .keys import create_test_pki

    pki = create_test_pki(args.outdir, overwrite=args.force)
    print(f"Created a TEST PKI in {pki.outdir}:")
    for label, path in (("trust root", pki.root_cert), ("signing key", pki.signer_key),
                        ("certificate", pki.signer_cert), ("chain", pki.chain),
                        ("PKCS#12", pki.pkcs12), ("passphrase", pki.passphrase_file)):
        print(f"  {label:12} {path}")
    print("TEST MATERIAL ONLY: the passphrase is fixed and public; reports signed with this key "
          "are not approvals.")
    print(f"Verify a report signed with it:  gsi-assess verify REPORT.pdf --trust {pki.root_cert}")
    return EXIT_OK


def cmd_verify(args: argparse.Namespace) -> int:
    from .verify import extract_attachments, verify_pdf

    from ..progress import SILENT

    progress = getattr(args, "progress", SILENT)
    with progress.step("verify signature"):
        report = verify_pdf(args.report, trust_roots=args.trust)

    rerun: dict | None = None
    callback = getattr(args, "rerun_callback", None)
    if args.rerun:
        rerun = {"requested": True, "available": callback is not None, "ok": None,
                 "message": ""}
        if callback is None:
            rerun["message"] = "re-running is not available in this installation"
        elif not report.ok:
            rerun["message"] = "skipped: the report did not verify, its inputs are not trustworthy"
        else:
            with progress.step("re-run the embedded dossier"):
                identical, message = callback(extract_attachments(args.report), progress=progress)
            rerun["ok"] = bool(identical)
            rerun["message"] = message

    ok = report.ok and (rerun is None or rerun["ok"] is True)
    if args.json:
        out = report.to_dict()
        out["rerun"] = rerun
        out["verdict"] = "verified" if ok else "verification failed"
        out["ok"] = ok
        json.dump(out, sys.stdout, indent=2, ensure_ascii=False)
        sys.stdout.write("\n")
    else:
        _print_text(report, rerun, ok)
    return EXIT_OK if ok else EXIT_VERIFICATION_FAILED


def _yes_no(flag: bool, yes: str, no: str) -> str:
    return yes if flag else no


def _print_text(report, rerun: dict | None, ok: bool) -> None:
    w = sys.stdout.write
    w(f"Report:      {report.file} ({report.file_size:,} bytes)\n")
    w(f"Signer:      {report.signer_subject or '(unknown)'}\n")
    if report.test_key:
        w("             TEST key: this report is not an approval by anybody\n")
    if report.signer_issuer:
        w(f"Issuer:      {report.signer_issuer}\n")
    if report.signing_time is not None:
        w(f"Signed at:   {report.signing_time:%Y-%m-%d %H:%M:%S %Z} (claimed by the signer)\n")
    if report.reason:
        w(f"Reason:      {report.reason}\n")
    if report.location:
        w(f"Location:    {report.location}\n")
    w(f"Signature:   {_yes_no(report.intact, 'intact', 'NOT intact')}, "
      f"{_yes_no(report.valid, 'valid', 'NOT valid')}\n")
    w("Trust:       " + (f"chains to {report.trust_root_subject or 'the trust root'}\n"
                         if report.trusted else "NOT trusted\n"))
    w("Coverage:    " + _yes_no(report.covers_whole_file, "the signature covers the whole file\n",
                                "the signature does NOT cover the whole file\n"))
    n_ok = sum(1 for a in report.attachments if a.ok)
    w(f"Attachments: {n_ok} of {len(report.attachments)} match the manifest"
      + ("" if report.attachments_ok else " -- NOT all in order") + "\n")
    for a in report.attachments:
        size = "?" if a.size is None else f"{a.size:,} B"
        digest = (a.sha256 or "-")[:16]
        w(f"  {'ok' if a.ok else 'BAD':4} {a.name}  ({size}, sha256 {digest}...)"
          + (f"  {a.problem}" if a.problem else "") + "\n")
    if rerun is not None:
        state = {True: "results identical", False: "results DIFFER", None: "not done"}[rerun["ok"]]
        w(f"Re-run:      {state}" + (f": {rerun['message']}" if rerun["message"] else "") + "\n")
    if ok:
        w("Verdict:     VERIFIED\n")
    else:
        w("Verdict:     VERIFICATION FAILED\n")
        for p in report.problems:
            w(f"  - {p}\n")
        if rerun is not None and rerun["ok"] is not True:
            w(f"  - re-run: {rerun['message'] or state}\n")
    for n in report.notes:
        w(f"Note:        {n}\n")

