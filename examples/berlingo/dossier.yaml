# Example GSI assessment: the study's Citroen Berlingo on the NEDC (hot start).
# Run it with:  gsi-assess examples/berlingo/dossier.yaml
# The vehicle comes from the example manufacturer plugin `gsi-assess-berlingo`
# (plugins/gsi-assess-berlingo); its fuel map is SYNTHETIC (see that plugin's README).
format: gsi-assess-dossier
format_version: 1

assessment:
  report_number: GSI-EX-2026-001
  authority: Example Type-Approval Authority (fictitious)
  technical_service: Example Technical Service (fictitious)
  laboratory: Virtual chassis dynamometer (simulation only)
  manufacturer: Example manufacturer (study vehicle; not a real approval)
  vehicle:
    make: Citroen
    type: Berlingo
    variant: LX 625 L1
    version: 1.6 HDi 90
    commercial_name: Berlingo
    category: N1
    vin: EXAMPLE000000001
  report_date: 2026-12-12
  place: Bath
  signatory: Example Signatory, Head of Technical Service
  remarks:
    - Example assessment reproducing the procedure of the study; the fuel map is synthetic.
    - The measured results are the study's published Type 1 tests (its Tables 4, 5 and 7), not tests of this model.

vehicle: berlingo          # from the vehicle plugin; `gsi-assess plugins` lists vehicles

# The fuel model is calibrated here from (virtual) chassis-dyno pedal-ramp recordings of gears 2, 3
# and 4 only; gears 1 and 5 are extrapolated through engine speed x net engine torque (study 4.1).
# The recordings are SYNTHETIC (dyno/README.md): made by `gsi-assess dyno simulate` from the
# plugin's truth engine. The settings are the study's (section 2.1), the defaults.
model:
  backend: ramp_calibration
  recordings:
    - dyno/*.csv
  extrapolate: [1, 5]
  source: "SYNTHETIC virtual-dynamometer ramp tests of the gsi-assess-berlingo truth engine (dyno/README.md)"

cycles:
  - name: nedc_automatic   # the study drives the automatic-transmission trace
    hz: 10                 # the study simulates at 10 Hz
    start: hot

baseline: STD
gsi_schedule: C            # the study's best schedule within its drivability limits

schedules:
  - name: STD              # R83 manual shift times applied to the automatic trace
    strategy: r83
  # The study's Table 3: road speed [km/h] at which gears 2..5 are engaged.
  - name: A
    strategy: speed_thresholds
    upshift_kmh: [21.5, 32.0, 46.9, 65.3]
  - name: B
    strategy: speed_thresholds
    upshift_kmh: [21.5, 30.0, 41.9, 65.3]
  - name: C
    strategy: speed_thresholds
    upshift_kmh: [19.3, 30.0, 36.9, 50.0]

constraints:
  min_post_upshift_rpm: 1100   # the study's lowest limit (schedule C)

search:
  # The study's exhaustive search: upshift points moved in 50 rpm steps from 500 rpm below to
  # 200 rpm above the baseline (its Table 3 STD column), plus the exact optimum of a 0.1 km/h grid.
  - strategy: grid
    center_kmh: [15.1, 32.7, 50.1, 68.5]
    step_rpm: 50
    below_rpm: 500
    above_rpm: 200
    fine_step_kmh: 0.1
    chosen_name: OPT
  # The lowest fuel any gear sequence can reach under the same limits: every schedule's optimality gap.
  - strategy: dp
    min_dwell_s: 1.0

# The study's published chassis-dynamometer Type 1 results (Tables 4, 5 and 7) as summaries.
# Table 5 prints no n; it breaks down the hot-start tests of Table 4, so Table 4's n is used.
measurements:
  fuel_from_bags: r101          # only used by tests given as bag results
  tests: []                     # individual tests: none published
  summaries:
    # Table 4 - hot start, total NEDC
    - {schedule: STD, start: hot, phase: total, n: 6, mean_fuel_g: 445.5, sd_fuel_g: 4.90, source: "study Table 4"}
    - {schedule: A,   start: hot, phase: total, n: 4, mean_fuel_g: 439.4, sd_fuel_g: 4.31, source: "study Table 4"}
    - {schedule: B,   start: hot, phase: total, n: 5, mean_fuel_g: 435.4, sd_fuel_g: 5.23, source: "study Table 4"}
    - {schedule: C,   start: hot, phase: total, n: 5, mean_fuel_g: 429.6, sd_fuel_g: 2.71, source: "study Table 4"}
    # Table 5 - hot start, Part 1 (urban)
    - {schedule: STD, start: hot, phase: part1, n: 6, mean_fuel_g: 195.7, sd_fuel_g: 2.13, source: "study Table 5 (n from Table 4)"}
    - {schedule: A,   start: hot, phase: part1, n: 4, mean_fuel_g: 186.5, sd_fuel_g: 2.40, source: "study Table 5 (n from Table 4)"}
    - {schedule: B,   start: hot, phase: part1, n: 5, mean_fuel_g: 183.6, sd_fuel_g: 3.15, source: "study Table 5 (n from Table 4)"}
    - {schedule: C,   start: hot, phase: part1, n: 5, mean_fuel_g: 178.1, sd_fuel_g: 1.05, source: "study Table 5 (n from Table 4)"}
    # Table 5 - hot start, Part 2 (extra-urban)
    - {schedule: STD, start: hot, phase: part2, n: 6, mean_fuel_g: 249.8, sd_fuel_g: 3.51, source: "study Table 5 (n from Table 4)"}
    - {schedule: A,   start: hot, phase: part2, n: 4, mean_fuel_g: 252.9, sd_fuel_g: 2.67, source: "study Table 5 (n from Table 4)"}
    - {schedule: B,   start: hot, phase: part2, n: 5, mean_fuel_g: 251.8, sd_fuel_g: 4.67, source: "study Table 5 (n from Table 4)"}
    - {schedule: C,   start: hot, phase: part2, n: 5, mean_fuel_g: 251.5, sd_fuel_g: 1.69, source: "study Table 5 (n from Table 4)"}
    # Table 7 - cold start (Type 1), schedules STD and C
    - {schedule: STD, start: cold, phase: part1, n: 9, mean_fuel_g: 229.8, sd_fuel_g: 2.40, source: "study Table 7"}
    - {schedule: C,   start: cold, phase: part1, n: 3, mean_fuel_g: 208.0, sd_fuel_g: 1.87, source: "study Table 7"}
    - {schedule: STD, start: cold, phase: part2, n: 9, mean_fuel_g: 264.3, sd_fuel_g: 3.92, source: "study Table 7"}
    - {schedule: C,   start: cold, phase: part2, n: 3, mean_fuel_g: 264.8, sd_fuel_g: 0.62, source: "study Table 7"}
    - {schedule: STD, start: cold, phase: total, n: 9, mean_fuel_g: 494.1, sd_fuel_g: 4.89, source: "study Table 7"}
    - {schedule: C,   start: cold, phase: total, n: 3, mean_fuel_g: 472.8, sd_fuel_g: 1.65, source: "study Table 7"}

statistics:
  confidence: 0.95
  test: student              # the study's two-tailed unpaired t-test

# Intervals on every modelled fuel figure and saving (the defaults, stated here): the ramp tests are
# reweighted in 200 Bayesian-bootstrap replicates (seed 1) and every surface refitted, plus the
# model-form error of every gear measured on the ramp data; 95 % intervals.
uncertainty:
  replicates: 200
  seed: 1
  confidence: 0.95

# What real drivers get. ASSUMPTIONS about drivers, not measurements (none of this vehicle's indicator
# exist): each upshift advice followed with probability 0.5, after a reaction delay drawn from a
# lognormal distribution (median 1.5 s, geometric SD 2); otherwise the driver keeps the baseline STD.
# The report shows the saving at every compliance from 0 to 100 % as well.
driver_response:
  model: advice_follower
  compliance: 0.5
  delay: {distribution: lognormal, median_s: 1.5, gsd: 2.0}
  fallback: baseline
  drivers: 2000
  seed: 1

outputs:
  writers: [json, html, pdf]  # pdf: signed with the authority's key (--settings FILE, or --test-pki DIR)
