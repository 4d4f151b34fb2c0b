"""Every kind of malformed plugin, installed as a distribution: named (entry-point name, distribution, version)
in one warning and skipped; ``gsi-assess plugins`` keeps working; a dossier using what it offers exits 2
naming it, without a traceback."""

from __future__ import annotations

import textwrap

import pytest
from plugin_kit import RAMP_CYCLE_PLUGIN, fake_distribution, mini_dossier

from gsi_assess.cli import main
from gsi_assess.plugins import PluginLoadWarning, build_registry

HEADER = '''
from gsi_assess import hookimpl
from gsi_assess.contract import VehicleSpec
from gsi_assess_berlingo.plugin import load_berlingo
'''

MALFORMED = {
    "one_spec_not_a_list": '''
        @hookimpl
        def gsi_assess_vehicles():
            return VehicleSpec("broken_van", load_berlingo, "a van")
    ''',
    "spec_missing_a_field": '''
        @hookimpl
        def gsi_assess_vehicles():
            return [VehicleSpec("broken_van")]
    ''',
    "spec_with_a_wrong_field": '''
        @hookimpl
        def gsi_assess_vehicles():
            return [VehicleSpec("broken_van", "vehicle.yaml", "load must be a function, not a file name")]
    ''',
    "exception_in_a_hook": '''
        @hookimpl
        def gsi_assess_vehicles():
            raise RuntimeError("vehicle list unavailable")
    ''',
    "exception_on_import": '''
        raise ImportError("needs a module that is not installed")
    ''',
    "misspelt_hook": '''
        @hookimpl
        def gsi_assess_vehicle():
            return [VehicleSpec("broken_van", load_berlingo, "a van")]
    ''',
    "hook_without_marker": '''
        def gsi_assess_vehicles():
            return [VehicleSpec("broken_van", load_berlingo, "a van")]
    ''',
    "hook_with_arguments_the_hookspec_lacks": '''
        @hookimpl
        def gsi_assess_vehicles(config):
            return [VehicleSpec("broken_van", load_berlingo, "a van")]
    ''',
}
"""A plugin per malformation; each means to offer the vehicle ``broken_van``."""

REASONS = {
    "one_spec_not_a_list": "gsi_assess_vehicles() returned VehicleSpec, expected a list of VehicleSpec (wrap it",
    "spec_missing_a_field": "gsi_assess_vehicles() raised TypeError",
    "spec_with_a_wrong_field": "vehicle 'broken_van': load must be a callable",
    "exception_in_a_hook": "gsi_assess_vehicles() raised RuntimeError: vehicle list unavailable",
    "exception_on_import": "it failed to load: ImportError: needs a module that is not installed",
    "misspelt_hook": "gsi_assess_vehicle() matches no hook; did you mean gsi_assess_vehicles?",
    "hook_without_marker": "gsi_assess_vehicles() is not marked @gsi_assess.hookimpl",
    "hook_with_arguments_the_hookspec_lacks": "pluggy refused it",
}


@pytest.fixture(params=sorted(MALFORMED))
def malformed(request, tmp_path, monkeypatch):
    """One malformed plugin installed as distribution ``malformed-<case>`` 0.4.2, entry point ``<case>``."""
    case = request.param
    site = fake_distribution(tmp_path / "site", f"malformed-{case.replace('_', '-')}", f"malformed_{case}",
                             HEADER + textwrap.dedent(MALFORMED[case]), version="0.4.2", entry_point=case)
    monkeypatch.syspath_prepend(str(site))
    return case, f"plugin {case!r} (malformed-{case.replace('_', '-')} 0.4.2)"


def test_a_malformed_plugin_is_named_in_one_warning_with_its_reason_and_skipped(malformed):
    case, named = malformed
    with pytest.warns(PluginLoadWarning) as records:
        registry = build_registry()
    texts = [str(w.message) for w in records if named in str(w.message)]
    assert len(texts) == 1, [str(w.message) for w in records]
    assert REASONS[case] in texts[0]
    assert "broken_van" not in registry.names("vehicle")
    assert [b.provider.plugin for b in registry.broken] == [case]


def test_plugins_command_keeps_working_with_a_malformed_plugin(malformed, capsys):
    case, named = malformed
    assert main(["plugins"]) == 0
    captured = capsys.readouterr()
    assert "skipped plugins (1)" in captured.out and case in captured.out and "nedc_manual" in captured.out
    assert captured.err.count(f"warning: {named} was skipped") == 1 and "Traceback" not in captured.err


def test_a_dossier_using_a_malformed_plugin_exits_2_naming_it(malformed, tmp_path, capsys):
    case, named = malformed
    dossier = mini_dossier(tmp_path, vehicle="broken_van", cycles=[{"name": "nedc_manual", "hz": 1}],
                           schedules=[{"name": "STD", "strategy": "r83"}])
    assert main([str(dossier), "-o", str(tmp_path / "OUT")]) == 2
    err = capsys.readouterr().err
    assert "vehicle 'broken_van'" in err and named in err and "dossier.yaml" in err
    assert "Traceback" not in err and not (tmp_path / "OUT").exists()


def test_an_exception_in_a_cycles_load_exits_2_naming_plugin_and_distribution(tmp_path, monkeypatch, capsys):
    source = RAMP_CYCLE_PLUGIN.replace("    t = np.arange(0.0, 61.0)\n",
                                       "    raise OSError('trace file unreadable')\n")
    site = fake_distribution(tmp_path / "site", "ramp-loader", "ramp_loader", source, version="1.0.1")
    monkeypatch.syspath_prepend(str(site))
    assert main(["plugins"]) == 0  # loading is lazy: listing never calls load()
    assert main([str(mini_dossier(tmp_path)), "-o", str(tmp_path / "OUT")]) == 2
    err = capsys.readouterr().err
    assert ("cycle 'test_ramp' from plugin 'ramp_loader' (ramp-loader 1.0.1) failed in load(): "
            "OSError: trace file unreadable") in err
    assert "cycles[0]" in err and "Traceback" not in err and not (tmp_path / "OUT").exists()
