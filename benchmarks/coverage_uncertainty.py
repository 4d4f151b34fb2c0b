"""Coverage study: does the reported 95 % interval of a modelled saving contain the true saving 95 % of the time?

Usage: ``python benchmarks/coverage_uncertainty.py [--cases N] [--engines berlingo petrol turbo gearloss]
[--schedule C] [--replicates 200] [--seed 1]``

For every case: a virtual-dynamometer campaign (``gsi_assess.calibration.dyno``, the engine of
``gsi-assess dyno simulate``) of gears 2–4 of the Berlingo, with its own noise seed and its own
speed set-points (5–7 per gear over a drawn engine-speed range); the example's calibration
(gears 1 and 5 extrapolated); the intervals of the example's schedules on the hot NEDC at 10 Hz,
exactly as an assessment computes them; and the truth: the same schedules simulated with the
engine itself. Engines: ``berlingo`` (the plugin's truth engine, fixed) and three families of
``benchmarks/truth_engines.py`` (a member drawn per case). Prints one JSON line per case and one
summary line per engine: coverage of the saving of ``--schedule`` (and of A, B and of the STD
fuel) with the number of cases, the mean interval half-width beside the mean and RMS bias.
Slow (about a second per case): not part of the test suite.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from truth_engines import GearLossDiesel, GearView, ThrottledPetrol, TruthModel, TurboLagDiesel  # noqa: E402

from gsi_assess.calibration import calibrate, dyno  # noqa: E402
from gsi_assess.dossier import VehicleSection  # noqa: E402
from gsi_assess.nedc import nedc_automatic, nedc_manual  # noqa: E402
from gsi_assess.plugins import build_registry  # noqa: E402
from gsi_assess.shifting import standard_sequence, threshold_gears, to_m_s  # noqa: E402
from gsi_assess.simulate import evaluate, gear_fields  # noqa: E402
from gsi_assess.uncertainty.assess import ModelUncertainty, _groups  # noqa: E402
from gsi_assess.uncertainty.settings import UncertaintySection  # noqa: E402
from gsi_assess.units import KMH_PER_M_S, RPM_PER_RAD_S  # noqa: E402

SCHEDULES = {"A": [21.5, 32.0, 46.9, 65.3], "B": [21.5, 30.0, 41.9, 65.3], "C": [19.3, 30.0, 36.9, 50.0]}
"""The study's Table 3, as in the example dossier."""


def setpoints(vehicle, gear: int, rng: np.random.Generator) -> list[float]:
    """5–7 speed set-points [km/h] spread over a drawn engine-speed range, jittered, whole km/h."""
    count = int(rng.integers(5, 8))
    lo, hi = rng.uniform(900.0, 1200.0), rng.uniform(3000.0, 3800.0)
    k = vehicle.engine_speed_per_road_speed(gear)
    rpm = np.linspace(lo, hi, count) + rng.uniform(-60.0, 60.0, count)
    speeds = sorted({float(round(r / RPM_PER_RAD_S / k * KMH_PER_M_S)) for r in rpm})
    return [v for v in speeds if vehicle.min_drive_speed_rad_s <= v / KMH_PER_M_S * k <= vehicle.max_speed_rad_s]


def campaign(engine, vehicle, rng: np.random.Generator, noise_seed: int):
    tests = []
    for gear in (2, 3, 4):
        view = engine.for_gear(gear)
        for v in setpoints(vehicle, gear, rng):
            tests.append(dyno.simulate_test(view, vehicle, gear, v, dyno.DynoSettings(), noise_seed).to_ramp_test())
    tests.append(dyno.simulate_idle(engine.for_gear(1), vehicle, dyno.DynoSettings(), noise_seed).to_ramp_test())
    return tests


def run_case(engine, vehicle, cycle, std, rng, noise_seed, settings, schedule):
    tests = campaign(engine, vehicle, rng, noise_seed)
    cal = calibrate(tests, vehicle, extrapolate=[1, 5])
    fields = gear_fields(cycle, vehicle, cal.model())
    items = {"STD": std.gear}
    for name, up in SCHEDULES.items():
        items[name] = threshold_gears(fields.speed_m_s, to_m_s(up), 0.5 / KMH_PER_M_S, std.declutched)[0]
    mu = ModelUncertainty(cal, settings)
    ev = mu.evaluate(fields, items)
    groups, _ = _groups([p.name for p in cycle.phases], [p.kind for p in cycle.phases],
                        [cycle.phase_distance_m(p) / 1000.0 for p in cycle.phases])
    truth = evaluate(gear_fields(cycle, vehicle, TruthModel(engine, vehicle)), np.stack(list(items.values())))
    true_fuel = truth.fuel_kg * 1000.0
    est_fuel = ev.point.sum(axis=1) * 1000.0
    out = {}
    total = len(groups.keys) - 1
    for name in items:
        terms = ev.terms(groups, ev.index(name), 0)
        u_s = float(np.sqrt(sum(t[5][total] ** 2 for t in terms)))
        u_f = float(np.sqrt(sum(t[3][total] ** 2 for t in terms))) * 1000.0
        i = ev.index(name)
        out[name] = {
            "saving_pct": float((est_fuel[0] - est_fuel[i]) / est_fuel[0] * 100.0),
            "true_saving_pct": float((true_fuel[0] - true_fuel[i]) / true_fuel[0] * 100.0),
            "u_saving_pct": u_s, "fuel_g": float(est_fuel[i]), "true_fuel_g": float(true_fuel[i]), "u_fuel_g": u_f,
            "scatter_u_saving_pct": float(terms[0][5][total]),
        }
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=100, help="calibration seeds per engine (default 100)")
    ap.add_argument("--engines", nargs="+", default=["berlingo", "petrol", "turbo", "gearloss"])
    ap.add_argument("--schedule", default="C")
    ap.add_argument("--replicates", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1, help="seed of the study (set-points, engine draws, noise seeds)")
    ap.add_argument("--no-model-form", action="store_true", help="scatter term only (to see what it misses)")
    ap.add_argument("--quiet", action="store_true", help="summary lines only")
    args = ap.parse_args(argv)
    registry = build_registry()
    spec = registry.get("vehicle", "berlingo")
    vehicle = VehicleSection.model_validate(spec.load()["vehicle"]).to_vehicle()
    families = {"berlingo": GearView(spec.truth_engine()), "petrol": ThrottledPetrol(), "turbo": TurboLagDiesel(),
                "gearloss": GearLossDiesel()}
    cycle = nedc_automatic().resample(10)
    std = standard_sequence(cycle, nedc_manual())
    settings = UncertaintySection(replicates=args.replicates, seed=args.seed, model_form=not args.no_model_form)
    k = 1.959963984540054
    for name in args.engines:
        family = families[name]
        rng = np.random.default_rng([args.seed, sorted(families).index(name)])
        rows = []
        start = time.perf_counter()
        for case in range(args.cases):
            engine = family.draw(rng)
            noise_seed = int(rng.integers(1, 2**31))
            result = run_case(engine, vehicle, cycle, std, rng, noise_seed, settings, args.schedule)
            rows.append(result)
            if not args.quiet:
                print(json.dumps({"engine": name, "case": case, **{f"{s}_{key}": round(v, 5) for s in result
                                                                      for key, v in result[s].items()}}), flush=True)
        summary = {"engine": name, "cases": len(rows), "seconds_per_case": round((time.perf_counter() - start) / len(rows), 3),
                   "model_form": not args.no_model_form, "replicates": args.replicates}
        for s in list(SCHEDULES):
            bias = np.array([r[s]["saving_pct"] - r[s]["true_saving_pct"] for r in rows])
            half = k * np.array([r[s]["u_saving_pct"] for r in rows])
            summary[f"{s}_saving_coverage_pct"] = round(float(np.mean(np.abs(bias) <= half) * 100.0), 1)
            summary[f"{s}_saving_mean_half_width_pp"] = round(float(half.mean()), 4)
            summary[f"{s}_saving_mean_bias_pp"] = round(float(bias.mean()), 4)
            summary[f"{s}_saving_rms_bias_pp"] = round(float(np.sqrt(np.mean(bias ** 2))), 4)
            summary[f"{s}_true_saving_mean_pct"] = round(float(np.mean([r[s]["true_saving_pct"] for r in rows])), 3)
        fb = np.array([r["STD"]["fuel_g"] - r["STD"]["true_fuel_g"] for r in rows])
        fh = k * np.array([r["STD"]["u_fuel_g"] for r in rows])
        summary["STD_fuel_coverage_pct"] = round(float(np.mean(np.abs(fb) <= fh) * 100.0), 1)
        summary["STD_fuel_mean_half_width_g"] = round(float(fh.mean()), 3)
        summary["STD_fuel_mean_bias_g"] = round(float(fb.mean()), 3)
        print(json.dumps({"summary": True, **summary}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
