"""Helpers for tests that install throwaway plugins: fake distributions on sys.path and tiny dossiers."""

from __future__ import annotations

import textwrap
from pathlib import Path

import yaml

RAMP_CYCLE_PLUGIN = textwrap.dedent('''
    """A test-time plugin: a short trace and a constant-gear shift strategy."""
    import numpy as np
    from pydantic import BaseModel, ConfigDict
    from gsi_assess import hookimpl
    from gsi_assess.contract import CycleSpec, ShiftStrategySpec
    from gsi_assess.cycle import DriveCycle, Phase
    from gsi_assess.shifting import GearSequence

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
            self.name = p.name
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


def fake_distribution(site: Path, name: str, module: str, source: str | None = None, *, version: str = "1.2.3",
                      entry_point: str | None = None, files: dict[str, str] | None = None) -> Path:
    """An installed-looking distribution in ``site``: a module (or a package, when ``files`` are given,
    with ``source`` as its ``plugin.py``) plus a dist-info declaring a ``gsi_assess`` entry point."""
    site.mkdir(parents=True, exist_ok=True)
    if files is None:
        (site / f"{module}.py").write_text(source or "", encoding="utf-8")
        target = module
    else:
        package = site / module
        package.mkdir(parents=True, exist_ok=True)
        (package / "__init__.py").write_text("", encoding="utf-8")
        (package / "plugin.py").write_text(source or "", encoding="utf-8")
        for relative, text in files.items():
            (package / relative).parent.mkdir(parents=True, exist_ok=True)
            (package / relative).write_text(text, encoding="utf-8")
        target = f"{module}.plugin"
    info = site / f"{name.replace('-', '_')}-{version}.dist-info"
    info.mkdir(exist_ok=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: {version}\n", encoding="utf-8")
    (info / "entry_points.txt").write_text(f"[gsi_assess]\n{entry_point or module} = {target}\n", encoding="utf-8")
    return site


def mini_dossier(directory: Path, *, vehicle: str = "berlingo", cycles=None, schedules=None, search=None,
                 writers=("json",), model=None, name: str = "dossier.yaml") -> Path:
    """A small dossier on the test ramp (fast to run) built from the example's assessment section."""
    example = Path(__file__).resolve().parents[1] / "examples" / "berlingo" / "dossier.yaml"
    base = yaml.safe_load(example.read_text(encoding="utf-8"))
    dossier = {
        "format": base["format"], "format_version": base["format_version"], "assessment": base["assessment"],
        "vehicle": vehicle,
        "cycles": cycles or [{"name": "test_ramp", "hz": 2}],
        "schedules": schedules or [{"name": "STD", "strategy": "fixed_gear", "gear": 2}],
        "baseline": "STD",
        "outputs": {"writers": list(writers)},
    }
    if model is not None:
        dossier["model"] = model
    if search is not None:
        dossier["search"] = search
    path = directory / name
    path.write_text(yaml.safe_dump(dossier, sort_keys=False), encoding="utf-8")
    return path
