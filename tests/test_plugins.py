"""Plugin discovery: built-ins like third parties, entry points, broken plugins, unknown names."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import pytest

from gsi_assess.cli import main
from gsi_assess.plugins import PluginLoadWarning, build_registry

PLUGIN_SOURCE = textwrap.dedent('''
    """A test-time plugin: a short trace and a constant-gear shift strategy."""
    import numpy as np
    from pydantic import BaseModel, ConfigDict
    from gsi_assess import hookimpl
    from gsi_assess.cycle import DriveCycle, Phase
    from gsi_assess.shifting import GearSequence
    from gsi_assess.specs import CycleSpec, ShiftStrategySpec

    def _ramp():
        t = np.arange(0.0, 61.0)
        v = np.concatenate([np.linspace(0, 50, 31), np.linspace(50, 0, 31)[1:]]) / 3.6
        return DriveCycle("test_ramp", t, v, (Phase("all", 0.0, 60.0, "whole trace", "urban"),),
                          description="test ramp", provenance="made up in the test")

    class P(BaseModel):
        model_config = ConfigDict(extra="forbid")
        name: str
        strategy: str
        gear: int

    class Fixed:
        def __init__(self, p):
            self.p = p
        def gears(self, cycle, context):
            f = context.fields
            declutched = f.standstill
            g = np.where(declutched, 0, self.p.gear).astype(np.int8)
            return GearSequence(gear=g, declutched=declutched)
        def describe(self):
            return {"strategy": "fixed_gear", "gear": self.p.gear}

    @hookimpl
    def gsi_assess_cycles():
        return [CycleSpec("test_ramp", _ramp, "0-50-0 km/h ramp for tests")]

    @hookimpl
    def gsi_assess_shift_strategies():
        return [ShiftStrategySpec("fixed_gear", P, lambda p, ctx: Fixed(p), "always the same gear")]
''')


def _fake_distribution(root, name, module, source):
    """An installed-looking distribution: a module plus a dist-info with an entry point."""
    (root / f"{module}.py").write_text(source)
    info = root / f"{name.replace('-', '_')}-1.2.3.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 1.2.3\n")
    (info / "entry_points.txt").write_text(f"[gsi_assess]\n{module} = {module}\n")
    return root


def _cli(args, pythonpath, cwd):
    env = dict(os.environ)
    env["PYTHONPATH"] = str(pythonpath) + os.pathsep + env.get("PYTHONPATH", "")
    return subprocess.run([sys.executable, "-m", "gsi_assess", *args], capture_output=True, text=True, env=env,
                          cwd=cwd)


def test_entry_point_plugin_is_discovered_and_used_by_a_dossier(tmp_path):
    from conftest import EXAMPLE

    (tmp_path / "site").mkdir()
    site = _fake_distribution(tmp_path / "site", "test-gsi-plugin", "test_gsi_plugin", PLUGIN_SOURCE)
    listing = _cli(["plugins", "--json"], site, tmp_path)
    assert listing.returncode == 0, listing.stderr
    records = json.loads(listing.stdout)
    ours = [r for r in records if r["distribution"] == "test-gsi-plugin"]
    assert {(r["kind"], r["name"], r["version"]) for r in ours} == {
        ("cycle", "test_ramp", "1.2.3"), ("shift_strategy", "fixed_gear", "1.2.3")}

    import yaml

    dossier = yaml.safe_load(EXAMPLE.read_text())
    dossier["cycles"] = [{"name": "test_ramp", "hz": 2}]
    dossier["schedules"][0] = {"name": "STD", "strategy": "fixed_gear", "gear": 2}
    for section in ("search", "measurements", "model"):
        dossier.pop(section, None)
    dossier["outputs"] = {"writers": ["json"]}
    dossier = yaml.safe_dump(dossier, sort_keys=False)
    path = tmp_path / "dossier.yaml"
    path.write_text(dossier)
    run = _cli([str(path), "-o", str(tmp_path / "OUT")], site, tmp_path)
    assert run.returncode == 0, run.stderr
    result = json.loads((tmp_path / "OUT" / "results.json").read_text())
    assert "test_ramp" in result["cycles"]
    assert result["cycles"]["test_ramp"]["schedules"]["STD"]["parameters"] == {"strategy": "fixed_gear", "gear": 2}
    used = {(p["kind"], p["name"]): p["distribution"] for p in result["plugins"]}
    assert used[("shift_strategy", "fixed_gear")] == "test-gsi-plugin"


def test_broken_plugin_is_named_and_the_rest_still_load(tmp_path):
    site = tmp_path / "site"
    site.mkdir()
    _fake_distribution(site, "broken-gsi-plugin", "broken_gsi_plugin", "raise RuntimeError('boom at import')\n")
    listing = _cli(["plugins"], site, tmp_path)
    assert listing.returncode == 0
    assert "broken_gsi_plugin" in listing.stderr and "boom at import" in listing.stderr
    assert "nedc_automatic" in listing.stdout and "berlingo" in listing.stdout


def test_plugin_given_at_runtime_is_registered():
    import types

    from gsi_assess import hookimpl
    from gsi_assess.specs import CycleSpec

    plugin = types.ModuleType("runtime_plugin")
    plugin.gsi_assess_cycles = hookimpl(lambda: [CycleSpec("runtime_cycle", lambda: None, "x")])
    registry = build_registry([plugin])
    assert registry.entry("cycle", "runtime_cycle").provider.distribution == "registered at runtime"


def test_plugin_failing_inside_a_hook_is_named_and_skipped():
    import types

    from gsi_assess import hookimpl

    def explode():
        raise ValueError("cannot list cycles")

    plugin = types.ModuleType("exploding_plugin")
    plugin.gsi_assess_cycles = hookimpl(explode)
    with pytest.warns(PluginLoadWarning, match="exploding_plugin.*cannot list cycles"):
        registry = build_registry([plugin])
    assert "nedc_manual" in registry.names("cycle")


def test_duplicate_name_keeps_the_builtin_and_warns():
    import types

    from gsi_assess import hookimpl
    from gsi_assess.specs import CycleSpec

    plugin = types.ModuleType("impostor")
    plugin.gsi_assess_cycles = hookimpl(lambda: [CycleSpec("nedc_manual", lambda: None, "fake")])
    with pytest.warns(PluginLoadWarning, match="already provided"):
        registry = build_registry([plugin])
    assert registry.entry("cycle", "nedc_manual").provider.distribution == "gsi-assess"


def test_builtins_are_registered_as_ordinary_plugins():
    registry = build_registry(load_entry_points=False)
    names = set(registry.manager.list_name_plugin() and dict(registry.manager.list_name_plugin()))
    assert {"gsi_assess.builtins.cycles", "gsi_assess.builtins.strategies", "gsi_assess.builtins.writers"} <= names
    for kind in ("cycle", "vehicle_model", "shift_strategy", "report_writer"):
        assert registry.names(kind), kind
        assert all(e.provider.distribution == "gsi-assess" for e in registry.entries(kind))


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
        assert heading in out
    assert "berlingo" in out and "gsi-assess-berlingo" in out


def test_env_var_plugin_module_is_loaded(tmp_path, monkeypatch):
    (tmp_path / "env_gsi_plugin.py").write_text(PLUGIN_SOURCE)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setenv("GSI_ASSESS_PLUGINS", "env_gsi_plugin")
    registry = build_registry(load_entry_points=False)
    assert "test_ramp" in registry.names("cycle")
