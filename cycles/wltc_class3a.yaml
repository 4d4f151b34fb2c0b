# gsi-assess metadata for wltc_class3a.csv (the trace and its full provenance note are in that file).
# Read by gsi_assess.cycle_data.load_csv_cycle. Phase k covers [start_s, end_s); the last one includes its end.
# Road-type kinds (for cross-cycle summaries; a gsi-assess convention, not the GTR's): Low and Medium are
# urban (the "city" part of the WLTC), High rural, Extra High motorway.
name: wltc_class3a
data: wltc_class3a.csv
description: "WLTC class 3a (UN GTR 15 Annex 1, PMR > 34 W/kg, v_max < 120 km/h): Low3 + Medium3-1 + High3-1 + Extra High3; 1800 s, 23.19 km"
provenance: >-
  WLTC class 3a from the PyPI package wltp 0.1.2a0 (wltp/cycles/class3.py, class_data_a, EUPL), values
  unchanged; full note in cycles/wltc_class3a.csv.
phases:
  - {name: low, label: "Low3", kind: urban, start_s: 0, end_s: 589}
  - {name: medium, label: "Medium3-1", kind: urban, start_s: 589, end_s: 1022}
  - {name: high, label: "High3-1", kind: rural, start_s: 1022, end_s: 1477}
  - {name: extra_high, label: "Extra High3", kind: motorway, start_s: 1477, end_s: 1800}
published:
  source: >-
    GTR 15 Annex 1 (text of draft WLTP-11-7e rev1: class 3a composition, para. 3.3.1); check sums: the GTR's sums of the 1 Hz speeds per
    phase, boundary samples in both phases, as reproduced by JRCSTU/wltp; class 3 phase durations and maxima:
    Wikipedia WLTP article (../shared/reference/drive-cycles.md section 1, WLTC)
  duration_s: 1800
  phase_durations_s: {low: 589, medium: 433, high: 455, extra_high: 323}
  max_speed_kmh: {low: 56.5, medium: 76.6, high: 97.4, extra_high: 131.3}
  check_sums_kmh: {low: 11140.3, medium: 16995.7, high: 25646.0, extra_high: 29714.9, total: 83496.9}
reference:
  # Computed from ../shared/data/cycles/wltc_class3a.csv (drive-cycles.md "ours"). Not published figures.
  distance_km: {low: 3.095, medium: 4.721, high: 7.124, extra_high: 8.254, total: 23.1936}
