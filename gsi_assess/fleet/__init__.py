"""Fleet assessment at scale on Dask distributed (issue 8).

* :func:`run_batch` (``gsi-assess batch``): many dossiers, one Dask task each, with a summary
  table (CSV, Parquet) and an HTML fleet report (:func:`render_fleet_html`); re-runs skip
  dossiers that are up to date.
* :func:`load_fleet_file` / :func:`collect_inputs`: the fleet file format and batch inputs.
* :func:`run_grid_distributed` and :class:`DaskBlockMapper`: a grid search's blocks evaluated on a
  Dask client, with results identical to :func:`gsi_assess.search.grid.run_grid`.
* :func:`dask_client`: a ``LocalCluster`` client (one worker process per core) or one connected to
  an existing scheduler.

Names are imported on first use, so ``import gsi_assess.fleet`` does not import Dask.
"""

from __future__ import annotations

from gsi_assess.lazy import lazy_exports

_EXPORTS = {
    "run_batch": "batch", "BatchOutcome": "batch", "DossierOutcome": "batch", "build_summary": "batch",
    "write_fleet_outputs": "batch",
    "FleetFile": "fleetfile", "FleetEntry": "fleetfile", "BatchInput": "fleetfile", "BatchItem": "fleetfile",
    "load_fleet_file": "fleetfile", "collect_inputs": "fleetfile",
    "FleetSummary": "summary", "CycleStats": "summary", "summary_dataframe": "summary",
    "render_fleet_html": "report",
    "assess_dossier": "tasks", "DossierTask": "tasks", "summary_rows": "tasks",
    "dask_client": "cluster",
    "DaskBlockMapper": "grid", "run_grid_distributed": "grid", "screen_block": "grid",
}

__all__ = sorted(_EXPORTS)

__getattr__ = lazy_exports(__name__, _EXPORTS)
