"""Built-in drive cycles kept as data in ``cycles/``: ARTEMIS CADC and WLTC (GTR 15).

Each is a CSV trace with its provenance note and a YAML of phases and published
figures, read by :func:`gsi_assess.cycle_data.load_csv_cycle`.
"""

from __future__ import annotations

from functools import partial

from gsi_assess import hookimpl
from gsi_assess.builtins import CSV_CYCLES, described
from gsi_assess.contract import CycleSpec
from gsi_assess.cycle_data import load_csv_cycle


@hookimpl
def gsi_assess_cycles():
    return [CycleSpec(name, partial(load_csv_cycle, name), description)
            for name, description in described(__name__, "cycle").items()]
