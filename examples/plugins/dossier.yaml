# Example dossier of the plugin-author kit: every kind of plugin at work in one assessment.
# Install the kit first (docs/plugins.md):  pip install examples/plugins/gsi-assess-example-plugins
# then run:                                  gsi-assess examples/plugins/dossier.yaml
#
# From the kit (gsi-assess-example-plugins):
#   vehicle           example-car          a compact car with a MEASURED fuel map shipped as a package resource
#   cycle             hill_loop            a SYNTHETIC urban + rural loop with a 3 % grade
#   shift strategy    rpm_band             schedule RPM: shift on engine speed
#   search strategy   random_thresholds    proposes RND, simulated on every cycle
#   model backend     willans              a Willans-line engine, compared with the measured map
#   driver model      glance               drivers who see the advice when they glance at the panel
#   report writer     schedule_csv         schedules.csv, one row per cycle and schedule
format: gsi-assess-dossier
format_version: 1

assessment:
  report_number: GSI-EX-2026-KIT
  authority: Example Type-Approval Authority (fictitious)
  technical_service: Example Technical Service (fictitious)
  laboratory: Virtual chassis dynamometer (simulation only)
  manufacturer: Example manufacturer (plugin-author kit; not a real approval)
  vehicle:
    make: Example
    type: Compact car 1.9 TDI 66 kW
    variant: measured ORNL engine map
    category: M1
    vin: EXAMPLE000000KIT
  report_date: 2026-12-20
  place: Bath
  signatory: Example Signatory, Head of Technical Service
  remarks:
    - Example assessment of the gsi-assess plugin-author kit; every vehicle figure but the engine's is assumed.
    - No Type 1 test of this vehicle exists; every figure is simulated.

vehicle: example-car       # the kit's vehicle plugin: vehicle section and the lookup model on its map

cycles:
  - name: nedc_automatic   # a built-in cycle
    hz: 1
    start: hot
  - name: hill_loop        # the kit's cycle plugin
    hz: 1
    start: hot

baseline: TYP
gsi_schedule: RPM

schedules:
  - name: TYP              # the typical driver of EU GSI type approval (built in; applies to any cycle)
    strategy: typical_driver
  - name: RPM              # the kit's shift strategy: up at 1600 rpm, down below 1100 rpm (the limit)
    strategy: rpm_band
    upshift_rpm: 1600
    downshift_rpm: 1100

constraints:
  min_post_upshift_rpm: 1100

search:
  - strategy: random_thresholds   # the kit's search strategy: proposes RND
    cycle: nedc_automatic
    seed: 7
    samples: 300
    chosen_name: RND

# The kit's model backend, run over the same gear sequences as the measured map: how far is a
# textbook Willans line from the measured engine? Typical figures of a 1.9 l direct-injection
# diesel, ASSUMED (not fitted to the map): indicated efficiency 0.44, FMEP 0.9 bar + 0.2 bar per
# 1000 rpm, 500 W of accessories; LHV of the ORNL test fuel.
compare_models:
  - label: Willans line
    model:
      backend: willans
      displacement_l: 1.896
      indicated_efficiency: 0.44
      fmep_bar: 0.9
      fmep_bar_per_1000rpm: 0.2
      accessory_power_W: 500
      driveline_efficiency: 0.92
      lower_heating_value_MJ_kg: 42.937
      source: "typical figures of a 1.9 l DI diesel (assumed); LHV of the ORNL test fuel (ADVISOR fc_fuel_lhv)"

# The kit's driver model. ASSUMPTIONS about drivers: a glance at the panel every 4 s, each advice
# seen followed with probability 0.5; otherwise the driver keeps the baseline TYP.
driver_response:
  model: glance
  compliance: 0.5
  glance_interval_s: 4
  fallback: baseline
  drivers: 500
  seed: 3

outputs:
  writers: [json, html, schedule_csv]
