"""The ``keygen`` and ``verify`` subcommands (registered into a stand-in main parser)."""

from __future__ import annotations

import argparse
import datetime as dt
import json

import pytest

from gsi_assess.errors import UserError
from gsi_assess.signing import cli
from gsi_assess.signing.keys import TEST_PASSPHRASE, TestPki, create_test_pki, load_signer
from gsi_assess.signing.pdf import render_pdf, sign_pdf

FIXED = dt.datetime(2026, 1, 1, tzinfo=dt.timezone.utc)
ATTACHMENTS = [("dossier.yaml", b"report_number: CLI-1\n", "The dossier")]


def run(*argv: str, rerun=None) -> int:
    parser = argparse.ArgumentParser(prog="gsi-assess")
    cli.register_cli(parser.add_subparsers(dest="command", required=True), rerun=rerun)
    args = parser.parse_args(argv)
    return args.handler(args)


@pytest.fixture(scope="module")
def pki(tmp_path_factory) -> TestPki:
    return create_test_pki(tmp_path_factory.mktemp("pki"))


@pytest.fixture(scope="module")
def report(tmp_path_factory, pki):
    d = tmp_path_factory.mktemp("report")
    pdf = render_pdf("<h1>Report CLI-1</h1><p>Verdict: saving 2 %.</p>", base_url=str(d),
                     attachments=ATTACHMENTS, fixed_time=FIXED)
    signer = load_signer(pkcs12_file=pki.pkcs12, passphrase=TEST_PASSPHRASE)
    path = d / "report.pdf"
    path.write_bytes(sign_pdf(pdf, signer, reason="test", location="here", signing_time=FIXED))
    return path


def test_keygen_creates_a_test_pki(tmp_path, capsys):
    assert run("keygen", str(tmp_path / "keys")) == 0
    assert TestPki.at(tmp_path / "keys").exists()
    assert "TEST MATERIAL ONLY" in capsys.readouterr().out


def test_keygen_refuses_to_overwrite_without_force(tmp_path):
    run("keygen", str(tmp_path))
    with pytest.raises(UserError, match="refusing to overwrite"):
        run("keygen", str(tmp_path))
    assert run("keygen", "--force", str(tmp_path)) == 0


def test_verify_good_report_exits_0_and_prints_signer_time_verdict(report, pki, capsys):
    assert run("verify", str(report), "--trust", str(pki.root_cert)) == 0
    out = capsys.readouterr().out
    assert "CN=gsi-assess TEST signer" in out
    assert "2026-01-01 00:00:00 UTC" in out
    assert "Verdict:     VERIFIED" in out


def test_verify_tampered_report_exits_3_with_reason(report, pki, tmp_path, capsys):
    bad = tmp_path / "appended.pdf"
    bad.write_bytes(report.read_bytes() + b"\n")
    assert run("verify", str(bad), "--trust", str(pki.root_cert)) == cli.EXIT_VERIFICATION_FAILED
    out = capsys.readouterr().out
    assert "VERIFICATION FAILED" in out
    assert "1 byte(s) follow the signed range" in out


def test_verify_without_trust_root_is_a_usage_error(report, capsys):
    with pytest.raises(SystemExit) as exc:
        run("verify", str(report))
    assert exc.value.code == 2
    assert "the following arguments are required: --trust" in capsys.readouterr().err


def test_verify_missing_report_is_user_error(tmp_path, pki):
    with pytest.raises(UserError, match="not found"):
        run("verify", str(tmp_path / "absent.pdf"), "--trust", str(pki.root_cert))


def test_verify_json_output(report, pki, capsys):
    assert run("verify", str(report), "--trust", str(pki.root_cert), "--json") == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["ok"] is True and doc["verdict"] == "verified"
    assert doc["signing_time"] == "2026-01-01T00:00:00+00:00"
    assert [a["name"] for a in doc["attachments"]] == ["dossier.yaml"]
    assert doc["rerun"] is None


def test_verify_rerun_without_callback_reports_unavailable(report, pki, capsys):
    assert run("verify", str(report), "--trust", str(pki.root_cert), "--rerun") == 3
    assert "not available" in capsys.readouterr().out


def test_verify_rerun_passes_embedded_files_to_callback(report, pki, capsys):
    seen = {}

    def rerun(files, progress=None):
        seen.update(files)
        return True, "results identical (1 of 1 values)"

    assert run("verify", str(report), "--trust", str(pki.root_cert), "--rerun", rerun=rerun) == 0
    assert seen == {name: data for name, data, _ in ATTACHMENTS}
    assert "results identical" in capsys.readouterr().out


def test_verify_rerun_with_different_results_exits_3(report, pki, capsys):
    different = lambda files, progress=None: (False, "CO2 saving 2.1 % now 2.3 %")  # noqa: E731
    assert run("verify", str(report), "--trust", str(pki.root_cert), "--rerun", rerun=different) == 3
    out = capsys.readouterr().out
    assert "results DIFFER" in out and "now 2.3 %" in out
