"""Built-in search strategies: ``grid``, ``genetic`` (NSGA-II), ``dp`` (a fuel bound) and ``gsi_logic``.

Each returns its result block and the schedules it proposes, resolved by the
pipeline through the registry like any dossier schedule:

* ``grid`` proposes its optimum over the study's discretisation (``best``; the
  fine grid's exact optimum is reported in ``fine.best`` and not proposed, so
  OPT stays the study's schedule) as a ``speed_thresholds`` schedule named
  ``chosen_name``;
* ``genetic`` proposes its lowest-fuel viable schedule (``best``) the same way;
* ``dp`` proposes nothing and gives the fuel bound every schedule's
  optimality gap is measured against;
* ``gsi_logic`` proposes its best calibration as a ``gsi_logic`` schedule.
"""

from __future__ import annotations

from gsi_assess import hookimpl
from gsi_assess.builtins import described
from gsi_assess.contract import FuelBound, ProposedSchedule, SearchOutcome, SearchStrategySpec

_DESCRIBED = described(__name__, "search_strategy")


def _threshold_proposal(params, best) -> tuple[ProposedSchedule, ...]:
    """The search's best upshift speeds as a speed-threshold schedule keeping the baseline's de-clutch points."""
    if best is None:
        return ()
    return (ProposedSchedule(params.chosen_name, "speed_thresholds",
                             {"upshift_kmh": list(best.upshift_kmh), "hysteresis_kmh": params.hysteresis_kmh,
                              "declutch": "baseline"}),)


def _grid(setting, params, context) -> SearchOutcome:
    from gsi_assess.search.grid import run_grid

    result = run_grid(setting, params, context.field)
    return SearchOutcome(result, _threshold_proposal(params, result.best))


def _genetic(setting, params, context) -> SearchOutcome:
    from gsi_assess.search.genetic import run_genetic

    result = run_genetic(setting, params, context.field)
    return SearchOutcome(result, _threshold_proposal(params, result.best))


def _dp(setting, params, context) -> SearchOutcome:
    from gsi_assess.search.dp import run_dp

    result, gears = run_dp(setting, params, context.field)
    return SearchOutcome(result, bound=FuelBound(fuel_g=result.fuel_g, gear=gears))


def _gsi(setting, params, context) -> SearchOutcome:
    from gsi_assess.search.gsi_search import run_gsi_search

    result = run_gsi_search(setting, params, context.field)
    best = result.best
    proposals = () if best is None else (ProposedSchedule(
        params.chosen_name, "gsi_logic",
        {"min_reserve_Nm": best.min_reserve_Nm, "min_upshift_rpm": best.min_upshift_rpm, "dwell_s": best.dwell_s}),)
    return SearchOutcome(result, proposals)


@hookimpl
def gsi_assess_search_strategies():
    from gsi_assess.search.dp import DpParams
    from gsi_assess.search.genetic import GeneticParams
    from gsi_assess.search.grid import GridParams
    from gsi_assess.search.gsi_search import GsiSearchParams, GsiSearchResult
    from gsi_assess.search.outcome import DpBoundResult, GeneticSearchResult, GridSearchResult

    return [
        SearchStrategySpec("grid", GridParams, GridSearchResult, _grid, _DESCRIBED["grid"]),
        SearchStrategySpec("genetic", GeneticParams, GeneticSearchResult, _genetic, _DESCRIBED["genetic"]),
        SearchStrategySpec("dp", DpParams, DpBoundResult, _dp, _DESCRIBED["dp"]),
        SearchStrategySpec("gsi_logic", GsiSearchParams, GsiSearchResult, _gsi, _DESCRIBED["gsi_logic"]),
    ]
