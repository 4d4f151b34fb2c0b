"""What plugins get to see while a dossier is resolved and run."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from .dossier import LoadedDossier, _loc
from .errors import UserError
from .progress import SILENT


@dataclass
class RunContext:
    """Passed to plugin ``build``/``gears``/``write`` callables.

    ``field`` is the dossier field path of the item being built, so a plugin's
    errors can name it; :meth:`error` adds the dossier file and line.
    """

    loaded: LoadedDossier
    registry: Any
    vehicle: Any = None
    vehicle_section: Any = None
    """The dossier's vehicle section (edge units), for strategies that need more than the SI vehicle."""
    field: str = ""
    fields: Any = None
    """Per-gear physics of the cycle being run (:class:`~gsi_assess.simulate.GearFields`)."""
    baseline_sequence: Any = None
    """Gear sequence of the baseline schedule on the cycle being run."""
    inputs: list = dataclasses.field(default_factory=list)
    """(role, path as given, resolved path) of every input file used."""
    progress: Any = SILENT
    """Where long work reports (:class:`gsi_assess.progress.Reporter`): ``with ctx.progress.step(...)``."""
    _cycles: dict = dataclasses.field(default_factory=dict)

    def at(self, field_path: str, **changes) -> "RunContext":
        """A copy for building the item at ``field_path``."""
        return replace(self, field=field_path, **changes)

    def error(self, message: str, *, field: str | None = None, hint: str | None = None) -> UserError:
        """A :class:`UserError` located in the dossier at ``field`` (default: the current item)."""
        field = field or self.field
        return UserError(message, file=self.loaded.path, field=field or None,
                         line=self.loaded.document.line_of(_loc(field)) if field else None, hint=hint)

    def resolve_path(self, value: str, *, field: str) -> Path:
        """A file named in the dossier, relative to it; recorded as an input."""
        path = self.loaded.resolve_path(value, field=field)
        self.inputs.append((field, value, path))
        return path

    def load_cycle(self, name: str):
        """A registered cycle at its native rate (cached per run)."""
        if name not in self._cycles:
            self._cycles[name] = self.registry.get("cycle", name, field=self.field or None,
                                                   file=str(self.loaded.path)).load()
        return self._cycles[name]
