"""Cold start against hot start: the cost of one schedule on the NEDC (10 Hz), and of the thermal solve alone.

For the measured-engine example (vehicle plugin ``caddy-tdi``, lookup backend with its cold map),
on the NEDC automatic trace at 10 Hz (11 800 intervals), STD:

* ``hot``: the warm engine's fuel of one schedule from the per-gear physics (``simulate.evaluate``);
* ``cold``: the same plus the cold start (``ColdStartRun.simulate``: the schedule's trace, the cold
  map on it by the kernel's rules, the warm-up in closed form, the blended fuel);
* ``warm_up``: the closed-form thermal solve alone, and ``warm_up_loop`` the plain loop it replaces.

The per-gear physics (``gear_fields``) are shared by hot and cold runs and computed once per cycle
either way; they are timed separately. Repeats are interleaved (hot, cold, hot, cold, …) so the load
of a shared machine falls on both alike; medians and the spread (min–max) are printed as JSON lines.

    python benchmarks/bench_cold_start.py [--repeats 25]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np
from _common import emit

REPO = Path(__file__).resolve().parents[1]
CADDY = REPO / "examples" / "caddy" / "dossier.yaml"


def _timed(fn, repeats_inner: int = 1) -> float:
    start = time.perf_counter()
    for _ in range(repeats_inner):
        fn()
    return (time.perf_counter() - start) / repeats_inner


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=25)
    args = parser.parse_args()

    from gsi_assess.cold_start import prepare_cold_start
    from gsi_assess.dossier import load_dossier
    from gsi_assess.pipeline import prepare_cycle, resolve
    from gsi_assess.plugins import build_registry
    from gsi_assess.simulate import evaluate, gear_fields, trace
    from gsi_assess.thermal import warm_up, warm_up_reference

    plan = resolve(load_dossier(CADDY), build_registry())
    index = next(i for i, (e, _, _) in enumerate(plan.cycles) if e.label == "nedc_cold")
    prepared = prepare_cycle(plan, index)
    fields, std = prepared.fields, prepared.baseline.gear[None, :]
    run = prepare_cold_start(plan, prepared.entry, f"cycles[{index}]", fields, prepared.baseline.gear)
    model = run.model
    inputs = model.heat_inputs(trace(fields, std[0]))
    c = run.conditions

    times = {"hot": [], "cold": [], "warm_up": []}
    for _ in range(args.repeats):
        times["hot"].append(_timed(lambda: evaluate(fields, std), 5))
        times["cold"].append(_timed(lambda: (evaluate(fields, std), run.simulate(fields, std)), 5))
        times["warm_up"].append(_timed(lambda: warm_up(inputs, fields.dt_s, c.soak_temperature_c,
                                                       c.ambient_temperature_c, model.params, model.blend), 5))
    loop = _timed(lambda: warm_up_reference(inputs, fields.dt_s, c.soak_temperature_c, c.ambient_temperature_c,
                                            model.params, model.blend))
    physics = [_timed(lambda: gear_fields(prepared.cycle, plan.vehicle, plan.model)) for _ in range(5)]

    def summary(values: list[float]) -> dict:
        return {"median_ms": round(statistics.median(values) * 1e3, 3), "min_ms": round(min(values) * 1e3, 3),
                "max_ms": round(max(values) * 1e3, 3)}

    for name, values in times.items():
        emit({"bench": "cold_start", "case": name, "schedules": 1, "intervals": int(fields.intervals),
              "repeats": args.repeats, **summary(values)})
    emit({"bench": "cold_start", "case": "warm_up_loop", "intervals": int(fields.intervals), **summary([loop])})
    emit({"bench": "cold_start", "case": "gear_fields (shared by hot and cold)", **summary(physics)})
    ratio = [c_ / h for c_, h in zip(times["cold"], times["hot"])]
    emit({"bench": "cold_start", "case": "cold / hot, per interleaved pair", "median": round(statistics.median(ratio), 2),
          "min": round(min(ratio), 2), "max": round(max(ratio), 2)})
    assert np.isfinite(run.simulate(fields, std)[0]).all()


if __name__ == "__main__":
    main()
