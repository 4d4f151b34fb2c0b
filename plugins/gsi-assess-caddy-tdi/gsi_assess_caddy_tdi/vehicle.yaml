# An N1 panel van of the Berlingo's class with the MEASURED Volkswagen 1.9 TDI engine map
# (Oak Ridge National Laboratory, published in NREL ADVISOR; data/SOURCES.md). Modelled on the
# VW Caddy (Typ 9K, 1996-2003), which was sold with this 66 kW engine family; the body figures
# below are ASSUMED, typical of the class, not taken from a type-approval document.
# This is the `vehicle` section of a gsi-assess dossier (format version 1).
#
# MEASURED (the engine; data/full_load.csv, data/fuel_map_*.csv):
#   full-load curve: the ORNL brake-torque curve at 899-4400 rpm (the 899 rpm point is ADVISOR's
#     0.8 x the 1194 rpm value), times the driveline efficiency below: net = brake x 0.92;
#   idle 900 rpm ("900 rpm ... is the idle speed", ORNL notes in the ADVISOR file);
#   maximum speed 4400 rpm, rated power 67.3 kW at 3982 rpm (the curve's highest power point).
# ASSUMED (body and driveline), with the reasoning:
#   kerb mass 1270 kg: an N1 van of this size with a 1.9 diesel (the study's Berlingo: 1354 kg);
#   test mass = R83 reference mass = kerb mass + 100 kg = 1370 kg;
#   equivalent inertia: the R83 Annex 4a inertia class of RM 1370 kg (1305 < RM <= 1420 kg): 1360 kg;
#   road load: F0 = rolling-resistance coefficient 0.0105 x 1370 kg x 9.80665 m/s^2 = 141 N
#     (van tyres; the Berlingo example uses the same coefficient); F2 = 1/2 x 1.2 kg/m^3 x Cd.A,
#     Cd 0.34 x A 2.6 m^2 = 0.884 m^2 (tall box body, 1.8 m high, 1.65 m wide) = 0.530 N/(m/s)^2
#     = 0.0409 N/(km/h)^2; F1 = 0;
#   wheel radius 0.290 m dynamic: 185/65 R14 tyres, unloaded radius 0.298 m, x 0.973 under load;
#   gearbox: five speeds 34/9, 36/17, 34/25, 34/35, 31/41 (3.778, 2.118, 1.360, 0.971, 0.756,
#     the ratios VW's five-speed transaxles carried with this engine in passenger cars, as
#     commonly quoted; not checked against a VW document) and a van final drive of 73/20 = 3.65
#     (shorter than a car's: 5th gear gives 25.2 rpm per km/h, 3030 rpm at 120 km/h; the
#     Berlingo example: 23.9 rpm per km/h);
#   driveline efficiency 0.92 (gearbox and final drive at part load; the Berlingo example's value);
#   minimum drive speed 1000 rpm: below it the measured full-load curve is only ADVISOR's estimate
#     and a turbodiesel of this age does not pull cleanly; overrun fuel cut-off above 1200 rpm
#     (typical for this class);
#   fuel: the R83 reference diesel defaults of gsi-assess (0.835 kg/l, carbon 0.866); the ORNL test
#     fuel was 0.843 kg/l, LHV 42.937 MJ/kg (the map's fuel flow is used as measured).
name: Caddy-class N1 van, VW 1.9 TDI 66 kW (measured ORNL engine map)
kerb_mass_kg: 1270
test_mass_kg: 1370
equivalent_inertia_kg: 1360
road_load:
  f0_N: 141.0
  f1_N_per_kmh: 0.0
  f2_N_per_kmh2: 0.0409
wheel_radius_m: 0.290
gears:
  - ratio: 3.7777777777777777   # 34/9
  - ratio: 2.1176470588235294   # 36/17
  - ratio: 1.36                 # 34/25
  - ratio: 0.9714285714285714   # 34/35
  - ratio: 0.7560975609756098   # 31/41
final_drive_ratio: 3.65         # 73/20
engine:
  description: Volkswagen 1.9 l TDI (1999, 66 kW), steady-state map measured by ORNL
  idle_rpm: 900
  min_drive_rpm: 1000
  max_rpm: 4400
  cutoff_rpm: 1200
  rated_power_kW: 67.3
  rated_speed_rpm: 3982
  full_load:   # net engine torque = measured brake torque (data/full_load.csv) x 0.92
    speed_rpm: [899, 1194, 1593, 1892, 2389, 2788, 3186, 3584, 3982, 4400]
    torque_Nm: [112.056, 140.07, 184.7268, 199.9436, 189.9616, 182.6016, 172.3712, 162.3984, 148.5524, 94.9164]
fuel:
  type: diesel
# What the GTR 15 (WLTP) gear-shift baseline needs: full-load ENGINE power = measured brake torque
# x engine speed (data/full_load.csv). No WLTP road load or test mass exists for this example
# vehicle: the NEDC figures above are reused (the defaults of the gtr15 block).
gtr15:
  rated_power_kW: 67.332
  rated_speed_rpm: 3982
  full_load:
    speed_rpm: [899, 1194, 1593, 1892, 2389, 2788, 3186, 3584, 3982, 4400]
    power_kW: [11.467, 19.037, 33.496, 43.06, 51.656, 57.948, 62.51, 66.251, 67.332, 47.537]
