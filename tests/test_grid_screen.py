"""The grid's block screening (head terms added to whole tail tables) against the plain per-schedule
evaluation of every schedule in the block (``evaluate_block``): the same counts and the same numbers, bit
for bit."""

from __future__ import annotations

import numpy as np
import pytest

from gsi_assess.search.common import rising
from gsi_assess.search.grid import (
    GridParams,
    evaluate_block,
    grid_candidates,
    reserve_pair_tables,
    screen_block,
)

STUDY_CENTER = [15.1, 32.7, 50.1, 68.5]


def reference_screen(problem, tables, pair, candidates, h, limit_post, limit_reserve, flat):
    """Evaluate every schedule of ``flat`` on its own and test each constraint."""
    block = evaluate_block(problem, tables, pair, candidates, flat)
    ok_rising = rising(block["upshift_m_s"], h)
    ok_post = block["post"] >= limit_post - 1e-9
    ok_feasible = block["infeasible"] == 0
    ok_reserve = np.ones(len(flat), bool) if limit_reserve is None else block["min_reserve"] >= limit_reserve
    ok = ok_rising & ok_post & ok_feasible & ok_reserve
    return {
        "rejected": {"not_rising": int((~ok_rising).sum()), "post_upshift_speed": int((~ok_post).sum()),
                     "infeasible_samples": int((~ok_feasible).sum()), "torque_reserve": int((~ok_reserve).sum())},
        "viable": int(ok.sum()), "index": flat[ok], "fuel": block["fuel"][ok], "reserve": block["mean_reserve"][ok],
        "post": block["post"][ok], "minres": block["min_reserve"][ok],
    }


@pytest.fixture(scope="module")
def shared(nedc_search_setting):
    s = nedc_search_setting
    params = GridParams(center_kmh=STUDY_CENTER, step_rpm=40)  # 18 candidates per gear
    problem = s.problem(params.hysteresis_kmh)
    candidates = grid_candidates(s, params, STUDY_CENTER)
    tables = [problem.tables(k, c) for k, c in enumerate(candidates)]
    pair = reserve_pair_tables(problem, candidates)
    return problem, tables, pair, candidates, problem.hysteresis_m_s, s.min_post_upshift_rad_s


@pytest.mark.parametrize("limit_reserve", [None, 30.0])
@pytest.mark.parametrize("span", [(0, 104_976), (0, 1), (5_000, 5_777), (17, 40_000), (60_000, 104_976)])
def test_block_screening_equals_the_per_schedule_evaluation(shared, limit_reserve, span):
    problem, tables, pair, candidates, h, limit_post = shared
    flat = np.arange(*span)
    got = screen_block(problem, tables, pair, candidates, h, limit_post, limit_reserve, flat)
    want = reference_screen(problem, tables, pair, candidates, h, limit_post, limit_reserve, flat)
    assert got["rejected"] == want["rejected"] and got["viable"] == want["viable"]
    for key in ("index", "fuel", "reserve", "post", "minres"):
        assert np.array_equal(got[key], want[key]), key  # exact: the same additions in the same order


def test_screening_finds_viable_schedules_and_rejects_some_for_each_reason(shared):
    problem, tables, pair, candidates, h, limit_post = shared
    got = screen_block(problem, tables, pair, candidates, h, limit_post, 30.0, np.arange(104_976))
    assert got["viable"] > 1000 and all(v > 0 for v in got["rejected"].values())
