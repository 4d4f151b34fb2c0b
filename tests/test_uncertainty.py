"""Intervals on modelled results: calibration replicates, model-form terms, paired savings.

The known truth is the Berlingo plugin's engine: the virtual dynamometer generates the ramp tests
from it, the calibrated model is compared with the engine itself through the same backward
simulation. The full coverage study (hundreds of calibration seeds, four engines) is
``benchmarks/coverage_uncertainty.py``; these tests check the mechanism.
"""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from gsi_assess.calibration import SelectionSettings, calibrate, dyno
from gsi_assess.calibration.truth import EngineModel
from gsi_assess.cli import main
from gsi_assess.nedc import nedc_automatic, nedc_manual
from gsi_assess.shifting import standard_sequence, threshold_gears, to_m_s
from gsi_assess.simulate import evaluate, gear_fields
from gsi_assess.uncertainty.assess import ModelUncertainty, _groups
from gsi_assess.uncertainty.model_form import error_models
from gsi_assess.uncertainty.propagate import CycleFuel
from gsi_assess.uncertainty.refit import CalibrationDesign
from gsi_assess.uncertainty.settings import UncertaintySection

SCHEDULES = {"A": [21.5, 32.0, 46.9, 65.3], "B": [21.5, 30.0, 41.9, 65.3], "C": [19.3, 30.0, 36.9, 50.0]}


@pytest.fixture(scope="module")
def berlingo(registry):
    from gsi_assess.dossier import VehicleSection

    spec = registry.get("vehicle", "berlingo")
    return VehicleSection.model_validate(spec.load()["vehicle"]).to_vehicle(), spec.truth_engine()


@pytest.fixture(scope="module")
def ramp_tests(berlingo):
    vehicle, engine = berlingo
    return [s.to_ramp_test() for s in dyno.simulate_campaign(engine, vehicle, [2, 3, 4], seed=1)]


@pytest.fixture(scope="module")
def calibration(berlingo, ramp_tests):
    return calibrate(ramp_tests, berlingo[0], extrapolate=[1, 5])


@pytest.fixture(scope="module")
def nedc(berlingo):
    cycle = nedc_automatic().resample(10)
    return cycle, standard_sequence(cycle, nedc_manual())


def _items(fields, std):
    items = {"STD": std.gear}
    for name, up in SCHEDULES.items():
        items[name] = threshold_gears(fields.speed_m_s, to_m_s(up), 0.5 / 3.6, std.declutched)[0]
    return items


@pytest.fixture(scope="module")
def setting(berlingo, calibration, nedc):
    cycle, std = nedc
    fields = gear_fields(cycle, berlingo[0], calibration.model())
    return fields, _items(fields, std)


# ------------------------------------------------------------------ refits and propagation are exact
@pytest.mark.parametrize("direction", ["average", "both"])
def test_refit_with_equal_weights_reproduces_the_calibration(berlingo, ramp_tests, direction):
    cal = calibrate(ramp_tests, berlingo[0], extrapolate=[1, 5], selection=SelectionSettings(direction=direction))
    design = CalibrationDesign(cal)
    refit = design.coefficients(np.ones((1, len(design.blocks))))
    for gear, fit in cal.gears.items():
        # Normal equations on scaled columns against the calibration's least squares: rounding only.
        np.testing.assert_allclose(refit[gear][0], fit.coefficients_si, rtol=1e-8)


def test_replicate_fuel_with_the_calibrated_surfaces_equals_the_simulation(calibration, setting):
    fields, items = setting
    fuel = CycleFuel(fields, items)
    expected = evaluate(fields, np.stack(list(items.values()))).fuel_kg_by_phase
    point = {g: c[None] for g, c in CalibrationDesign(calibration).point_coefficients().items()}
    # The replicate path (design matrices, sparse sums) and gear_fields/evaluate are independent codes.
    np.testing.assert_allclose(fuel.point_fuel_kg(), expected, rtol=1e-12)
    np.testing.assert_allclose(fuel.fuel_kg(point, np.array([calibration.idle_fuel_kg_s]))[..., 0], expected,
                               rtol=1e-12)


def test_same_seed_gives_the_same_replicates_and_another_seed_others(calibration, setting):
    fields, items = setting
    a = ModelUncertainty(calibration, UncertaintySection(seed=3, replicates=20)).evaluate(fields, items).replicate
    b = ModelUncertainty(calibration, UncertaintySection(seed=3, replicates=20)).evaluate(fields, items).replicate
    c = ModelUncertainty(calibration, UncertaintySection(seed=4, replicates=20)).evaluate(fields, items).replicate
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_paired_replicates_make_the_saving_surer_than_unpaired_ones(calibration, setting):
    fields, items = setting
    ev = ModelUncertainty(calibration, UncertaintySection(replicates=400)).evaluate(fields, items)
    total = ev.replicate.sum(axis=1)
    std, c = total[ev.index("STD")], total[ev.index("C")]
    paired = np.std((std - c) / std)
    unpaired = np.std((np.roll(std, 1) - c) / np.roll(std, 1))
    # Baseline and candidate share every surface: most of the scatter cancels in the saving.
    assert paired < 0.7 * unpaired


# ------------------------------------------------------------------ model form
def test_every_gear_has_a_measured_model_form_term_with_six_setpoints(calibration):
    models = error_models(CalibrationDesign(calibration))
    assert {g: m.kind for g, m in models.items()} == {1: "extrapolated", 2: "mapped", 3: "mapped", 4: "mapped",
                                                       5: "extrapolated"}
    assert all(m.field is not None for m in models.values())
    assert models[1].source_gear == 2 and models[5].source_gear == 4
    # Errors of a quadratic against the Willans engine: about 1 %, surely below 3 %.
    assert all(0.001 < m.field.rms() < 0.03 for m in models.values())


def test_three_setpoints_leave_the_gears_model_form_unmeasured_and_say_why(berlingo):
    vehicle, engine = berlingo
    speeds = {2: [20.0, 35.0, 50.0], 3: [30.0, 50.0, 70.0, 85.0]}
    sims = dyno.simulate_campaign(engine, vehicle, [2, 3], speeds_kmh=speeds, seed=2)
    cal = calibrate([s.to_ramp_test() for s in sims], vehicle, extrapolate=[1, 4, 5])
    models = error_models(CalibrationDesign(cal))
    # Lack of fit is still measured; the error beyond the outermost set-points is not, and the reason says so.
    assert models[2].field is not None and "only 3 speed set-points" in models[2].missing
    assert models[3].field is not None and not models[3].missing
    assert models[5].source_gear == 3 and models[5].steps == 2


def test_single_mapped_gear_cannot_measure_the_extrapolation_error(berlingo):
    vehicle, engine = berlingo
    sims = dyno.simulate_campaign(engine, vehicle, [3], seed=2)
    cal = calibrate([s.to_ramp_test() for s in sims], vehicle, extrapolate=[1, 2, 4, 5])
    models = error_models(CalibrationDesign(cal))
    assert models[3].field is not None
    assert all(models[g].field is None and "only one gear is mapped" in models[g].missing for g in (1, 2, 4, 5))


# ------------------------------------------------------------------ against the known truth
def _interval_of(mu, fields, items, cycle, name):
    ev = mu.evaluate(fields, items)
    groups, _ = _groups([p.name for p in cycle.phases], [p.kind for p in cycle.phases],
                        [cycle.phase_distance_m(p) / 1000.0 for p in cycle.phases])
    total = len(groups.keys) - 1
    terms = ev.terms(groups, ev.index(name), ev.index("STD"))
    point = ev.point.sum(axis=1)
    saving = (point[0] - point[ev.index(name)]) / point[0] * 100.0
    return saving, mu.k * float(np.sqrt(sum(t[5][total] ** 2 for t in terms))), terms


def test_true_savings_lie_inside_the_intervals_on_a_few_calibration_seeds(berlingo, nedc):
    # The coverage study in miniature (benchmarks/coverage_uncertainty.py measures it over hundreds of seeds):
    # four campaigns with their own noise and set-points; the truth of A, B and C inside every interval,
    # and the intervals narrow (below 0.5 percentage points either side for savings of 2-4 %).
    vehicle, engine = berlingo
    cycle, std = nedc
    truth_fields = gear_fields(cycle, vehicle, EngineModel.for_vehicle(engine, vehicle))
    rng = np.random.default_rng(7)
    for seed in range(4):
        speeds = {g: sorted({float(round(v + rng.uniform(-3, 3))) for v in dyno.default_setpoints_kmh(vehicle, g)})
                  for g in (2, 3, 4)}
        sims = dyno.simulate_campaign(engine, vehicle, [2, 3, 4], speeds_kmh=speeds, seed=100 + seed)
        cal = calibrate([s.to_ramp_test() for s in sims], vehicle, extrapolate=[1, 5])
        fields = gear_fields(cycle, vehicle, cal.model())
        items = _items(fields, std)
        truth = evaluate(truth_fields, np.stack(list(items.values()))).fuel_kg
        mu = ModelUncertainty(cal, UncertaintySection(replicates=100, seed=seed))
        for name in SCHEDULES:
            saving, half, _ = _interval_of(mu, fields, items, cycle, name)
            true = (truth[0] - truth[list(items).index(name)]) / truth[0] * 100.0
            assert abs(saving - true) <= half, (seed, name, saving, true, half)
            assert half < 0.5


def test_scatter_alone_is_much_narrower_than_the_model_form_terms(calibration, setting, nedc):
    # On this engine the ramp data's scatter is small; what the calibration does not know is the form.
    fields, items = setting
    _, _, terms = _interval_of(ModelUncertainty(calibration, UncertaintySection()), fields, items, nedc[0], "C")
    total = -1
    scatter = terms[0][5][total]
    model_form = np.sqrt(sum(t[5][total] ** 2 for t in terms[1:]))
    assert terms[0][1] == "scatter" and all(t[1] == "model_form" for t in terms[1:])
    assert scatter < model_form


# ------------------------------------------------------------------ in the results
def test_every_modelled_figure_of_the_example_has_an_interval(example_outcome):
    r = example_outcome.result
    assert r.uncertainty.status == "computed" and r.uncertainty.replicates == 200
    for cycle in r.cycles.values():
        for s in cycle.schedules.values():
            u = s.uncertainty
            for figure in ("fuel_g", "fuel_l_per_100km", "co2_g_km", "saving_pct", "co2_saving_g_km"):
                values, intervals = getattr(s, figure), getattr(u, figure)
                assert set(intervals) == set(values)
                for key, value in values.items():
                    assert intervals[key].low <= value <= intervals[key].high
            assert set(u.saving_by_kind_pct) == set(s.saving_by_kind_pct)
            assert sum(b.share_of_fuel_pct for b in u.budget) == pytest.approx(100.0)
            if s.name != cycle.baseline:
                assert sum(b.share_of_saving_pct for b in u.budget) == pytest.approx(100.0)
                assert u.saving_pct["total"].high - u.saving_pct["total"].low > 0


def test_the_baseline_saving_is_exactly_zero_with_no_spread(example_outcome):
    std = example_outcome.result.cycles["nedc_automatic"].schedules["STD"].uncertainty
    assert (std.saving_pct["total"].low, std.saving_pct["total"].high, std.saving_pct["total"].u) == (0.0, 0.0, 0.0)


def test_a_model_without_calibration_data_has_no_interval_and_says_why(tmp_path, registry):
    from conftest import EXAMPLE

    from gsi_assess.pipeline import run_assessment

    d = yaml.safe_load(EXAMPLE.read_text())
    for section in ("search", "measurements", "model"):
        d.pop(section, None)
    d["outputs"] = {"writers": ["json"]}
    path = tmp_path / "dossier.yaml"
    path.write_text(yaml.safe_dump(d, sort_keys=False))
    r = run_assessment(path, registry=registry, write=False).result
    assert r.model["backend"] == "quadratic"
    assert r.uncertainty.status == "not_available" and "nothing to propagate" in r.uncertainty.reason
    assert all(s.uncertainty is None for s in r.cycles["nedc_automatic"].schedules.values())
    assert r.verdict.cycles["nedc_automatic"].model_demonstrated is False
    assert "so the model alone demonstrates no saving" in r.verdict.statement


@pytest.mark.parametrize("setting, words", [
    ({"replicates": 0}, "at least 1 replicate"),
    ({"confidence": 95}, "fraction between 0.5 and 1"),
    ({"idle_block_s": -1}, "greater than 0"),
])
def test_bad_uncertainty_settings_get_one_clear_message(example_copy, capsys, setting, words):
    d = yaml.safe_load(example_copy.read_text())
    d["uncertainty"] = setting
    example_copy.write_text(yaml.safe_dump(d, sort_keys=False))
    code = main(["validate", str(example_copy)])
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert code == 2 and len(lines) == 1 and "Traceback" not in err
    field = next(iter(setting))
    assert f"uncertainty.{field}" in lines[0] and words in lines[0]


# ------------------------------------------------------------------ the verdict uses the interval
def test_the_verdict_counts_a_saving_as_demonstrated_by_the_model_only_if_its_interval_excludes_zero(example_outcome):
    r = example_outcome.result
    cv = r.verdict.cycles["nedc_automatic"]
    interval = r.cycles["nedc_automatic"].schedules["C"].uncertainty.saving_pct["total"]
    assert cv.saving_interval_pct == [interval.low, interval.high]
    assert interval.low > 0 and cv.model_demonstrated is True and r.verdict.demonstration_threshold_pct == 0.0
    assert "Its whole interval lies above zero: the model demonstrates a saving." in r.verdict.statement
    assert cv.real_world_saving_pct == r.driver_response.cycles["nedc_automatic"].saving_pct["total"].mean
    assert "Drivers who respond as assumed (advice_follower, compliance 50 %)" in r.verdict.statement


def test_a_threshold_above_the_intervals_low_end_is_not_demonstrated(example_copy, registry):
    from gsi_assess.pipeline import run_assessment

    d = yaml.safe_load(example_copy.read_text())
    for section in ("search", "measurements"):
        d.pop(section)
    d["outputs"] = {"writers": ["json"]}
    d["uncertainty"] = {"demonstration_threshold_pct": 3.6}
    d["driver_response"] = {"drivers": 50, "curve_drivers": 20, "curve_points": 3}
    example_copy.write_text(yaml.safe_dump(d, sort_keys=False))
    r = run_assessment(example_copy, registry=registry, write=False).result
    cv = r.verdict.cycles["nedc_automatic"]
    # C saves 3.75 % with an interval of about 3.5 to 4.0 %: not wholly above 3.6 %.
    assert cv.saving_interval_pct[0] < 3.6 < cv.saving_pct
    assert cv.model_demonstrated is False and r.verdict.demonstration_threshold_pct == 3.6
    assert "not wholly above 3.6 %: the model does not demonstrate a saving on its own" in r.verdict.statement
