"""Shift-schedule search: the grid equals per-sample simulation, the fine optimum, NSGA-II, the DP bound."""

from __future__ import annotations

import numpy as np
import pytest

from gsi_assess.reference_sim import simulate_per_sample
from gsi_assess.search.common import rising
from gsi_assess.search.dp import DpParams, run_dp
from gsi_assess.search.genetic import GeneticParams, run_genetic
from gsi_assess.search.grid import (
    GridParams,
    evaluate_block,
    grid_candidates,
    reserve_pair_tables,
    run_fine_grid,
    run_grid,
)
from gsi_assess.search.pareto import pareto_indices
from gsi_assess.shifting import threshold_gears
from gsi_assess.simulate import evaluate, shift_events

STUDY_CENTER = [15.1, 32.7, 50.1, 68.5]  # study Table 3, STD column [km/h]


@pytest.fixture(scope="module")
def setting(nedc_search_setting):
    return nedc_search_setting


@pytest.fixture(scope="module")
def grid(setting):
    return run_grid(setting, GridParams(center_kmh=STUDY_CENTER))


def _block(setting, params, flat):
    problem = setting.problem(params.hysteresis_kmh)
    candidates = grid_candidates(setting, params, STUDY_CENTER)
    tables = [problem.tables(k, c) for k, c in enumerate(candidates)]
    pair = reserve_pair_tables(problem, candidates)
    return problem, evaluate_block(problem, tables, pair, candidates, flat)


def _per_sample(setting, problem, u_m_s):
    gears = threshold_gears(setting.fields.speed_m_s, u_m_s, problem.hysteresis_m_s, problem.declutched)[0]
    return gears, simulate_per_sample(setting.cycle, setting.vehicle, setting.model, gears)


def test_reduced_grid_equals_per_sample_simulation_schedule_for_schedule(setting):
    params = GridParams(center_kmh=STUDY_CENTER, step_rpm=350, below_rpm=350, above_rpm=0, fine_step_kmh=None)
    flat = np.arange(2 ** 4)
    problem, block = _block(setting, params, flat)
    for i in flat:
        gears, ref = _per_sample(setting, problem, block["upshift_m_s"][i])
        # Same sums in another order: agreement to 1e-9 relative (fuel), exactly (counts).
        assert block["fuel"][i] == pytest.approx(ref["fuel_kg_by_phase"], rel=1e-9)
        assert block["infeasible"][i] == ref["below_min_speed"] + ref["above_full_load"] + ref["over_speed"]
        batch = evaluate(setting.fields, gears[None, :])
        if np.isfinite(batch.reserve_min_nm[0]):
            assert block["min_reserve"][i] == pytest.approx(batch.reserve_min_nm[0], rel=1e-12)
            assert block["mean_reserve"][i] == pytest.approx(batch.reserve_mean_nm[0], rel=1e-9)


def test_random_sample_of_the_full_study_grid_equals_per_sample_simulation(setting):
    # The decomposition holds for nested switches, i.e. rising thresholds with non-overlapping bands:
    # the only schedules the grid keeps. Sample among those.
    params = GridParams(center_kmh=STUDY_CENTER, fine_step_kmh=None)
    problem, everything = _block(setting, params, np.arange(15 ** 4))
    candidates = np.flatnonzero(rising(everything["upshift_m_s"], problem.hysteresis_m_s))
    flat = np.random.default_rng(2024).choice(candidates, size=12, replace=False)
    problem, block = _block(setting, params, flat)
    for i in range(len(flat)):
        _, ref = _per_sample(setting, problem, block["upshift_m_s"][i])
        assert block["fuel"][i] == pytest.approx(ref["fuel_kg_by_phase"], rel=1e-9)
        if np.isfinite(ref["min_post_upshift_speed_rad_s"]):
            assert block["post"][i] == pytest.approx(ref["min_post_upshift_speed_rad_s"], rel=1e-12)


def test_study_grid_has_fifteen_points_per_gear_and_counts_viable(grid):
    # Study section 4: 50 rpm steps from 500 below to 200 above → 15 per gear, 15^4 schedules.
    assert [len(c) for c in grid.candidates_per_gear] == [15] * 4
    assert grid.candidates == 15 ** 4
    assert 0 < grid.viable < grid.candidates


def test_grid_best_is_viable_and_lowest_of_the_front(grid):
    assert grid.best.min_post_upshift_rpm >= 1100 - 1e-6
    assert grid.best.fuel_g["total"] == min(p.fuel_g["total"] for p in grid.pareto)
    u = np.array(grid.best.upshift_kmh)
    assert np.all(np.diff(u) > 0.5)


def test_pareto_front_is_non_dominated(grid):
    fuel = [p.fuel_g["total"] for p in grid.pareto]
    reserve = [p.mean_reserve_Nm for p in grid.pareto]
    assert fuel == sorted(fuel)
    assert all(b > a for a, b in zip(reserve, reserve[1:]))


def test_pareto_indices_keep_only_non_dominated_points():
    cost = np.array([1.0, 2.0, 2.0, 3.0, 1.5])
    benefit = np.array([1.0, 3.0, 2.0, 2.5, 0.5])
    assert pareto_indices(cost, benefit).tolist() == [0, 1]


def test_fine_grid_optimum_beats_the_coarse_one_and_is_confirmed_by_simulation(grid):
    fine = grid.fine
    assert fine.combinations > 1e8
    assert fine.best.fuel_g["total"] <= grid.best.fuel_g["total"] + 1e-9
    assert fine.verified_fuel_g == pytest.approx(fine.best.fuel_g["total"], rel=1e-12)
    assert fine.best.min_post_upshift_rpm >= 1100 - 1e-6


def test_fine_grid_dynamic_programme_equals_brute_force_on_a_small_grid(setting):
    params = GridParams(center_kmh=STUDY_CENTER, step_rpm=100, below_rpm=300, above_rpm=100, fine_step_kmh=1.5)
    problem = setting.problem(0.5)
    coarse = grid_candidates(setting, params, STUDY_CENTER)
    fine = run_fine_grid(setting, problem, params, coarse, np.inf)
    # Brute force over the same 1.5 km/h grid.
    grids = []
    for c in coarse:
        lo, hi = np.floor(c.min() * 3.6 / 1.5), np.ceil(c.max() * 3.6 / 1.5)
        grids.append(np.round(np.arange(lo, hi + 0.5) * 1.5, 9) / 3.6)
    tables = [problem.tables(k, g) for k, g in enumerate(grids)]
    pair = reserve_pair_tables(problem, grids)
    flat = np.arange(int(np.prod([len(g) for g in grids])))
    block = evaluate_block(problem, tables, pair, grids, flat)
    ok = rising(block["upshift_m_s"], problem.hysteresis_m_s) & (block["infeasible"] == 0) & \
        (block["post"] >= setting.min_post_upshift_rad_s - 1e-9)
    assert fine.best.fuel_g["total"] == pytest.approx(block["fuel"][ok].sum(axis=1).min() * 1000, rel=1e-12)


def test_genetic_reaches_the_grid_optimum_within_0_1_percent_with_a_fifth_of_its_evaluations(setting, grid):
    result = run_genetic(setting, GeneticParams(center_kmh=STUDY_CENTER, seed=1))
    assert result.evaluations <= grid.candidates / 5
    assert result.best.fuel_g["total"] <= grid.best.fuel_g["total"] * 1.001


def test_genetic_is_reproducible_for_a_seed(setting):
    params = GeneticParams(center_kmh=STUDY_CENTER, seed=3, population=16, generations=5)
    assert run_genetic(setting, params) == run_genetic(setting, params)


@pytest.fixture(scope="module")
def dp(setting):
    return run_dp(setting, DpParams(min_dwell_s=1.0))


def test_dp_bound_is_below_the_grid_optimum_which_is_below_std(setting, grid, dp):
    bound, _ = dp
    std = evaluate(setting.fields, setting.baseline_sequence.gear[None, :]).fuel_kg[0] * 1000
    assert bound.fuel_g["total"] <= grid.fine.best.fuel_g["total"] <= grid.best.fuel_g["total"] <= std


def test_dp_sequence_respects_every_limit(setting, dp):
    bound, gears = dp
    f = setting.fields
    batch = evaluate(f, gears[None, :])
    assert batch.infeasible[0] == 0
    assert bound.verified_fuel_g == pytest.approx(bound.fuel_g["total"], rel=1e-12)
    up, down = shift_events(gears[None, :], f.standstill)
    ups = np.flatnonzero(up[0])
    geared = f.geared_speed_rad_s[gears[ups], ups] * 60 / (2 * np.pi)
    assert np.all(geared >= 1100 - 1e-6)
    changes = np.flatnonzero((up | down)[0])
    assert np.all(np.diff(changes) >= 10)  # 1.0 s at 10 Hz
    assert np.all(gears[setting.baseline_sequence.declutched] == 0)


# ----------------------------------------------------------------- dossier
def _edit(path, old, new):
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))


def _fails_with(path, capsys, *needles):
    from gsi_assess.cli import main

    out = path.parent / "OUT"
    assert main([str(path), "-o", str(out), "--test-pki", str(path.parent / "test-pki")]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and not out.exists()
    for needle in needles:
        assert needle in err, err


def test_zero_step_is_refused(example_copy, capsys):
    _edit(example_copy, "step_rpm: 50", "step_rpm: 0")
    _fails_with(example_copy, capsys, "search[0].step_rpm", "greater than 0")


def test_empty_range_is_refused(example_copy, capsys):
    _edit(example_copy, "below_rpm: 500\n    above_rpm: 200", "below_rpm: 0\n    above_rpm: 0")
    _fails_with(example_copy, capsys, "search[0]", "search range is empty")


def test_constraints_no_schedule_can_meet_are_explained(example_copy, capsys):
    _edit(example_copy, "min_post_upshift_rpm: 1100", "min_post_upshift_rpm: 4000")
    _fails_with(example_copy, capsys, "search[0]", "no schedule of the grid meets the constraints", "post upshift")


def test_unknown_search_strategy_lists_installed_ones(example_copy, capsys):
    _edit(example_copy, "strategy: dp", "strategy: annealing")
    _fails_with(example_copy, capsys, "search[1].strategy", "grid", "genetic", "dp")


def test_results_hold_chosen_schedule_front_bound_and_gaps(example_outcome):
    r = example_outcome.result
    grid = next(s for s in r.search if s.strategy == "grid")
    bound = next(s for s in r.search if s.strategy == "dp")
    schedules = r.cycles["nedc_automatic"].schedules
    assert schedules["OPT"].origin == "search"
    assert schedules["OPT"].parameters["upshift_kmh"] == grid.best["upshift_kmh"]
    assert schedules["OPT"].fuel_g["total"] == pytest.approx(grid.best["fuel_g"]["total"], rel=1e-12)
    assert grid.proposed == ["OPT"] and bound.proposed == []
    assert grid.distribution == bound.distribution == "gsi-assess"
    assert len(grid.pareto) > 1
    assert r.cycles["nedc_automatic"].dp_bound_g["total"] == bound.fuel_g["total"]
    for s in schedules.values():
        assert s.optimality_gap_pct >= 0
