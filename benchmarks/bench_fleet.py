"""Fleet throughput on Dask, and the distributed grid's speed-up, on this machine.

Prints JSON lines:

* ``{"bench": "fleet", "workers": 1, "vehicles": 20, "seconds": …, "vehicles_per_minute": …, …}`` for 1
  and 2 local worker processes: the example fleet (examples/fleet/make_fleet.py, with its small grid
  search) through :func:`gsi_assess.fleet.run_batch` on a warm local cluster (after a small warm-up
  batch; ``cold_seconds`` adds starting the cluster); the time includes the fleet outputs;
  ``per_vehicle`` splits it: ``worker_seconds``, a worker's wall time per vehicle (the run's time × workers /
  vehicles); ``process_*_s``, one vehicle's wall time in its worker, from the fork of its process to its
  report; ``dossiers_seconds``, the run up to the last report, and ``fleet_outputs_seconds``, the fleet's
  summary and report written after it;
* ``{"bench": "grid", …}``: ``run_grid`` in one process against :func:`run_grid_distributed` on 2
  workers, on a grid of 20 rpm steps from 700 rpm below to 400 rpm above the study's centre
  (56⁴ = 9 834 496 schedules, 194 × the study's 15⁴ = 50 625), both with the fine grid off (it is
  serial in both); ``speedup`` is over ``run_grid`` as it is, ``speedup_same_blocks`` over one process
  evaluating the distributed run's blocks the same way (``screen_block``'s cache-sized slices), i.e.
  the gain from the workers alone; results are checked identical;
* ``{"bench": "estimate", …}``: the workers and machines of this size (one worker per core) an EU-wide fleet
  (10 000 variants) needs to finish in one hour, and the hours it takes on three such machines, from the
  1-worker throughput and the 2-worker scaling.

Usage: python benchmarks/bench_fleet.py [--vehicles 20] [--repeat 2] [--step-rpm 20 --below-rpm 700 --above-rpm 400]
       [--only fleet|grid]
Needs the example plugin (gsi-assess-berlingo) installed.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
EU_VARIANTS = 10_000
STUDY_CENTER_KMH = [15.1, 32.7, 50.1, 68.5]
"""The study's Table 3 STD column: the grid centre it searched around."""
EU_HOURS = 1.0


def _make_fleet_module():
    spec = importlib.util.spec_from_file_location("make_fleet", REPO / "examples" / "fleet" / "make_fleet.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _warm(client) -> None:
    """Import the pipeline and build the plugin registry on every worker."""
    from gsi_assess.fleet import tasks

    def warm():
        import gsi_assess.pipeline  # noqa: F401
        import gsi_assess.report.html_report  # noqa: F401

        tasks._registry()
        return True

    client.run(warm)


def bench_fleet(vehicles: int, workers: int, repeat: int) -> dict:
    from gsi_assess.fleet import run_batch
    from gsi_assess.fleet.cluster import dask_client

    with tempfile.TemporaryDirectory(prefix="bench-fleet-") as tmp:
        fleet = _make_fleet_module().write_fleet(Path(tmp) / "fleet", count=vehicles)
        cold_start = time.perf_counter()
        with dask_client(workers=workers) as client:
            _warm(client)
            startup = time.perf_counter() - cold_start
            warm = _make_fleet_module().write_fleet(Path(tmp) / "warm", count=2 * workers, seed=1)
            run_batch([warm], outdir=Path(tmp) / "out-warm", client=client, progress=None)  # first figures
            best, best_outcome = None, None
            for k in range(repeat):
                start = time.perf_counter()
                outcome = run_batch([fleet], outdir=Path(tmp) / f"out-{k}", client=client, force=True, progress=None)
                seconds = time.perf_counter() - start
                if not outcome.ok:
                    raise SystemExit(f"bench_fleet: {len(outcome.failed)} dossier(s) failed: "
                                     f"{outcome.failed[0].error}")
                if best is None or seconds < best:
                    best, best_outcome = seconds, outcome
        stats = best_outcome.summary.stats[0]
    each = [d.seconds for d in best_outcome.dossiers if d.seconds is not None]
    return {"bench": "fleet", "workers": workers, "vehicles": vehicles, "seconds": round(best, 3),
            "cold_seconds": round(best + startup, 3), "vehicles_per_minute": round(vehicles / best * 60.0, 1),
            "per_vehicle": {
                "worker_seconds": round(best * workers / vehicles, 4),
                "process_median_s": round(statistics.median(each), 4) if each else None,
                "process_min_s": round(min(each), 4) if each else None,
                "process_max_s": round(max(each), 4) if each else None,
                "dossiers_seconds": round(best_outcome.seconds, 3),
                "fleet_outputs_seconds": round(best - best_outcome.seconds, 3)},
            "weighted_co2_saving_g_km": round(stats.weighted_co2_saving_g_km, 4),
            "share_of_target_pct": round(stats.share_of_target_pct, 2)}


def search_setting():
    """The example vehicle on the NEDC automatic trace at 10 Hz (the same setting as bench_search.py)."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from bench_search import setting

    return setting()


def bench_grid(workers: int, repeat: int, step_rpm: float, below_rpm: float, above_rpm: float) -> dict:
    from gsi_assess.fleet.cluster import dask_client
    from gsi_assess.fleet.grid import DaskBlockMapper, run_grid_distributed, serial_map_blocks
    from gsi_assess.search.grid import GridParams, run_grid

    s = search_setting()
    params = GridParams(center_kmh=STUDY_CENTER_KMH, step_rpm=step_rpm, below_rpm=below_rpm, above_rpm=above_rpm,
                        fine_step_kmh=None)
    study = GridParams(center_kmh=STUDY_CENTER_KMH, fine_step_kmh=None)
    study_candidates = run_grid(s, study).candidates

    single, reference = None, None
    for _ in range(repeat):
        start = time.perf_counter()
        reference = run_grid(s, params)
        t = time.perf_counter() - start
        single = t if single is None else min(single, t)
    with dask_client(workers=workers) as client:
        _warm(client)
        run_grid_distributed(s, study, client)  # warm the workers' imports
        mapper = DaskBlockMapper(client)
        block = mapper.block_size(reference.candidates)
        best, result = None, None
        for _ in range(repeat):
            start = time.perf_counter()
            result = run_grid_distributed(s, params, map_blocks=mapper, block_size=block)
            t = time.perf_counter() - start
            best = t if best is None else min(best, t)
    same_blocks = None
    for _ in range(repeat):  # one process, but the distributed run's block size
        start = time.perf_counter()
        serial = run_grid_distributed(s, params, map_blocks=serial_map_blocks, block_size=block)
        t = time.perf_counter() - start
        same_blocks = t if same_blocks is None else min(same_blocks, t)
    identical = result.model_dump() == reference.model_dump() == serial.model_dump()
    return {"bench": "grid", "workers": workers, "candidates": reference.candidates,
            "study_candidates": study_candidates, "times_study": round(reference.candidates / study_candidates, 1),
            "viable": reference.viable, "block_size": block, "blocks": -(-reference.candidates // block),
            "scatters_per_run": mapper.scatters // repeat,
            "single_seconds": round(single, 3), "distributed_seconds": round(best, 3),
            "speedup": round(single / best, 2),
            "single_same_blocks_seconds": round(same_blocks, 3),
            "speedup_same_blocks": round(same_blocks / best, 2), "identical": identical}


def emit(line: dict) -> None:
    """Print one JSON line, with the 1-minute load average (other work on the machine skews the figures)."""
    line = {**line, "loadavg_1min": round(os.getloadavg()[0], 2), "cores": os.cpu_count()}
    print(json.dumps(line), flush=True)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vehicles", type=int, default=20, help="variants in the benchmark fleet (default 20)")
    parser.add_argument("--repeat", type=int, default=2, help="best of N runs (default 2)")
    parser.add_argument("--step-rpm", type=float, default=20.0, help="grid step [rpm] (default 20; study 50)")
    parser.add_argument("--below-rpm", type=float, default=700.0, help="range below [rpm] (default 700; study 500)")
    parser.add_argument("--above-rpm", type=float, default=400.0, help="range above [rpm] (default 400; study 200)")
    parser.add_argument("--only", choices=["fleet", "grid"], default=None, help="run one part only")
    args = parser.parse_args()
    lines = []
    if args.only in (None, "fleet"):
        for workers in (1, 2):
            lines.append(bench_fleet(args.vehicles, workers, args.repeat))
            emit(lines[-1])
    if args.only in (None, "grid"):
        emit(bench_grid(2, args.repeat, args.step_rpm, args.below_rpm, args.above_rpm))
    if not lines:
        return 0
    per_worker = lines[0]["vehicles_per_minute"]
    scaling = lines[1]["vehicles_per_minute"] / (2 * per_worker)
    needed = EU_VARIANTS / (EU_HOURS * 60.0)
    workers = needed / (per_worker * min(1.0, scaling))
    cores = os.cpu_count() or 1
    emit({"bench": "estimate", "variants": EU_VARIANTS, "hours": EU_HOURS,
                      "vehicles_per_minute_needed": round(needed, 1),
                      "vehicles_per_minute_per_worker": per_worker, "two_worker_scaling": round(scaling, 3),
                      "workers_needed": int(-(-workers // 1)),
                      "machines_of_this_size": int(-(-workers // cores)),
                      "hours_on_three_machines": round(EU_VARIANTS / (per_worker * min(1.0, scaling) * 3 * cores)
                                                       / 60.0, 2),
                      "note": "one worker = one core with one thread; assumes the 2-worker scaling holds "
                              "and a shared file system that keeps up"})
    return 0


if __name__ == "__main__":
    sys.exit(main())
