"""A plugin's data files are package resources: named by package and relative path, never by install location."""

from __future__ import annotations

import hashlib
import sys

import numpy as np
import pytest
from plugin_kit import RAMP_CYCLE_PLUGIN, fake_distribution, mini_dossier

from gsi_assess.errors import UserError
from gsi_assess.resources import PluginResource, plugin_resource

MAP_VEHICLE_PLUGIN = RAMP_CYCLE_PLUGIN + '''
from gsi_assess.contract import VehicleSpec
from gsi_assess_berlingo.plugin import load_berlingo

def _load():
    vehicle = load_berlingo()["vehicle"]
    return {"vehicle": dict(vehicle, name="Mapped van"),
            "model": {"backend": "lookup", "file": "maps/fuel_map.csv", "source": "test map"}}

@hookimpl
def gsi_assess_vehicles():
    return [VehicleSpec("mapped_van", _load, "a vehicle whose lookup map is a package resource")]
'''


@pytest.fixture(scope="module")
def fuel_map_csv(registry) -> str:
    """A coarse fuel map of the Berlingo plugin's truth engine, as CSV text."""
    from gsi_assess.models.lookup import fuel_map_from_function, write_fuel_map

    engine = registry.get("vehicle", "berlingo").truth_engine()
    fuel_map = fuel_map_from_function(engine.fuel_rate_kg_s, np.arange(800.0, 4801.0, 250.0),
                                      np.arange(0.0, 221.0, 20.0), ["coarse map of the Berlingo truth engine"])
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as scratch:
        return write_fuel_map(Path(scratch) / "map.csv", fuel_map).read_text(encoding="utf-8")


def _install_mapped_van(site, fuel_map_csv):
    return fake_distribution(site, "mapped-van", "mapped_van_pkg", MAP_VEHICLE_PLUGIN,
                             files={"maps/fuel_map.csv": fuel_map_csv})


def _forget(module_prefix: str, monkeypatch) -> None:
    for name in [n for n in sys.modules if n == module_prefix or n.startswith(module_prefix + ".")]:
        monkeypatch.delitem(sys.modules, name)


def test_relative_file_of_a_plugin_vehicle_is_its_package_resource(tmp_path, monkeypatch, fuel_map_csv):
    from gsi_assess.pipeline import run_assessment

    site = _install_mapped_van(tmp_path / "site", fuel_map_csv)
    monkeypatch.syspath_prepend(str(site))
    work = tmp_path / "work"
    (work / "maps").mkdir(parents=True)
    (work / "maps" / "fuel_map.csv").write_text("not a fuel map\n")  # beside the dossier: must not be used
    result = run_assessment(mini_dossier(work, vehicle="mapped_van"), write=False).result
    [resource] = [f for f in result.inputs if f.package is not None]
    assert (resource.role, resource.package, resource.path) == ("model.file", "mapped_van_pkg", "maps/fuel_map.csv")
    assert resource.sha256 == hashlib.sha256(fuel_map_csv.encode("utf-8")).hexdigest()
    assert result.model["backend"] == "lookup"


def test_results_are_byte_identical_wherever_the_plugin_is_installed(tmp_path, monkeypatch, fuel_map_csv):
    from gsi_assess.pipeline import run_assessment
    from gsi_assess.report.json_report import results_json

    dossier = mini_dossier(tmp_path, vehicle="mapped_van")
    texts = []
    for place in ("one/site", "two/deeper/site"):
        with monkeypatch.context() as m:
            site = _install_mapped_van(tmp_path / place, fuel_map_csv)
            m.syspath_prepend(str(site))
            _forget("mapped_van_pkg", m)
            texts.append(results_json(run_assessment(dossier, write=False).result))
            assert str(site) not in texts[-1]
    assert texts[0] == texts[1]


def test_a_resource_missing_from_the_package_is_an_error_naming_package_and_file(tmp_path, monkeypatch):
    from gsi_assess.pipeline import run_assessment

    site = fake_distribution(tmp_path / "site", "mapless-van", "mapless_van_pkg",
                             MAP_VEHICLE_PLUGIN.replace('"mapped_van"', '"mapless_van"'), files={})
    monkeypatch.syspath_prepend(str(site))
    with pytest.raises(UserError) as info:
        run_assessment(mini_dossier(tmp_path, vehicle="mapless_van"), write=False)
    assert info.value.field == "model.file"
    assert "package 'mapless_van_pkg' ships no file 'maps/fuel_map.csv'" in info.value.message


def test_resource_paths_may_not_leave_their_package():
    with pytest.raises(UserError, match="not a relative path inside the package"):
        plugin_resource("gsi_assess", "../README.md")
    with pytest.raises(UserError, match="not a relative path inside the package"):
        plugin_resource("gsi_assess", "/etc/passwd")


def test_a_resource_reads_its_bytes_and_hash_from_the_installed_package():
    resource = plugin_resource("gsi_assess_berlingo", "vehicle.yaml")
    assert resource == PluginResource("gsi_assess_berlingo", "vehicle.yaml")
    assert str(resource) == "gsi_assess_berlingo:vehicle.yaml"
    assert resource.sha256() == hashlib.sha256(resource.local_path().read_bytes()).hexdigest()
