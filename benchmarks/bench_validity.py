"""What the validity domain costs: the per-gear physics with and without the domain masks, and the shares.

The masks are computed once per cycle in ``gear_fields`` (the searches never see them); each reported
schedule then indexes them. Measured on the NEDC automatic trace at 10 Hz for the example's calibrated
quadratic model (leverage domain) and for a lookup map of the plugin's truth engine (grid domain),
with the domain switched on and off alternately in the same process (the machine is shared), and the
median and min–max of ``--repeat`` rounds printed as one JSON line per model:

  {"model": "ramp_calibration", "domain": "data", "gear_fields_s": {...}, "without_domain_s": {...},
   "overhead_pct": ..., "shares_per_schedule_ms": {...}, ...}

Usage: python benchmarks/bench_validity.py [--repeat 15]
Needs the example plugin (gsi-assess-berlingo) installed.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from _common import EXAMPLE_DOSSIER, emit

from gsi_assess.dossier import load_dossier
from gsi_assess.models.lookup import LookupModel, fuel_map_from_function
from gsi_assess.models.validity import UnknownDomain
from gsi_assess.nedc import nedc_automatic, nedc_manual
from gsi_assess.pipeline import resolve
from gsi_assess.plugins import build_registry
from gsi_assess.shifting import standard_sequence
from gsi_assess.simulate import gear_fields
from gsi_assess.validity import domain_shares


class WithoutDomain:
    """The same model, declaring no domain: gear_fields then skips the masks (they are left False)."""

    def __init__(self, model):
        self._model = model
        self.backend = model.backend
        self.idle_fuel_rate_kg_s = model.idle_fuel_rate_kg_s
        self.validity_domain = UnknownDomain("switched off for the benchmark")

    def fuel_rate_kg_s(self, gear, speed_m_s, force_n):
        return self._model.fuel_rate_kg_s(gear, speed_m_s, force_n)


def _summary(values: list[float], scale: float = 1.0) -> dict:
    return {"median": statistics.median(values) * scale, "min": min(values) * scale, "max": max(values) * scale}


def measure(name: str, model, vehicle, cycle, sequences: np.ndarray, repeat: int) -> None:
    bare = WithoutDomain(model)
    with_domain, without, shares = [], [], []
    for k in range(repeat):
        order = [(model, with_domain), (bare, without)]
        for m, sink in (order if k % 2 == 0 else order[::-1]):
            start = time.perf_counter()
            fields = gear_fields(cycle, vehicle, m)
            sink.append(time.perf_counter() - start)
        fields = gear_fields(cycle, vehicle, model)
        cols = np.arange(fields.intervals)[None, :]
        start = time.perf_counter()
        domain_shares(fields, sequences, fields.fuel_rate_kg_s[sequences, cols])
        shares.append((time.perf_counter() - start) / len(sequences))
    on, off = statistics.median(with_domain), statistics.median(without)
    emit({"model": name, "domain": model.validity_domain.kind, "samples": int(cycle.time_s.size - 1),
          "repeat": repeat, "gear_fields_s": _summary(with_domain), "without_domain_s": _summary(without),
          "overhead_pct": (on - off) / off * 100.0, "shares_per_schedule_ms": _summary(shares, 1000.0)})


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=15)
    args = parser.parse_args()
    registry = build_registry()
    plan = resolve(load_dossier(EXAMPLE_DOSSIER), registry)
    cycle = nedc_automatic().resample(10)
    std = standard_sequence(cycle, nedc_manual()).gear
    sequences = np.stack([std] * 5)  # the example reports five schedules
    measure("ramp_calibration", plan.model, plan.vehicle, cycle, sequences, args.repeat)
    engine = registry.get("vehicle", "berlingo").truth_engine()
    fuel_map = fuel_map_from_function(engine.fuel_rate_kg_s, np.arange(800.0, 4751.0, 50.0), np.arange(0.0, 201.0, 5.0))
    measure("lookup", LookupModel.for_vehicle(fuel_map, plan.vehicle), plan.vehicle, cycle, sequences, args.repeat)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
