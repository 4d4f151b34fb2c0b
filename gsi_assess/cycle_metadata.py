"""The YAML metadata of the drive cycles kept as data (``cycles/NAME.yaml``; :mod:`gsi_assess.cycle_data`).

Apart from the trace reader so that listing the cycles (their one-line descriptions) needs no numpy.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from .resources import data_dir

_YAML_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class CycleDataError(ValueError):
    """A cycle data file shipped with gsi-assess is malformed."""


def read_cycle_metadata(name: str, *, directory: Path | None = None) -> dict:
    """The parsed ``NAME.yaml``, checked for the keys the loader needs."""
    path = (directory or data_dir("cycles")) / f"{name}.yaml"
    try:
        meta = yaml.load(path.read_text(encoding="utf-8"), Loader=_YAML_LOADER)
    except FileNotFoundError:
        raise CycleDataError(f"{path}: no metadata file for cycle {name!r}") from None
    if not isinstance(meta, dict):
        raise CycleDataError(f"{path}: expected a mapping")
    missing = [k for k in ("name", "data", "description", "provenance", "phases") if k not in meta]
    if missing:
        raise CycleDataError(f"{path}: missing {', '.join(missing)}")
    if meta["name"] != name:
        raise CycleDataError(f"{path}: names cycle {meta['name']!r}, expected {name!r}")
    return meta
