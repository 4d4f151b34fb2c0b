"""Signing belongs to the authority: keys come from its settings or command line, never from a dossier."""

from __future__ import annotations

import json

import pytest

from gsi_assess.cli import main
from gsi_assess.errors import UserError
from gsi_assess.settings import AuthoritySettings, SigningSettings, load_settings


@pytest.fixture(scope="module")
def pki(tmp_path_factory):
    from gsi_assess.signing.keys import create_test_pki

    return create_test_pki(tmp_path_factory.mktemp("pki"))


def _run(capsys, *args):
    code = main([str(a) for a in args])
    captured = capsys.readouterr()
    return code, captured.out + captured.err


def _with_signing(dossier, lines: str) -> None:
    text = dossier.read_text(encoding="utf-8")
    dossier.write_text(text.rstrip("\n") + "\n  signing:\n" + lines, encoding="utf-8")


def test_a_dossier_naming_a_pkcs12_key_beside_it_is_refused(example_copy, pki, capsys):
    # Once, the key was an input and went into report.pdf as keys/signer.p12.
    keys = example_copy.parent / "keys"
    keys.mkdir()
    (keys / "signer.p12").write_bytes(pki.pkcs12.read_bytes())
    _with_signing(example_copy, "    pkcs12: keys/signer.p12\n")
    out = example_copy.parent / "OUT"
    code, text = _run(capsys, example_copy, "-o", out, "--test-pki", example_copy.parent / "authority-pki")
    assert code == 2
    assert "outputs.signing" in text and "cannot choose the signing key" in text and "--settings" in text
    assert not out.exists()


def test_a_dossier_naming_a_pem_key_outside_its_folder_is_refused(example_copy, pki, tmp_path_factory, capsys):
    # Once, such a key went into report.pdf as external/signer.UNENCRYPTED.key.pem.
    _with_signing(example_copy, f"    key: {pki.signer_key}\n    certificate: {pki.signer_cert}\n")
    out = example_copy.parent / "OUT"
    code, text = _run(capsys, example_copy, "-o", out)
    assert code == 2 and "outputs.signing" in text
    assert "BEGIN" not in text  # nothing of the key is echoed
    assert not out.exists()


def test_a_dossier_cannot_make_key_files_anywhere(example_copy, tmp_path, capsys):
    planted = tmp_path / "planted-keys"
    _with_signing(example_copy, f"    test_pki: {planted}\n")
    code, text = _run(capsys, example_copy, "-o", tmp_path / "OUT")
    assert code == 2 and "outputs.signing" in text
    assert not planted.exists()
    code, text = _run(capsys, "validate", example_copy)
    assert code == 2 and not planted.exists()


def test_a_missing_passphrase_stops_the_run_before_computing_naming_the_variable(
        example_copy, pki, tmp_path, monkeypatch, capsys):
    import gsi_assess.pipeline as pipeline

    monkeypatch.delenv("AUTHORITY_KEY_PASS", raising=False)
    monkeypatch.setattr(pipeline, "compute", lambda plan: pytest.fail("computed before the key was checked"))
    settings = tmp_path / "authority.yaml"
    settings.write_text("format: gsi-assess-authority-settings\nformat_version: 1\nsigning:\n"
                        f"  key: {pki.signer_key}\n  certificate: {pki.signer_cert}\n"
                        "  passphrase_env: AUTHORITY_KEY_PASS\n", encoding="utf-8")
    code, text = _run(capsys, example_copy, "-o", tmp_path / "OUT", "--settings", settings)
    assert code == 2
    assert "encrypted but no passphrase" in text and "AUTHORITY_KEY_PASS" in text
    assert not (tmp_path / "OUT").exists()


def test_the_passphrase_comes_from_the_variable_the_settings_name(pki, monkeypatch):
    from gsi_assess.signing.authority import load_authority_signer
    from gsi_assess.signing.keys import TEST_PASSPHRASE

    signing = SigningSettings(pkcs12=str(pki.pkcs12), passphrase_env="AUTHORITY_KEY_PASS")
    monkeypatch.setenv("AUTHORITY_KEY_PASS", "not the passphrase")
    with pytest.raises(UserError, match="wrong passphrase") as info:
        load_authority_signer(signing, prompt=False)
    assert "AUTHORITY_KEY_PASS" in info.value.hint
    monkeypatch.setenv("AUTHORITY_KEY_PASS", TEST_PASSPHRASE)
    assert load_authority_signer(signing, prompt=False).is_test


def test_settings_paths_resolve_against_the_settings_file(tmp_path):
    (tmp_path / "etc").mkdir()
    path = tmp_path / "etc" / "authority.yaml"
    path.write_text("format: gsi-assess-authority-settings\nformat_version: 1\n"
                    "signing:\n  pkcs12: keys/authority.p12\n  chain: [ca/root.pem]\n", encoding="utf-8")
    settings = load_settings(path)
    assert settings.signing.pkcs12 == str(tmp_path / "etc" / "keys" / "authority.p12")
    assert settings.signing.chain == [str(tmp_path / "etc" / "ca" / "root.pem")]


@pytest.mark.parametrize("body, field", [
    ("signing:\n  pkcs12: a.p12\n  key: b.pem\n  certificate: c.pem\n", "signing"),
    ("signing:\n  pkcs12: a.p12\n  passphrase: hunter2\n", "signing.passphrase"),
    ("limitz: {}\n", "limitz"),
])
def test_a_bad_settings_file_is_a_clear_error(tmp_path, capsys, example_copy, body, field):
    path = tmp_path / "authority.yaml"
    path.write_text("format: gsi-assess-authority-settings\nformat_version: 1\n" + body, encoding="utf-8")
    code, text = _run(capsys, example_copy, "-o", tmp_path / "OUT", "--settings", path)
    assert code == 2 and str(path) in text and field in text
    assert "hunter2" not in text


def test_test_pki_and_a_settings_signing_key_together_are_refused(tmp_path, capsys, example_copy):
    path = tmp_path / "authority.yaml"
    path.write_text("format: gsi-assess-authority-settings\nformat_version: 1\nsigning:\n  pkcs12: a.p12\n",
                    encoding="utf-8")
    code, text = _run(capsys, example_copy, "--settings", path, "--test-pki", tmp_path / "pki")
    assert code == 2 and "--test-pki" in text
    assert not (tmp_path / "pki").exists()


def test_schema_prints_the_settings_json_schema(capsys):
    code, text = _run(capsys, "schema", "--settings")
    assert code == 0
    schema = json.loads(text)
    assert schema["title"] == "AuthoritySettings" and "signing" in schema["properties"]
    assert set(schema["required"]) == {"format", "format_version"}


@pytest.mark.parametrize("kind", ["pem", "pkcs12", "der"])
def test_key_material_is_never_embedded_whoever_names_it(pki, kind):
    from cryptography.hazmat.primitives import serialization

    from gsi_assess.signing.authority import contains_key_material, refuse_key_material
    from gsi_assess.signing.keys import TEST_PASSPHRASE, load_signer

    if kind == "pem":
        data = b"time_s,speed_kmh\n# " + pki.signer_key.read_bytes()
    elif kind == "pkcs12":
        data = pki.pkcs12.read_bytes()
    else:
        key = serialization.load_pem_private_key(pki.signer_key.read_bytes(), TEST_PASSPHRASE.encode())
        data = key.private_bytes(serialization.Encoding.DER, serialization.PrivateFormat.PKCS8,
                                 serialization.NoEncryption())
    assert contains_key_material(data) is not None
    with pytest.raises(UserError, match="key material is never embedded"):
        refuse_key_material("trips/drive.csv", data)
    assert load_signer(pkcs12_file=pki.pkcs12, passphrase=TEST_PASSPHRASE)  # the material is real


def test_ordinary_inputs_are_not_mistaken_for_keys(pki):
    from gsi_assess.signing.authority import contains_key_material

    assert contains_key_material(b"0,1.5\n0.1,1.6\n") is None
    assert contains_key_material(pki.root_cert.read_bytes()) is None  # a certificate is public
    assert contains_key_material(b"format: gsi-assess-dossier\n") is None


def test_settings_built_in_code_have_no_signing_unless_given():
    assert AuthoritySettings.make().signing is None
