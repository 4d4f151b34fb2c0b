"""Every resource limit gsi-assess applies to a dossier and the files it names, in one place.

A dossier is untrusted input: a submitter can ask for a YAML alias bomb, a 50 MB
file, a grid with a 10⁻⁹ rpm step or 5 000 schedules. Each such request is
refused *before* the computation, with the field, the estimate and the limit.
The defaults are generous for real assessments (the example dossiers use well
under a tenth of each) and keep a run within about 1 GB of memory (measured:
two 13.8-hour trips at 10 Hz with four schedules, 80 % of ``schedule_samples``,
peak 0.6 GB with the HTML report).

Only the authority can change a limit: on the command line
(``gsi-assess --limit NAME=VALUE …``) or in its settings file (``limits:``
mapping); never from a dossier. Code reads the limits in force with
:func:`active`; the command line applies the authority's with :func:`applied`.

The README's *Limits* table is generated from :class:`Limits` (``python -m gsi_assess.docs``).
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
from contextvars import ContextVar
from dataclasses import dataclass, field
from typing import Iterator, Mapping

from .errors import UserError


def _limit(default: int, unit: str, description: str):
    return field(default=default, metadata={"unit": unit, "description": description})


@dataclass(frozen=True)
class Limits:
    """The resource limits of one run. Every value is a whole number; 0 is not allowed."""

    # ------------------------------------------------------------------ files
    yaml_file_bytes: int = _limit(1 << 20, "bytes", "Size of a dossier, fleet file or any YAML file a dossier "
                                  "names (checked before it is read; a 1 MiB document parses in a few seconds).")
    data_file_bytes: int = _limit(64 << 20, "bytes", "Size of a data file a dossier names: recording, trip, fuel "
                                  "map or full-load CSV (checked before it is read).")
    data_file_lines: int = _limit(1_000_000, "lines", "Lines of a data file (a 10 Hz trip of 27 h).")
    input_files: int = _limit(1_000, "files", "Files one dossier names, glob matches included.")
    # ------------------------------------------------------------------- YAML
    yaml_nodes: int = _limit(200_000, "values", "Values (scalars, lists, mappings) of a YAML document, counted "
                             "with every alias expanded: an alias bomb is refused before anything expands it.")
    yaml_aliases: int = _limit(200, "aliases", "Aliases (`*name`) in a YAML document.")
    yaml_depth: int = _limit(40, "levels", "Nesting depth of lists and mappings in a YAML document.")
    text_chars: int = _limit(10_000, "characters", "Length of any one text value in a YAML document (remarks, "
                             "descriptions, sources).")
    name_chars: int = _limit(64, "characters", "Length of a name shown in tables and figures: schedule names, "
                             "cycle labels, chosen names of searches.")
    # ------------------------------------------------------------ dossier size
    schedules: int = _limit(100, "schedules", "Schedules a dossier lists.")
    cycles: int = _limit(20, "cycles", "Cycles of a dossier.")
    cycle_samples: int = _limit(500_000, "intervals", "Simulated intervals of one cycle (duration × hz; 13.9 h "
                                "at 10 Hz).")
    total_samples: int = _limit(1_000_000, "intervals", "Simulated intervals of all the cycles of a dossier "
                                "(their per-gear physics is held at once: about 0.45 kB per interval).")
    curve_points: int = _limit(1_000, "points", "Points of a curve given in a dossier (full-load curves).")
    # ------------------------------------------------------------ size of work
    schedule_samples: int = _limit(5_000_000, "schedule × intervals", "Schedules simulated in full × intervals, "
                                   "summed over the cycles (each keeps a trace of about 80 bytes per interval "
                                   "for the report), plus what searches hold at once (a genetic population, a "
                                   "GSI-logic search's combinations).")
    grid_schedules: int = _limit(50_000_000, "schedules", "Schedules a coarse grid search enumerates (the "
                                 "product of the candidates per gear).")
    grid_thresholds: int = _limit(20_000, "candidates", "Candidate upshift speeds of a grid search, coarse and "
                                  "fine grids, summed over the gears (each costs a pass over the cycle).")
    dp_states: int = _limit(20_000_000, "states", "States of the dynamic-programming bound: intervals × gears × "
                            "dwell steps (4 bytes each).")
    search_evaluations: int = _limit(2_000_000, "schedules", "Schedules a genetic or GSI-logic search simulates "
                                     "over its cycle (population × generations, or the parameter combinations).")
    replicates: int = _limit(100_000, "replicates", "Calibration replicates of the intervals on modelled "
                             "results (200 take a tenth of a second; time grows in proportion).")
    drivers: int = _limit(200_000, "drivers", "Simulated drivers per cycle, and per point of the compliance curve "
                          "(100 000 take about a third of a second on the NEDC).")
    evaluation_samples: int = _limit(2_000_000_000, "schedule × intervals", "Schedules a search evaluates × "
                                     "intervals of its cycle (a genetic search's evaluations, a grid's "
                                     "neighbouring-threshold reserve tables).")
    # ------------------------------------------------------------- batch members
    dossier_seconds: int = _limit(1_800, "s", "Wall-clock time one dossier of a batch may take (its own process is "
                                  "stopped then, and the dossier recorded as failed with this limit).")
    dossier_memory_mb: int = _limit(6_144, "MiB", "Address space one dossier of a batch may use (RLIMIT_AS of its own "
                                    "process; beyond it allocations fail and the dossier is recorded as failed "
                                    "with this limit).")

    def replace(self, values: Mapping[str, int]) -> "Limits":
        """A copy with ``values`` (limit name → value) applied; unknown names and non-positive values refused."""
        known = {f.name for f in dataclasses.fields(self)}
        for name, value in values.items():
            if name not in known:
                raise UserError(f"unknown limit {name!r}", hint="known limits: " + ", ".join(sorted(known)))
            if isinstance(value, bool) or not isinstance(value, int) or value <= 0:
                raise UserError(f"limit {name} must be a positive whole number, got {value!r}")
        return dataclasses.replace(self, **dict(values))

    def describe(self, name: str) -> str:
        """``"NAME = VALUE UNIT"`` for messages."""
        unit = next(f.metadata["unit"] for f in dataclasses.fields(self) if f.name == name)
        return f"{name} = {getattr(self, name):,} {unit}"


DEFAULT = Limits()
"""The limits in force unless the authority sets others."""

_ACTIVE: ContextVar[Limits | None] = ContextVar("gsi_assess_limits", default=None)


def active() -> Limits:
    """The limits in force: the authority's, when :func:`applied`, else :data:`DEFAULT`."""
    return _ACTIVE.get() or DEFAULT


@contextlib.contextmanager
def applied(limits: Limits) -> Iterator[Limits]:
    """Run the body under ``limits`` (the command line uses this with the authority's settings)."""
    token = _ACTIVE.set(limits)
    try:
        yield limits
    finally:
        _ACTIVE.reset(token)


def parse_assignments(items: list[str]) -> dict[str, int]:
    """``["yaml_nodes=500000", …]`` (the command line's ``--limit``) → ``{"yaml_nodes": 500000}``."""
    out: dict[str, int] = {}
    for item in items:
        name, sep, value = item.partition("=")
        name = name.strip()
        text = value.strip().replace("_", "")
        if not sep or not name or not text.isdigit():
            raise UserError(f"--limit takes NAME=VALUE with a whole number, got {item!r}",
                            hint="e.g. --limit yaml_nodes=500000; `gsi-assess limits` lists them")
        out[name] = int(text)
    return out


def exceeded(name: str, estimate: int | float, what: str, *, limits: Limits | None = None) -> str:
    """The message for ``what`` needing ``estimate`` of limit ``name``."""
    limits = limits or active()
    return (f"{what} is {format_number(estimate)}, above the limit {limits.describe(name)} "
            f"(the authority can raise it: --limit {name}=VALUE)")


def check(name: str, estimate: int | float, what: str) -> str | None:
    """:func:`exceeded`'s message if ``estimate`` is above limit ``name``, else None."""
    if estimate > getattr(active(), name):
        return exceeded(name, estimate, what)
    return None


def format_number(value: int | float) -> str:
    """A count or estimate for messages: thousands separated, huge ones in scientific notation."""
    if isinstance(value, float) and not math.isfinite(value):
        return "beyond 1e308"
    if isinstance(value, float) and not value.is_integer() and abs(value) < 1000:
        return f"{value:.3g}"
    value = int(value)
    return f"{value:,}" if value < 10**15 else f"{value:.3e}"


def reference_table() -> str:
    """The README's limits table (Markdown)."""
    lines = ["| limit | default | unit | what it bounds |", "|---|---|---|---|"]
    for f in dataclasses.fields(Limits):
        lines.append(f"| `{f.name}` | {f.default:,} | {f.metadata['unit']} | {f.metadata['description']} |")
    return "\n".join(lines)
