"""Example gsi-assess vehicle plugin on a measured engine: a Caddy-class N1 van with the VW 1.9 TDI
whose steady-state fuel map (fully warm and at ~21 °C) Oak Ridge National Laboratory measured.

The map, its full-load curve and ADVISOR's permission notice ship in ``data/`` (``SOURCES.md``
there gives the provenance); ``vehicle.yaml`` says which vehicle figures are measured and which
are assumed.
"""

__version__ = "0.1.0"
