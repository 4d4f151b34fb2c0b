# Example GSI assessment on a MEASURED engine: a Caddy-class N1 van with the VW 1.9 TDI whose
# steady-state fuel map Oak Ridge National Laboratory measured (plugin gsi-assess-caddy-tdi,
# plugins/gsi-assess-caddy-tdi; its README says which vehicle figures are measured and which assumed).
# Run it with:  gsi-assess examples/caddy/dossier.yaml
# The study's procedure (GSI-methodology study, sections 2.2 and 4): STD on the NEDC automatic
# trace, three schedules designed with the study's rule, the exhaustive grid search with its
# Pareto front, and the DP bound.
format: gsi-assess-dossier
format_version: 1

assessment:
  report_number: GSI-EX-2026-002
  authority: Example Type-Approval Authority (fictitious)
  technical_service: Example Technical Service (fictitious)
  laboratory: Virtual chassis dynamometer (simulation only)
  manufacturer: Example manufacturer (example vehicle; not a real approval)
  vehicle:
    make: Example (Caddy-class panel van)
    type: N1 van 1.9 TDI 66 kW
    variant: measured ORNL engine map
    category: N1
    vin: EXAMPLE000000002
  report_date: 2026-12-12
  place: Bath
  signatory: Example Signatory, Head of Technical Service
  remarks:
    - Example assessment on a measured engine map (VW 1.9 TDI, ORNL 1999, via NREL ADVISOR); the body, road load and gearing are assumed (see the vehicle plugin).
    - No Type 1 test of this vehicle exists; every figure is simulated.

vehicle: caddy-tdi   # the plugin supplies the model too: the lookup backend on the measured hot map

cycles:
  - name: nedc_automatic   # the study drives the automatic-transmission trace
    hz: 10                 # the study simulates at 10 Hz
    start: hot
  # The Type 1 test proper: a cold start after an R83 soak (20-30 C; the study's cell: 25 C), with the
  # plugin's thermal model and measured cold map, parameters as documented (no fit). The study's measured
  # cold and hot STD (Berlingo, Tables 4, 5 and 7) are given only to be reported beside the model's.
  - name: nedc_automatic
    label: nedc_cold
    hz: 10
    start: cold
    soak_temperature_C: 25
    warmup_fit:
      fit: none
      measured_cold_fuel_g: {part1: 229.8, part2: 264.3, total: 494.1}
      measured_hot_fuel_g: {part1: 195.7, part2: 249.8, total: 445.5}
      source: "study Tables 4, 5 and 7: Citroen Berlingo 1.6 HDi 90, STD (another engine of this class)"
  # The same cold start with the size of the cold penalty fitted so that STD's cold/hot ratio is the
  # study's measured 494.1 / 445.5 g: this engine if it started as far from warm as the study's did (the
  # heat capacity alone cannot reach that ratio with this cold map; results.json says how far it gets).
  - name: nedc_automatic
    label: nedc_cold_fitted
    hz: 10
    start: cold
    soak_temperature_C: 25
    warmup_fit:
      fit: cold_excess
      measured_cold_fuel_g: {part1: 229.8, part2: 264.3, total: 494.1}
      measured_hot_fuel_g: {part1: 195.7, part2: 249.8, total: 445.5}
      source: "study Tables 4, 5 and 7: Citroen Berlingo 1.6 HDi 90, STD (another engine of this class)"

baseline: STD
gsi_schedule: C

# A, B and C follow the study's design rule (section 2.2): every upshift at a higher road speed than
# the one before, and a minimum engine speed after the upshift of 1300, 1200 and 1100 rpm. Here each
# upshift is at the lowest road speed, on a 0.1 km/h grid, that meets the limit in this vehicle's
# gears (2nd 70.70, 3rd 45.40, 4th 32.43, 5th 25.24 rpm per km/h): speed = limit / (rpm per km/h),
# rounded up. Downshifts 0.5 km/h lower, de-clutch points those of STD (the study's).
schedules:
  - name: STD              # R83 manual shift times applied to the automatic trace
    strategy: r83
  - name: A                # >= 1300 rpm after every upshift
    strategy: speed_thresholds
    upshift_kmh: [18.4, 28.7, 40.1, 51.5]
  - name: B                # >= 1200 rpm
    strategy: speed_thresholds
    upshift_kmh: [17.0, 26.5, 37.1, 47.6]
  - name: C                # >= 1100 rpm, the study's lowest limit
    strategy: speed_thresholds
    upshift_kmh: [15.6, 24.3, 34.0, 43.6]

constraints:
  min_post_upshift_rpm: 1100

# The study's calibration procedure on a real engine (section 2.1): quadratic surfaces per gear
# calibrated from pedal-ramp recordings of gears 2-4 (gears 1 and 5 extrapolated), recorded on the
# virtual chassis dynamometer from the MEASURED map (dyno/README.md). Every schedule is also simulated
# with it: how much of a GSI saving survives the quadratic approximation of a real engine?
compare_models:
  - label: quadratic, calibrated from ramp tests
    model:
      backend: ramp_calibration
      recordings:
        - dyno/*.csv
      extrapolate: [1, 5]
      source: "virtual-dynamometer ramp tests of gears 2-4 with the measured VW 1.9 TDI map as the engine (dyno/README.md)"

search:
  # The study's exhaustive search: upshift points in 50 rpm steps from 500 rpm below to 200 rpm above
  # the baseline's observed first upshift speeds (the default centre), plus the exact optimum of a
  # 0.1 km/h grid.
  - strategy: grid
    step_rpm: 50
    below_rpm: 500
    above_rpm: 200
    fine_step_kmh: 0.1
    chosen_name: OPT
  - strategy: dp
    min_dwell_s: 1.0

outputs:
  writers: [json, html, pdf]  # pdf: signed with the authority's key (--settings FILE, or --test-pki DIR)
