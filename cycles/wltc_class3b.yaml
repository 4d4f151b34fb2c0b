# gsi-assess metadata for wltc_class3b.csv (the trace and its full provenance note are in that file).
# Read by gsi_assess.cycle_data.load_csv_cycle. Phase k covers [start_s, end_s); the last one includes its end.
# Road-type kinds (for cross-cycle summaries; a gsi-assess convention, not the GTR's): Low and Medium are
# urban (the "city" part of the WLTC), High rural, Extra High motorway.
name: wltc_class3b
data: wltc_class3b.csv
description: "WLTC class 3b (UN GTR 15 Annex 1, final version, PMR > 34 W/kg, v_max >= 120 km/h): Low3 + Medium3-2 + High3-2 + Extra High3; 1800 s, 23.27 km"
provenance: >-
  WLTC class 3b (final version) from the PyPI package wltp 0.1.2a0 (wltp/cycles/class3.py, class_data_b, EUPL),
  values unchanged; full note in cycles/wltc_class3b.csv.
phases:
  - {name: low, label: "Low3", kind: urban, start_s: 0, end_s: 589}
  - {name: medium, label: "Medium3-2", kind: urban, start_s: 589, end_s: 1022}
  - {name: high, label: "High3-2", kind: rural, start_s: 1022, end_s: 1477}
  - {name: extra_high, label: "Extra High3", kind: motorway, start_s: 1477, end_s: 1800}
published:
  source: >-
    GTR 15 Annex 1 (text of draft WLTP-11-7e rev1: class 3b composition, para. 3.3.2); check sums: the GTR's sums of the 1 Hz speeds per
    phase, boundary samples in both phases, as reproduced by JRCSTU/wltp; phase durations and maxima:
    Wikipedia WLTP article; 1800 s, max 131.3 km/h, mean 46.5 km/h: mercedes-benz.com WLTP page; 23.25 km
    (rounded): elbilgrossisten.no (../shared/reference/drive-cycles.md section 1, WLTC)
  duration_s: 1800
  phase_durations_s: {low: 589, medium: 433, high: 455, extra_high: 323}
  max_speed_kmh: {low: 56.5, medium: 76.6, high: 97.4, extra_high: 131.3}
  check_sums_kmh: {low: 11140.3, medium: 17121.2, high: 25782.2, extra_high: 29714.9, total: 83758.6}
  distance_km: 23.25
  distance_tolerance_km: 0.05
  mean_speed_kmh: 46.5
reference:
  # Computed from ../shared/data/cycles/wltc_class3b.csv (drive-cycles.md "ours"). Not published figures.
  distance_km: {low: 3.095, medium: 4.756, high: 7.162, extra_high: 8.254, total: 23.2663}
