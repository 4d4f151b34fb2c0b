"""Built-in cycles ``nedc_manual`` and ``nedc_automatic``, built from the UN/ECE R83 Annex 4a tables."""

from __future__ import annotations

from gsi_assess import hookimpl
from gsi_assess.contract import CycleSpec
from gsi_assess.nedc import nedc_automatic, nedc_manual


@hookimpl
def gsi_assess_cycles():
    return [
        CycleSpec("nedc_manual", nedc_manual,
                  "NEDC (UN/ECE R83 Annex 4a), manual-gearbox trace with prescribed gears; 1180 s"),
        CycleSpec("nedc_automatic", nedc_automatic,
                  "NEDC (UN/ECE R83 Annex 4a), automatic-transmission trace; 1180 s; STD = R83 shift times"),
    ]
