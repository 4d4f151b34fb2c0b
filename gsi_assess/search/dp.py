"""The ``dp`` strategy: the lowest fuel any gear sequence can reach on a cycle.

Dynamic programming over the gear of every interval, not restricted to speed
thresholds, under the same limits: no infeasible interval, upshifts only into
a gear whose engine speed is at least the minimum post-upshift speed, the
minimum torque reserve where the dossier sets one, and a minimum time between
gear changes. De-clutched intervals are kept from the baseline. Its fuel is a
bound: no schedule obeying those limits can use less, which gives every
schedule an optimality gap.

State: (gear, intervals since the last change, capped at the dwell). Cost
per interval: that gear's fuel. One forward pass with argmin bookkeeping and
one backward pass to recover the sequence; the sequence is re-simulated with
the ordinary kernel to confirm its fuel.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from ..errors import UserError
from ..simulate import evaluate, shift_events
from ..units import G_PER_KG, RPM_PER_RAD_S
from .common import SearchSetting, fuel_dict
from .outcome import DpBoundResult


INFEASIBLE_PENALTY_KG = 1.0e3
"""Cost of one interval outside the limits: far above the fuel of any cycle."""


class DpParams(BaseModel):
    """Dynamic-programming lower bound on fuel over all gear sequences."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    strategy: Literal["dp"] = "dp"
    cycle: str | None = Field(None, description="Cycle to bound (default: the dossier's first).")
    min_dwell_s: float = Field(1.0, ge=0, description="Minimum time between gear changes [s].")


def optimal_gears(setting: SearchSetting, min_dwell_s: float) -> np.ndarray:
    """The fuel-optimal gear per interval under the limits (0 where de-clutched)."""
    f = setting.fields
    n, gears = f.intervals, f.gear_count
    dwell = max(1, int(round(min_dwell_s / f.dt_s)))
    forced = setting.baseline_sequence.declutched
    cost = f.fuel_rate_kg_s[1:] * f.dt_s
    allowed = ~f.infeasible[1:]
    if setting.min_torque_reserve_nm is not None:
        allowed &= ~(f.traction[None, :] & (np.nan_to_num(f.reserve_nm[1:], nan=np.inf) < setting.min_torque_reserve_nm))
    # Intervals no gear can drive within the limits (the trace asks more than the vehicle has) must still be
    # crossed: they cost a penalty far above any fuel, so the DP first minimises their number, then fuel.
    cost = np.where(allowed, cost, cost + INFEASIBLE_PENALTY_KG)
    post_ok = f.geared_speed_rad_s[1:] >= setting.min_post_upshift_rad_s - 1e-9
    up = np.triu(np.ones((gears, gears), bool), k=1)  # up[a, b]: b > a
    same = np.eye(gears, dtype=bool)

    value = np.zeros((gears, dwell))
    pred_g = np.full((n, gears, dwell), -1, dtype=np.int16)
    pred_c = np.full((n, gears, dwell), -1, dtype=np.int16)
    restart = True
    free = dwell - 1
    for t in range(n):
        if forced[t]:
            restart = True
            continue
        c = cost[:, t]
        new = np.full((gears, dwell), np.inf)
        if restart:
            flat = int(np.argmin(value))
            base = value.flat[flat]
            new[:, free] = base + c
            pred_g[t, :, free] = flat // dwell
            pred_c[t, :, free] = flat % dwell
            restart = False
        else:
            # Stay in the gear: the counter advances, capped at "free".
            for k in range(dwell):
                target = min(k + 1, free)
                better = value[:, k] < new[:, target]
                new[better, target] = value[better, k]
                pred_g[t, better, target] = np.flatnonzero(better)
                pred_c[t, better, target] = k
            # Change gear, only from a free state; upshifts need the post-upshift speed.
            m = value[:, free][:, None] + np.where(same | (up & ~post_ok[None, :, t]), np.inf, 0.0)
            src = np.argmin(m, axis=0)
            best = m[src, np.arange(gears)]
            better = best < new[:, 0]
            new[better, 0] = best[better]
            pred_g[t, better, 0] = src[better]
            pred_c[t, better, 0] = free
            new += c[:, None]
        if not np.isfinite(new).any():
            time = f.cycle.time_s[t]
            raise UserError(f"no gear sequence can reach t = {time:g} s of {f.cycle.name} within the limits "
                            f"(every change is blocked)", hint="relax constraints.min_post_upshift_rpm")
        value = new

    sequence = np.zeros(n, dtype=np.int8)
    flat = int(np.argmin(value))
    g, k = flat // dwell, flat % dwell
    for t in range(n - 1, -1, -1):
        if forced[t]:
            continue
        sequence[t] = g + 1
        g, k = int(pred_g[t, g, k]), int(pred_c[t, g, k])
        if g < 0:
            # Start of the cycle: nothing before.
            g, k = 0, 0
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
        cycle=setting.cycle.name,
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
