"""Built-in drive cycles kept as data in ``cycles/``: ARTEMIS CADC and WLTC (GTR 15).

Each is a CSV trace with its provenance note and a YAML of phases and published
figures, read by :func:`gsi_assess.cycle_data.load_csv_cycle`.
"""

from __future__ import annotations

from functools import partial

from gsi_assess import hookimpl
from gsi_assess.contract import CycleSpec
from gsi_assess.cycle_data import load_csv_cycle, read_cycle_metadata

CSV_CYCLES = (
    "cadc_urban",
    "cadc_rural_road",
    "cadc_motorway_130",
    "cadc_motorway_150",
    "wltc_class1",
    "wltc_class2",
    "wltc_class3a",
    "wltc_class3b",
)
"""Names of the cycles this plugin registers; each has ``cycles/NAME.yaml`` and its CSV."""


@hookimpl
def gsi_assess_cycles():
    return [CycleSpec(name, partial(load_csv_cycle, name), read_cycle_metadata(name)["description"])
            for name in CSV_CYCLES]
