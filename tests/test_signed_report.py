"""The signed type-approval report: PAdES signature, offline verification, embedded inputs, fail-closed output."""

from __future__ import annotations

import contextlib
import io
import shutil
import subprocess

import pytest

from gsi_assess.cli import main
from pdf_pages import words_under_the_signature


@pytest.fixture(scope="module")
def signed(tmp_path_factory):
    """The example signed through an authority settings file whose TEST PKI lies, carelessly, inside the
    dossier's own folder: the worst place for a key, next to the files a report embeds."""
    from conftest import copy_example

    folder = tmp_path_factory.mktemp("signed")
    dossier = copy_example(folder)
    settings = folder / "authority.yaml"
    settings.write_text("format: gsi-assess-authority-settings\nformat_version: 1\n"
                        "signing:\n  test_pki: keys\n  reason: GSI efficacy assessment (test)\n", encoding="utf-8")
    with contextlib.redirect_stdout(io.StringIO()):
        assert main([str(dossier), "-o", str(folder / "OUT"), "--settings", str(settings)]) == 0
    return folder / "OUT" / "report.pdf", folder / "keys" / "root.pem"


def _verify(capsys, *args):
    code = main(["verify", *map(str, args)])
    out = capsys.readouterr()
    return code, out.out + out.err


def test_the_authoritys_test_pki_is_created_on_first_use(signed):
    pdf, root = signed
    assert root.is_file() and (root.parent / "PASSPHRASE-TEST-ONLY.txt").is_file()


def test_a_report_signed_through_the_authoritys_settings_carries_no_key_material(signed):
    from gsi_assess.signing.authority import contains_key_material
    from gsi_assess.signing.verify import extract_attachments

    pdf, root = signed
    files = extract_attachments(pdf.read_bytes(), include_manifest=True)
    recordings = sorted(p.relative_to(pdf.parents[1]).as_posix() for p in (pdf.parents[1] / "dyno").glob("*.csv"))
    assert sorted(files) == sorted(["dossier.yaml", "results.json", "gsi-assess-manifest.json", *recordings])
    assert not any(name.startswith(("keys/", "external/")) for name in files)
    assert all(contains_key_material(data) is None for data in files.values())
    key_pem = (root.parent / "signer.key.pem").read_bytes()
    assert key_pem not in pdf.read_bytes() and b"PRIVATE KEY" not in pdf.read_bytes()


def test_gsi_assess_verify_accepts_the_example_report(signed, capsys):
    pdf, root = signed
    code, out = _verify(capsys, pdf, "--trust", root)
    assert code == 0, out
    assert "VERIFIED" in out and "TEST key" in out and "covers the whole file" in out


def test_pdfsig_reports_a_valid_signature(signed):
    pdf, _ = signed
    if shutil.which("pdfsig") is None:
        pytest.skip("poppler's pdfsig is not installed (apt-get install poppler-utils)")
    out = subprocess.run(["pdfsig", str(pdf)], capture_output=True, text=True).stdout
    assert "Signature is Valid" in out and "Total document signed" in out


def test_the_visible_signature_block_covers_no_text_of_its_page(signed, tmp_path):
    pdf, _ = signed
    if shutil.which("pdftotext") is None:
        pytest.skip("poppler's pdftotext is not installed (apt-get install poppler-utils)")
    page, covered, read = words_under_the_signature(pdf, tmp_path)
    assert read > 100  # the cover's text was read
    assert covered == [], f"the signature block on page {page} covers {covered}"


def test_dossier_and_results_are_embedded(signed):
    from gsi_assess.signing.verify import extract_attachments

    pdf, _ = signed
    files = extract_attachments(pdf.read_bytes())
    assert {"dossier.yaml", "results.json"} <= set(files)
    assert files["results.json"] == (pdf.parent / "results.json").read_bytes()


def test_verify_rerun_reproduces_the_results(signed, capsys):
    pdf, root = signed
    code, out = _verify(capsys, pdf, "--trust", root, "--rerun")
    assert code == 0, out
    assert "results identical" in out


def test_a_flipped_byte_is_rejected(signed, tmp_path, capsys):
    pdf, root = signed
    data = bytearray(pdf.read_bytes())
    data[len(data) // 3] ^= 0x01
    bad = tmp_path / "tampered.pdf"
    bad.write_bytes(bytes(data))
    code, out = _verify(capsys, bad, "--trust", root)
    assert code == 3 and "VERIFIED" not in out.replace("NOT VERIFIED", "")


def test_appended_bytes_are_rejected(signed, tmp_path, capsys):
    pdf, root = signed
    bad = tmp_path / "appended.pdf"
    bad.write_bytes(pdf.read_bytes() + b"\n%extra\n")
    code, out = _verify(capsys, bad, "--trust", root)
    assert code == 3 and ("after the signed range" in out or "whole file" in out)


def test_another_root_is_rejected(signed, tmp_path, capsys):
    from gsi_assess.signing.keys import create_test_pki

    pdf, _ = signed
    other = create_test_pki(tmp_path / "other")
    code, out = _verify(capsys, pdf, "--trust", other.root_cert)
    assert code == 3


FAILING_WRITER = '''
from gsi_assess import hookimpl
from gsi_assess.contract import ReportWriterSpec

def _boom(report, staging):
    (staging / "partial.txt").write_text("half a report")
    raise RuntimeError("writer exploded half way")

@hookimpl
def gsi_assess_report_writers():
    return [ReportWriterSpec("boom", _boom, "fails on purpose")]
'''


def test_a_step_failing_mid_pipeline_leaves_no_report_files(example_copy, monkeypatch, capsys):
    (example_copy.parent / "boom_writer.py").write_text(FAILING_WRITER)
    monkeypatch.syspath_prepend(str(example_copy.parent))
    monkeypatch.setenv("GSI_ASSESS_PLUGINS", "boom_writer")
    text = example_copy.read_text().replace("writers: [json, html, pdf]", "writers: [json, html, boom, pdf]")
    example_copy.write_text(text)
    out = example_copy.parent / "OUT"
    code = main([str(example_copy), "-o", str(out), "--test-pki", str(example_copy.parent / "pki")])
    assert code == 2  # a third-party plugin's fault: named, no traceback
    err = capsys.readouterr().err
    assert "writer exploded half way" in err and "boom_writer" in err and "Traceback" not in err
    assert not out.exists()


def test_existing_output_folder_keeps_only_old_files_after_a_failure(example_copy, monkeypatch, capsys):
    (example_copy.parent / "boom_writer2.py").write_text(FAILING_WRITER)
    monkeypatch.syspath_prepend(str(example_copy.parent))
    monkeypatch.setenv("GSI_ASSESS_PLUGINS", "boom_writer2")
    example_copy.write_text(example_copy.read_text().replace("writers: [json, html, pdf]", "writers: [json, boom]"))
    out = example_copy.parent / "OUT"
    out.mkdir()
    (out / "old.txt").write_text("earlier run")
    assert main([str(example_copy), "-o", str(out)]) == 2
    assert sorted(p.name for p in out.iterdir()) == ["old.txt"]


def test_pdf_without_a_configured_key_is_refused_before_computing(example_copy, monkeypatch, capsys):
    import gsi_assess.pipeline as pipeline

    monkeypatch.setattr(pipeline, "compute", lambda plan: pytest.fail("computed before the key was checked"))
    out = example_copy.parent / "OUT"
    assert main([str(example_copy), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "outputs.writers[2]" in err and "no signing key is configured" in err and "--test-pki" in err
    assert not out.exists()
