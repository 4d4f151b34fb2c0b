"""``report.pdf``: the HTML report rendered by WeasyPrint, every input embedded, signed (PAdES B-B).

The PDF fails closed: if the key cannot be loaded, the rendering fails or the
signature does not verify, nothing is written (the pipeline's staging
directory is discarded).
"""

from __future__ import annotations

import datetime as dt
from pathlib import Path

from ..results import AssessmentResult
from .json_report import RESULTS_FILE, results_json

REPORT_FILE = "report.pdf"


def attachment_name(given: str, resolved: Path, base_dir: Path) -> str:
    """Name of an input inside the PDF: its path relative to the dossier where possible."""
    try:
        return resolved.resolve().relative_to(base_dir.resolve()).as_posix()
    except ValueError:
        return f"external/{resolved.name}"


def attachments_for(result: AssessmentResult, plan) -> list[tuple[str, bytes, str]]:
    """(name, bytes, description) of the dossier, every input file and results.json."""
    loaded = plan.loaded
    items = [(loaded.path.name, loaded.path.read_bytes(), "dossier")]
    seen = {loaded.path.name}
    for role, given, path in plan.context.inputs:
        name = attachment_name(given, path, loaded.base_dir)
        if name not in seen:
            seen.add(name)
            items.append((name, path.read_bytes(), f"input: {role}"))
    items.append((RESULTS_FILE, results_json(result).encode("utf-8"), "results of this assessment"))
    return items


def load_report_signer(plan):
    """The signer the dossier's ``outputs.signing`` names (a test PKI is created on first use)."""
    return signer_for(plan.loaded.dossier.outputs.signing, plan.loaded.base_dir, plan.context.resolve_path)


def signer_for(signing, base_dir: Path, resolve_path, field_prefix: str = "outputs.signing"):
    """Load the signer a :class:`~gsi_assess.dossier.SigningSection` names.

    :param base_dir: folder relative paths (and a test PKI) resolve against.
    :param resolve_path: ``resolve_path(value, field=...) -> Path``, which reports a missing file.
    """
    from ..signing.keys import TestPki, create_test_pki, load_signer, resolve_passphrase

    if signing.test_pki:
        pki = TestPki.at((base_dir / signing.test_pki).resolve())
        if not pki.exists():
            pki = create_test_pki(pki.outdir)
        passphrase = pki.passphrase_file.read_text(encoding="utf-8").splitlines()[0].strip()
        return load_signer(pkcs12_file=pki.pkcs12, passphrase=passphrase)
    passphrase = resolve_passphrase(signing.passphrase_env, what="signing key")
    if signing.pkcs12:
        return load_signer(pkcs12_file=resolve_path(signing.pkcs12, field=f"{field_prefix}.pkcs12"),
                           passphrase=passphrase)
    return load_signer(
        key_file=resolve_path(signing.key, field=f"{field_prefix}.key"),
        cert_file=resolve_path(signing.certificate, field=f"{field_prefix}.certificate"),
        chain_files=[resolve_path(c, field=f"{field_prefix}.chain[{i}]") for i, c in enumerate(signing.chain)],
        passphrase=passphrase,
    )


def render_and_sign(html: str, attachments, signer, signing, *, fixed_time, location: str | None) -> bytes:
    """Render ``html`` with its attachments and sign it (the same path for dossier and fleet reports)."""
    from ..signing.pdf import render_pdf, sign_pdf

    pdf = render_pdf(html, base_url=".", attachments=attachments, fixed_time=fixed_time)
    return sign_pdf(pdf, signer, reason=signing.reason, location=signing.location or location or None,
                    signing_time=dt.datetime.now(dt.timezone.utc).replace(microsecond=0))


def write_pdf(result: AssessmentResult, staging: Path, context: dict) -> list[str]:
    from ..signing.pdf import build_manifest
    from .html_report import render_html

    plan = context["plan"]
    d = plan.loaded.dossier
    if d.outputs.signing is None:
        raise plan.context.error("the pdf writer signs its report, so it needs outputs.signing",
                                 field="outputs.writers", hint="add outputs.signing (e.g. test_pki: keys)")
    signer = load_report_signer(plan)
    attachments = attachments_for(result, plan)
    manifest = build_manifest(attachments)
    html = render_html(result, context, for_pdf=True, manifest=manifest, signer=signer)
    report_day = dt.datetime.combine(d.assessment.report_date, dt.time(12, 0), tzinfo=dt.timezone.utc)
    signed = render_and_sign(html, attachments, signer, d.outputs.signing, fixed_time=report_day,
                             location=d.assessment.place)
    (staging / REPORT_FILE).write_bytes(signed)
    return [REPORT_FILE]
