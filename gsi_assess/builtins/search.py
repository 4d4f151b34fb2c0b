"""Built-in search strategies: ``grid``, ``genetic`` (NSGA-II) and the ``dp`` bound."""

from __future__ import annotations

from gsi_assess import hookimpl
from gsi_assess.specs import SearchStrategySpec


def _grid(setting, params, field):
    from gsi_assess.search.grid import run_grid

    return run_grid(setting, params, field), None


def _genetic(setting, params, field):
    from gsi_assess.search.genetic import run_genetic

    return run_genetic(setting, params, field), None


def _dp(setting, params, field):
    from gsi_assess.search.dp import run_dp

    return run_dp(setting, params, field)


def _gsi(setting, params, field):
    from gsi_assess.search.gsi_search import run_gsi_search

    return run_gsi_search(setting, params, field), None


@hookimpl
def gsi_assess_search_strategies():
    from gsi_assess.search.dp import DpParams
    from gsi_assess.search.genetic import GeneticParams
    from gsi_assess.search.grid import GridParams
    from gsi_assess.search.gsi_search import GsiSearchParams

    return [
        SearchStrategySpec("grid", GridParams, _grid, "exhaustive grid of upshift points (the study's), plus the "
                                                      "exact optimum of a fine grid"),
        SearchStrategySpec("genetic", GeneticParams, _genetic, "multi-objective NSGA-II (pymoo) over continuous "
                                                               "upshift speeds"),
        SearchStrategySpec("dp", DpParams, _dp, "dynamic-programming lower bound on fuel over all gear sequences"),
        SearchStrategySpec("gsi_logic", GsiSearchParams, _gsi, "grid over the GSI logic's parameters: outputs a "
                                                              "GSI calibration"),
    ]
