"""Cycle plugin: ``hill_loop``, a synthetic 600 s drive with an urban and a rural phase and a road grade.

A cycle is a :class:`gsi_assess.DriveCycle`: sample times [s] from 0 in equal steps, the speed at
each sample in **m/s**, phases that cover the trace end to end (each with a ``kind``: ``urban``,
``rural``, ``motorway`` or ``mixed``), a one-line description, its provenance, and optionally a
road grade per sample [%]. ``load()`` returns it at its native rate (here 1 Hz); the pipeline
resamples it to the dossier's ``cycles[i].hz``.

The trace is kept as waypoints in ``data/hill_loop.csv``, a package resource: naming it in
``DriveCycle.resources`` makes results.json record it (package, path, SHA-256).

numpy and the cycle types are imported inside the functions: the hook runs whenever the registry is
built (``gsi-assess plugins`` too), the trace is built only when a dossier uses it.
"""

from __future__ import annotations

import csv
from typing import TYPE_CHECKING

from gsi_assess import CycleSpec, hookimpl, plugin_resource

from . import PACKAGE

if TYPE_CHECKING:
    import numpy as np

    from gsi_assess import DriveCycle

WAYPOINTS = "data/hill_loop.csv"
"""The waypoint file (columns time_s [s], speed_kmh [km/h], grade_pct [%]), relative to the package."""

SAMPLE_STEP_S = 1.0
"""Native sampling interval of the cycle [s]."""

URBAN_END_S = 300.0
"""End of the urban phase and start of the rural one [s]."""

KMH_PER_M_S = 3.6


def read_waypoints(text: str) -> tuple["np.ndarray", "np.ndarray", "np.ndarray"]:
    """(time [s], speed [km/h], grade [%]) of the waypoint CSV ``text`` ('#' lines are its provenance note)."""
    import numpy as np

    rows = list(csv.DictReader(line for line in text.splitlines() if not line.startswith("#")))
    columns = [np.array([float(row[name]) for row in rows]) for name in ("time_s", "speed_kmh", "grade_pct")]
    return columns[0], columns[1], columns[2]


def hill_loop() -> "DriveCycle":
    """The cycle at 1 Hz: the waypoints interpolated linearly."""
    import numpy as np

    from gsi_assess import DriveCycle, Phase

    resource = plugin_resource(PACKAGE, WAYPOINTS)
    time_wp, speed_wp_kmh, grade_wp = read_waypoints(resource.read_text())
    time_s = np.arange(0.0, time_wp[-1] + SAMPLE_STEP_S / 2, SAMPLE_STEP_S)
    return DriveCycle(
        name="hill_loop",
        time_s=time_s,
        speed_m_s=np.interp(time_s, time_wp, speed_wp_kmh) / KMH_PER_M_S,
        phases=(Phase("urban", 0.0, URBAN_END_S, "Urban (three microtrips)", "urban"),
                Phase("rural", URBAN_END_S, float(time_s[-1]), "Rural (3 % climb and descent)", "rural")),
        description="Hill loop: SYNTHETIC 600 s urban and rural drive with a 3 % climb and descent",
        provenance=("SYNTHETIC: waypoints designed for the gsi-assess plugin-author kit "
                    "(gsi_assess_example_plugins/data/hill_loop.csv, SOURCES.md there), interpolated to 1 Hz"),
        grade_pct=np.interp(time_s, time_wp, grade_wp),
        resources=(resource,),
    )


@hookimpl
def gsi_assess_cycles():
    return [CycleSpec("hill_loop", hill_loop, "SYNTHETIC 600 s urban + rural loop with a 3 % climb and descent")]
