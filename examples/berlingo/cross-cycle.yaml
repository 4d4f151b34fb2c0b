# Do the NEDC savings travel? The study's Berlingo on the NEDC, ARTEMIS CADC Urban, Rural Road and
# Motorway 130, and WLTC class 3b (issue 7 and issue 9 of gsi-assess).
# Baselines: NEDC = R83 shift times (STD); CADC = the "typical driver" of EU GSI type approval;
# WLTC = the UN GTR 15 Annex 2 gear-shift calculation (the WLTP baseline).
# Candidates: the study's schedule C, the NEDC-optimised schedule (OPT, found by the grid search on
# the NEDC and applied unchanged everywhere), the rule-based GSI logic, and the DP bound per cycle.
format: gsi-assess-dossier
format_version: 1

assessment:
  report_number: GSI-EX-2026-002
  title: Efficacy of the gear shift indicator across cycles
  authority: Example Type-Approval Authority (fictitious)
  technical_service: Example Technical Service (fictitious)
  laboratory: Virtual chassis dynamometer (simulation only)
  manufacturer: Example manufacturer (study vehicle; not a real approval)
  vehicle:
    make: Citroen
    type: Berlingo
    variant: LX 625 L1
    version: 1.6 HDi 90
    category: N1
    vin: EXAMPLE000000001
  report_date: 2026-12-12
  place: Bath
  signatory: Example Signatory, Head of Technical Service
  remarks:
    - Simulation only; the fuel map is synthetic (see the vehicle plugin).

vehicle: berlingo

cycles:
  - {name: nedc_automatic, hz: 10}
  - {name: cadc_urban, hz: 10, baseline: TYP}
  - {name: cadc_rural_road, hz: 10, baseline: TYP}
  - {name: cadc_motorway_130, hz: 10, baseline: TYP}
  - {name: wltc_class3b, hz: 10, baseline: WLTP}

baseline: STD
gsi_schedule: GSI

schedules:
  - {name: STD, strategy: r83}
  - {name: TYP, strategy: typical_driver}
  - {name: WLTP, strategy: gtr15}
  - {name: C, strategy: speed_thresholds, upshift_kmh: [19.3, 30.0, 36.9, 50.0]}
  - {name: GSI, strategy: gsi_logic, min_reserve_Nm: 20, min_upshift_rpm: 1100, dwell_s: 2}

constraints:
  min_post_upshift_rpm: 1100

search:
  - {strategy: grid, cycle: nedc_automatic, center_kmh: [15.1, 32.7, 50.1, 68.5], chosen_name: OPT}
  - {strategy: gsi_logic, cycle: nedc_automatic, chosen_name: GSI-OPT}   # calibrate the GSI logic on the NEDC
  - {strategy: dp, cycle: nedc_automatic}
  - {strategy: dp, cycle: cadc_urban}
  - {strategy: dp, cycle: cadc_rural_road}
  - {strategy: dp, cycle: cadc_motorway_130}
  - {strategy: dp, cycle: wltc_class3b}

outputs:
  writers: [json, html]
