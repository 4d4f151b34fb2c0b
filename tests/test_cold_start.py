"""Cold start: refused without a cold-start model, simulated through the model's cold_start capability."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from gsi_assess import hookimpl
from gsi_assess.cli import main
from gsi_assess.contract import ModelBackendSpec

STUDY_WORDS = "may not be used to predict the absolute fuel consumption for a cold test"


def _edit(path, old, new):
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))


def test_cold_start_is_refused_by_validate_quoting_the_study(example_copy, capsys):
    _edit(example_copy, "    start: hot", "    start: cold")
    assert main(["validate", str(example_copy)]) == 2
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in err
    # File, line and field path of the offending entry; the study's own limitation, quoted (section 3.2).
    assert "dossier.yaml:" in lines[0] and "cycles[0].start" in lines[0]
    assert STUDY_WORDS in lines[0] and "'ramp_calibration' model provides none" in lines[0]


def test_cold_start_is_refused_by_a_run_before_anything_is_written(example_copy, capsys):
    _edit(example_copy, "    start: hot", "    start: cold")
    out = example_copy.parent / "OUT"
    assert main([str(example_copy), "-o", str(out)]) == 2
    assert STUDY_WORDS in capsys.readouterr().err
    assert not out.exists()


class WarmUp:
    """A toy warm-up: fuel × (1 + 0.3·exp(−t/200 s)), the kind of shape a cold start has."""

    def fuel_rate_kg_s(self, trace, dt_s, conditions):
        return trace["fuel_rate_kg_s"] * (1.0 + 0.3 * np.exp(-trace["time_s"] / 200.0))

    def describe(self):
        return {"kind": "toy warm-up factor 1 + 0.3·exp(-t/200 s)"}


class ColdQuadratic:
    """A warm quadratic model with the cold_start capability added."""

    backend = "cold_quadratic"
    cold_start = WarmUp()

    def __init__(self, warm):
        self.warm = warm
        self.idle_fuel_rate_kg_s = warm.idle_fuel_rate_kg_s

    def fuel_rate_kg_s(self, gear, speed_m_s, force_n):
        return self.warm.fuel_rate_kg_s(gear, speed_m_s, force_n)

    def describe(self):
        return {**self.warm.describe(), "backend": self.backend}


class ColdCapablePlugin:
    @hookimpl
    def gsi_assess_vehicle_models(self):
        from gsi_assess.builtins.quadratic_backend import QuadraticParams, build_quadratic

        class ColdParams(QuadraticParams):
            backend: str = "cold_quadratic"

        def build(params, vehicle, context):
            return ColdQuadratic(build_quadratic(params, vehicle, context))

        return [ModelBackendSpec("cold_quadratic", ColdParams, build, "quadratic with a toy warm-up")]


@pytest.fixture(scope="module")
def cold_runs(registry, tmp_path_factory):
    """The Berlingo plugin's model on the NEDC, STD and C, hot and cold, through a backend with cold_start."""
    from conftest import EXAMPLE

    from gsi_assess.pipeline import run_assessment
    from gsi_assess.plugins import build_registry

    reg = build_registry([ColdCapablePlugin()])
    model = registry.get("vehicle", "berlingo").load()["model"]
    dossier = yaml.safe_load(EXAMPLE.read_text())
    dossier["model"] = {**model, "backend": "cold_quadratic"}
    dossier["cycles"] = [{"name": "nedc_automatic", "hz": 10, "start": "cold", "label": "cold"},
                         {"name": "nedc_automatic", "hz": 10, "start": "hot", "label": "hot"}]
    dossier["schedules"] = [s for s in dossier["schedules"] if s["name"] in ("STD", "C")]
    for key in ("search", "measurements", "statistics"):
        dossier.pop(key, None)
    dossier["outputs"] = {"writers": ["json"]}
    path = tmp_path_factory.mktemp("cold") / "cold.yaml"
    path.write_text(yaml.safe_dump(dossier, sort_keys=False))
    return run_assessment(path, registry=reg, write=False)


def test_a_cold_start_is_simulated_by_the_models_cold_start_capability(cold_runs):
    result, artefacts = cold_runs.result, cold_runs.artefacts
    assert result.cycles["cold"].start == "cold"
    assert result.model["cold_start"] == WarmUp().describe()
    for name in ("STD", "C"):
        hot = artefacts["hot"].traces[name]
        # Independent computation: the warm trace's fuel rate times the toy factor, summed over the intervals.
        expected_g = float((hot["fuel_rate_kg_s"] * (1 + 0.3 * np.exp(-hot["time_s"] / 200.0))).sum() * 0.1 * 1000)
        cold = result.cycles["cold"].schedules[name]
        assert cold.fuel_g["total"] == pytest.approx(expected_g, rel=1e-12)
        assert cold.fuel_g["total"] > result.cycles["hot"].schedules[name].fuel_g["total"]
        assert cold.fuel_g["part1"] + cold.fuel_g["part2"] == pytest.approx(cold.fuel_g["total"], rel=1e-12)
    # Savings are computed from the cold fuel too.
    c, std = result.cycles["cold"].schedules["C"], result.cycles["cold"].schedules["STD"]
    assert c.saving_pct["total"] == pytest.approx((std.fuel_g["total"] - c.fuel_g["total"]) / std.fuel_g["total"] * 100)
