"""Batch inputs: the fleet file format, folders and files; bad input is a clear UserError (exit 2)."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest
import yaml

from gsi_assess.errors import UserError
from gsi_assess.fleet.fleetfile import collect_inputs, load_fleet_file

REPO = Path(__file__).resolve().parents[1]
EXAMPLE = REPO / "examples" / "berlingo" / "dossier.yaml"


def _dossiers(folder: Path, names=("a", "b")) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for name in names:
        target = folder / f"{name}.yaml"
        shutil.copy(EXAMPLE, target)
        out.append(target)
    return out


def _fleet(tmp_path: Path, entries, **extra) -> Path:
    doc = {"format": "gsi-assess-fleet", "format_version": 1, **extra, "dossiers": entries}
    path = tmp_path / "fleet.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return path


def test_fleet_file_gives_items_with_registrations_labels_and_ids(tmp_path):
    _dossiers(tmp_path / "d")
    fleet = _fleet(tmp_path, [
        {"dossier": "d/a.yaml", "registrations": 120, "vehicle": "Van", "variant": "L1"},
        {"dossier": "d/b.yaml", "registrations": 0, "id": "second"},
    ], title="T", target_g_co2_km=8)
    batch = collect_inputs([fleet])
    assert batch.weighted and batch.fleet.title == "T" and batch.fleet.target_g_co2_km == 8
    a, b = batch.items
    assert (a.key, a.registrations, a.vehicle, a.variant) == ("a", 120, "Van", "L1")
    assert (b.key, b.registrations, b.vehicle) == ("second", 0, None)
    assert a.dossier == (tmp_path / "d" / "a.yaml").resolve()


def test_folder_takes_dossiers_and_skips_other_yaml_formats(tmp_path):
    _dossiers(tmp_path / "d", ("b", "a"))
    (tmp_path / "d" / "fleet.yaml").write_text("format: gsi-assess-fleet\nformat_version: 1\ndossiers: []\n")
    (tmp_path / "d" / "broken.yaml").write_text("this: [is not closed\n")  # kept: fails as a dossier
    (tmp_path / "d" / "notes.txt").write_text("not yaml")
    batch = collect_inputs([tmp_path / "d"])
    assert [i.key for i in batch.items] == ["a", "b", "broken"]
    assert [p.name for p in batch.ignored] == ["fleet.yaml"]
    assert not batch.weighted and all(i.registrations is None for i in batch.items)


def test_same_stem_in_two_folders_gets_unique_keys(tmp_path):
    a = _dossiers(tmp_path / "x", ("dossier",))
    b = _dossiers(tmp_path / "y", ("dossier",))
    batch = collect_inputs([*a, *b, a[0]])  # the repeated file is assessed once
    assert [i.key for i in batch.items] == ["dossier", "dossier-2"]


@pytest.mark.parametrize("entries, extra, field, words", [
    ([{"dossier": "d/a.yaml"}], {}, "dossiers[0].registrations", "Field required"),
    ([{"dossier": "d/a.yaml", "registrations": -3}], {}, "dossiers[0].registrations", "greater than or equal"),
    ([{"dossier": "d/a.yaml", "registrations": "many"}], {}, "dossiers[0].registrations", "integer"),
    ([{"dossier": "d/a.yaml", "registrations": 1, "colour": "red"}], {}, "dossiers[0].colour", "Extra inputs"),
    ([{"dossier": "d/missing.yaml", "registrations": 1}], {}, "dossiers[0].dossier", "not found"),
    ([{"dossier": "d/a.yaml", "registrations": 1, "id": "../up"}], {}, "dossiers[0].id", "folder name"),
    ([{"dossier": "d/a.yaml", "registrations": 1, "id": "x"}, {"dossier": "d/b.yaml", "registrations": 1, "id": "x"}],
     {}, "dossiers[1].id", "already used"),
    ([{"dossier": "d/a.yaml", "registrations": 1}, {"dossier": "d/../d/a.yaml", "registrations": 2}],
     {}, "dossiers[1].dossier", "already listed"),
    ([], {}, "dossiers", "at least 1"),
    ([{"dossier": "d/a.yaml", "registrations": 1}], {"target_g_co2_km": 0}, "target_g_co2_km", "greater than"),
    ([{"dossier": "d/a.yaml", "registrations": 1}], {"format_version": 2}, "format_version", "1"),
])
def test_bad_fleet_files_name_the_field_and_line(tmp_path, entries, extra, field, words):
    _dossiers(tmp_path / "d")
    fleet = _fleet(tmp_path, entries, **extra)
    with pytest.raises(UserError) as info:
        collect_inputs([fleet])
    err = info.value
    assert err.field == field, str(err)
    assert words in str(err)
    assert err.file == str(fleet)
    assert err.line is not None


def _big(path: Path) -> None:
    from gsi_assess.limits import DEFAULT

    path.write_bytes(b"#" * (DEFAULT.yaml_file_bytes + 1))


@pytest.mark.parametrize("make, words", [
    (_big, "above the limit yaml_file_bytes"),
    (lambda path: os.mkfifo(path), "is a FIFO (named pipe), not a regular file"),
    (lambda path: path.mkdir(), "is a directory, not a regular file"),
])
def test_a_member_file_refused_for_what_it_is_is_recorded_on_its_item_not_raised(tmp_path, make, words):
    _dossiers(tmp_path / "d")
    make(tmp_path / "d" / "bad.yaml")
    fleet = _fleet(tmp_path, [{"dossier": "d/a.yaml", "registrations": 1},
                              {"dossier": "d/bad.yaml", "registrations": 2}])
    good, bad = collect_inputs([fleet]).items
    assert good.refused is None
    assert (bad.key, bad.dossier, bad.registrations) == ("bad", (tmp_path / "d" / "bad.yaml").resolve(), 2)
    assert bad.refused.startswith(f"{fleet}:6: dossiers[1].dossier: dossier file 'd/bad.yaml'") and words in bad.refused


def test_a_refused_member_does_not_hide_an_error_of_the_fleet_file(tmp_path):
    _dossiers(tmp_path / "d")
    os.mkfifo(tmp_path / "d" / "pipe.yaml")
    fleet = _fleet(tmp_path, [{"dossier": "d/pipe.yaml", "registrations": 1, "id": "x"},
                              {"dossier": "d/a.yaml", "registrations": 1, "id": "x"}])
    with pytest.raises(UserError, match="already used") as info:
        collect_inputs([fleet])
    assert info.value.field == "dossiers[1].id"


def test_malformed_fleet_file_is_a_user_error_with_line(tmp_path):
    path = tmp_path / "fleet.yaml"
    path.write_text("format: gsi-assess-fleet\nformat_version: 1\ndossiers:\n  - dossier: [x\n")
    with pytest.raises(UserError, match="malformed YAML"):
        load_fleet_file(path)


def test_fleet_file_must_be_alone(tmp_path):
    d = _dossiers(tmp_path / "d")
    fleet = _fleet(tmp_path, [{"dossier": "d/a.yaml", "registrations": 1}])
    with pytest.raises(UserError, match="only input"):
        collect_inputs([fleet, d[1]])


def test_missing_path_and_empty_folder(tmp_path):
    with pytest.raises(UserError, match="not found"):
        collect_inputs([tmp_path / "nope.yaml"])
    (tmp_path / "empty").mkdir()
    with pytest.raises(UserError, match="no dossier"):
        collect_inputs([tmp_path / "empty"])
    with pytest.raises(UserError, match="no dossiers given"):
        collect_inputs([])


def test_cli_bad_fleet_file_exits_2_and_writes_nothing(tmp_path, monkeypatch, capsys):
    import gsi_assess.cli as cli

    _dossiers(tmp_path / "d")
    fleet = _fleet(tmp_path, [{"dossier": "d/a.yaml", "registrations": -1}])
    out = tmp_path / "out"
    assert cli.main(["batch", str(fleet), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "dossiers[0].registrations" in err and "Traceback" not in err
    assert not out.exists()
