"""The Python API: run a dossier from a notebook or a script, and get its results as tidy tables.

::

    import gsi_assess as gsi

    results = gsi.run("examples/berlingo/dossier.yaml")       # computes; writes nothing by default
    results.result.gsi_schedule                                 # the typed AssessmentResult
    table = results.schedules()                                 # cycle × schedule × phase
    table.query("phase == 'total'")[["schedule", "fuel_g", "co2_g_km", "saving_pct"]]

    gsi.read_results("gsi-out/results.json").schedules()        # the same tables from a results.json

Tables are pandas DataFrames in long ("tidy") form, one observation per row; every numeric column
name ends with its unit like the fields of results.json (``fuel_g``, ``co2_g_km``, ``saving_pct``).
A run keeps full precision; results.json holds the same numbers at the precision of
:mod:`gsi_assess.precision`, so ``results.schedules().round(...)`` — or :meth:`Results.schedules`
of :func:`read_results` — equals the file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .errors import UserError
from .progress import SILENT

if TYPE_CHECKING:  # pandas is imported when a table is asked for
    import pandas as pd

    from .results import AssessmentResult

__all__ = ["Assessment", "Results", "load", "read_results", "run"]

SCHEDULE_COLUMNS = (
    "cycle", "schedule", "strategy", "origin", "is_baseline", "phase", "phase_kind", "distance_km",
    "fuel_g", "fuel_l_per_100km", "co2_g_km", "saving_pct", "co2_saving_g_km",
    "fuel_low_g", "fuel_high_g", "saving_low_pct", "saving_high_pct",
    "feasible", "meets_constraints",
)
"""Columns of :meth:`Results.schedules`, in order."""


@dataclass
class Assessment:
    """A dossier read, validated and resolved (every plugin and file found), ready to run."""

    path: Path
    plan: Any = field(repr=False)
    """The pipeline's resolved plan (its contents are not part of the API)."""

    @property
    def dossier(self):
        """The validated dossier (:class:`gsi_assess.dossier.Dossier`)."""
        return self.plan.loaded.dossier

    def run(self, *, progress=None) -> "Results":
        """Compute the assessment (nothing is written); ``progress`` defaults to the one given to :func:`load`."""
        from .pipeline import compute

        if progress is not None:
            self.plan.context.progress = progress
        computation = compute(self.plan)
        return Results(result=computation.result, artefacts=computation.cycles)


def load(dossier: str | Path, *, registry=None, progress=SILENT) -> Assessment:
    """Read and resolve ``dossier`` without computing: the same checks as ``gsi-assess validate``.

    :raises UserError: for a bad dossier, with the file, field and line.
    """
    from .dossier import load_dossier
    from .pipeline import resolve
    from .plugins import build_registry

    loaded = load_dossier(dossier)
    plan = resolve(loaded, registry or build_registry(), progress=progress)
    return Assessment(path=loaded.path, plan=plan)


def run(dossier: str | Path, *, outdir: str | Path | None = None, write: bool = False, settings=None,
        registry=None, progress=SILENT) -> "Results":
    """Run the assessment ``dossier`` describes.

    :param write: also write the dossier's reports (results.json, report.html, report.pdf as its
        ``outputs.writers`` ask) into ``outdir`` (default ``gsi-out/`` beside the dossier), as the
        command line does; a signed PDF needs the authority's ``settings``.
    :param progress: a :class:`gsi_assess.progress.Reporter`, e.g. ``ConsoleReporter()`` for bars.
    """
    from .pipeline import run_assessment

    outcome = run_assessment(dossier, outdir=outdir, registry=registry, write=write or outdir is not None,
                             settings=settings, progress=progress)
    return Results(result=outcome.result, artefacts=outcome.artefacts, files=list(outcome.files))


def read_results(path: str | Path) -> "Results":
    """The results of an earlier run, from its results.json (per-sample traces are not in the file)."""
    import json

    from .results import AssessmentResult

    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise UserError(f"cannot read results: {exc}", file=path) from None
    if not isinstance(data, dict) or data.get("format") != "gsi-assess-results":
        raise UserError("not a gsi-assess results.json (format is not 'gsi-assess-results')", file=path,
                        field="format")
    return Results(result=AssessmentResult.model_validate(data), artefacts=None, source=path)


@dataclass
class Results:
    """An assessment's results: the typed :attr:`result` and tables of it."""

    result: "AssessmentResult"
    """Everything results.json holds, typed (:mod:`gsi_assess.results`)."""
    artefacts: dict | None = field(default=None, repr=False)
    """Per-cycle simulation data of a run (None when read from a file)."""
    files: list[Path] = field(default_factory=list)
    """Files written, if the run wrote any."""
    source: Path | None = None
    """The results.json these results were read from, if any."""

    def to_json(self) -> str:
        """The results.json text of these results (rounded as the file is)."""
        from .report.json_report import results_json

        return results_json(self.result)

    # ----------------------------------------------------------------- tables
    def schedules(self) -> "pd.DataFrame":
        """One row per cycle × schedule × phase (each phase of the cycle, then ``total``).

        Columns (:data:`SCHEDULE_COLUMNS`): fuel [g], l/100 km, g CO₂/km, the saving against the
        cycle's baseline [%] and in g CO₂/km, the interval on fuel and saving where the model has
        one (NaN otherwise), the phase's distance [km] and kind (urban, rural, motorway, or
        ``total``), and whether the schedule is feasible and within the constraints.
        """
        import pandas as pd

        rows = []
        for key, cycle in self.result.cycles.items():
            distance = {p.name: p.distance_km for p in cycle.phases} | {"total": cycle.distance_km}
            kinds = {p.name: p.kind for p in cycle.phases} | {"total": "total"}
            for name, s in cycle.schedules.items():
                u = s.uncertainty
                for phase in [p.name for p in cycle.phases] + ["total"]:
                    rows.append({
                        "cycle": key, "schedule": name, "strategy": s.strategy, "origin": s.origin,
                        "is_baseline": name == cycle.baseline, "phase": phase, "phase_kind": kinds[phase],
                        "distance_km": distance[phase],
                        "fuel_g": s.fuel_g[phase], "fuel_l_per_100km": s.fuel_l_per_100km[phase],
                        "co2_g_km": s.co2_g_km[phase], "saving_pct": s.saving_pct[phase],
                        "co2_saving_g_km": s.co2_saving_g_km[phase],
                        "fuel_low_g": _end(u, "fuel_g", phase, "low"), "fuel_high_g": _end(u, "fuel_g", phase, "high"),
                        "saving_low_pct": _end(u, "saving_pct", phase, "low"),
                        "saving_high_pct": _end(u, "saving_pct", phase, "high"),
                        "feasible": s.feasible, "meets_constraints": s.meets_constraints,
                    })
        return pd.DataFrame(rows, columns=list(SCHEDULE_COLUMNS))

    def traces(self, cycle: str | None = None, schedules: list[str] | None = None) -> "pd.DataFrame":
        """Per-sample traces of a run: one row per cycle × schedule × interval.

        Columns: time at the start of the interval [s], road speed [km/h], tractive force [N], gear
        (0 = none engaged), engine speed [rpm], net engine torque [N·m], fuel rate [g/s], torque
        reserve [N·m]. ``cycle`` and ``schedules`` narrow it down (default: all).
        """
        import numpy as np
        import pandas as pd

        from .units import G_PER_KG, KMH_PER_M_S, RPM_PER_RAD_S

        if self.artefacts is None:
            raise UserError("per-sample traces exist only for a run, not for results read from a file",
                            file=self.source, hint="use gsi_assess.run(dossier) to get them")
        keys = [cycle] if cycle is not None else list(self.artefacts)
        frames = []
        for key in keys:
            if key not in self.artefacts:
                raise UserError(f"no cycle {key!r} in these results", hint=f"cycles: {', '.join(self.artefacts)}")
            traces = self.artefacts[key].traces
            wanted = schedules if schedules is not None else list(traces)
            for name in wanted:
                if name not in traces:
                    raise UserError(f"no schedule {name!r} on {key}", hint=f"schedules: {', '.join(traces)}")
                t = traces[name]
                frames.append(pd.DataFrame({
                    "cycle": key, "schedule": name,
                    "time_s": t["time_s"], "speed_kmh": t["speed_m_s"] * KMH_PER_M_S, "force_N": t["force_n"],
                    "gear": np.asarray(t["gear"], dtype=int), "engine_speed_rpm": t["engine_speed_rad_s"] * RPM_PER_RAD_S,
                    "torque_Nm": t["torque_nm"], "fuel_rate_g_s": t["fuel_rate_kg_s"] * G_PER_KG,
                    "reserve_Nm": t["reserve_nm"],
                }))
        return pd.concat(frames, ignore_index=True)

    def search(self) -> "pd.DataFrame":
        """The schedules every search reported: one row per search × candidate.

        ``role`` is ``best`` (the search's choice), ``pareto`` (on its fuel–drivability front) or
        ``evaluated`` (every calibration a GSI-logic search tried); ``upshift_kmh`` lists the
        upshift speeds into gears 2…G [km/h] where the candidate is a speed-threshold schedule.
        Columns that a strategy does not report are NaN.
        """
        import pandas as pd

        rows = []
        for i, block in enumerate(self.result.search):
            data = block.model_dump(mode="json")
            strategy = data.get("strategy")
            for role in ("best", "pareto", "evaluated"):
                found = data.get(role)
                items = found if isinstance(found, list) else ([found] if isinstance(found, dict) else [])
                for item in items:
                    row = {"search": i, "strategy": strategy, "cycle": data.get("cycle"), "role": role}
                    for name, value in item.items():
                        if name == "fuel_g" and isinstance(value, dict):
                            row.update({f"fuel_{phase}_g": v for phase, v in value.items()})
                        elif not isinstance(value, dict):
                            row[name] = value
                    rows.append(row)
        frame = pd.DataFrame(rows)
        return frame.rename(columns={"fuel_total_g": "fuel_g"})

    def pareto(self) -> "pd.DataFrame":
        """The fuel–drivability Pareto front of every search that has one (:meth:`search` rows with role ``pareto``)."""
        table = self.search()
        return table[table["role"] == "pareto"].reset_index(drop=True) if len(table) else table

    def measured(self) -> "pd.DataFrame":
        """Statistics of the measured Type 1 tests: one row per start × phase × schedule.

        Columns as in results.json's ``measurements`` (n, mean, SD, CV, SEM, saving with its
        confidence interval as ``saving_ci_low_pct``/``saving_ci_high_pct``, p-value, CO₂); empty
        when the dossier has no measurements.
        """
        import pandas as pd

        rows = []
        for start, phases in (self.result.measurements or {}).items():
            for phase, by_schedule in phases.items():
                for name, stats in by_schedule.items():
                    row = {"start": start, "phase": phase, "schedule": name}
                    data = stats.model_dump(mode="json")
                    ci = data.pop("saving_ci_pct")
                    row.update(data)
                    row["saving_ci_low_pct"], row["saving_ci_high_pct"] = (ci if ci else (math.nan, math.nan))
                    rows.append(row)
        return pd.DataFrame(rows)


def _end(uncertainty, quantity: str, phase: str, end: str) -> float:
    if uncertainty is None:
        return math.nan
    interval = getattr(uncertainty, quantity).get(phase)
    return math.nan if interval is None else getattr(interval, end)
