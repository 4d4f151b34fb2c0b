"""Simulated drivers who follow the indicator's advice or not: the real-world saving."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from gsi_assess.cli import main
from gsi_assess.driver.assess import DriverSimulation
from gsi_assess.driver.models import (
    AdviceFollower,
    AdviceFollowerParams,
    FixedDelay,
    FollowerShare,
    FollowerShareParams,
    NoDelay,
)
from gsi_assess.driver.situation import advice_situation


def _nedc(outcome):
    art = outcome.artefacts["nedc_automatic"]
    return art.fields, art.sequences


def _simulation(outcome, advice="C", fallback="STD"):
    fields, seq = _nedc(outcome)
    situation = advice_situation(np.arange(fields.intervals) * fields.dt_s, fields.dt_s, fields.speed_m_s,
                                 seq[advice], seq[fallback])
    return DriverSimulation(fields, situation)


def _savings(sim, model, drivers=300, seed=0):
    fuel, _ = sim.run(model, np.random.default_rng(seed), drivers, "driver_response")
    base = sim.fallback_kg.sum()
    return (base - fuel.sum(axis=1)) / base * 100.0


def follower(**kw):
    return AdviceFollower(AdviceFollowerParams(**kw))


# ------------------------------------------------------------------ segments and events
def test_segments_and_events_are_where_advice_and_fallback_differ():
    advice = np.array([1, 1, 2, 2, 3, 3, 3, 3, 2, 2])
    fallback = np.array([1, 1, 1, 1, 2, 2, 3, 3, 3, 2])
    s = advice_situation(np.arange(10.0), 1.0, np.zeros(10), advice, fallback)
    assert s.segment_start.tolist() == [2, 8] and s.segment_end.tolist() == [6, 9]
    # Shown at each segment's start and where the advised gear changes inside one (3rd gear at t = 4).
    assert s.event_index.tolist() == [2, 4, 8]
    assert s.event_upshift.tolist() == [True, True, False]


def test_a_fixed_delay_postpones_the_switch_by_whole_intervals():
    advice = np.array([1, 2, 2, 2, 2, 2, 1])
    fallback = np.ones(7, dtype=int)
    s = advice_situation(np.arange(7) * 0.1, 0.1, np.zeros(7), advice, fallback)
    mask = follower(compliance=1.0, delay=FixedDelay(seconds=0.25)).follow(s, np.random.default_rng(0), 1)
    # Advice at interval 1; 0.25 s at 10 Hz is 3 intervals (rounded up): the driver shifts at interval 4.
    assert mask[0].tolist() == [False, False, False, False, True, True, False]


# ------------------------------------------------------------------ limits that must hold exactly
def test_full_compliance_without_delay_reproduces_the_modelled_saving(example_outcome):
    sim = _simulation(example_outcome)
    saving = _savings(sim, follower(compliance=1.0, delay=NoDelay()))
    modelled = example_outcome.result.cycles["nedc_automatic"].schedules["C"].saving_pct["total"]
    # Every driver drives C's gears: the same fuel as the simulation of C, to rounding (the Monte Carlo sums the
    # fuel as fallback + advised differences, the simulation interval by interval: 1e-12 relative).
    np.testing.assert_allclose(saving, modelled, rtol=1e-12, atol=0)


def test_zero_compliance_saves_exactly_nothing(example_outcome):
    saving = _savings(_simulation(example_outcome), follower(compliance=0.0))
    assert np.all(saving == 0.0)


@pytest.mark.parametrize("share, expected", [(0.0, "zero"), (1.0, "modelled")])
def test_follower_share_limits(example_outcome, share, expected):
    sim = _simulation(example_outcome)
    saving = _savings(sim, FollowerShare(FollowerShareParams(share=share, delay=NoDelay())))
    modelled = example_outcome.result.cycles["nedc_automatic"].schedules["C"].saving_pct["total"]
    assert np.allclose(saving, 0.0 if expected == "zero" else modelled, rtol=1e-12, atol=0)


def test_delay_and_partial_compliance_lower_the_saving_in_between(example_outcome):
    sim = _simulation(example_outcome)
    modelled = example_outcome.result.cycles["nedc_automatic"].schedules["C"].saving_pct["total"]
    delayed = _savings(sim, follower(compliance=1.0, delay=FixedDelay(seconds=2.0)))
    half = _savings(sim, follower(compliance=0.5, delay=NoDelay()))
    assert 0.0 < delayed.mean() < modelled
    assert 0.0 < half.mean() < modelled
    # Following each advice with probability 1/2 gets about half the saving (advice segments contribute additively).
    assert half.mean() == pytest.approx(modelled / 2.0, rel=0.1)


def test_drivers_who_differ_spread_the_savings_wider_at_the_same_mean(example_outcome):
    sim = _simulation(example_outcome)
    alike = _savings(sim, follower(compliance=0.5), drivers=1000)
    differ = _savings(sim, follower(compliance=0.5, concentration=2.0), drivers=1000)
    assert differ.std() > 1.5 * alike.std()
    assert differ.mean() == pytest.approx(alike.mean(), abs=0.15)


def test_same_seed_same_drivers(example_outcome):
    sim = _simulation(example_outcome)
    model = follower(compliance=0.6)
    assert np.array_equal(_savings(sim, model, seed=5), _savings(sim, model, seed=5))
    assert not np.array_equal(_savings(sim, model, seed=5), _savings(sim, model, seed=6))


# ------------------------------------------------------------------ in the results
def test_the_example_reports_real_world_savings_and_the_compliance_curve(example_outcome):
    r = example_outcome.result
    d = r.driver_response
    assert d.status == "computed" and d.model == "advice_follower"
    c = d.cycles["nedc_automatic"]
    assert c.advice == r.gsi_schedule and c.fallback == r.baseline
    s = c.saving_pct["total"]
    assert s.p5 <= s.mean <= s.p95
    assert 0.0 < s.mean < c.deterministic_saving_pct
    assert c.deterministic_saving_pct == pytest.approx(r.cycles["nedc_automatic"].schedules["C"].saving_pct["total"],
                                                       rel=1e-12)
    assert c.mean_saving_interval_pct.low < s.mean < c.mean_saving_interval_pct.high
    curve = c.compliance_curve
    assert [p.compliance for p in curve] == pytest.approx(np.linspace(0, 1, 11).tolist())
    assert curve[0].saving_pct.mean == 0.0 and curve[0].saving_pct.sd == 0.0
    assert all(a.saving_pct.mean < b.saving_pct.mean for a, b in zip(curve, curve[1:]))


def test_typical_driver_fallback_measures_the_saving_against_the_typical_driver(example_copy, registry):
    from gsi_assess.pipeline import run_assessment

    d = yaml.safe_load(example_copy.read_text())
    for section in ("search", "measurements"):
        d.pop(section)
    d["outputs"] = {"writers": ["json"]}
    d["schedules"].append({"name": "TYP", "strategy": "typical_driver"})
    d["driver_response"] = {"fallback": "typical_driver", "compliance": 1.0, "delay": {"distribution": "none"},
                            "drivers": 50, "curve_drivers": 20, "curve_points": 3}
    example_copy.write_text(yaml.safe_dump(d, sort_keys=False))
    r = run_assessment(example_copy, registry=registry, write=False).result
    c = r.driver_response.cycles["nedc_automatic"]
    s = r.cycles["nedc_automatic"].schedules
    assert c.fallback == "typical driver"
    expected = (s["TYP"].fuel_g["total"] - s["C"].fuel_g["total"]) / s["TYP"].fuel_g["total"] * 100.0
    assert c.saving_pct["total"].mean == pytest.approx(expected, rel=1e-9)
    assert r.driver_response.stated == ["compliance", "delay"]


@pytest.mark.parametrize("setting, field, words", [
    ({"compliance": 1.5}, "driver_response.compliance", "probability between 0 and 1"),
    ({"delay": {"distribution": "fixed", "seconds": -1}}, "driver_response.delay", "cannot be negative"),
    ({"delay": {"distribution": "lognormal", "median_s": -2}}, "driver_response.delay", "cannot be negative"),
    ({"drivers": 0}, "driver_response.drivers", "enabled: false"),
    ({"model": "psychic"}, "driver_response.model", "installed: advice_follower, follower_share"),
    ({"fallback": "nobody"}, "driver_response.fallback", "neither 'baseline'"),
])
def test_bad_driver_settings_get_one_clear_message(example_copy, capsys, setting, field, words):
    d = yaml.safe_load(example_copy.read_text())
    d["driver_response"] = setting
    example_copy.write_text(yaml.safe_dump(d, sort_keys=False))
    code = main(["validate", str(example_copy)])
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert code == 2 and len(lines) == 1 and "Traceback" not in err
    assert field in lines[0] and words in lines[0]


def test_a_model_that_only_gives_follow_masks_gets_the_same_drivers(example_outcome):
    # A plugin may implement follow() alone; the built-ins also offer switches(), the fast path.
    class MaskOnly:
        def __init__(self, inner):
            self.inner = inner

        def follow(self, situation, rng, drivers):
            return self.inner.follow(situation, rng, drivers)

    sim = _simulation(example_outcome)
    model = follower(compliance=0.7)
    fast, fast_followed = sim.run(model, np.random.default_rng(3), 200, "driver_response")
    general, general_followed = sim.run(MaskOnly(model), np.random.default_rng(3), 200, "driver_response")
    np.testing.assert_allclose(general, fast, rtol=1e-12)
    np.testing.assert_allclose(general_followed, fast_followed, rtol=0, atol=1e-12)


# ------------------------------------------------------------------ the plugin kind
def test_driver_models_are_a_plugin_kind_with_builtins(registry, capsys):
    from gsi_assess.contract import DriverModelSpec, kind

    assert kind("driver_model").hook == "gsi_assess_driver_models"
    entries = {e.name: e for e in registry.entries("driver_model")}
    assert set(entries) >= {"advice_follower", "follower_share"}
    assert all(isinstance(e.spec, DriverModelSpec) for e in entries.values())
    assert entries["advice_follower"].provider.distribution == "gsi-assess"
    assert main(["plugins"]) == 0
    assert "driver models (" in capsys.readouterr().out


def test_a_driver_model_spec_that_breaks_the_contract_says_what_to_fix():
    from gsi_assess.contract import DriverModelSpec, SpecError

    with pytest.raises(SpecError, match="params_model must be a pydantic model class"):
        DriverModelSpec("bad", dict, lambda params, context: None, "no params model")
    with pytest.raises(SpecError, match="build must accept 2"):
        DriverModelSpec("bad", AdviceFollowerParams, lambda params: None, "build takes one argument")


def test_a_third_party_driver_model_is_used_by_a_dossier_and_recorded(example_copy):
    import types

    from pydantic import Field

    from gsi_assess import hookimpl
    from gsi_assess.contract import DriverModelSpec
    from gsi_assess.params import ParamsModel
    from gsi_assess.pipeline import run_assessment
    from gsi_assess.plugins import build_registry

    class EveryOtherParams(ParamsModel):
        model: str = Field("every_other_segment", description="The model.")
        first: bool = Field(True, description="Follow the first segment (and every other one from there).")

    class EveryOther:
        """Follows every other advice segment, at once (no switches(): the general path)."""

        def __init__(self, params, p=0.5):
            self.params, self._p = params, p

        def follow(self, situation, rng, drivers):
            take = (situation.segment_of % 2 == (0 if self.params.first else 1)) & (situation.segment_of >= 0)
            return np.repeat(take[None, :], drivers, axis=0) & (rng.random((drivers, 1)) < self._p * 2)

        def at_compliance(self, compliance):
            return EveryOther(self.params, compliance)

        @property
        def compliance(self):
            return self._p

        def describe(self):
            return self.params.model_dump()

    plugin = types.ModuleType("every_other_plugin")
    plugin.gsi_assess_driver_models = hookimpl(lambda: [DriverModelSpec(
        "every_other_segment", EveryOtherParams, lambda params, ctx: EveryOther(params), "every other segment")])
    registry = build_registry([plugin])
    d = yaml.safe_load(example_copy.read_text())
    for section in ("search", "measurements"):
        d.pop(section)
    d["outputs"] = {"writers": ["json"]}
    d["driver_response"] = {"model": "every_other_segment", "first": False, "drivers": 20, "curve_points": 3,
                            "curve_drivers": 10}
    example_copy.write_text(yaml.safe_dump(d, sort_keys=False))
    r = run_assessment(example_copy, registry=registry, write=False).result
    c = r.driver_response.cycles["nedc_automatic"]
    assert r.driver_response.model == "every_other_segment" and r.driver_response.stated == ["first"]
    assert 0.0 < c.saving_pct["total"].mean < c.deterministic_saving_pct
    assert any(p.kind == "driver_model" and p.name == "every_other_segment" for p in r.plugins)
