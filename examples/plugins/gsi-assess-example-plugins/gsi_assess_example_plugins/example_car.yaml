# The example vehicle, in the dossier's own format (a `vehicle` and a `model` section, format version 1):
# what the `example-car` vehicle plugin (vehicle.py) gives a dossier that says `vehicle: example-car`.
#
# MEASURED (the engine, data/SOURCES.md): the VW 1.9 TDI (66 kW) fuel map of Oak Ridge National
#   Laboratory (a subset, data/fuel_map.csv) and its full-load curve (ADVISOR fc_max_trq: 899-4400 rpm,
#   the 899 rpm point being 0.8 x the 1194 rpm value), idle 900 rpm, maximum 4400 rpm, rated power
#   67.3 kW at 3982 rpm (the curve's highest power point).
# ASSUMED (the car around it; typical of a compact hatchback of that engine's time, not taken from a
#   type-approval document), with the reasoning:
#   kerb mass 1230 kg; test mass = R83 reference mass = kerb mass + 100 kg = 1330 kg;
#   equivalent inertia: the R83 Annex 4a inertia class of RM 1330 kg (1305 < RM <= 1420 kg): 1360 kg;
#   road load: F0 = rolling-resistance coefficient 0.010 x 1330 kg x 9.80665 m/s^2 = 130.4 N; F1 = 0;
#     F2 = 1/2 x 1.2 kg/m^3 x Cd 0.32 x A 2.10 m^2 = 0.4032 N/(m/s)^2 = 0.03111 N/(km/h)^2;
#   wheel radius: 195/65 R15, unloaded (15 x 25.4 / 2 + 0.65 x 195) mm = 317.3 mm, x 0.97 under load = 0.308 m;
#   gearbox 3.778, 2.118, 1.360, 0.971, 0.756 (the five-speed ratios commonly quoted for this engine's
#     cars) and final drive 3.389: 22.1 rpm per km/h in 5th, 2650 rpm at 120 km/h;
#   driveline efficiency 0.92 (gearbox and final drive at part load): net torque = brake torque x 0.92;
#   minimum drive speed 1000 rpm and overrun fuel cut-off above 1200 rpm (typical of the class).
vehicle:
  name: Example compact car, VW 1.9 TDI 66 kW (measured ORNL map)
  kerb_mass_kg: 1230
  test_mass_kg: 1330
  equivalent_inertia_kg: 1360
  road_load:
    f0_N: 130.4
    f1_N_per_kmh: 0.0
    f2_N_per_kmh2: 0.03111
  wheel_radius_m: 0.308
  gears:
    - ratio: 3.778
    - ratio: 2.118
    - ratio: 1.360
    - ratio: 0.971
    - ratio: 0.756
  final_drive_ratio: 3.389
  engine:
    description: Volkswagen 1.9 l TDI (1999, 66 kW), steady-state map measured by ORNL
    idle_rpm: 900
    min_drive_rpm: 1000
    max_rpm: 4400
    cutoff_rpm: 1200
    rated_power_kW: 67.3
    rated_speed_rpm: 3982
    full_load:   # net engine torque = measured brake torque x 0.92
      speed_rpm: [899, 1194, 1593, 1892, 2389, 2788, 3186, 3584, 3982, 4400]
      torque_Nm: [112.056, 140.07, 184.7268, 199.9436, 189.9616, 182.6016, 172.3712, 162.3984, 148.5524, 94.9164]
  fuel:
    type: diesel

# The `lookup` backend on the measured map. `file` is relative to this package: gsi-assess reads it as a
# package resource and records it in results.json by package, path and SHA-256, never by where the
# package is installed.
model:
  backend: lookup
  file: data/fuel_map.csv
  map_torque: brake
  driveline_efficiency: 0.92
  source: "MEASURED: VW 1.9 TDI steady-state fuel map, fully warmed engine (ORNL 1999, NREL ADVISOR FC_CI67_emis.m), every second grid point"
