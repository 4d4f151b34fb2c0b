# gsi-assess metadata for cadc_motorway_130.csv (the trace and its full provenance note are in that file).
# Read by gsi_assess.cycle_data.load_csv_cycle. Phase k covers [start_s, end_s); the last one includes its end.
name: cadc_motorway_130
data: cadc_motorway_130.csv
description: "ARTEMIS CADC Motorway 130 (Common Artemis Driving Cycles, 130 km/h variant); 1068 s, 28.74 km, max 131.8 km/h"
provenance: >-
  CADC Motorway 130 from the PyPI package carculator-utils 1.3.5 (carculator_utils/data/driving_cycles/car.csv,
  column 'CADC Motorway 130', BSD-3-Clause), one leading 0 km/h sample prepended; full note in
  cycles/cadc_motorway_130.csv.
phases:
  - {name: motorway, label: "Motorway 130", kind: motorway, start_s: 0, end_s: 1068}
published:
  duration_s: 1068
  source: "commonly quoted CADC duration (drive-cycles.md section 1; unverified against a publication)"
reference:
  # Computed from ../shared/data/cycles/cadc_motorway_130.csv (SOURCES.md table). Not published figures.
  distance_km: 28.7358
  max_speed_kmh: 131.8
  sum_of_speeds_kmh: 103448.7
