"""Authority settings: what only the authority running gsi-assess decides, never a submitted dossier.

A dossier (or fleet file) comes from whoever submits it and is untrusted; the authority that runs
``gsi-assess`` owns its signing key and the resources it grants a run. Those come from the
authority's command line (``--settings FILE``, ``--test-pki DIR``) and never from a dossier. The
settings file is YAML (format ``gsi-assess-authority-settings``, version 1)::

    format: gsi-assess-authority-settings
    format_version: 1
    signing:                         # how report.pdf and fleet-report.pdf are signed
      pkcs12: /etc/gsi-assess/authority.p12    # or key + certificate (+ chain), or test_pki
      passphrase_env: GSI_ASSESS_KEY_PASSPHRASE
      reason: GSI efficacy assessment report
      location: Ispra, IT

    limits:                          # resource limits raised (or lowered) for this authority's runs
      yaml_nodes: 500000
      schedules: 200
    allowed_dirs:                    # folders, besides each dossier's own, that dossiers may name files in
      - /srv/gsi/shared-trips

Relative paths resolve against the settings file's folder. ``--limit NAME=VALUE`` and
``--allow-dir DIR`` on the command line add to (and, for a limit, override) the file's. Each section is a pydantic model here,
so ``gsi-assess schema --settings`` (JSON Schema) and the README's settings reference are generated
from the same field descriptions. Further sections (such as resource limits) join
:class:`AuthoritySettings` as fields of their own.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Literal

import contextlib
from typing import Iterator

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from .errors import UserError
from .validation import to_user_error
from .yamlsource import read_yaml

FORMAT_NAME = "gsi-assess-authority-settings"
FORMAT_VERSION = 1
DEFAULT_PASSPHRASE_ENV = "GSI_ASSESS_KEY_PASSPHRASE"
"""Environment variable holding the signing key's passphrase unless the settings name another."""
_SECRET_WORDS = ("passphrase", "password", "secret", "pin")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class SigningSettings(_Strict):
    """The authority's signing key for report.pdf and fleet-report.pdf (PAdES B-B).

    Exactly one of ``test_pki``, ``pkcs12`` or ``key`` + ``certificate``. The passphrase comes from
    the environment variable ``passphrase_env`` or, on a terminal, a prompt; never from a file that
    a dossier could name.
    """

    test_pki: str | None = Field(None, description="Folder of a TEST root CA and signing key (`gsi-assess "
                                                   "keygen`), created there on first use; reports signed "
                                                   "with it say they are not approvals.")
    pkcs12: str | None = Field(None, description="PKCS#12 file with the authority's key and certificate chain.")
    key: str | None = Field(None, description="Private key file, PEM or DER (with `certificate`).")
    certificate: str | None = Field(None, description="Signing certificate, PEM or DER (with `key`).")
    chain: list[str] = Field(default_factory=list, description="Certificates of the chain up to the root "
                                                               "(PEM or DER), if the key files do not hold "
                                                               "them.")
    passphrase_env: str = Field(DEFAULT_PASSPHRASE_ENV, min_length=1,
                                description="Environment variable holding the key's passphrase (else a "
                                            "prompt on a terminal). Not used for a test PKI, whose "
                                            "passphrase is fixed and published.")
    reason: str = Field("GSI efficacy assessment report", description="Reason recorded in the signature.")
    location: str = Field("", description="Location recorded in the signature (default: the dossier's "
                                          "assessment.place).")

    @model_validator(mode="after")
    def _one_key(self):
        given = [name for name in ("test_pki", "pkcs12", "key") if getattr(self, name)]
        if len(given) != 1:
            raise ValueError("give exactly one of test_pki, pkcs12, or key + certificate")
        if self.key and not self.certificate:
            raise ValueError("`key` needs `certificate`")
        if self.certificate and not self.key:
            raise ValueError("`certificate` needs `key`")
        if self.test_pki and self.chain:
            raise ValueError("a test PKI brings its own chain; `chain` goes with pkcs12 or key + certificate")
        return self


class AuthoritySettings(_Strict):
    """What only the authority running gsi-assess decides, one section per concern (the signing key, ...)."""

    format: Literal["gsi-assess-authority-settings"] = Field(description=f"Always '{FORMAT_NAME}'.")
    format_version: Literal[1] = Field(description="Settings format version; this is version 1.")
    signing: SigningSettings | None = Field(None, description="The signing key; needed when a dossier lists "
                                                              "the pdf writer or a fleet file asks for a "
                                                              "signed fleet report.")
    limits: dict[str, int] = Field(default_factory=dict, description="Resource limits for this authority's runs "
                                                                    "(limit name: whole number), replacing the "
                                                                    "defaults; see the README's Limits table.")
    allowed_dirs: list[str] = Field(default_factory=list, description="Folders, besides each dossier's own "
                                                                      "folder tree, whose files dossiers may "
                                                                      "name (e.g. a shared library of trips).")

    @field_validator("limits")
    @classmethod
    def _known_limits(cls, values: dict[str, int]) -> dict[str, int]:
        from .limits import DEFAULT

        try:
            DEFAULT.replace(values)
        except UserError as exc:
            raise ValueError(exc.message + (f" ({exc.hint})" if exc.hint else "")) from None
        return values

    def resource_limits(self):
        """The :class:`~gsi_assess.limits.Limits` of runs under these settings."""
        from .limits import DEFAULT

        return DEFAULT.replace(self.limits)

    @classmethod
    def make(cls, **sections) -> "AuthoritySettings":
        """Settings built in code (no file): ``AuthoritySettings.make(signing=...)``."""
        return cls(format=FORMAT_NAME, format_version=FORMAT_VERSION, **sections)


def _absolute(signing: SigningSettings, base_dir: Path) -> SigningSettings:
    def at(value: str | None) -> str | None:
        return None if value is None else str((base_dir / Path(value).expanduser()).absolute())

    return signing.model_copy(update={
        "test_pki": at(signing.test_pki), "pkcs12": at(signing.pkcs12), "key": at(signing.key),
        "certificate": at(signing.certificate), "chain": [at(c) for c in signing.chain]})


def load_settings(path: str | Path) -> AuthoritySettings:
    """Read and validate an authority settings file; relative paths in it become absolute.

    :raises UserError: naming the file, field path and line of the first problem.
    """
    path = Path(path)
    document = read_yaml(path, what="settings file")
    if not isinstance(document.data, dict):
        raise UserError("an authority settings file must be a YAML mapping (key: value lines) at the top level",
                        file=path, line=1, hint=f"start with `format: {FORMAT_NAME}` and `format_version: 1`")
    signing = document.data.get("signing")
    if isinstance(signing, dict):
        for key in signing:
            if isinstance(key, str) and any(word in key.lower() for word in _SECRET_WORDS) \
                    and key != "passphrase_env":
                raise UserError(f"`signing.{key}`: a settings file does not hold passphrases", file=path,
                                field=f"signing.{key}", line=document.line_of(("signing", key)),
                                hint="remove it; put the passphrase in the environment variable that "
                                     "`signing.passphrase_env` names (or type it at the prompt)")
    try:
        settings = AuthoritySettings.model_validate(document.data)
    except ValidationError as exc:
        # Never echo the offending value: a settings file is where a secret may have been typed by mistake.
        error = to_user_error(exc, doc=document)
        raise UserError(re.sub(r" \(got .*?\)(?=;|$)", "", error.message), file=error.file, field=error.field,
                        line=error.line, hint=error.hint) from None
    if settings.signing is not None:
        settings = settings.model_copy(update={"signing": _absolute(settings.signing, path.absolute().parent)})
    if settings.allowed_dirs:
        base = path.absolute().parent
        settings = settings.model_copy(update={"allowed_dirs": [str((base / Path(d).expanduser()).absolute())
                                                                for d in settings.allowed_dirs]})
    return settings


def test_pki_settings(folder: str | Path) -> AuthoritySettings:
    """Settings that sign with the TEST PKI in ``folder`` (``--test-pki DIR``), created there on first use."""
    return AuthoritySettings.make(signing=SigningSettings(test_pki=str(Path(folder).expanduser().absolute())))


test_pki_settings.__test__ = False  # not a pytest test


def from_command_line(settings_file: str | Path | None, test_pki: str | Path | None, *,
                      limits: dict[str, int] | None = None,
                      allowed_dirs: list[str | Path] | None = None) -> AuthoritySettings:
    """The settings of ``--settings FILE``, ``--test-pki DIR``, ``--limit NAME=VALUE`` and ``--allow-dir DIR``
    together (any may be None): command-line limits override the file's, allowed folders add to them.

    :raises UserError: when both name a signing key, or for an unknown limit.
    """
    settings = load_settings(settings_file) if settings_file is not None else AuthoritySettings.make()
    if limits or allowed_dirs:
        from .limits import DEFAULT

        merged = {**settings.limits, **(limits or {})}
        DEFAULT.replace(merged)  # unknown names and bad values named as the command line gave them
        settings = settings.model_copy(update={
            "limits": merged,
            "allowed_dirs": [*settings.allowed_dirs, *(str(Path(d).expanduser().absolute()) for d in allowed_dirs or ())]})
    if test_pki is not None:
        if settings.signing is not None:
            raise UserError("both --test-pki and the settings file's `signing` name a signing key",
                            file=settings_file, field="signing", hint="give only one of them")
        settings = settings.model_copy(update={"signing": test_pki_settings(test_pki).signing})
    return settings


@contextlib.contextmanager
def applied(settings: AuthoritySettings | None) -> Iterator[None]:
    """Run the body under the resource limits and allowed folders of ``settings`` (None: the defaults)."""
    if settings is None:
        yield
        return
    from .inputfiles import allowing
    from .limits import applied as limits_applied

    with limits_applied(settings.resource_limits()), allowing(settings.allowed_dirs):
        yield


def settings_json_schema() -> dict:
    """JSON Schema of the authority settings file."""
    schema = AuthoritySettings.model_json_schema()
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["$id"] = f"https://gsi-assess.invalid/schema/authority-settings-v{FORMAT_VERSION}.json"
    return schema


def refuse_signing_in(document, loc: tuple, *, what: str) -> None:
    """Refuse a signing section in a submitted file (``loc`` is where older versions took one).

    Signing keys, their passphrase source and a test PKI's folder were once named in the dossier
    (``outputs.signing``) and the fleet file (``signing``). They are the authority's: a file
    that still names them is refused with the way to do it now, before anything is read.
    """
    node = document.data
    for key in loc:
        node = node.get(key) if isinstance(node, dict) else None
    if node is None:
        return
    from .validation import field_path

    raise UserError(f"a {what} cannot choose the signing key: `{field_path(loc)}` is not accepted",
                    file=document.path, field=field_path(loc), line=document.line_of(loc),
                    hint="remove it; the authority signs with `--settings FILE` (a `signing` section) or "
                         "a TEST key with `--test-pki DIR` on its own command line")
