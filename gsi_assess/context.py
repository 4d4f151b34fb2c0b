"""What plugins get to see while a dossier is resolved and run (:class:`RunContext`)."""

from __future__ import annotations

import dataclasses
import glob
import os
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from .contract import InputSource
from .dossier import LoadedDossier, _loc
from .errors import UserError
from .progress import SILENT


@dataclass
class RunContext:
    """Passed to plugin ``build``, ``gears``, ``run`` and ``check`` callables.

    ``field`` is the dossier field path of the item being built (e.g.
    ``schedules[2]``), so a plugin's errors can name it: :meth:`error` adds the
    dossier file and line. ``package`` is set while a section supplied by a
    vehicle plugin is built: relative file names then resolve against that
    package's resources (:meth:`resolve_path`), not against the dossier.
    """

    loaded: LoadedDossier
    """The dossier being run."""
    registry: Any
    """The :class:`~gsi_assess.plugins.Registry` (every plugin's items)."""
    vehicle: Any = None
    """The SI vehicle (:class:`~gsi_assess.vehicle.Vehicle`), once resolved."""
    vehicle_section: Any = None
    """The dossier's vehicle section (edge units), for strategies that need more than the SI vehicle."""
    field: str = ""
    """Dossier field path of the item being built or run."""
    fields: Any = None
    """Per-gear physics of the cycle being run (:class:`~gsi_assess.simulate.GearFields`)."""
    baseline_sequence: Any = None
    """Gear sequence of the baseline schedule on the cycle being run (None while computing the baseline)."""
    package: str | None = None
    """Import package whose resources relative file names resolve against (None: the dossier's folder)."""
    inputs: list[InputSource] = dataclasses.field(default_factory=list)
    """Every input file used so far (shared by all copies made with :meth:`at`)."""
    progress: Any = SILENT
    """Where long work reports (:class:`gsi_assess.progress.Reporter`): ``with ctx.progress.step(...)``."""
    _cycles: dict = dataclasses.field(default_factory=dict)

    def at(self, field_path: str, **changes) -> "RunContext":
        """A copy for building the item at ``field_path`` (sharing the run's inputs and cycle cache)."""
        return replace(self, field=field_path, **changes)

    def error(self, message: str, *, field: str | None = None, hint: str | None = None) -> UserError:
        """A :class:`UserError` located in the dossier at ``field`` (default: the current item)."""
        field = field or self.field
        return UserError(message, file=self.loaded.path, field=field or None,
                         line=self.loaded.document.line_of(_loc(field)) if field else None, hint=hint)

    @property
    def base_dir(self) -> Path:
        """The folder relative file names resolve against: the package's, or the dossier's."""
        if self.package is not None:
            from .resources import package_root

            return package_root(self.package)
        return self.loaded.base_dir

    def resolve_path(self, value: str, *, field: str, kind: str = "data") -> Path:
        """A file named at ``field``: relative to the dossier (confined to its folder tree, regular, within the
        size limits of ``kind``, 'data' or 'yaml'), or a resource of :attr:`package`; recorded as an input of
        the run (with its package, for a resource)."""
        if self.package is not None:
            from .resources import plugin_resource

            try:
                resource = plugin_resource(self.package, value)
            except UserError as exc:
                raise self.error(f"{exc.message} (named by the vehicle plugin)", field=field, hint=exc.hint) from None
            path = resource.local_path()
            self.inputs.append(InputSource(role=field, given=resource.path, path=path, package=self.package))
            return path
        path = self.loaded.resolve_path(value, field=field, kind=kind)
        self.inputs.append(InputSource(role=field, given=value, path=path))
        return path

    def expand(self, pattern: str, *, field: str) -> list[str]:
        """The file names (sorted) a glob ``pattern`` matches: in the dossier's folder tree (confined and
        bounded like every dossier file), or among the resources of :attr:`package`; an error if none."""
        if self.package is None:
            from .inputfiles import expand

            loaded = self.loaded
            return [name for name, _ in expand(pattern, base=loaded.base_dir, field=field, document=loaded.path,
                                               line=loaded.document.line_of(_loc(field)))]
        base = self.base_dir
        matches = sorted(p for p in glob.glob(str(base / pattern)) if os.path.isfile(p))
        if not matches:
            raise self.error(f"{pattern!r} matches no file of package {self.package!r}", field=field)
        return [Path(os.path.relpath(p, base)).as_posix() for p in matches]

    def record_resource(self, resource, *, role: str) -> None:
        """Record a plugin's :class:`~gsi_assess.resources.PluginResource` (e.g. a cycle's trace) as an input."""
        self.inputs.append(InputSource(role=role, given=resource.path, path=resource.local_path(),
                                       package=resource.package))

    def load_cycle(self, name: str):
        """A registered cycle at its native rate (cached per run)."""
        if name not in self._cycles:
            from .plugins import guarded

            entry = self.registry.entry("cycle", name, field=self.field or None, file=str(self.loaded.path))
            with guarded(entry, "load()"):
                self._cycles[name] = entry.spec.load()
        return self._cycles[name]
