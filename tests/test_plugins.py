"""Plugin discovery: built-ins like third parties, entry points, broken plugins, clashes, unknown names.

Every malformed plugin is named (entry-point name, distribution, version) in one warning and skipped; a
dossier that uses it exits 2 naming it, without a traceback; ``gsi-assess plugins`` keeps working.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
import types

import pytest
from plugin_kit import RAMP_CYCLE_PLUGIN, fake_distribution, mini_dossier

from gsi_assess import hookimpl
from gsi_assess.cli import main
from gsi_assess.contract import CycleSpec, VehicleSpec
from gsi_assess.plugins import PluginLoadWarning, build_registry


def _cli(args, pythonpath, cwd, **env_extra):
    env = dict(os.environ)
    env["PYTHONPATH"] = str(pythonpath) + os.pathsep + env.get("PYTHONPATH", "")
    env.update(env_extra)
    return subprocess.run([sys.executable, "-m", "gsi_assess", *args], capture_output=True, text=True, env=env,
                          cwd=cwd)


@pytest.fixture
def site(tmp_path, monkeypatch):
    """A folder on sys.path where tests install fake distributions (found through entry points in-process)."""
    path = tmp_path / "site"
    path.mkdir()
    monkeypatch.syspath_prepend(str(path))
    return path


def _install(site, dist, module, source, **kw):
    """A fake distribution that also brings the test ramp cycle and the fixed-gear strategy along."""
    extra = "\nfrom gsi_assess.contract import VehicleSpec\n" + textwrap.dedent(source)
    return fake_distribution(site, dist, module, RAMP_CYCLE_PLUGIN + extra, **kw)


def _broken(source: str) -> str:
    return textwrap.dedent(source)


def _skipped_warning(records, *fragments):
    texts = [str(w.message) for w in records if issubclass(w.category, PluginLoadWarning)]
    matching = [t for t in texts if all(f in t for f in fragments)]
    assert len(matching) == 1, texts
    return matching[0]


# ----------------------------------------------------------------- discovery
def test_entry_point_plugin_is_discovered_and_used_by_a_dossier(tmp_path):
    site = fake_distribution(tmp_path / "site", "test-gsi-plugin", "test_gsi_plugin", RAMP_CYCLE_PLUGIN)
    listing = _cli(["plugins", "--json"], site, tmp_path)
    assert listing.returncode == 0, listing.stderr
    records = json.loads(listing.stdout)["items"]
    ours = [r for r in records if r["distribution"] == "test-gsi-plugin"]
    assert {(r["kind"], r["name"], r["version"]) for r in ours} == {
        ("cycle", "test_ramp", "1.2.3"), ("shift_strategy", "fixed_gear", "1.2.3")}

    path = mini_dossier(tmp_path)
    run = _cli([str(path), "-o", str(tmp_path / "OUT")], site, tmp_path)
    assert run.returncode == 0, run.stderr
    result = json.loads((tmp_path / "OUT" / "results.json").read_text())
    assert "test_ramp" in result["cycles"]
    assert result["cycles"]["test_ramp"]["schedules"]["STD"]["parameters"] == {"strategy": "fixed_gear", "gear": 2}
    used = {(p["kind"], p["name"]): p["distribution"] for p in result["plugins"]}
    assert used[("shift_strategy", "fixed_gear")] == "test-gsi-plugin"


def test_plugin_failing_to_import_is_named_with_its_distribution_and_plugins_keeps_working(tmp_path):
    site = fake_distribution(tmp_path / "site", "broken-gsi-plugin", "broken_gsi_plugin",
                             "raise RuntimeError('boom at import')\n", version="0.9.1")
    listing = _cli(["plugins"], site, tmp_path)
    assert listing.returncode == 0
    assert "plugin 'broken_gsi_plugin' (broken-gsi-plugin 0.9.1) was skipped" in listing.stderr
    assert "RuntimeError: boom at import" in listing.stderr and "Traceback" not in listing.stderr
    assert "nedc_automatic" in listing.stdout and "berlingo" in listing.stdout
    assert "skipped plugins (1)" in listing.stdout


def test_hook_returning_one_spec_instead_of_a_list_is_named_and_skipped(site, tmp_path, capsys):
    fake_distribution(site, "single-spec", "single_spec_plugin", RAMP_CYCLE_PLUGIN.replace(
        'return [CycleSpec("test_ramp", _ramp, "0-50-0 km/h ramp for tests")]',
        'return CycleSpec("test_ramp", _ramp, "0-50-0 km/h ramp for tests")'))
    with pytest.warns(PluginLoadWarning) as records:
        registry = build_registry()
    text = _skipped_warning(records, "single_spec_plugin", "single-spec 1.2.3")
    assert "gsi_assess_cycles() returned CycleSpec, expected a list of CycleSpec (wrap it: return [spec])" in text
    assert "test_ramp" not in registry.names("cycle") and "fixed_gear" not in registry.names("shift_strategy")

    assert main(["plugins"]) == 0  # still lists everything else
    assert main([str(mini_dossier(tmp_path)), "-o", str(tmp_path / "OUT")]) == 2
    err = capsys.readouterr().err
    assert "cycle 'test_ramp' comes from plugin 'single_spec_plugin' (single-spec 1.2.3), which was skipped" in err
    assert "Traceback" not in err and not (tmp_path / "OUT").exists()


def test_spec_missing_a_field_is_named_and_skipped(site):
    fake_distribution(site, "missing-field", "missing_field_plugin", _broken('''
        from gsi_assess import hookimpl
        from gsi_assess.contract import CycleSpec

        @hookimpl
        def gsi_assess_cycles():
            return [CycleSpec("half_done")]
    '''))
    with pytest.warns(PluginLoadWarning) as records:
        build_registry()
    text = _skipped_warning(records, "missing_field_plugin", "missing-field 1.2.3")
    assert "gsi_assess_cycles() raised TypeError" in text and "load" in text


def test_spec_with_a_wrong_field_says_what_to_fix(site):
    fake_distribution(site, "wrong-field", "wrong_field_plugin", _broken('''
        from gsi_assess import hookimpl
        from gsi_assess.contract import ShiftStrategySpec

        @hookimpl
        def gsi_assess_shift_strategies():
            return [ShiftStrategySpec("my_rule", dict, lambda params, context: None, "params_model is wrong")]
    '''))
    with pytest.warns(PluginLoadWarning) as records:
        build_registry()
    text = _skipped_warning(records, "wrong_field_plugin", "wrong-field 1.2.3")
    assert "shift strategy 'my_rule': params_model must be a pydantic model class" in text


def test_spec_with_an_invalid_name_is_named_and_skipped():
    plugin = types.ModuleType("bad_name_plugin")
    plugin.gsi_assess_cycles = hookimpl(lambda: [CycleSpec("My Cycle!", lambda: None, "x")])
    with pytest.warns(PluginLoadWarning, match=r"bad_name_plugin.*name 'My Cycle!' is not valid: use lower-case"):
        registry = build_registry([plugin], load_entry_points=False)
    assert registry.broken[0].provider.plugin == "bad_name_plugin"


def test_list_holding_something_other_than_specs_is_named_and_skipped():
    plugin = types.ModuleType("dict_plugin")
    plugin.gsi_assess_vehicles = hookimpl(lambda: [{"name": "car"}])
    with pytest.warns(PluginLoadWarning, match=r"item 0 is a dict, expected gsi_assess.VehicleSpec"):
        build_registry([plugin], load_entry_points=False)


def test_exception_in_a_hook_is_named_and_the_rest_still_load():
    def explode():
        raise ValueError("cannot list cycles")

    plugin = types.ModuleType("exploding_plugin")
    plugin.gsi_assess_cycles = hookimpl(explode)
    with pytest.warns(PluginLoadWarning, match="exploding_plugin.*raised ValueError: cannot list cycles"):
        registry = build_registry([plugin], load_entry_points=False)
    assert "nedc_manual" in registry.names("cycle")


def test_hook_matching_no_hookspec_is_named_with_a_suggestion(site):
    fake_distribution(site, "misspelt", "misspelt_plugin", _broken('''
        from gsi_assess import hookimpl
        from gsi_assess.contract import VehicleSpec

        @hookimpl
        def gsi_assess_vehicle():
            return []
    '''))
    with pytest.warns(PluginLoadWarning) as records:
        registry = build_registry()
    text = _skipped_warning(records, "misspelt_plugin", "misspelt 1.2.3")
    assert "gsi_assess_vehicle() matches no hook; did you mean gsi_assess_vehicles?" in text
    registry.manager.check_pending()  # what is left is all valid


def test_hook_function_without_the_marker_is_named_and_skipped(site):
    fake_distribution(site, "unmarked", "unmarked_plugin", _broken('''
        from gsi_assess.contract import CycleSpec

        def gsi_assess_cycles():
            return []
    '''))
    with pytest.warns(PluginLoadWarning) as records:
        build_registry()
    text = _skipped_warning(records, "unmarked_plugin", "unmarked 1.2.3")
    assert "gsi_assess_cycles() is not marked @gsi_assess.hookimpl, so it would be ignored" in text


def test_hook_taking_arguments_the_hookspec_lacks_is_refused_by_pluggy():
    plugin = types.ModuleType("argument_plugin")
    plugin.gsi_assess_cycles = hookimpl(lambda config: [])
    with pytest.warns(PluginLoadWarning, match=r"argument_plugin.*pluggy refused it.*config"):
        build_registry([plugin], load_entry_points=False)


def test_exception_in_a_vehicles_load_exits_2_naming_plugin_and_distribution(site, tmp_path, capsys):
    _install(site, "failing-load", "failing_load_plugin", _broken('''
        def _load():
            raise KeyError("vehicle.yaml")

        @hookimpl
        def gsi_assess_vehicles():
            return [VehicleSpec("flaky_van", _load, "fails when loaded")]
    '''), version="2.0.0")
    assert main([str(mini_dossier(tmp_path, vehicle="flaky_van"))]) == 2
    err = capsys.readouterr().err
    assert ("vehicle 'flaky_van' from plugin 'failing_load_plugin' (failing-load 2.0.0) failed in load(): "
            "KeyError: 'vehicle.yaml'") in err
    assert "dossier.yaml" in err and "Traceback" not in err


def test_exception_in_a_schedule_during_a_run_exits_2_naming_the_plugin(site, tmp_path, capsys):
    _install(site, "failing-gears", "failing_gears_plugin", "", version="3.1.0")
    source = (site / "failing_gears_plugin.py").read_text().replace(
        "        f = context.fields\n", "        raise ZeroDivisionError('gear table empty')\n")
    (site / "failing_gears_plugin.py").write_text(source)
    out = tmp_path / "OUT"
    assert main([str(mini_dossier(tmp_path)), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "shift strategy 'fixed_gear' from plugin 'failing_gears_plugin' (failing-gears 3.1.0) failed in " \
           "gears(): ZeroDivisionError: gear table empty" in err
    assert "schedules[0]" in err and "Traceback" not in err and not out.exists()


def test_trace_variable_shows_the_hook_calls_and_a_failing_plugins_traceback(site, tmp_path, capsys, monkeypatch):
    _install(site, "traced", "traced_plugin", "")
    source = (site / "traced_plugin.py").read_text().replace(
        "        f = context.fields\n", "        raise ZeroDivisionError('traced failure')\n")
    (site / "traced_plugin.py").write_text(source)
    monkeypatch.setenv("GSI_ASSESS_TRACE", "1")
    assert main([str(mini_dossier(tmp_path)), "-o", str(tmp_path / "OUT")]) == 2
    err = capsys.readouterr().err
    assert "gsi_assess_cycles" in err  # pluggy's trace of the hook calls
    assert "Traceback" in err and "ZeroDivisionError: traced failure" in err


# -------------------------------------------------------------------- clashes
VAN = '''
from gsi_assess import hookimpl
from gsi_assess.contract import VehicleSpec
from gsi_assess_berlingo.plugin import load_berlingo

def _load():
    data = load_berlingo()
    data["vehicle"] = dict(data["vehicle"], name="{label}")
    return data

@hookimpl
def gsi_assess_vehicles():
    return [VehicleSpec("van", _load, "{label}")]
'''


@pytest.fixture
def two_vans(site):
    fake_distribution(site, "ramp-tools", "ramp_tools", RAMP_CYCLE_PLUGIN)
    fake_distribution(site, "van-maker-a", "van_a", VAN.format(label="van by A"), version="1.0")
    fake_distribution(site, "van-maker-b", "van_b", VAN.format(label="van by B"), version="2.0")
    return site


def test_plugins_command_shows_two_plugins_giving_the_same_name(two_vans, capsys):
    assert main(["plugins"]) == 0
    out = capsys.readouterr().out
    assert "[clash: use van-maker-a:van]" in out and "[clash: use van-maker-b:van]" in out
    assert "vehicle 'van': van-maker-a 1.0 and van-maker-b 2.0" in out


def test_dossier_using_a_clashing_name_exits_2_naming_both_distributions(two_vans, tmp_path, capsys):
    assert main([str(mini_dossier(tmp_path, vehicle="van"))]) == 2
    err = capsys.readouterr().err
    assert "vehicle 'van' is provided by 2 plugins: van-maker-a 1.0 (plugin 'van_a') and van-maker-b 2.0" in err
    assert "'van-maker-a:van', 'van-maker-b:van'" in err and "dossier.yaml" in err


def test_qualified_name_chooses_one_of_the_clashing_plugins(two_vans, tmp_path):
    from gsi_assess.pipeline import run_assessment

    result = run_assessment(mini_dossier(tmp_path, vehicle="van-maker-b:van"), write=False).result
    assert result.vehicle["specification"]["name"] == "van by B"
    assert result.vehicle["origin"] == "vehicle plugin 'van' (van-maker-b)"
    used = [p for p in result.plugins if p.kind == "vehicle"]
    assert [(p.name, p.distribution, p.version) for p in used] == [("van", "van-maker-b", "2.0")]


def test_two_distributions_with_the_same_entry_point_name_both_load(site):
    fake_distribution(site, "first-dist", "first_mod", VAN.format(label="first").replace('"van"', '"van_one"'),
                      entry_point="vans")
    fake_distribution(site, "second-dist", "second_mod", VAN.format(label="second").replace('"van"', '"van_two"'),
                      entry_point="vans")
    registry = build_registry()
    one, two = registry.entry("vehicle", "van_one"), registry.entry("vehicle", "van_two")
    assert (one.provider.plugin, one.provider.distribution) == ("vans", "first-dist")
    assert (two.provider.plugin, two.provider.distribution) == ("vans", "second-dist")


def test_a_third_party_giving_a_builtin_name_makes_the_bare_name_ambiguous():
    plugin = types.ModuleType("impostor")
    plugin.gsi_assess_cycles = hookimpl(lambda: [CycleSpec("nedc_manual", lambda: None, "fake")])
    registry = build_registry([plugin], load_entry_points=False)
    from gsi_assess.plugins import PluginClash

    with pytest.raises(PluginClash, match="nedc_manual' is provided by 2 plugins"):
        registry.entry("cycle", "nedc_manual")
    assert registry.entry("cycle", "gsi-assess:nedc_manual").provider.distribution == "gsi-assess"


# ------------------------------------------------------------------- registry
def test_builtins_are_registered_as_ordinary_plugins():
    registry = build_registry(load_entry_points=False)
    names = {name for name, _ in registry.manager.list_name_plugin()}
    from gsi_assess.plugins import BUILTIN_PLUGINS

    assert set(BUILTIN_PLUGINS) <= names
    for kind in ("cycle", "vehicle_model", "shift_strategy", "search_strategy", "report_writer"):
        assert registry.names(kind), kind
        assert all(e.provider.distribution == "gsi-assess" for e in registry.entries(kind))
    assert registry.broken == []


def test_each_builtin_module_offers_exactly_what_its_declaration_lists():
    from gsi_assess.builtins import offers
    from gsi_assess.plugins import BUILTIN_PLUGINS

    registry = build_registry(load_entry_points=False)
    for module in BUILTIN_PLUGINS:
        for kind, names in offers(module).items():
            for name, description in names.items():
                entry = registry.entry(kind, name)
                assert entry.provider.plugin == module
                assert entry.spec.name == name and entry.spec.description == description  # the spec, made now


def test_a_builtin_module_offering_other_items_than_declared_is_a_bug_named_on_first_use(monkeypatch):
    from gsi_assess.builtins import report_writers

    monkeypatch.setattr(report_writers, "_DESCRIBED", {**report_writers._DESCRIBED, "json": "something else"})
    registry = build_registry(load_entry_points=False)
    assert registry.entry("report_writer", "json").description == report_writers.described(
        report_writers.__name__, "report_writer")["json"]  # listed from the declaration
    with pytest.raises(RuntimeError, match=r"gsi_assess.builtins.report_writers does not offer .*'json'"):
        registry.get("report_writer", "json")


LISTING_PROBE = """
import sys
from gsi_assess.cli import main
code = main(sys.argv[1:])
print("LOADED=" + ",".join(m for m in ("numpy", "gsi_assess.builtins.searches", "gsi_assess.nedc") if m in sys.modules))
"""


@pytest.mark.parametrize("argv", [["plugins"], ["plugins", "--json"], ["cycle", "--list"]])
def test_listing_the_plugins_imports_neither_numpy_nor_a_builtin_module(argv):
    out = subprocess.run([sys.executable, "-c", LISTING_PROBE, *argv], capture_output=True, text=True, check=True)
    assert out.stdout.strip().splitlines()[-1] == "LOADED="


def test_plugin_given_at_runtime_is_registered():
    plugin = types.ModuleType("runtime_plugin")
    plugin.gsi_assess_cycles = hookimpl(lambda: [CycleSpec("runtime_cycle", lambda: None, "x")])
    registry = build_registry([plugin])
    assert registry.entry("cycle", "runtime_cycle").provider.distribution == "registered at runtime"


def test_unknown_name_error_lists_installed_names():
    from gsi_assess.errors import PluginNotFound

    registry = build_registry(load_entry_points=False)
    with pytest.raises(PluginNotFound) as info:
        registry.entry("shift_strategy", "nope", field="schedules[0].strategy")
    assert "r83" in str(info.value) and "speed_thresholds" in str(info.value)


def test_registry_accepts_an_object_in_place_of_a_name():
    registry = build_registry(load_entry_points=False)
    marker = object()
    assert registry.get("cycle", marker) is marker


def test_plugins_command_lists_every_kind_with_distributions(capsys):
    assert main(["plugins"]) == 0
    out = capsys.readouterr().out
    for heading in ("cycles", "vehicle-model backends", "vehicles", "shift strategies", "search strategies",
                    "report writers"):
        assert f"{heading} (" in out
    assert "berlingo" in out and "gsi-assess-berlingo" in out


def test_env_var_plugin_module_is_loaded(tmp_path, monkeypatch):
    (tmp_path / "env_gsi_plugin.py").write_text(RAMP_CYCLE_PLUGIN)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setenv("GSI_ASSESS_PLUGINS", "env_gsi_plugin")
    registry = build_registry(load_entry_points=False)
    assert "test_ramp" in registry.names("cycle")


def test_vehicle_spec_resources_default_to_the_package_of_its_load_function():
    from gsi_assess_berlingo.plugin import load_berlingo

    assert VehicleSpec("x", load_berlingo).resource_package == "gsi_assess_berlingo"
    assert VehicleSpec("x", load_berlingo, package="other_pkg").resource_package == "other_pkg"
