"""The conformance check (gsi_assess.testing): built-in and shipped plugins pass it; a broken plugin fails it
with one message per defect, each naming the item and what to fix."""

from __future__ import annotations

import ast
import shutil
import sys
from pathlib import Path

import pytest
import yaml
from plugin_kit import fake_distribution

from gsi_assess.contract import MODEL_CAPABILITIES, model_capability
from gsi_assess.plugins import BUILTIN_PLUGINS
from gsi_assess.testing import CAPABILITY_CHECKS, ConformanceError, capability_problems, check_plugin

ROOT = Path(__file__).resolve().parents[1]
pytest_plugins = ["pytester"]


def _dossier(folder: Path, name: str = "dossier.yaml", **changes) -> Path:
    """A small dossier (the Berlingo on the 1 Hz NEDC, one speed-threshold baseline, results.json only)."""
    base = yaml.safe_load((ROOT / "examples" / "berlingo" / "dossier.yaml").read_text(encoding="utf-8"))
    dossier = {"format": base["format"], "format_version": base["format_version"], "assessment": base["assessment"],
               "vehicle": "berlingo", "cycles": [{"name": "nedc_manual", "hz": 1}],
               "schedules": [{"name": "STD", "strategy": "speed_thresholds", "upshift_kmh": [15, 35, 50, 70]}],
               "baseline": "STD", "outputs": {"writers": ["json"]}, "uncertainty": {"enabled": False},
               "driver_response": {"enabled": False}, **changes}
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    path.write_text(yaml.safe_dump(dossier, sort_keys=False), encoding="utf-8")
    return path


def _builtin_inputs(module: str, folder: Path) -> dict:
    """What a built-in needs to be run: examples of parameters without defaults, dossiers for file readers."""
    if module.endswith("threshold_schedules"):
        return {"examples": {"speed_thresholds": {"upshift_kmh": [15, 32, 50, 70]}}}
    if module.endswith("recorded_trips"):
        shutil.copy(ROOT / "examples" / "trips" / "trip_1hz.csv", folder / "trip_1hz.csv")
        return {"dossiers": [_dossier(folder, cycles=[{"name": "csv", "file": "trip_1hz.csv", "hz": 1}])]}
    if module.endswith("quadratic_backend"):  # the Berlingo's own model is quadratic
        return {"dossiers": [_dossier(folder)]}
    if module.endswith("lookup_backend"):  # the Caddy's is a hot and a cold map
        return {"dossiers": [_dossier(folder, vehicle="caddy-tdi")]}
    if module.endswith("ramp_calibration_backend"):
        shutil.copytree(ROOT / "examples" / "berlingo" / "dyno", folder / "dyno")
        return {"dossiers": [_dossier(folder, model={"backend": "ramp_calibration", "recordings": ["dyno/*.csv"],
                                                     "extrapolate": [1, 5]})]}
    return {}


# ----------------------------------------------------------------- plugins that conform
@pytest.mark.parametrize("module", BUILTIN_PLUGINS)
def test_every_builtin_plugin_conforms_and_is_run(module, tmp_path):
    report = check_plugin(module, **_builtin_inputs(module, tmp_path))
    assert report.ok and report.items
    not_run = [n for n in report.notes if "was not run" in n or "reads a file" in n]
    assert not_run == []


def test_the_berlingo_plugin_conforms():
    report = check_plugin("gsi-assess-berlingo")
    assert report.items == ["vehicle 'berlingo'"] and report.notes == []


def test_the_caddy_plugin_conforms_with_its_example_dossier():
    report = check_plugin("gsi-assess-caddy-tdi", dossiers=[ROOT / "examples" / "caddy" / "dossier.yaml"])
    assert report.items == ["vehicle 'caddy-tdi'"] and report.ok


def test_the_check_is_a_pytest_fixture_too(pytester):
    pytester.makeconftest('pytest_plugins = ["gsi_assess.testing"]')
    pytester.makepyfile('''
        def test_builtin_cycles_conform(gsi_plugin_check):
            assert gsi_plugin_check("gsi_assess.builtins.nedc_cycles").ok
    ''')
    pytester.runpytest_inprocess("-q", "-p", "no:cacheprovider").assert_outcomes(passed=1)


# ----------------------------------------------------------------- a plugin with one defect per item
BROKEN = '''
"""A plugin with one defect in each item, for the conformance check's tests."""
import numpy as np
from pydantic import BaseModel, Field

from gsi_assess import hookimpl
from gsi_assess.contract import (CycleSpec, SearchOutcome, SearchParams, SearchStrategySpec,
                                 ShiftStrategySpec, VehicleSpec)
from gsi_assess_berlingo.plugin import load_berlingo


class EarlyShiftParams(BaseModel):
    name: str
    strategy: str
    margin: float = Field(0.0, description="How much earlier to shift than the baseline.")


def build_early_shift(params, context):
    return {"gear": 2}


class RandomParams(SearchParams):
    """Random upshift speeds."""


class RandomResult(BaseModel):
    """The upshift speeds drawn."""
    upshift_kmh: list[float] = Field(description="Drawn upshift speeds into gears 2…5 [km/h].")


def random_search(setting, params, context):
    drawn = sorted(float(v) for v in np.random.default_rng().uniform(12.0, 70.0, 4))
    return SearchOutcome(RandomResult(upshift_kmh=drawn))


def load_van():
    sections = load_berlingo()
    return {"vehicle": sections["vehicle"], "model": {"backend": "lookup", "file": "maps/fuel_map.csv"}}


@hookimpl
def gsi_assess_cycles():
    return [CycleSpec("Hill Loop", lambda: None, "a loop")]


@hookimpl
def gsi_assess_vehicles():
    return [VehicleSpec("mapless_van", load_van, "a van whose fuel map is not in its package")]


@hookimpl
def gsi_assess_shift_strategies():
    return [ShiftStrategySpec("early_shift", EarlyShiftParams, build_early_shift, "shifts early")]


@hookimpl
def gsi_assess_search_strategies():
    return [SearchStrategySpec("random_upshifts", RandomParams, RandomResult, random_search, "random upshifts")]
'''


@pytest.fixture(scope="module")
def broken(tmp_path_factory):
    site = fake_distribution(tmp_path_factory.mktemp("site"), "broken-kit", "broken_kit", BROKEN, files={})
    sys.path.insert(0, str(site))
    try:
        report = check_plugin("broken_kit.plugin", raise_on_failure=False)
    finally:
        sys.path.remove(str(site))
    return {str(p) for p in report.problems}, report


def _one(problems: set[str], *fragments: str) -> str:
    found = [p for p in problems if all(f in p for f in fragments)]
    assert len(found) == 1, sorted(problems)
    return found[0]


def test_broken_plugin_a_bad_name_is_named_with_the_rule(broken):
    _one(broken[0], "plugin 'broken_kit.plugin' [hooks]", "gsi_assess_cycles() built an invalid CycleSpec",
         "name 'Hill Loop' is not valid: use lower-case letters")


def test_broken_plugin_a_missing_docstring_is_named(broken):
    _one(broken[0], "shift strategy 'early_shift' [documentation]",
         "params_model EarlyShiftParams has no docstring")


def test_broken_plugin_a_float_without_unit_is_named(broken):
    _one(broken[0], "shift strategy 'early_shift' [documentation]", "field 'margin' does not state its unit",
         "'[km/h]'")


def test_broken_plugin_a_wrong_return_type_is_named(broken):
    _one(broken[0], "shift strategy 'early_shift' [run]", "failed in build(): returned dict, expected a schedule "
                                                          "with gears(cycle, context) and describe()")


def test_broken_plugin_a_search_without_seed_is_not_deterministic(broken):
    _one(broken[0], "search strategy 'random_upshifts' [determinism]", "two identical runs gave different "
                                                                       "results.json", "seed")


def test_broken_plugin_a_missing_resource_is_named_with_its_package(broken):
    _one(broken[0], "vehicle 'mapless_van' [run]", "package 'broken_kit' ships no file 'maps/fuel_map.csv'")


def test_broken_plugin_has_exactly_those_defects(broken):
    assert len(broken[0]) == 6, sorted(broken[0])
    assert broken[1].items == ["vehicle 'mapless_van'", "shift strategy 'early_shift'",
                               "search strategy 'random_upshifts'"]


def test_a_plugin_that_does_not_conform_raises_with_every_problem_listed():
    import types

    from gsi_assess import hookimpl
    from gsi_assess.contract import CycleSpec

    plugin = types.ModuleType("two_defects")
    plugin.gsi_assess_cycle = hookimpl(lambda: [])
    plugin.gsi_assess_cycles = lambda: [CycleSpec("x", lambda: None, "")]
    with pytest.raises(ConformanceError) as info:
        check_plugin(plugin)
    text = str(info.value)
    assert "gsi_assess_cycle() matches no hook; did you mean gsi_assess_cycles?" in text
    assert "gsi_assess_cycles() is not marked @gsi_assess.hookimpl" in text
    assert len(info.value.report.problems) == 2


# ----------------------------------------------------------------- model capabilities
def test_every_model_capability_has_a_check():
    assert set(CAPABILITY_CHECKS) == set(MODEL_CAPABILITIES) and MODEL_CAPABILITIES
    assert all(len(what) > 40 for what in MODEL_CAPABILITIES.values())


def test_every_model_capability_is_in_the_readme():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    table = readme[readme.index("**Optional model capabilities.**"):readme.index("On a cold-start cycle")]
    assert [name for name in MODEL_CAPABILITIES if f"`{name}`" not in table] == []


def test_an_unknown_capability_is_refused_by_the_accessor():
    with pytest.raises(KeyError, match="'warp_drive' is not a model capability"):
        model_capability(object(), "warp_drive")


def test_a_capability_that_is_not_what_it_must_be_is_named():
    class Model:
        validity_domain = "everywhere"
        map_file = "/opt/maps/fuel.csv"

    problems = capability_problems(Model())
    assert any("'validity_domain' is not what MODEL_CAPABILITIES says (it lacks kind, outside" in p for p in problems)
    assert any("'map_file'" in p and "is absolute" in p for p in problems)


def test_the_package_asks_for_model_capabilities_only_through_the_accessor():
    offending = []
    for path in sorted((ROOT / "gsi_assess").rglob("*.py")):
        if path.parent.name == "report":  # the writers read their typed input, checked by the writers' tests
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Call) and getattr(node.func, "id", None) in ("getattr", "hasattr") \
                    and len(node.args) >= 2 and isinstance(node.args[1], ast.Constant) \
                    and node.args[1].value in MODEL_CAPABILITIES:
                offending.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    assert offending == []



def test_a_name_that_is_no_plugin_says_what_check_plugin_accepts():
    with pytest.raises(ValueError, match=r"no entry point, distribution or importable module.*installed entry points: .*berlingo"):
        check_plugin("no-such-plugin")
