"""gsi-assess: how much fuel and CO2 does a gear shift indicator save?

The public API is what ``__all__`` lists:

* running assessments: :func:`run`, :func:`load` and :func:`read_results` (:mod:`gsi_assess.api`),
  whose :class:`Results` hold the typed results (:mod:`gsi_assess.results`) and give them as pandas
  DataFrames;
* writing plugins: the ``hookimpl`` marker and the plugin contract (:mod:`gsi_assess.contract`: the
  spec of each kind and what it receives and returns), the types plugins build or receive
  (``DriveCycle``, ``Phase``, ``GearSequence``, ``RunContext``, ``ParamsModel``, ...), package resources
  (:func:`plugin_resource`) and the kernel functions a strategy computes with (:func:`evaluate`
  simulates many gear sequences at once, :func:`threshold_gears` and :func:`declutch_points` build
  them); ``docs/plugins.md`` is the guide.

Everything else may move between versions. Names are imported on first use, so ``import gsi_assess``
stays cheap.
"""

from importlib.metadata import PackageNotFoundError
from typing import TYPE_CHECKING

import pluggy

PROJECT_NAME = "gsi_assess"
"""Name of the pluggy project and of the entry-point group plugins register under."""

hookimpl = pluggy.HookimplMarker(PROJECT_NAME)
"""Marker for hook implementations: ``@gsi_assess.hookimpl``."""

try:
    from .distributions import installed_version as _installed_version

    __version__ = _installed_version("gsi-assess")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0.0.0+source"

from .lazy import lazy_exports  # noqa: E402 - after the names the submodules import from here

_EXPORTS = {
    # running assessments
    "Assessment": "api", "Results": "api", "load": "api", "read_results": "api", "run": "api",
    # the plugin contract
    "CycleSpec": "contract", "VehicleSpec": "contract", "ModelBackendSpec": "contract",
    "ShiftStrategySpec": "contract", "SearchStrategySpec": "contract", "ReportWriterSpec": "contract",
    "Schedule": "contract", "SearchParams": "contract", "SearchOutcome": "contract",
    "ProposedSchedule": "contract", "FuelBound": "contract", "ReportInput": "contract", "RunCache": "contract",
    "InputSource": "contract", "CycleData": "contract", "SearchReport": "contract", "SpecError": "contract",
    "KINDS": "contract", "DriverModelSpec": "contract", "DriverModel": "contract",
    # what plugins build or receive
    "DriveCycle": "cycle", "Phase": "cycle", "GearSequence": "shifting", "NotApplicable": "shifting",
    "VehicleModel": "models.base", "Vehicle": "vehicle", "RunContext": "context",
    "SearchSetting": "search.common", "UserError": "errors",
    "PluginResource": "resources", "plugin_resource": "resources",
    "ParamsModel": "params", "WorkItem": "workload", "AdviceSituation": "driver.situation",
    # what plugins compute with
    "evaluate": "simulate", "threshold_gears": "shifting", "declutch_points": "shifting",
    # results
    "AssessmentResult": "results",
}
"""Public name → module of the package that defines it."""

__all__ = [
    "PROJECT_NAME", "__version__", "hookimpl",
    "Assessment", "Results", "load", "read_results", "run",
    "CycleSpec", "VehicleSpec", "ModelBackendSpec", "ShiftStrategySpec", "SearchStrategySpec", "ReportWriterSpec",
    "Schedule", "SearchParams", "SearchOutcome", "ProposedSchedule", "FuelBound", "ReportInput", "RunCache",
    "InputSource", "CycleData", "SearchReport", "SpecError", "KINDS", "DriverModelSpec", "DriverModel",
    "DriveCycle", "Phase", "GearSequence", "NotApplicable", "VehicleModel", "Vehicle", "RunContext",
    "SearchSetting", "UserError", "PluginResource", "plugin_resource",
    "ParamsModel", "WorkItem", "AdviceSituation", "evaluate", "threshold_gears", "declutch_points",
    "AssessmentResult",
]

__getattr__ = lazy_exports(__name__, _EXPORTS)


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))


if TYPE_CHECKING:
    from .api import Assessment, Results, load, read_results, run
    from .context import RunContext
    from .contract import (
        KINDS,
        CycleData,
        CycleSpec,
        DriverModel,
        DriverModelSpec,
        FuelBound,
        InputSource,
        ModelBackendSpec,
        ProposedSchedule,
        ReportInput,
        ReportWriterSpec,
        RunCache,
        Schedule,
        SearchOutcome,
        SearchParams,
        SearchReport,
        SearchStrategySpec,
        ShiftStrategySpec,
        SpecError,
        VehicleSpec,
    )
    from .cycle import DriveCycle, Phase
    from .driver.situation import AdviceSituation
    from .errors import UserError
    from .models.base import VehicleModel
    from .params import ParamsModel
    from .resources import PluginResource, plugin_resource
    from .results import AssessmentResult
    from .search.common import SearchSetting
    from .shifting import GearSequence, NotApplicable, declutch_points, threshold_gears
    from .simulate import evaluate
    from .vehicle import Vehicle
    from .workload import WorkItem
