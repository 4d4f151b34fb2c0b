"""Built-in cycles ``nedc_manual`` and ``nedc_automatic``, built from the UN/ECE R83 Annex 4a tables."""

from __future__ import annotations

from gsi_assess import hookimpl
from gsi_assess.builtins import described
from gsi_assess.contract import CycleSpec
from gsi_assess.nedc import nedc_automatic, nedc_manual

_DESCRIBED = described(__name__, "cycle")


@hookimpl
def gsi_assess_cycles():
    return [
        CycleSpec("nedc_manual", nedc_manual, _DESCRIBED["nedc_manual"]),
        CycleSpec("nedc_automatic", nedc_automatic, _DESCRIBED["nedc_automatic"]),
    ]
