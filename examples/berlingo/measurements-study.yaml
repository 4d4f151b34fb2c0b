# The study's published chassis-dynamometer results (gsi-methodology-paper,
# section 3, Tables 4, 5 and 7) as summaries: n, mean and sample SD of the
# fuel used [g] per schedule, start condition and NEDC part.
#
# Table 5 does not print n; it breaks down the same hot-start tests as Table 4,
# so Table 4's n (STD 6, A 4, B 5, C 5) is used for Part 1 and Part 2.
# Paste the block below into the example dossier as its `measurements` section.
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
