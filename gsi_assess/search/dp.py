"""The ``dp`` strategy: the lowest fuel any gear sequence can reach on a cycle.

Dynamic programming over the gear of every interval, not restricted to speed
thresholds, under the same limits: no infeasible interval, upshifts only into
a gear whose engine speed is at least the minimum post-upshift speed, the
minimum torque reserve where the dossier sets one, and a minimum time between
gear changes. De-clutched intervals are kept from the baseline. Its fuel is a
bound: no schedule obeying those limits can use less, which gives every
schedule an optimality gap.

State: (gear, intervals since the last change, capped at the dwell). Cost
per interval: that gear's fuel. One forward pass over the intervals, each step
vectorised over the gears and dwell states, with argmin bookkeeping, and one
backward pass to recover the sequence; the sequence is re-simulated with the
ordinary kernel to confirm its fuel.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field

from ..contract import SearchParams
from ..errors import UserError
from ..workload import WorkItem, count
from ..simulate import evaluate, shift_events
from ..units import G_PER_KG, RPM_PER_RAD_S
from .common import SearchSetting, fuel_dict
from .outcome import DpBoundResult

INFEASIBLE_PENALTY_KG = 1.0e3
"""Cost of one interval outside the limits: far above the fuel of any cycle."""


class DpParams(SearchParams):
    """Dynamic-programming lower bound on fuel over all gear sequences."""

    strategy: Literal["dp"] = "dp"
    cycle: str | None = Field(None, description="Cycle to bound (default: the dossier's first).")
    min_dwell_s: float = Field(1.0, ge=0, description="Minimum time between gear changes [s].")

    def estimated_work(self, setting) -> list[WorkItem]:
        """States of the forward pass: intervals × gears × dwell steps (two int16 predecessors each)."""
        dwell = max(1.0, float(np.round(self.min_dwell_s / setting.dt_s)))  # a float: the ratio may overflow
        return [WorkItem("dp_states", float(setting.intervals) * setting.gear_count * dwell,
                         f"{count(setting.intervals)} intervals × {setting.gear_count} gears × {count(dwell)} "
                         f"dwell steps", field=f"{setting.field}.min_dwell_s")]


def optimal_gears(setting: SearchSetting, min_dwell_s: float) -> np.ndarray:
    """The fuel-optimal gear per interval under the limits (0 where de-clutched).

    One step per interval, vectorised over the gears and dwell states: the states within the
    dwell only age (a shift of the value table), the free state either stays free or is reached
    from the last dwell state, and a change starts from any other gear's free state. Ties go the
    same way as a plain loop over the states (stay before change, lower gear first), so the
    sequence is the same as that of the reference loop in the tests, interval for interval.
    """
    f = setting.fields
    n, gears = f.intervals, f.gear_count
    dwell = max(1, int(round(min_dwell_s / f.dt_s)))
    free = dwell - 1
    forced = np.asarray(setting.baseline_sequence.declutched, dtype=bool)
    cost = f.fuel_rate_kg_s[1:] * f.dt_s
    allowed = ~f.infeasible[1:]
    if setting.min_torque_reserve_nm is not None:
        allowed &= ~(f.traction[None, :] & (np.nan_to_num(f.reserve_nm[1:], nan=np.inf) < setting.min_torque_reserve_nm))
    # Intervals no gear can drive within the limits (the trace asks more than the vehicle has) must still be
    # crossed: they cost a penalty far above any fuel, so the DP first minimises their number, then fuel.
    cost = np.ascontiguousarray(np.where(allowed, cost, cost + INFEASIBLE_PENALTY_KG).T)  # (n, gears)
    post_ok = f.geared_speed_rad_s[1:] >= setting.min_post_upshift_rad_s - 1e-9
    # Cost of changing from gear a to gear b: never to the same gear; upshifts only into a gear whose
    # post-upshift speed is allowed. One matrix per pattern of allowed gears (at most 2^gears).
    bits = 1 << np.arange(gears)
    pattern = (bits @ post_ok.astype(np.int64)).tolist()
    up = np.triu(np.ones((gears, gears), bool), k=1)
    same = np.eye(gears, dtype=bool)
    change_cost = {p: np.where(same | (up & ((p & bits) == 0)[None, :]), np.inf, 0.0) for p in set(pattern)}

    source = np.zeros((n, gears), dtype=np.int8)  # the gear a change into each gear comes from
    stayed = np.zeros((n, gears), dtype=bool)  # the free state was free before (dwell 1: no change)
    resumed = np.full(n, -1, dtype=np.int64)  # after de-clutched intervals: the state the cycle resumes from
    value = np.zeros((gears, dwell))
    new = np.empty((gears, dwell))
    columns = np.arange(gears)
    restart = True
    for t in range(n):
        if forced[t]:
            restart = True
            continue
        c = cost[t]
        if restart:
            flat = int(np.argmin(value))
            new.fill(np.inf)
            new[:, free] = value.flat[flat] + c
            resumed[t] = flat
            restart = False
        else:
            m = value[:, free][:, None] + change_cost[pattern[t]]
            src = m.argmin(axis=0)
            best = m[src, columns]
            source[t] = src
            if free:
                new[:, 1:free] = value[:, :free - 1]
                keep = value[:, free] < value[:, free - 1]
                new[:, free] = np.where(keep, value[:, free], value[:, free - 1])
                new[:, 0] = best
            else:
                keep = ~(best < value[:, 0])
                new[:, 0] = np.where(keep, value[:, 0], best)
            stayed[t] = keep
            new += c[:, None]
        if new.min() == np.inf:
            time = f.cycle.time_s[t]
            raise UserError(f"no gear sequence can reach t = {time:g} s of {f.cycle.name} within the limits "
                            f"(every change is blocked)", hint="relax constraints.min_post_upshift_rpm")
        value, new = new, value

    sequence = np.zeros(n, dtype=np.int8)
    g, k = divmod(int(np.argmin(value)), dwell)
    for t in range(n - 1, -1, -1):
        if forced[t]:
            continue
        sequence[t] = g + 1
        if resumed[t] >= 0:
            g, k = divmod(int(resumed[t]), dwell)
        elif k == free and stayed[t, g]:
            pass  # free before as well
        elif k == free and free:
            k = free - 1
        elif k == free or k == 0:
            g, k = int(source[t, g]), free
        else:
            k -= 1
    return sequence


def run_dp(setting: SearchSetting, params: DpParams, field: str = "search") -> tuple[DpBoundResult, np.ndarray]:
    gears = optimal_gears(setting, params.min_dwell_s)
    f = setting.fields
    batch = evaluate(f, gears[None, :])
    up, down = shift_events(gears[None, :], f.standstill)
    infeasible = int(batch.infeasible[0])
    limits = ["no infeasible interval" if infeasible == 0 else
              f"fewest infeasible intervals possible ({infeasible}: the trace asks more than any gear gives)",
              f"minimum time between gear changes {params.min_dwell_s:g} s"]
    if setting.min_post_upshift_rpm is not None:
        limits.append(f"post-upshift engine speed ≥ {setting.min_post_upshift_rpm:g} rpm")
    if setting.min_torque_reserve_nm is not None:
        limits.append(f"torque reserve ≥ {setting.min_torque_reserve_nm:g} N·m")
    post = batch.min_post_upshift_speed_rad_s[0]
    reserve = batch.reserve_min_nm[0]
    result = DpBoundResult(
        min_dwell_s=params.min_dwell_s,
        fuel_g=fuel_dict(setting.phase_names, batch.fuel_kg_by_phase[0]),
        verified_fuel_g=float(batch.fuel_kg[0] * G_PER_KG),
        gear_time_s={str(g): float(v) for g, v in enumerate(batch.gear_time_s[0])},
        shifts=int(up.sum() + down.sum()),
        min_post_upshift_rpm=None if not np.isfinite(post) else float(post * RPM_PER_RAD_S),
        min_reserve_Nm=None if not np.isfinite(reserve) else float(reserve),
        limits=limits,
        infeasible_samples=infeasible,
    )
    return result, gears
