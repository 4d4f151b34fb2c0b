"""The size of a run's work, estimated when the dossier is resolved, before any computation.

Each part of a dossier that costs computation says what it will cost, in the
units of a limit of :mod:`gsi_assess.limits`: the simulation (schedules ×
intervals of every cycle), each search (grid schedules and candidate speeds,
dynamic-programming states, genetic evaluations), and whatever a plugin or a
later feature adds. Contributions to the same limit are summed, and a total
above its limit is refused naming the field that contributes most, the
estimate and the limit — before any of the work starts. ``gsi-assess
validate`` prints the totals.

How a part states its cost: its validated parameter model (a
:class:`~gsi_assess.params.ParamsModel`: a model backend's, a shift or search
strategy's, or a dossier section such as ``uncertainty``) defines
``estimated_work(setting: WorkSetting) -> list[WorkItem]``. The default
(:meth:`ParamsModel.estimated_work <gsi_assess.params.ParamsModel.estimated_work>`)
states none. A feature that adds work of a new kind (bootstrap replicates,
driver Monte Carlo) adds its limit to :class:`~gsi_assess.limits.Limits` and
its items here through that method.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

from . import limits as _limits
from .errors import UserError
from .units import KMH_PER_M_S, RPM_PER_RAD_S


@dataclass(frozen=True)
class WorkItem:
    """One part of a run's work, in the unit of one limit."""

    limit: str
    """Name of the :class:`~gsi_assess.limits.Limits` field this counts against."""
    amount: float
    """The estimate, in the limit's unit."""
    what: str
    """How it was estimated, e.g. ``"population × generations × intervals = 60 × 80 × 11,800"``."""
    field: str | None = None
    """Dossier field the work comes from (the one a refusal names)."""


@dataclass(frozen=True)
class WorkSetting:
    """What an ``estimated_work`` method knows at resolve time (nothing has been computed yet)."""

    field: str
    """Dossier field path of the part being estimated, e.g. ``search[0]``."""
    intervals: int
    """Simulated intervals of the cycle the part runs on (for a search: its cycle; else the longest)."""
    total_intervals: int
    """Simulated intervals of all the dossier's cycles together."""
    gear_count: int
    """Forward gears of the vehicle."""
    rpm_per_kmh: tuple[float, ...]
    """Engine speed per road speed in gears 1…G [rpm per km/h]."""
    schedules: int
    """Schedules the dossier lists."""
    dt_s: float
    """Interval length of that cycle [s]."""


@dataclass
class Workload:
    """Every estimated part of a run's work, and the totals per limit."""

    items: list[WorkItem] = field(default_factory=list)

    def add(self, items: Iterable[WorkItem]) -> None:
        self.items.extend(items)

    def totals(self) -> dict[str, float]:
        """Limit name → summed estimate, in the order of :class:`~gsi_assess.limits.Limits`."""
        sums: dict[str, float] = {}
        for item in self.items:
            sums[item.limit] = sums.get(item.limit, 0.0) + float(item.amount)
        order = list(_limits.Limits.__dataclass_fields__)
        return {name: sums[name] for name in order if name in sums}

    def check(self, *, file=None, line_of=None) -> None:
        """Refuse the first total above its limit, naming the largest contributor's field.

        :param line_of: ``line_of(field) -> int | None`` to locate the field in the dossier.
        """
        active = _limits.active()
        for name, total in self.totals().items():
            if total <= getattr(active, name):
                continue
            parts = [i for i in self.items if i.limit == name]
            worst = max(parts, key=lambda i: i.amount)
            what = worst.what if len(parts) == 1 else f"{worst.what}, plus {len(parts) - 1} more part(s)"
            raise UserError(_limits.exceeded(name, total, f"the estimated work ({what})"), file=file,
                            field=worst.field, line=None if line_of is None or worst.field is None
                            else line_of(worst.field),
                            hint="make the search coarser or smaller, or simulate fewer schedules, cycles "
                                 "or intervals")

    def lines(self) -> list[str]:
        """``"NAME: ESTIMATE of LIMIT UNIT"`` per limit with an estimate, for ``gsi-assess validate``."""
        active = _limits.active()
        out = []
        for name, total in self.totals().items():
            unit = _limits.Limits.__dataclass_fields__[name].metadata["unit"]
            out.append(f"{name}: {_limits.format_number(total)} of {getattr(active, name):,} {unit}")
        return out


def count(value: float) -> str:
    """A count for an estimate's description (thousands separated)."""
    return _limits.format_number(value)


def estimate_work(plan, intervals: list[tuple[int, float]]) -> Workload:
    """The workload of a resolved ``plan``.

    :param intervals: (simulated intervals, interval length [s]) of each of the plan's cycles, in order.
    :raises UserError: for a cycle longer than ``cycle_samples`` (each cycle is bounded on its own).
    """
    d = plan.loaded.dossier
    workload = Workload()
    for i, (n, _) in enumerate(intervals):
        message = _limits.check("cycle_samples", n, f"cycles[{i}] at {d.cycles[i].hz:g} Hz: the number of intervals")
        if message:
            raise UserError(message, file=plan.loaded.path, field=f"cycles[{i}]",
                            line=plan.loaded.document.line_of(("cycles", i)),
                            hint="simulate a shorter trip or at a lower rate (hz)")
    total = sum(n for n, _ in intervals)
    message = _limits.check("total_samples", total, "the number of intervals of all cycles")
    if message:
        raise UserError(message, file=plan.loaded.path, field="cycles",
                        line=plan.loaded.document.line_of(("cycles",)),
                        hint="simulate fewer or shorter cycles, or at a lower rate (hz)")
    simulated = len(plan.schedules) + sum(len(params.proposed_names()) for _, params, *_ in plan.searches)
    for i, (n, _) in enumerate(intervals):
        workload.add([WorkItem("schedule_samples", simulated * n,
                               f"{count(simulated)} schedules × {count(n)} intervals of cycles[{i}]",
                               field=f"cycles[{i}]")])
    vehicle = plan.vehicle
    rpm_per_kmh = tuple(vehicle.engine_speed_per_road_speed(g) * RPM_PER_RAD_S / KMH_PER_M_S
                        for g in range(1, vehicle.gear_count + 1))
    longest = max(range(len(intervals)), key=lambda i: intervals[i][0])
    for where, params, cycle_index in plan.priced:
        index = longest if cycle_index is None else cycle_index
        n, dt_s = intervals[index]
        setting = WorkSetting(field=where, intervals=n, total_intervals=total, gear_count=vehicle.gear_count,
                              rpm_per_kmh=rpm_per_kmh, schedules=len(plan.schedules), dt_s=dt_s)
        method = getattr(params, "estimated_work", None)
        if callable(method):
            workload.add(method(setting))
    return workload
