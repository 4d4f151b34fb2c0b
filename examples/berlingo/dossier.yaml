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

vehicle: berlingo          # from the vehicle plugin; `gsi-assess plugins` lists vehicles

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

outputs:
  writers: [json, html]
