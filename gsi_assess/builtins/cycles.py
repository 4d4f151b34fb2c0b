"""Built-in drive cycles."""

from __future__ import annotations

from gsi_assess import hookimpl
from gsi_assess.errors import UserError
from gsi_assess.nedc import nedc_automatic, nedc_manual
from gsi_assess.specs import CycleSpec


def _recorded_trip():
    raise UserError("the csv cycle is a recorded trip: name it in a dossier with `file:` "
                    "(cycles: [{name: csv, file: trip.csv}])")


@hookimpl
def gsi_assess_cycles():
    return [
        CycleSpec("nedc_manual", nedc_manual,
                  "NEDC (UN/ECE R83 Annex 4a), manual-gearbox trace with prescribed gears; 1180 s"),
        CycleSpec("nedc_automatic", nedc_automatic,
                  "NEDC (UN/ECE R83 Annex 4a), automatic-transmission trace; 1180 s; STD = R83 shift times"),
        CycleSpec("csv", _recorded_trip,
                  "a recorded trip from a CSV file (time, speed, optional grade), validated and resampled"),
    ]
