"""Every hook gsi-assess calls, grouped by the pipeline phase that uses it.

A plugin is any module or object with functions named like these hooks,
marked ``@gsi_assess.hookimpl``. Built-in cycles, models, strategies and
writers are plugins of exactly this kind (``gsi_assess.builtins.*``); a third
party registers under the entry-point group ``gsi_assess``::

    [project.entry-points.gsi_assess]
    my_vehicles = "my_package.plugin"

Every hook collects contributions: each implementation returns a **list** of
spec objects of one kind (:mod:`gsi_assess.contract`, which documents what each
kind receives and returns), and the registry merges them by name. Hooks take
no arguments; implementations may leave out hooks they have nothing for.

Every hook is called once per process, when the registry is built (for
``gsi-assess plugins``, ``cycle``, ``schema`` and every assessment); the
callables inside the specs run only when a dossier uses them. A hook that
raises or returns anything but a list of valid specs gets its plugin skipped,
with a warning naming it (:mod:`gsi_assess.plugins`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import pluggy

from . import PROJECT_NAME

if TYPE_CHECKING:
    from .contract import (
        CycleSpec,
        DriverModelSpec,
        ModelBackendSpec,
        ReportWriterSpec,
        SearchStrategySpec,
        ShiftStrategySpec,
        VehicleSpec,
    )

hookspec = pluggy.HookspecMarker(PROJECT_NAME)


# --------------------------------------------------------------------------
# Inputs: what an assessment can be run on
# --------------------------------------------------------------------------
@hookspec
def gsi_assess_cycles() -> list["CycleSpec"]:
    """Drive cycles this plugin provides.

    Called once when the registry is built. Loading the trace itself is deferred
    to :attr:`CycleSpec.load <gsi_assess.contract.CycleSpec>` (or ``read_file``
    for a cycle read from a file the dossier names), so offering many cycles
    costs nothing.

    :returns: one :class:`~gsi_assess.contract.CycleSpec` per cycle.
    """


@hookspec
def gsi_assess_vehicles() -> list["VehicleSpec"]:
    """Vehicles this plugin provides, for dossiers that name a vehicle instead
    of describing it inline (``vehicle: berlingo``).

    Called once when the registry is built.

    :returns: one :class:`~gsi_assess.contract.VehicleSpec` per vehicle; its
        ``load()`` returns the vehicle (and optionally model) sections in the
        dossier's own format, so they are validated exactly like inline ones;
        relative files in them are resources of the plugin's package.
    """


# --------------------------------------------------------------------------
# Model: how fuel rate follows from road speed and tractive force
# --------------------------------------------------------------------------
@hookspec
def gsi_assess_vehicle_models() -> list["ModelBackendSpec"]:
    """Vehicle-model backends (e.g. ``quadratic``, ``lookup``).

    Called once when the registry is built; the dossier's ``model.backend``
    selects one, whose ``params_model`` validates the rest of the section and
    whose ``build(params, vehicle, context)`` returns a
    :class:`~gsi_assess.models.base.VehicleModel`.

    :returns: one :class:`~gsi_assess.contract.ModelBackendSpec` per backend.
    """


# --------------------------------------------------------------------------
# Schedules: which gear drives each interval
# --------------------------------------------------------------------------
@hookspec
def gsi_assess_shift_strategies() -> list["ShiftStrategySpec"]:
    """Shift strategies (e.g. ``r83``, ``speed_thresholds``).

    Called once when the registry is built; each dossier schedule (and each
    schedule a search proposes) names one in ``strategy``. Its
    ``params_model`` validates the entry and its ``build(params, context)``
    returns a :class:`~gsi_assess.contract.Schedule` with
    ``gears(cycle, context)`` and ``describe()``.

    :returns: one :class:`~gsi_assess.contract.ShiftStrategySpec` per strategy.
    """


@hookspec
def gsi_assess_search_strategies() -> list["SearchStrategySpec"]:
    """Strategies that search for good schedules (e.g. ``grid``).

    Called once when the registry is built; each dossier ``search[i].strategy``
    selects one, whose ``run(setting, params, context)`` returns a
    :class:`~gsi_assess.contract.SearchOutcome`: its own result block (carried
    in results.json) and the schedules it proposes (simulated on every cycle).

    :returns: one :class:`~gsi_assess.contract.SearchStrategySpec` per strategy.
    """


# --------------------------------------------------------------------------
# Driver response: what real drivers do with the advice
# --------------------------------------------------------------------------
@hookspec
def gsi_assess_driver_models() -> list["DriverModelSpec"]:
    """Driver models (e.g. ``advice_follower``): how simulated drivers respond to the indicator.

    Called once when the registry is built; the dossier's
    ``driver_response.model`` selects one, whose ``params_model`` validates
    its assumptions and whose ``build(params, context)`` returns a
    :class:`~gsi_assess.contract.DriverModel`. The pipeline simulates its
    drivers on every cycle where the GSI schedule runs.

    :returns: one :class:`~gsi_assess.contract.DriverModelSpec` per model.
    """


# --------------------------------------------------------------------------
# Outputs
# --------------------------------------------------------------------------
@hookspec
def gsi_assess_report_writers() -> list["ReportWriterSpec"]:
    """Report writers (e.g. ``json``, ``html``).

    Called once when the registry is built; the dossier's ``outputs.writers``
    lists the ones to run. Each ``write(report, staging_dir)`` receives a
    :class:`~gsi_assess.contract.ReportInput` and writes its files into a
    staging directory; the pipeline moves them into place only when every
    writer has succeeded, so a failure leaves nothing behind.

    :returns: one :class:`~gsi_assess.contract.ReportWriterSpec` per writer.
    """
