"""Built-in cycle ``csv``: a recorded trip read from a CSV file the dossier names (:mod:`gsi_assess.trips`)."""

from __future__ import annotations

from pathlib import Path

from gsi_assess import hookimpl
from gsi_assess.builtins import described
from gsi_assess.contract import CycleSpec


def read_trip(path: Path, entry):
    """The trip in ``path`` at the dossier entry's rate, with the repairs applied (``(DriveCycle, repairs)``)."""
    from gsi_assess.trips import load_trip

    return load_trip(path, hz=entry.hz, speed_unit=entry.speed_unit, time_column=entry.time_column,
                     speed_column=entry.speed_column, grade_column=entry.grade_column, repairs=entry.repairs,
                     name=entry.label or path.stem)


@hookimpl
def gsi_assess_cycles():
    return [CycleSpec("csv", None, described(__name__, "cycle")["csv"], read_file=read_trip)]
