# gsi-assess metadata for cadc_rural_road.csv (the trace and its full provenance note are in that file).
# Read by gsi_assess.cycle_data.load_csv_cycle. Phase k covers [start_s, end_s); the last one includes its end.
name: cadc_rural_road
data: cadc_rural_road.csv
description: "ARTEMIS CADC Rural Road (Common Artemis Driving Cycles); 1082 s, 17.27 km, max 111.5 km/h"
provenance: >-
  CADC Rural Road from the PyPI package carculator-utils 1.3.5 (carculator_utils/data/driving_cycles/car.csv,
  column 'CADC Road', BSD-3-Clause), one leading 0 km/h sample prepended; full note in cycles/cadc_rural_road.csv.
phases:
  - {name: rural_road, label: "Rural Road", kind: rural, start_s: 0, end_s: 1082}
published:
  duration_s: 1082
  source: "commonly quoted CADC duration (drive-cycles.md section 1; unverified against a publication)"
reference:
  # Computed from ../shared/data/cycles/cadc_rural_road.csv (SOURCES.md table). Not published figures.
  distance_km: 17.2725
  max_speed_kmh: 111.5
  sum_of_speeds_kmh: 62180.9
