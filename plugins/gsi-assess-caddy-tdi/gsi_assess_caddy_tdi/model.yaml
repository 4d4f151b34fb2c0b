# The `model` section of a gsi-assess dossier for the Caddy-class van: the `lookup` backend on the
# MEASURED hot (fully warmed) fuel map of the VW 1.9 TDI (data/SOURCES.md). The map is in brake
# (crankshaft) torque, as an engine dynamometer measures it; the backend looks it up at
# net torque / 0.92 (the driveline efficiency vehicle.yaml explains).
# File names are relative to this plugin's package; the plugin resolves them when it loads.
backend: lookup
file: data/fuel_map_hot.csv
map_torque: brake
driveline_efficiency: 0.92
full_load_file: data/full_load.csv
source: "MEASURED: VW 1.9 TDI steady-state fuel map, fully warmed engine (ORNL 1999, NREL ADVISOR FC_CI67_emis.m)"
