"""Subcommands ``dyno simulate``, ``dyno map`` and ``calibrate``.

``gsi-assess dyno simulate --vehicle berlingo --gears 2 3 4 --seed 1 -o DIR``
    writes virtual-dynamometer pedal-ramp recordings (one CSV per gear and speed set-point,
    plus ``idle.csv``) generated from the vehicle plugin's truth engine.

``gsi-assess dyno map --vehicle berlingo -o map.csv``
    writes the truth engine's fuel map in the ``lookup`` backend's CSV format (and its
    full-load curve beside it).

``gsi-assess calibrate RECORDINGS... --vehicle NAME -o model.yaml``
    calibrates one quadratic surface per gear from the recordings (files or directories of
    ``*.csv``), extrapolates the unmapped gears, writes the model file the ``quadratic``
    backend reads, and the constant-speed fuel-consumption table (kg/h per gear at 2.5, 7.5,
    12.5 … km/h) as CSV.

The main command line calls :func:`register_cli` with its ``add_subparsers()`` object; each
subcommand sets ``handler(args) -> int``; user errors are raised as :class:`UserError`.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import UserError
from ..units import G_PER_KG, KMH_PER_M_S, RPM_PER_RAD_S

__all__ = ["register_cli", "load_vehicle"]


def register_cli(subparsers: "argparse._SubParsersAction[argparse.ArgumentParser]") -> None:
    """Add ``dyno`` (with ``simulate`` and ``map``) and ``calibrate`` to an argparse ``subparsers`` object."""
    dyno = subparsers.add_parser(
        "dyno", help="virtual chassis dynamometer: synthetic pedal-ramp recordings from a vehicle's truth engine",
        description="Generate data from a vehicle plugin's truth engine (VehicleSpec.truth_engine).")
    dsub = dyno.add_subparsers(dest="dyno_command", metavar="SUBCOMMAND")

    sim = dsub.add_parser(
        "simulate", help="write pedal-ramp recordings (CSV) of a vehicle's truth engine",
        description="Pedal-ramp tests at steady road speeds as in the study (pedal 0→100 %% over 2 min, hold, "
                    "100→0 %% over 2 min), with CO2-tracer delay and lag, ramp hysteresis and seeded noise. "
                    "One CSV per gear and speed set-point, plus idle.csv (gear 0).")
    sim.add_argument("--vehicle", required=True, help="registered vehicle with a truth engine, e.g. berlingo")
    sim.add_argument("--gears", type=int, nargs="+", metavar="G", help="gears to test (default: all)")
    sim.add_argument("--speeds-kmh", type=float, nargs="+", metavar="V",
                     help="road-speed set-points [km/h] for every gear (default per gear: six set-points spread "
                          "over 1000–3500 rpm); set-points the gear cannot run are skipped and named")
    sim.add_argument("--seed", type=int, default=1, help="noise seed (default 1)")
    sim.add_argument("--hz", type=float, default=10.0, help="recording rate [Hz] (default 10, as the study)")
    sim.add_argument("--fuel-signal", choices=("co2", "fuel"), default="co2",
                     help="co2: tailpipe CO2 %% and exhaust flow l/s (the study's tracer method, default); "
                          "fuel: fuel flow g/s")
    sim.add_argument("--no-idle", action="store_true", help="do not write the idle recording")
    sim.add_argument("-o", "--output", type=Path, required=True, metavar="DIR", help="directory to write into")
    sim.set_defaults(handler=cmd_dyno_simulate)

    mp = dsub.add_parser("map", help="write a truth engine's fuel map as a lookup-backend CSV",
                         description="Sample the truth engine on an engine-speed × net-torque grid and write it "
                                     "in the lookup backend's format, with its full-load curve beside it "
                                     "(NAME-full-load.csv).")
    mp.add_argument("--vehicle", required=True, help="registered vehicle with a truth engine")
    mp.add_argument("--rpm-step", type=float, default=50.0, help="engine-speed step [rpm] (default 50)")
    mp.add_argument("--torque-step", type=float, default=5.0, help="net-torque step [N·m] (default 5)")
    mp.add_argument("-o", "--output", type=Path, required=True, metavar="MAP.csv", help="fuel-map file to write")
    mp.set_defaults(handler=cmd_dyno_map)
    dyno.set_defaults(handler=_needs_subcommand)

    cal = subparsers.add_parser(
        "calibrate", help="calibrate the quadratic vehicle model from pedal-ramp recordings",
        description="Fit one quadratic fuel surface per gear to pedal-ramp recordings (format: "
                    "gsi_assess/calibration/FORMAT.md), extrapolate unmapped gears through engine speed × net "
                    "torque, write the model file (read it with model: {backend: quadratic, file: ...}) and the "
                    "constant-speed fuel-consumption table.")
    cal.add_argument("recordings", nargs="+", type=Path, metavar="RECORDING",
                     help="recording CSV files, or directories whose *.csv files are read")
    cal.add_argument("--vehicle", required=True,
                     help="registered vehicle name, or a YAML file with a vehicle section (dossier format)")
    cal.add_argument("-o", "--output", type=Path, required=True, metavar="MODEL.yaml", help="model file to write")
    cal.add_argument("--extrapolate", type=int, nargs="*", metavar="G",
                     help="gears to extrapolate (default: every gear without recordings)")
    cal.add_argument("--direction", choices=("average", "rising", "falling", "both"), default="average",
                     help="ramp directions: average (default), rising, falling, or both (a surface each, mean used)")
    cal.add_argument("--pedal-min-pct", type=float, default=25.0,
                     help="no positive tractive force at or below this pedal [%%] (default 25, the study)")
    cal.add_argument("--pedal-saturation-pct", type=float, default=70.0,
                     help="force saturated at and above this pedal [%%] (default 70, the study)")
    cal.add_argument("--transient-s", type=float, default=3.0, help="dropped at each ramp end [s] (default 3)")
    cal.add_argument("--fuel-delay-s", type=float, default=0.0,
                     help="delay of the fuel signal behind force and pedal [s], compensated (default 0)")
    cal.add_argument("--idle-fuel-g-s", type=float, default=None,
                     help="idle fuelling [g/s] (default: mean of the idle recordings, gear 0)")
    cal.add_argument("--table", type=Path, default=None, metavar="TABLE.csv",
                     help="constant-speed fuel-consumption table (default: MODEL-constant-speed.csv beside the model)")
    cal.add_argument("--no-table", action="store_true", help="do not write the constant-speed table")
    cal.set_defaults(handler=cmd_calibrate)


def _progress(args):
    from ..progress import SILENT

    return getattr(args, "progress", SILENT)


def _needs_subcommand(args) -> int:
    raise UserError("`gsi-assess dyno` needs a subcommand: simulate or map", hint="see gsi-assess dyno --help")


def _registry():
    from ..plugins import build_registry

    return build_registry()


def load_vehicle(registry, name: str):
    """The SI vehicle of a registered vehicle plugin, or of a YAML file holding a vehicle section."""
    from ..dossier import VehicleSection
    from ..validation import validate
    from ..yamlsource import read_yaml

    path = Path(name)
    if path.suffix.lower() in (".yaml", ".yml"):
        doc = read_yaml(path, what="vehicle file")
        data = doc.data
        prefix: tuple = ()
        if isinstance(data, dict) and isinstance(data.get("vehicle"), dict):
            data, prefix = data["vehicle"], ("vehicle",)
        if not isinstance(data, dict):
            raise UserError("a vehicle file must hold a vehicle section (a YAML mapping)", file=path, line=1)
        return validate(VehicleSection, data, doc=doc, prefix=prefix).to_vehicle()
    spec = registry.get("vehicle", name, field="--vehicle")
    return validate(VehicleSection, spec.load()["vehicle"], doc=None, prefix=(f"<vehicle {name}>",)).to_vehicle()


# ------------------------------------------------------------------ dyno
def cmd_dyno_simulate(args) -> int:
    from .dyno import DynoSettings, provenance_lines
    from .truth import truth_engine_of

    registry = _registry()
    vehicle = load_vehicle(registry, args.vehicle)
    engine = truth_engine_of(registry, args.vehicle)
    if args.hz <= 0:
        raise UserError(f"--hz must be positive, got {args.hz:g}", field="--hz")
    gears = args.gears or list(range(1, vehicle.gear_count + 1))
    bad = [g for g in gears if not 1 <= g <= vehicle.gear_count]
    if bad:
        raise UserError(f"gear {bad[0]} does not exist: the vehicle has gears 1–{vehicle.gear_count}", field="--gears")
    settings = DynoSettings(hz=args.hz, fuel_signal=args.fuel_signal)
    header = provenance_lines(vehicle.name, getattr(engine, "__name__", type(engine).__name__), settings, args.seed)
    from ..publish import publishing

    with publishing(args.output, what="recordings") as stage:
        stage.order = _simulate_recordings(args, vehicle, engine, gears, settings, header, stage.path)
    written = stage.published
    size = sum(p.stat().st_size for p in written)
    print(f"wrote {len(written)} recording(s), {size / 1e6:.2f} MB, to {args.output}:")
    for p in written:
        print(f"  {p.name}")
    return 0


def _simulate_recordings(args, vehicle, engine, gears, settings, header, folder) -> list[str]:
    """Write the recordings ``dyno simulate`` asks for into ``folder``; return their file names."""
    from .dyno import default_setpoints_kmh, simulate_idle, simulate_test

    written = []
    plan = []
    for gear in gears:
        if args.speeds_kmh:
            k = vehicle.engine_speed_per_road_speed(gear)
            speeds = []
            for v in args.speeds_kmh:
                rpm = v / KMH_PER_M_S * k * RPM_PER_RAD_S
                if v <= 0 or not (vehicle.min_drive_speed_rad_s <= v / KMH_PER_M_S * k <= vehicle.max_speed_rad_s):
                    print(f"gear {gear}: {v:g} km/h skipped ({rpm:.0f} rpm is outside the engine's "
                          f"{vehicle.min_drive_speed_rad_s * RPM_PER_RAD_S:.0f}–"
                          f"{vehicle.max_speed_rad_s * RPM_PER_RAD_S:.0f} rpm)")
                    continue
                speeds.append(v)
            if not speeds:
                raise UserError(f"none of the --speeds-kmh can be run in gear {gear}", field="--speeds-kmh")
        else:
            speeds = default_setpoints_kmh(vehicle, gear)
        plan.extend((gear, v) for v in speeds)
    with _progress(args).step("simulate ramp tests", total=len(plan), unit="tests") as task:
        for gear, v in plan:
            test = simulate_test(engine, vehicle, gear, v, settings, args.seed)
            written.append(test.write_csv(folder / test.file_name, header).name)
            task.advance()
    if not args.no_idle:
        test = simulate_idle(engine, vehicle, settings, args.seed)
        written.append(test.write_csv(folder / test.file_name, header).name)
    return written


def cmd_dyno_map(args) -> int:
    import numpy as np

    from ..models.lookup import fuel_map_from_function, write_fuel_map, write_full_load
    from ..vehicle import FullLoadCurve
    from .truth import truth_engine_of

    registry = _registry()
    vehicle = load_vehicle(registry, args.vehicle)
    engine = truth_engine_of(registry, args.vehicle)
    if args.rpm_step <= 0 or args.torque_step <= 0:
        raise UserError("--rpm-step and --torque-step must be positive")
    lo = vehicle.idle_speed_rad_s * RPM_PER_RAD_S
    hi = vehicle.max_speed_rad_s * RPM_PER_RAD_S
    rpm = np.arange(lo, hi, args.rpm_step)
    rpm = np.append(rpm, hi) if hi - rpm[-1] > 1e-9 else rpm
    peak = float(np.max(engine.full_load_net_torque_nm(rpm / RPM_PER_RAD_S)))
    torque = np.arange(0.0, peak + args.torque_step, args.torque_step)
    name = getattr(engine, "__name__", type(engine).__name__)
    provenance = [f"SYNTHETIC fuel map: truth engine {name} of vehicle {vehicle.name}, sampled by gsi-assess dyno map",
                  f"grid {rpm[0]:g}-{rpm[-1]:g} rpm step {args.rpm_step:g}, 0-{torque[-1]:g} N.m step "
                  f"{args.torque_step:g}; net engine torque; values above full load from the same engine formula"]
    fuel_map = fuel_map_from_function(engine.fuel_rate_kg_s, rpm, torque, provenance)
    from ..publish import publishing

    curve = FullLoadCurve(rpm / RPM_PER_RAD_S, np.asarray(engine.full_load_net_torque_nm(rpm / RPM_PER_RAD_S)))
    fl_path = args.output.with_name(args.output.stem + "-full-load.csv")
    # The two files land together in a folder that holds other files too: no folder manifest.
    with publishing(args.output.parent, what="fuel map", manifest=False) as stage:
        write_fuel_map(stage.path / args.output.name, fuel_map)
        write_full_load(stage.path / fl_path.name, curve,
                        [f"Full-load net engine torque of truth engine {name} of vehicle {vehicle.name}"])
    print(f"wrote {args.output} ({len(rpm)} × {len(torque)} grid) and {fl_path}")
    return 0


# ------------------------------------------------------------------ calibrate
_FIELD_TO_OPTION = {"recordings": "RECORDING", "extrapolate": "--extrapolate", "idle_fuel_g_s": "--idle-fuel-g-s"}


def cmd_calibrate(args) -> int:
    from pydantic import ValidationError

    from .export import constant_speed_table, save_model, write_constant_speed_csv
    from .fit import CalibrationRefused, calibrate
    from .recording import all_tests, expand_paths, read_recordings
    from .selection import SelectionSettings

    registry = _registry()
    vehicle = load_vehicle(registry, args.vehicle)
    try:
        selection = SelectionSettings(direction=args.direction, pedal_min_pct=args.pedal_min_pct,
                                      pedal_saturation_pct=args.pedal_saturation_pct, transient_s=args.transient_s,
                                      fuel_delay_s=args.fuel_delay_s)
    except ValidationError as exc:
        err = exc.errors(include_url=False)[0]
        option = "--" + str(err["loc"][0]).replace("_", "-") if err["loc"] else None
        raise UserError(err["msg"].removeprefix("Value error, "), field=option) from None
    if args.idle_fuel_g_s is not None and args.idle_fuel_g_s <= 0:
        raise UserError("--idle-fuel-g-s must be positive", field="--idle-fuel-g-s")
    progress = _progress(args)
    paths = expand_paths(args.recordings)
    with progress.step(f"read {len(paths)} recordings"):
        recordings = read_recordings(paths, carbon_mass_fraction=vehicle.fuel.carbon_mass_fraction)
    tests = all_tests(recordings)
    mapped = sorted({t.gear for t in tests if t.gear > 0})
    if args.extrapolate is None:
        extrapolate = [g for g in range(1, vehicle.gear_count + 1) if g not in mapped]
    else:
        extrapolate = args.extrapolate
    try:
        with progress.step(f"calibrate from {len(tests)} ramp tests"):
            cal = calibrate(tests, vehicle, selection=selection, extrapolate=extrapolate,
                            idle_fuel_kg_s=None if args.idle_fuel_g_s is None else args.idle_fuel_g_s / G_PER_KG)
    except CalibrationRefused as exc:
        raise UserError(exc.message, field=_FIELD_TO_OPTION.get(exc.field or "", exc.field), hint=exc.hint) from None

    d = cal.diagnostics()
    data = d["data"]
    print(f"{vehicle.name}: {data['tests']} ramp test(s) in {data['files']} file(s); "
          f"{data['share_used_pct']:.1f} % of the samples used ({data['share_of_ramps_pct']:.1f} % of the ramp time)")
    print(f"  {'gear':>4}  {'surface':<12} {'R²':>7} {'RMSE g/s':>9} {'set-points [km/h]':<30} rising−falling")
    for g in d["gears"]:
        if g["kind"] == "mapped":
            where = ", ".join(f"{v:g}" for v in g["setpoints_kmh"])
            diff = g.get("direction_difference")
            diff_text = f"{diff['mean_pct']:+.1f} % (max {diff['max_abs_pct']:.1f} %)" if diff else "–"
        else:
            lo, hi = g["valid_speed_range_kmh"]
            where = f"from gears {', '.join(map(str, g['from_gears']))}; valid {lo:.0f}–{hi:.0f} km/h"
            diff_text = ""
        print(f"  {g['gear']:>4}  {g['kind']:<12} {g['r2']:>7.4f} {g['rmse_g_s']:>9.4f} {where:<30} {diff_text}")
    fl = d["full_load"]
    diffs = [x for x in fl["difference_pct"] if x is not None]
    if diffs:
        print(f"  full load: {len(fl['speed_rpm'])} point(s) {fl['speed_rpm'][0]:.0f}–{fl['speed_rpm'][-1]:.0f} rpm, "
              f"within {max(abs(x) for x in diffs):.1f} % of the vehicle's declared curve")
    print(f"  idle fuelling {d['idle']['fuel_g_s']:.4f} g/s ({d['idle']['source']})")
    if extrapolate and args.extrapolate is None:
        print(f"  gears {', '.join(map(str, extrapolate))} had no recordings and were extrapolated")
    from ..publish import publishing

    table_path = None if args.no_table else (args.table or args.output.with_name(args.output.stem
                                                                                  + "-constant-speed.csv"))
    provenance = [f"{vehicle.name}: {cal.describe_source()}", "written by gsi-assess calibrate"]
    # Model and table land together where they share a folder (which may hold other files: no folder manifest).
    together = table_path is not None and table_path.parent.resolve() == args.output.parent.resolve()
    with publishing(args.output.parent, what="calibrated model", manifest=False) as stage:
        save_model(stage.path / args.output.name, cal)
        if together:
            write_constant_speed_csv(stage.path / table_path.name, constant_speed_table(cal.model(), vehicle),
                                     provenance)
    print(f"wrote {args.output}  (use it with  model: {{backend: quadratic, file: {args.output.name}}})")
    if table_path is not None:
        if not together:
            with publishing(table_path.parent, what="constant-speed table", manifest=False) as stage:
                write_constant_speed_csv(stage.path / table_path.name, constant_speed_table(cal.model(), vehicle),
                                         provenance)
        print(f"wrote {table_path}")
    return 0
