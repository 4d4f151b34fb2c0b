# gsi-assess metadata for wltc_class2.csv (the trace and its full provenance note are in that file).
# Read by gsi_assess.cycle_data.load_csv_cycle. Phase k covers [start_s, end_s); the last one includes its end.
# Road-type kinds (for cross-cycle summaries; a gsi-assess convention, not the GTR's): Low and Medium are
# urban (the "city" part of the WLTC), High rural, Extra High motorway.
name: wltc_class2
data: wltc_class2.csv
description: "WLTC class 2 (UN GTR 15 Annex 1, 22 < PMR <= 34 W/kg): Low2 + Medium2 + High2 + Extra High2; 1800 s, 22.65 km"
provenance: >-
  WLTC class 2 from the PyPI package wltp 0.1.2a0 (wltp/cycles/class2.py, EUPL), values unchanged;
  full note in cycles/wltc_class2.csv.
phases:
  - {name: low, label: "Low2", kind: urban, start_s: 0, end_s: 589}
  - {name: medium, label: "Medium2", kind: urban, start_s: 589, end_s: 1022}
  - {name: high, label: "High2", kind: rural, start_s: 1022, end_s: 1477}
  - {name: extra_high, label: "Extra High2", kind: motorway, start_s: 1477, end_s: 1800}
published:
  source: >-
    GTR 15 Annex 1 (text of draft WLTP-11-7e rev1: composition Low2, Medium2, High2, Extra High2, para. 3.2.1); check sums: the GTR's sums
    of the 1 Hz speeds per phase, boundary samples in both phases, as reproduced by JRCSTU/wltp
    (../shared/reference/drive-cycles.md section 1, WLTC)
  duration_s: 1800
  phase_durations_s: {low: 589, medium: 433, high: 455, extra_high: 323}
  check_sums_kmh: {low: 11162.2, medium: 17054.3, high: 24450.6, extra_high: 28869.8, total: 81536.9}
reference:
  # Computed from ../shared/data/cycles/wltc_class2.csv (drive-cycles.md "ours"). Not published figures.
  distance_km: {low: 3.101, medium: 4.737, high: 6.792, extra_high: 8.019, total: 22.6491}
  max_speed_kmh: {low: 51.4, medium: 74.7, high: 85.2, extra_high: 123.1}
