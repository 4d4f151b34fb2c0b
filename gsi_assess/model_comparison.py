"""Other vehicle models run over the same gear sequences: how much do fuel and savings depend on the model?

The assessment's model decides every gear sequence (the dossier's schedules and those its searches
chose); each comparison model then recomputes the per-gear physics of every cycle
(:func:`gsi_assess.simulate.gear_fields`) and evaluates those same sequences. Nothing but the fuel
model differs, so the differences in fuel and saving are the model's alone — e.g. the study's
quadratic surfaces, calibrated from ramp tests, against the measured map they approximate.
"""

from __future__ import annotations

import numpy as np

from .results import ComparedCycle, ComparedSchedule, CycleResult, ModelComparison
from .simulate import evaluate, gear_fields
from .units import G_PER_KG


def compare_models(plan, cycles: dict[str, CycleResult], artefacts: dict) -> list[ModelComparison]:
    """Every comparison model of ``plan`` on every cycle of the assessment (hot starts; see ``not_compared``)."""
    out = []
    for label, backend, model in plan.comparisons:
        compared, skipped = {}, {}
        for key, result in cycles.items():
            if result.start != "hot":
                skipped[key] = "a cold start needs the comparison model's own cold-start model; compared hot only"
                continue
            compared[key] = _compare_cycle(plan.vehicle, model, result, artefacts[key])
        out.append(ModelComparison(label=label, backend=backend, model=model.describe(), cycles=compared,
                                   not_compared=skipped))
    return out


def _compare_cycle(vehicle, model, result: CycleResult, art) -> ComparedCycle:
    names = list(result.schedules)
    gears = np.stack([art.traces[n]["gear"] for n in names])
    batch = evaluate(gear_fields(art.cycle, vehicle, model), gears)
    keys = [p.name for p in result.phases] + ["total"]
    fuel = {n: dict(zip(keys, [*(batch.fuel_kg_by_phase[k] * G_PER_KG), float(batch.fuel_kg[k]) * G_PER_KG]))
            for k, n in enumerate(names)}
    base = fuel[result.baseline]
    schedules = {}
    for n in names:
        own = result.schedules[n]
        saving = {key: (base[key] - fuel[n][key]) / base[key] * 100.0 for key in keys}
        schedules[n] = ComparedSchedule(
            fuel_g={key: float(v) for key, v in fuel[n].items()},
            fuel_difference_pct={key: float((fuel[n][key] - own.fuel_g[key]) / own.fuel_g[key] * 100.0) for key in keys},
            saving_pct={key: float(v) for key, v in saving.items()},
            saving_difference_pct={key: float(saving[key] - own.saving_pct[key]) for key in keys},
        )
    return ComparedCycle(baseline=result.baseline, schedules=schedules)
