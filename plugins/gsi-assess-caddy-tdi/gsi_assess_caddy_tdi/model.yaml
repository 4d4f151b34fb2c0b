# The `model` section of a gsi-assess dossier for the Caddy-class van: the `lookup` backend on the
# MEASURED hot (fully warmed) fuel map of the VW 1.9 TDI (data/SOURCES.md). The map is in brake
# (crankshaft) torque, as an engine dynamometer measures it; the backend looks it up at
# net torque / 0.92 (the driveline efficiency vehicle.yaml explains).
# File names are relative to this plugin's package: gsi-assess reads them as its package resources.
backend: lookup
file: data/fuel_map_hot.csv
map_torque: brake
driveline_efficiency: 0.92
full_load_file: data/full_load.csv
source: "MEASURED: VW 1.9 TDI steady-state fuel map, fully warmed engine (ORNL 1999, NREL ADVISOR FC_CI67_emis.m)"
# Cold starts (start: cold): the MEASURED cold map and a lumped thermal model of the engine
# (gsi_assess/thermal.py). Fuel rate blended linearly in engine temperature from the cold map
# (ORNL: coolant and intake air held at 21.1 C) to the hot map (from 90 C on).
cold_start:
  cold_map_file: data/fuel_map_cold.csv
  cold_map_temperature_C: 21.1     # ORNL/ADVISOR fc_cold_tmp: the cold map's coolant and intake-air temperature
  hot_map_temperature_C: 90        # ASSUMED: "fully warmed" from here on (the study's hot-start criterion is oil
                                   # at 90 C); below the 99 C thermostat, so a warm engine cooling a little on an
                                   # overrun is still on the hot map
  cold_excess_scale: 1.0           # the cold map as measured
  thermal:
    # C = base engine (block and head) 1.8 kg/kW x 67.3 kW = 121.2 kg x 500 J/(kg K) (ADVISOR fc_base_mass,
    #     fc_cp: iron)                                                       60 599 J/K
    #   + coolant 6.0 l x 1.06 kg/l x 3500 J/(kg K) (50 % glycol; ASSUMED volume)  22 260 J/K
    #   + oil 4.3 l x 0.86 kg/l x 2000 J/(kg K) (ASSUMED volume)                    7 396 J/K
    heat_capacity_J_K: 90255
    ambient_conductance_W_K: 10    # ADVISOR fc_h2x_th_cond: engine to engine compartment, heater off
    exhaust_heat_fraction: 0.40    # ASSUMED: diesels send roughly 35-55 % of the heat not turned into work
                                   # out with the exhaust (the rest into coolant, oil and metal)
    thermostat_C: 99               # ADVISOR fc_tstat ("typically 95 +/- 5 C")
    lower_heating_value_MJ_kg: 42.937   # ORNL test fuel (ADVISOR fc_fuel_lhv)
    source: "ADVISOR FC_CI67_emis.m thermal data (fc_base_mass, fc_cp, fc_h2x_th_cond, fc_tstat, fc_fuel_lhv); coolant and oil volumes and the exhaust share assumed"
  source: "MEASURED: VW 1.9 TDI steady-state fuel map with coolant and intake air held at ~21.1 C (ORNL 1999, NREL ADVISOR fc_fuel_map_cold)"
