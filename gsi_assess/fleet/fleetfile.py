"""What a batch runs: dossier files, folders of dossiers, or a fleet file.

A **fleet file** (format ``gsi-assess-fleet``, version 1) lists the dossiers of a fleet with their
registrations and optional labels::

    format: gsi-assess-fleet
    format_version: 1
    title: Example fleet            # title of the fleet report (optional)
    report_number: FLEET-2026-001   # optional, printed on every page of the fleet report
    report_date: 2026-12-12         # optional (ISO 8601); part of the inputs, so reruns are identical
    prepared_by: Example Technical Service   # optional
    target_g_co2_km: 10             # optional; the complementary-measures target (Regulation (EC) No 443/2009)
    remarks: [free text, ...]       # optional
    signed_pdf: true                # optional: also write fleet-report.pdf, signed with the authority's key
    dossiers:
      - dossier: dossiers/v001.yaml # path, relative to the fleet file
        registrations: 1259         # new registrations of the variant (weights the fleet mean)
        id: v001                    # optional: name of the variant's output folder (default: the file's stem)
        vehicle: Citroen Berlingo   # optional label (default: make and type from the dossier)
        variant: L1 1.6 HDi 90      # optional label (default: variant and version from the dossier)

Every error of the fleet file itself is a :class:`~gsi_assess.errors.UserError` naming the file,
the field path (e.g. ``dossiers[3].registrations``) and the line, and nothing runs. A listed dossier
file that exists but is refused for what it is (a FIFO, a device or a folder, unreadable, above the
``yaml_file_bytes`` limit) is not an error of the fleet file: that member fails with the message, the
others run (:attr:`BatchItem.refused`).
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Literal

from pydantic import Field, field_validator

from ..errors import UserError
from ..inputfiles import FileRefused, confine
from ..params import Date, Name, NotBool, ParamsModel
from ..validation import validate
from ..yamlsource import YamlDocument, read_yaml, yaml_format

FORMAT_NAME = "gsi-assess-fleet"
FORMAT_VERSION = 1
DOSSIER_FORMAT = "gsi-assess-dossier"
DEFAULT_TARGET_G_CO2_KM = 10.0
"""The 10 g CO2/km that Regulation (EC) No 443/2009 leaves to complementary measures beyond the
130 g/km fleet average from vehicle motor technology."""
YAML_SUFFIXES = (".yaml", ".yml")
_ID = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,127}$")


class FleetEntry(ParamsModel):
    """One dossier of the fleet."""

    dossier: str = Field(min_length=1, description="Dossier file, relative to the fleet file and inside its folder "
                                                   "tree (or a folder the authority allows).")
    registrations: int = Field(ge=0, description="New registrations of this variant: its weight in the fleet "
                                                 "mean [vehicles].")
    id: str | None = Field(None, description="Name of the variant's output folder; default: the dossier file's "
                                             "stem (made unique).")
    vehicle: Name | None = Field(None, description="Vehicle label in the fleet tables; default: make and type "
                                                   "from the dossier.")
    variant: Name | None = Field(None, description="Variant label in the fleet tables; default: variant and "
                                                  "version from the dossier.")

    @field_validator("id")
    @classmethod
    def _id_is_a_folder_name(cls, value):
        if value is not None and not _ID.match(value):
            raise ValueError("id must be a folder name: letters, digits, '.', '_' or '-', starting with a "
                             "letter or digit")
        return value


class FleetFile(ParamsModel):
    """A fleet: its dossiers with registrations, and the cover data of the fleet report."""

    format: Literal["gsi-assess-fleet"] = Field(description="Always 'gsi-assess-fleet'.")
    format_version: Annotated[Literal[1], NotBool] = Field(description="Fleet file format version; this is "
                                                                       "version 1.")
    title: str = Field("GSI fleet assessment", description="Title of the fleet report.")
    report_number: str = Field("", description="Number of the fleet report.")
    report_date: Date | None = Field(None, description="Date of the fleet report (ISO 8601).")
    prepared_by: str = Field("", description="Who prepared the fleet assessment.")
    target_g_co2_km: float = Field(DEFAULT_TARGET_G_CO2_KM, gt=0,
                                   description="CO2 reduction the fleet's complementary measures must find "
                                               "[g/km] (Regulation (EC) No 443/2009: 10).")
    remarks: list[str] = Field(default_factory=list, description="Remarks printed in the fleet report.")
    signed_pdf: bool = Field(False, description="Also write fleet-report.pdf, signed with the authority's key "
                                                "(`batch --settings FILE` or `--test-pki DIR`), as the single "
                                                "reports are.")
    dossiers: list[FleetEntry] = Field(min_length=1, description="The fleet's dossiers.")


@dataclass(frozen=True)
class BatchItem:
    """One dossier to assess: where it is, where its outputs go, and its fleet data."""

    key: str
    """Unique name of the dossier in the batch; also its output folder's name."""
    dossier: Path
    """Absolute path of the dossier file."""
    registrations: int | None
    """Registrations from the fleet file; None when the batch was given files or folders."""
    vehicle: str | None = None
    variant: str | None = None
    refused: str | None = None
    """Why the dossier file was refused when the fleet file was resolved (not a regular file,
    unreadable, too large): the member fails with this message and is not run."""


@dataclass(frozen=True)
class BatchInput:
    """Everything a batch was asked to do."""

    items: list[BatchItem]
    fleet: FleetFile | None
    """The fleet file, if the batch was given one."""
    source: Path | None
    """The fleet file's path, or None."""
    ignored: list[Path]
    """YAML files found in folders that are not dossiers (another ``format``)."""

    @property
    def weighted(self) -> bool:
        """True when registrations come from a fleet file (else every variant weighs 1)."""
        return self.fleet is not None


def _yaml_format(path: Path) -> str | None:
    """The top-level ``format`` of a YAML file, or None if it has none or cannot be read."""
    return yaml_format(path)


def _entry_error(doc: YamlDocument, index: int, name: str, message: str, hint: str | None = None) -> UserError:
    loc = ("dossiers", index, name)
    return UserError(message, file=doc.path, field=f"dossiers[{index}].{name}", line=doc.line_of(loc), hint=hint)


def load_fleet_file(path: str | Path) -> tuple[FleetFile, YamlDocument, dict[int, str]]:
    """Read and validate a fleet file; check that every dossier it lists exists, inside its folder tree.

    :returns: the fleet, its YAML document, and for each entry whose dossier file was refused for
        what it is (:class:`~gsi_assess.inputfiles.FileRefused`) the message, by entry index.
    """
    path = Path(path)
    doc = read_yaml(path, what="fleet file")
    if not isinstance(doc.data, dict):
        raise UserError("a fleet file must be a YAML mapping (key: value lines) at the top level", file=path,
                        line=1, hint="start from examples/fleet (make_fleet.py writes one)")
    from ..settings import refuse_signing_in

    refuse_signing_in(doc, ("signing",), what="fleet file")
    fleet = validate(FleetFile, doc.data, doc=doc)
    ids: dict[str, int] = {}
    dossiers: dict[Path, int] = {}
    refused: dict[int, str] = {}
    for i, entry in enumerate(fleet.dossiers):
        # Confined like every file a dossier names: inside the fleet file's folder tree (or an allowed
        # folder), a regular file within the size limit. A path outside stays an error of the whole fleet:
        # confinement is the authority's rule over which files a batch may touch at all, so a fleet file
        # that reaches beyond it is refused before anything runs, and the fix (move the dossier, or
        # --allow-dir on the authority's command line) is not in the member's content. Likewise a path to
        # nothing is the fleet file's own mistake. Only a file that exists where it may and is refused for
        # what it is (FIFO, device, folder, unreadable, too large) fails that one member.
        try:
            target = confine(entry.dossier, base=path.parent, field=f"dossiers[{i}].dossier", document=path,
                             what="dossier file", kind="yaml", line=doc.line_of(("dossiers", i, "dossier")))
        except FileRefused as exc:
            refused[i] = str(exc)
            target = Path(os.path.realpath(path.parent / entry.dossier))
        if entry.id is not None:
            if entry.id in ids:
                raise _entry_error(doc, i, "id", f"id {entry.id!r} is already used by dossiers[{ids[entry.id]}]",
                                   hint="every variant needs its own output folder")
            ids[entry.id] = i
        absolute = target.resolve()
        if absolute in dossiers:
            raise _entry_error(doc, i, "dossier", f"dossier {entry.dossier!r} is already listed as "
                               f"dossiers[{dossiers[absolute]}]", hint="list each dossier once")
        dossiers[absolute] = i
    return fleet, doc, refused


def _unique_key(stem: str, used: set[str]) -> str:
    base = stem if _ID.match(stem) else (re.sub(r"[^A-Za-z0-9._-]", "_", stem).lstrip("._-") or "dossier")
    key, n = base, 2
    while key in used:
        key, n = f"{base}-{n}", n + 1
    used.add(key)
    return key


def collect_inputs(paths: list[str | Path]) -> BatchInput:
    """Turn the command line's paths into batch items.

    * one fleet file (``format: gsi-assess-fleet``): its dossiers, with registrations and labels (a
      dossier file refused for what it is carries the message in :attr:`BatchItem.refused`);
    * dossier files and folders: every file given, and every ``*.yaml``/``*.yml`` directly inside
      each folder (sorted by name) except files whose ``format`` names another kind of file (a fleet
      file, a measurements file); unreadable files are kept, so they fail with their own error.

    :raises UserError: for a missing path, a fleet file mixed with other paths, a folder without
        dossiers, or a bad fleet file.
    """
    if not paths:
        raise UserError("no dossiers given", hint="name dossier files, folders of dossiers, or one fleet file")
    resolved = [Path(p) for p in paths]
    for p in resolved:
        if not p.exists():
            raise UserError("not found", file=p, hint="give dossier files, folders or a fleet file")
    fleets = [p for p in resolved if p.is_file() and _yaml_format(p) == FORMAT_NAME]
    if fleets:
        if len(resolved) > 1:
            raise UserError("a fleet file must be the only input of a batch", file=fleets[0],
                            hint="list the other dossiers in the fleet file, or run them separately")
        fleet, _, refused = load_fleet_file(fleets[0])
        used: set[str] = {e.id for e in fleet.dossiers if e.id is not None}
        items = []
        for i, entry in enumerate(fleet.dossiers):
            dossier = (fleets[0].parent / entry.dossier).resolve()
            key = entry.id if entry.id is not None else _unique_key(dossier.stem, used)
            items.append(BatchItem(key=key, dossier=dossier, registrations=entry.registrations,
                                   vehicle=entry.vehicle, variant=entry.variant, refused=refused.get(i)))
        return BatchInput(items=items, fleet=fleet, source=fleets[0].resolve(), ignored=[])

    files: list[Path] = []
    ignored: list[Path] = []
    for p in resolved:
        if p.is_dir():
            found = []
            for child in sorted(p.iterdir()):
                if not child.is_file() or child.suffix.lower() not in YAML_SUFFIXES:
                    continue
                fmt = _yaml_format(child)
                if fmt is not None and fmt != DOSSIER_FORMAT:
                    ignored.append(child)
                    continue
                found.append(child)
            if not found:
                raise UserError("the folder holds no dossier (*.yaml or *.yml with format: gsi-assess-dossier)",
                                file=p)
            files.extend(found)
        else:
            files.append(p)
    seen: set[Path] = set()
    used = set()
    items = []
    for f in files:
        absolute = f.resolve()
        if absolute in seen:
            continue
        seen.add(absolute)
        items.append(BatchItem(key=_unique_key(absolute.stem, used), dossier=absolute, registrations=None))
    return BatchInput(items=items, fleet=None, source=None, ignored=ignored)
