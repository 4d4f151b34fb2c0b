"""Shared fixtures. The independent reference data the tests compare against is in tests/data."""

from __future__ import annotations

import shutil
import tarfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "tests" / "data"
EXAMPLE = REPO / "examples" / "berlingo" / "dossier.yaml"
CADDY = REPO / "examples" / "caddy" / "dossier.yaml"
"""The measured-engine example (vehicle plugin gsi-assess-caddy-tdi)."""
GTR15_ARCHIVE = DATA / "gtr15" / "reference-cases.tar.xz"


@pytest.fixture(scope="session")
def reference_cycles() -> Path:
    """Independent 1 Hz copies of the NEDC, CADC and WLTC traces (provenance: tests/data/cycles/SOURCES.md)."""
    return DATA / "cycles"


@pytest.fixture(scope="session")
def gtr15_reference(tmp_path_factory) -> Path:
    """The 125 GTR 15 Annex 2 reference cases, extracted once per session (tests/data/gtr15/SOURCES.md).

    The folder holds ``matlab/src`` (inputs), ``matlab/outs`` (expected outputs) and
    ``derived/gears_per_second.csv``, in the layout of the collection the archive was taken from.
    """
    target = tmp_path_factory.mktemp("gtr15")
    with tarfile.open(GTR15_ARCHIVE, "r:xz") as archive:
        archive.extractall(target, filter="data")
    return target


@pytest.fixture(scope="session")
def registry():
    """The registry as a user gets it: built-ins plus installed entry points (the Berlingo plugin)."""
    from gsi_assess.plugins import build_registry

    reg = build_registry()
    if "berlingo" not in reg.names("vehicle"):
        pytest.fail("the example plugin gsi-assess-berlingo is not installed; run the README's test command")
    return reg


@pytest.fixture(scope="session")
def example_outcome(registry):
    """The example dossier, run once per session without writing files."""
    from gsi_assess.pipeline import run_assessment

    return run_assessment(EXAMPLE, registry=registry, write=False)


@pytest.fixture(scope="session")
def caddy_outcome(registry):
    """The measured-engine example dossier, run once per session without writing files."""
    from gsi_assess.pipeline import run_assessment

    if "caddy-tdi" not in registry.names("vehicle"):
        pytest.fail("the example plugin gsi-assess-caddy-tdi is not installed; run the README's test command")
    return run_assessment(CADDY, registry=registry, write=False)


def copy_example(target_dir: Path) -> Path:
    """Copy the example folder (dossier and the recordings it names, not keys or outputs) into ``target_dir``."""
    shutil.copytree(EXAMPLE.parent, target_dir, dirs_exist_ok=True,
                    ignore=shutil.ignore_patterns("keys", "gsi-out", "OUT*"))
    return target_dir / EXAMPLE.name


def light_dossier(folder: Path, seed: int) -> tuple[Path, dict]:
    """A light dossier (one generated fleet vehicle, no search) written into ``folder``: its path and content."""
    import importlib.util

    import yaml

    spec = importlib.util.spec_from_file_location(f"make_fleet_{seed}", REPO / "examples" / "fleet" / "make_fleet.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    fleet = module.write_fleet(folder, count=1, seed=seed, search=False)
    entry = yaml.safe_load(fleet.read_text(encoding="utf-8"))["dossiers"][0]
    path = folder / entry["dossier"]
    return path, yaml.safe_load(path.read_text(encoding="utf-8"))


@pytest.fixture
def example_copy(tmp_path) -> Path:
    """A private copy of the example dossier (and its data files) to edit."""
    return copy_example(tmp_path)


STUDY_CENTER_KMH = [15.1, 32.7, 50.1, 68.5]
"""The study's Table 3 STD column [km/h]: the centre of its grid search."""


@pytest.fixture(scope="session")
def nedc_search_setting(registry):
    """The example vehicle (plugin map) on the NEDC automatic trace at 10 Hz, R83 baseline, 1100 rpm limit."""
    from gsi_assess.builtins.quadratic_backend import QuadraticParams, build_quadratic
    from gsi_assess.dossier import VehicleSection
    from gsi_assess.nedc import nedc_automatic, nedc_manual
    from gsi_assess.search.common import SearchSetting
    from gsi_assess.shifting import standard_sequence
    from gsi_assess.simulate import gear_fields

    supplied = registry.get("vehicle", "berlingo").load()
    vehicle = VehicleSection.model_validate(supplied["vehicle"]).to_vehicle()
    model = build_quadratic(QuadraticParams.model_validate(supplied["model"]), vehicle, None)
    cycle = nedc_automatic().resample(10)
    fields = gear_fields(cycle, vehicle, model)
    baseline = standard_sequence(cycle, nedc_manual())
    setting = SearchSetting(cycle, fields, vehicle, baseline, STUDY_CENTER_KMH, 1100.0, None, ["part1", "part2"])
    setting.model = model
    return setting
