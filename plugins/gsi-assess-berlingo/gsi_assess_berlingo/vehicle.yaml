# Citroen Berlingo LX 625 L1, 1.6 HDi 90 hp, diesel: the study's test vehicle.
# This is the `vehicle` section of a gsi-assess dossier (format version 1).
#
# Provenance of every number:
#   kerb mass, gear and final-drive teeth: the study, Table 2 (ratios there are
#     output/input, e.g. gear 1 = 11/38; here input/output, i.e. 38/11 = 3.4545);
#   test mass: R83 reference mass = kerb mass + 100 kg = 1454 kg;
#   equivalent inertia: R83 Annex 4a inertia class for 1360 < RM <= 1470 kg: 1470 kg;
#   road load: ESTIMATED, not measured: F0 = rolling-resistance coefficient 0.0105
#     x 1454 kg x 9.81 m/s^2 = 150 N; F2 = 1/2 x 1.2 kg/m^3 x Cd.A 0.96 m^2
#     (Cd 0.33, A 2.9 m^2, typical for this van) = 0.576 N/(m/s)^2 = 0.0444 N/(km/h)^2;
#   wheel radius: 195/65 R15 tyres (static radius 0.317 m); 0.314 m dynamic, which
#     also puts the study's schedule C 3->4 upshift (36.9 km/h) at its 1100 rpm limit;
#   engine speeds and full load: gsi_assess_berlingo/engine.py (published 215 N.m at
#     1750 rpm and 66 kW at 4000 rpm; net torque = brake torque x 0.92 driveline
#     efficiency); minimum drive speed 900 rpm and cut-off 1100 rpm are typical
#     values for this engine class (assumed);
#   fuel: R83 reference diesel defaults of gsi-assess (0.835 kg/l, carbon 0.866).
name: Citroen Berlingo LX 625 L1 1.6 HDi 90
kerb_mass_kg: 1354
test_mass_kg: 1454
equivalent_inertia_kg: 1470
road_load:
  f0_N: 150.0
  f1_N_per_kmh: 0.0
  f2_N_per_kmh2: 0.0444
wheel_radius_m: 0.314
gears:
  - ratio: 3.4545454545454546   # 38/11
  - ratio: 1.8666666666666667   # 28/15
  - ratio: 1.15625              # 37/32
  - ratio: 0.8222222222222222   # 37/45
  - ratio: 0.66                 # 33/50
final_drive_ratio: 4.294117647058823   # 73/17
engine:
  description: PSA DV6 1.6 HDi 90 hp (66 kW) common-rail turbodiesel
  idle_rpm: 800
  min_drive_rpm: 900
  max_rpm: 4750
  cutoff_rpm: 1100
  rated_power_kW: 66
  rated_speed_rpm: 4000
  full_load:
    speed_rpm: [800, 1000, 1250, 1500, 1750, 2000, 2500, 3000, 3500, 4000, 4500, 4750]
    torque_Nm: [87.4, 119.6, 156.4, 184.0, 197.8, 197.8, 188.6, 176.64, 161.0, 144.992, 115.0, 96.6]
fuel:
  type: diesel
# What the GTR 15 (WLTP) gear-shift baseline needs. Full-load ENGINE power = the brake
# torque of engine.py x engine speed (66.0 kW at 4000 rpm, the published rating). No WLTP
# road load or test mass is published for this van: the NEDC estimates above are reused
# (the defaults of the gtr15 block), which is an assumption of the example.
gtr15:
  rated_power_kW: 66.0
  rated_speed_rpm: 4000
  full_load:
    speed_rpm: [800, 1000, 1250, 1500, 1750, 2000, 2500, 3000, 3500, 4000, 4500, 4750]
    power_kW: [7.959, 13.614, 22.253, 31.416, 39.401, 45.029, 53.669, 60.319, 64.141, 66.015, 58.905, 52.229]
