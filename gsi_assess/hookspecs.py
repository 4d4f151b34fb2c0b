"""Every hook gsi-assess calls, grouped by the pipeline phase that uses it.

A plugin is any module or object with functions named like these hooks,
marked ``@gsi_assess.hookimpl``. Built-in cycles, models, strategies and
writers are plugins of exactly this kind (``gsi_assess.builtins.*``); a third
party registers under the entry-point group ``gsi_assess``::

    [project.entry-points.gsi_assess]
    my_vehicles = "my_package.plugin"

Every hook here collects contributions: each implementation returns a list of
*spec* objects (:mod:`gsi_assess.specs`), and the registry merges them by
name. Implementations may ignore hooks they have nothing for.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import pluggy

from . import PROJECT_NAME

if TYPE_CHECKING:
    from .specs import (
        CycleSpec,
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

    Called once when the registry is built (for ``gsi-assess cycle``,
    ``plugins`` and every assessment). Loading the trace itself is deferred
    to :attr:`CycleSpec.load`, so offering many cycles costs nothing.

    :returns: one :class:`~gsi_assess.specs.CycleSpec` per cycle.
    """


@hookspec
def gsi_assess_vehicles() -> list["VehicleSpec"]:
    """Vehicles this plugin provides, for dossiers that name a vehicle instead
    of describing it inline (``vehicle: berlingo``).

    Called once when the registry is built.

    :returns: one :class:`~gsi_assess.specs.VehicleSpec` per vehicle; its
        ``load()`` returns the vehicle (and optionally model) sections in the
        dossier's own format, so they are validated exactly like inline ones.
    """


# --------------------------------------------------------------------------
# Model: how fuel rate follows from road speed and tractive force
# --------------------------------------------------------------------------
@hookspec
def gsi_assess_vehicle_models() -> list["ModelBackendSpec"]:
    """Vehicle-model backends (e.g. ``quadratic``, ``lookup``).

    Called once when the registry is built; the dossier's ``model.backend``
    selects one, whose ``params_model`` validates the rest of the section and
    whose ``build(params, vehicle, base_dir)`` returns a
    :class:`~gsi_assess.models.base.VehicleModel`.

    :returns: one :class:`~gsi_assess.specs.ModelBackendSpec` per backend.
    """


# --------------------------------------------------------------------------
# Schedules: which gear drives each interval
# --------------------------------------------------------------------------
@hookspec
def gsi_assess_shift_strategies() -> list["ShiftStrategySpec"]:
    """Shift strategies (e.g. ``r83``, ``speed_thresholds``).

    Called once when the registry is built; each dossier schedule names one
    in ``strategy``. Its ``params_model`` validates the schedule entry and its
    ``build(params, context)`` returns a schedule object with
    ``gears(cycle, context)`` and ``describe()``.

    :returns: one :class:`~gsi_assess.specs.ShiftStrategySpec` per strategy.
    """


@hookspec
def gsi_assess_search_strategies() -> list["SearchStrategySpec"]:
    """Strategies that search for the best schedule (e.g. ``grid``).

    Called once when the registry is built; the dossier's ``search.strategy``
    selects one.

    :returns: one :class:`~gsi_assess.specs.SearchStrategySpec` per strategy.
    """


# --------------------------------------------------------------------------
# Outputs
# --------------------------------------------------------------------------
@hookspec
def gsi_assess_report_writers() -> list["ReportWriterSpec"]:
    """Report writers (e.g. ``json``, ``html``).

    Called once when the registry is built; the dossier's ``outputs.writers``
    lists the ones to run. Each ``write(result, staging_dir, context)`` writes
    its files into a staging directory; the pipeline moves them into place only
    when every writer has succeeded, so a failure leaves nothing behind.

    :returns: one :class:`~gsi_assess.specs.ReportWriterSpec` per writer.
    """
