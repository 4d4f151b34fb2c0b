# gsi-assess metadata for wltc_class1.csv (the trace and its full provenance note are in that file).
# Read by gsi_assess.cycle_data.load_csv_cycle. Phase k covers [start_s, end_s); the last one includes its end.
# Road-type kinds (for cross-cycle summaries; a gsi-assess convention, not the GTR's): Low and Medium are
# urban (the "city" part of the WLTC), High rural, Extra High motorway. Class 1 has Low and Medium only.
name: wltc_class1
data: wltc_class1.csv
description: "WLTC class 1 (UN GTR 15 Annex 1, PMR <= 22 W/kg): Low1 + Medium1 + Low1; 1611 s, 11.43 km"
provenance: >-
  WLTC class 1 from the PyPI package wltp 0.1.2a0 (wltp/cycles/class1.py, EUPL), Low1 + Medium1 as in the
  source and Low1 appended once more (GTR 15 Annex 1 para. 3.1.1); full note in cycles/wltc_class1.csv.
phases:
  - {name: low, label: "Low1", kind: urban, start_s: 0, end_s: 589}
  - {name: medium, label: "Medium1", kind: urban, start_s: 589, end_s: 1022}
  - {name: low_repeat, label: "Low1 (repeated)", kind: urban, start_s: 1022, end_s: 1611}
published:
  source: >-
    GTR 15 Annex 1 (text of draft WLTP-11-7e rev1: composition Low1 + Medium1 + Low1, para. 3.1.1); check sums: the GTR's sums of the
    1 Hz speeds per phase, boundary samples in both phases, as reproduced by JRCSTU/wltp
    (../shared/reference/drive-cycles.md section 1, WLTC)
  duration_s: 1611
  phase_durations_s: {low: 589, medium: 433, low_repeat: 589}
  check_sums_kmh: {low: 11988.4, medium: 17162.8, low_repeat: 11988.4, total: 41139.6}
reference:
  # Computed from ../shared/data/cycles/wltc_class1.csv (drive-cycles.md "ours"). Not published figures.
  distance_km: {low: 3.330, medium: 4.767, low_repeat: 3.330, total: 11.4277}
  max_speed_kmh: {low: 49.1, medium: 64.4, low_repeat: 49.1}
