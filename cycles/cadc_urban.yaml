# gsi-assess metadata for cadc_urban.csv (the trace and its full provenance note are in that file).
# Read by gsi_assess.cycle_data.load_csv_cycle. Phase k covers [start_s, end_s); the last one includes its end.
name: cadc_urban
data: cadc_urban.csv
description: "ARTEMIS CADC Urban (Common Artemis Driving Cycles); 993 s, 4.87 km, max 57.7 km/h"
provenance: >-
  CADC Urban from the PyPI package carculator-utils 1.3.5 (carculator_utils/data/driving_cycles/car.csv,
  column 'CADC Urban', BSD-3-Clause), values unchanged; full note in cycles/cadc_urban.csv.
phases:
  - {name: urban, label: "Urban", kind: urban, start_s: 0, end_s: 993}
published:
  # No publication with CADC summary figures could be retrieved (../shared/reference/drive-cycles.md
  # section 1, CADC): the duration is the commonly quoted one, unverified against André (2004).
  duration_s: 993
  source: "commonly quoted CADC duration (drive-cycles.md section 1; unverified against a publication)"
reference:
  # Computed from the independent copy ../shared/data/cycles/cadc_urban.csv (SOURCES.md table;
  # trapezoidal distance). Not published figures.
  distance_km: 4.8698
  max_speed_kmh: 57.7
  sum_of_speeds_kmh: 17531.2
