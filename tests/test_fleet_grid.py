"""The grid search on Dask: identical to the single-process ``run_grid`` (counts, best, Pareto front, fine grid)."""

from __future__ import annotations

import numpy as np
import pytest

STUDY_CENTER_KMH = [15.1, 32.7, 50.1, 68.5]


@pytest.fixture(scope="module")
def setting(nedc_search_setting):
    return nedc_search_setting


@pytest.fixture(scope="module")
def client():
    from gsi_assess.fleet.cluster import dask_client

    with dask_client(workers=2) as c:  # worker processes: the shared tables really travel
        yield c


def _with(setting, **changes):
    from dataclasses import replace

    return replace(setting, **changes)


def test_distributed_grid_equals_run_grid_on_the_study_grid(setting, client):
    from gsi_assess.fleet.grid import DaskBlockMapper, run_grid_distributed
    from gsi_assess.search.grid import GridParams, run_grid

    params = GridParams(center_kmh=STUDY_CENTER_KMH, fine_step_kmh=0.1)
    reference = run_grid(setting, params)
    mapper = DaskBlockMapper(client)
    result = run_grid_distributed(setting, params, map_blocks=mapper, block_size=4096)  # 13 blocks
    assert result.model_dump() == reference.model_dump()
    assert result.candidates == 50625 and result.viable == reference.viable
    assert result.best == reference.best and result.pareto == reference.pareto
    assert mapper.scatters == 1  # the tables went out once, not once per block


def test_distributed_grid_equals_run_grid_with_a_torque_reserve_limit(setting, client):
    from gsi_assess.fleet.grid import run_grid_distributed
    from gsi_assess.search.grid import GridParams, run_grid

    s = _with(setting, min_torque_reserve_nm=15.0)
    params = GridParams(center_kmh=STUDY_CENTER_KMH, step_rpm=40, below_rpm=600, above_rpm=280, fine_step_kmh=None)
    reference = run_grid(s, params)
    assert reference.rejected["torque_reserve"] > 0
    assert run_grid_distributed(s, params, client, block_size=20_000).model_dump() == reference.model_dump()
    assert run_grid_distributed(s, params, client).model_dump() == reference.model_dump()  # automatic blocks


@pytest.mark.parametrize("block_size", [1, 777, 50625, 1 << 20])
def test_any_block_size_gives_the_same_result_in_process(setting, block_size):
    from gsi_assess.fleet.grid import run_grid_distributed, serial_map_blocks
    from gsi_assess.search.grid import GridParams, run_grid

    params = GridParams(center_kmh=STUDY_CENTER_KMH, step_rpm=100, fine_step_kmh=None)  # 8⁴ schedules
    reference = run_grid(setting, params)
    got = run_grid_distributed(setting, params, map_blocks=serial_map_blocks, block_size=block_size)
    assert got.model_dump() == reference.model_dump()


def test_reduce_block_keeps_what_the_result_needs(setting):
    from gsi_assess.fleet.grid import reduce_block, screen_block
    from gsi_assess.search.grid import GridParams, _center, grid_candidates, reserve_pair_tables
    from gsi_assess.search.pareto import pareto_indices

    params = GridParams(center_kmh=STUDY_CENTER_KMH)
    problem = setting.problem(params.hysteresis_kmh)
    center, _ = _center(setting, params, "search")
    candidates = grid_candidates(setting, params, center)
    tables = [problem.tables(k, c) for k, c in enumerate(candidates)]
    pair = reserve_pair_tables(problem, candidates)
    shared = (problem, tables, pair, candidates, problem.hysteresis_m_s, setting.min_post_upshift_rad_s, None)
    flat = np.arange(0, 50625)
    full = screen_block(*shared, flat)
    small = reduce_block(*shared, flat)
    assert full["viable"] == small["viable"] > 1000 and full["rejected"] == small["rejected"]
    assert len(small["index"]) < full["viable"] / 10
    front = full["index"][pareto_indices(full["fuel"].sum(axis=1), full["reserve"])]
    assert set(front) <= set(small["index"])
    assert np.all(np.diff(small["index"]) > 0)  # survivors keep their order


def test_mapper_yields_in_order_and_cleans_up_when_stopped_early(client):
    from gsi_assess.fleet.grid import DaskBlockMapper

    def block_sum(offset, flat):
        return offset + int(flat.sum())

    mapper = DaskBlockMapper(client, max_in_flight=3)
    spans = [(i * 10, i * 10 + 10) for i in range(12)]
    assert list(mapper(block_sum, (1000,), spans)) == [1000 + sum(range(a, b)) for a, b in spans]
    gen = mapper(block_sum, (0,), spans)
    assert next(gen) == sum(range(10))
    gen.close()  # cancels the outstanding blocks, releases the scattered data
    assert list(mapper(block_sum, (0,), [])) == []
    assert mapper.scatters == 2


def test_distributed_genetic_equals_the_single_process_run(setting, client):
    from gsi_assess.fleet.grid import DaskBlockMapper
    from gsi_assess.search.genetic import GeneticParams, run_genetic
    from gsi_assess.search.grid import serial_map_blocks

    params = GeneticParams(center_kmh=STUDY_CENTER_KMH, seed=5, population=24, generations=6)
    reference = run_genetic(setting, params)
    assert run_genetic(setting, params, map_blocks=serial_map_blocks, batch=5) == reference
    assert run_genetic(setting, params, map_blocks=DaskBlockMapper(client), batch=8) == reference
