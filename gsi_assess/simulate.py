"""The backward-facing simulation kernel.

The speed trace fixes speed and acceleration of every interval, so the
tractive force does not depend on the gear. Everything that depends on the
gear (engine speed, net torque, fuel rate, torque reserve, feasibility) is
computed once per cycle for *every* gear (:func:`gear_fields`); a schedule is
then only a choice of one row per interval, and many schedules are evaluated
in one call by fancy indexing (:func:`evaluate`).

Row 0 of every field is "no gear drives the wheels" (standstill, neutral,
clutch disengaged): the engine idles.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .cycle import STANDSTILL_M_S, DriveCycle
from .models.base import VehicleModel
from .models.validity import validity_domain
from .vehicle import Vehicle

BATCH_SIZE = 256
"""Schedules evaluated per numpy batch; bounds memory at BATCH_SIZE × intervals."""


@dataclass(frozen=True, eq=False)
class GearFields:
    """Per-gear physics of one cycle: arrays of shape (gears + 1, intervals)."""

    cycle: DriveCycle
    vehicle: Vehicle
    dt_s: float
    """Interval length [s]."""
    speed_m_s: np.ndarray
    """Mean speed of each interval [m/s] (intervals,)."""
    force_n: np.ndarray
    """Tractive force required at the wheels [N] (intervals,)."""
    phase_index: np.ndarray
    """Phase of each interval (intervals,)."""
    fuel_rate_kg_s: np.ndarray
    """Fuel rate [kg/s] in each gear."""
    engine_speed_rad_s: np.ndarray
    """Engine speed [rad/s] in each gear (clutch slip included; idle in row 0)."""
    geared_speed_rad_s: np.ndarray
    """Engine speed the gear ratio alone gives, road speed × ratio [rad/s] (no slip; idle in row 0):
    the speed drivability limits such as the post-upshift engine speed are judged on."""
    torque_nm: np.ndarray
    """Net engine torque [N·m] in each gear (0 in row 0)."""
    reserve_nm: np.ndarray
    """Torque reserve, full-load minus actual net torque [N·m]; NaN where not under traction."""
    below_min_speed: np.ndarray
    """True where the engine would pull below its minimum drive speed."""
    above_full_load: np.ndarray
    """True where the torque needed exceeds full load."""
    over_speed: np.ndarray
    """True where the engine would exceed its maximum speed."""
    traction: np.ndarray
    """True where the wheels must deliver positive force (intervals,)."""
    standstill: np.ndarray
    """True where the vehicle stands still (intervals,)."""
    outside_domain: np.ndarray | None = None
    """True where the fuel rate in a gear is computed outside the model's validity domain: traction samples the
    gear can drive (infeasible ones are counted as such); row 0 False. None when not computed."""
    domain_known: np.ndarray | None = None
    """Per gear (row 0 = no gear: True), whether the model's validity domain is known there."""

    @property
    def gear_count(self) -> int:
        return self.fuel_rate_kg_s.shape[0] - 1

    @property
    def intervals(self) -> int:
        return self.fuel_rate_kg_s.shape[1]

    @property
    def infeasible(self) -> np.ndarray:
        """True where a gear cannot drive the interval as the trace asks."""
        return self.below_min_speed | self.above_full_load | self.over_speed


def fuel_rate_in_gear(model: VehicleModel, vehicle: Vehicle, gear: int, engine_speed_rad_s: np.ndarray,
                      force_n: np.ndarray, traction: np.ndarray, standstill: np.ndarray) -> np.ndarray:
    """The kernel's fuel rule in ``gear`` (≥ 1) [kg/s], for samples at engine speed [rad/s] (clutch slip
    included) with tractive force [N]: the model's rate under traction, never below idle fuelling; idle
    fuelling at standstill; on the overrun no fuel above the cut-off speed and idle fuelling below it."""
    idle_rate = model.idle_fuel_rate_kg_s
    # The model is in road speed; a slipping clutch means the engine runs at the road speed that
    # would give its actual engine speed.
    speed_equiv = engine_speed_rad_s / vehicle.engine_speed_per_road_speed(gear)
    traction_rate = np.maximum(model.fuel_rate_kg_s(gear, speed_equiv, np.where(traction, force_n, 0.0)), idle_rate)
    overrun_rate = np.where(engine_speed_rad_s >= vehicle.cutoff_speed_rad_s, 0.0, idle_rate)
    return np.where(traction, traction_rate, np.where(standstill, idle_rate, overrun_rate))


def trace_fuel_rate_kg_s(model: VehicleModel, vehicle: Vehicle, trace: dict) -> np.ndarray:
    """Fuel rate [kg/s] of every interval of one schedule's trace (:func:`trace`) with ``model``: the kernel's
    rules on that trace's gears, engine speeds and forces (idle fuelling where no gear is engaged)."""
    gear = np.asarray(trace["gear"])
    speed, force, omega = trace["speed_m_s"], trace["force_n"], trace["engine_speed_rad_s"]
    standstill = speed <= STANDSTILL_M_S
    traction = (force > 0) & ~standstill
    out = np.full(gear.shape, float(model.idle_fuel_rate_kg_s))
    for g in np.unique(gear[gear > 0]):
        mask = gear == g
        out[mask] = fuel_rate_in_gear(model, vehicle, int(g), omega[mask], force[mask], traction[mask],
                                      standstill[mask])
    return out


def gear_fields(cycle: DriveCycle, vehicle: Vehicle, model: VehicleModel) -> GearFields:
    """Compute the per-gear physics of ``cycle`` once."""
    speed = cycle.interval_mean_speed_m_s()
    accel = cycle.interval_acceleration_m_s2()
    grade = None if cycle.grade_pct is None else cycle.grade_pct[:-1]
    force = vehicle.tractive_force_n(speed, accel, grade)
    standstill = speed <= STANDSTILL_M_S
    traction = (force > 0) & ~standstill
    n = len(speed)
    gears = vehicle.gear_count
    idle_rate = model.idle_fuel_rate_kg_s

    fuel = np.empty((gears + 1, n))
    omega = np.empty((gears + 1, n))
    geared = np.empty((gears + 1, n))
    torque = np.zeros((gears + 1, n))
    reserve = np.full((gears + 1, n), np.nan)
    low = np.zeros((gears + 1, n), dtype=bool)
    high = np.zeros((gears + 1, n), dtype=bool)
    over = np.zeros((gears + 1, n), dtype=bool)

    domain = validity_domain(model)
    outside = np.zeros((gears + 1, n), dtype=bool)
    known = np.ones(gears + 1, dtype=bool)

    fuel[0] = idle_rate
    omega[0] = vehicle.idle_speed_rad_s
    geared[0] = vehicle.idle_speed_rad_s
    # No gear engaged while the trace needs traction: the car cannot follow it.
    high[0] = traction

    for g in range(1, gears + 1):
        k = vehicle.engine_speed_per_road_speed(g)
        wheel_omega = speed * k
        lugging = traction & (wheel_omega < vehicle.min_drive_speed_rad_s - 1e-9)
        if g == 1:
            # Moving off: the clutch slips and holds the engine at its minimum drive speed.
            omega_g = np.maximum(wheel_omega, vehicle.min_drive_speed_rad_s)
        else:
            # A higher gear that would lug the engine: simulated as a slipping clutch at the
            # minimum drive speed, and flagged infeasible (below_min_speed), never hidden.
            omega_g = np.where(lugging, vehicle.min_drive_speed_rad_s, wheel_omega)
        omega_g = np.where(standstill, vehicle.idle_speed_rad_s, omega_g)
        torque_g = force * vehicle.wheel_radius_m / vehicle.overall_ratio(g)
        full = vehicle.full_load(omega_g)
        # The fuel map is in road speed; a slipping clutch means the engine runs
        # at the road speed that would give its actual engine speed.
        speed_equiv = omega_g / k
        model_force = np.where(traction, force, 0.0)
        # Judged at the very point the model is asked about (clutch slip included).
        beyond = domain.outside(g, speed_equiv, model_force)
        fuel[g] = fuel_rate_in_gear(model, vehicle, g, omega_g, force, traction, standstill)
        omega[g] = omega_g
        geared[g] = np.where(standstill, vehicle.idle_speed_rad_s, wheel_omega)
        torque[g] = np.where(standstill, 0.0, torque_g)
        reserve[g] = np.where(traction, full - torque_g, np.nan)
        low[g] = lugging if g > 1 else False
        high[g] = traction & (torque_g > full)
        over[g] = ~standstill & (omega_g > vehicle.max_speed_rad_s + 1e-9)
        if beyond is None:
            known[g] = False
        else:
            # A sample the gear cannot drive is counted as infeasible, not a second time here.
            outside[g] = traction & beyond & ~(low[g] | high[g] | over[g])

    return GearFields(
        cycle=cycle, vehicle=vehicle, dt_s=cycle.dt_s, speed_m_s=speed, force_n=force,
        phase_index=cycle.interval_phase_index(), fuel_rate_kg_s=fuel, engine_speed_rad_s=omega,
        geared_speed_rad_s=geared,
        torque_nm=torque, reserve_nm=reserve, below_min_speed=low, above_full_load=high,
        over_speed=over, traction=traction, standstill=standstill, outside_domain=outside, domain_known=known,
    )


@dataclass(frozen=True)
class BatchResult:
    """Metrics of S schedules on one cycle (leading axis = schedule)."""

    fuel_kg_by_phase: np.ndarray
    """Fuel [kg] per schedule and phase (S, phases)."""
    gear_time_s: np.ndarray
    """Time [s] in each gear, row 0 = no gear (S, gears + 1)."""
    upshifts: np.ndarray
    """Number of upshifts (S,)."""
    downshifts: np.ndarray
    """Number of downshifts (S,)."""
    min_post_upshift_speed_rad_s: np.ndarray
    """Lowest engine speed right after an upshift [rad/s]; NaN without upshifts (S,)."""
    reserve_min_nm: np.ndarray
    """Lowest torque reserve under traction [N·m] (S,)."""
    reserve_p5_nm: np.ndarray
    """5th percentile of the torque reserve under traction [N·m] (S,)."""
    reserve_mean_nm: np.ndarray
    """Mean torque reserve under traction [N·m] (S,)."""
    below_min_speed: np.ndarray
    """Intervals pulling below minimum engine speed (S,)."""
    above_full_load: np.ndarray
    """Intervals needing more than full-load torque, or traction with no gear (S,)."""
    over_speed: np.ndarray
    """Intervals above the maximum engine speed (S,)."""

    @property
    def fuel_kg(self) -> np.ndarray:
        """Total fuel [kg] (S,)."""
        return self.fuel_kg_by_phase.sum(axis=1)

    @property
    def infeasible(self) -> np.ndarray:
        """Infeasible intervals in all (S,)."""
        return self.below_min_speed + self.above_full_load + self.over_speed


def shift_events(gears: np.ndarray, standstill: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Upshift and downshift masks (S, intervals) for gear sequences (S, intervals).

    A shift is a change between two engaged gears; de-clutched intervals in
    between do not break the chain, a standstill does (moving off in 1st from
    neutral is not a gear change, as the study counts them).
    """
    gears = np.atleast_2d(gears)
    s, n = gears.shape
    engaged = gears > 0
    # Last engaged gear, carried forward; a standstill resets it to "none" (0).
    known = np.where(engaged, gears, np.where(standstill[None, :], 0, -1))
    idx = np.maximum.accumulate(np.where(known >= 0, np.arange(n)[None, :], 0), axis=1)
    carried = np.maximum(np.take_along_axis(known, idx, axis=1), 0)
    prev = np.zeros_like(carried)
    prev[:, 1:] = carried[:, :-1]
    valid = engaged & (prev > 0)
    return valid & (gears > prev), valid & (gears < prev)


def evaluate(fields: GearFields, gears: np.ndarray) -> BatchResult:
    """Evaluate gear sequences ``gears`` (S, intervals), values 0…G, on ``fields``."""
    gears = np.atleast_2d(np.asarray(gears))
    if gears.shape[1] != fields.intervals:
        raise ValueError(f"gear sequences have {gears.shape[1]} intervals, the cycle {fields.intervals}")
    parts = [_evaluate_batch(fields, gears[i:i + BATCH_SIZE]) for i in range(0, len(gears), BATCH_SIZE)]
    return BatchResult(*(np.concatenate([getattr(p, name) for p in parts]) for name in BatchResult.__dataclass_fields__))


def _evaluate_batch(fields: GearFields, gears: np.ndarray) -> BatchResult:
    s, n = gears.shape
    cols = np.arange(n)[None, :]
    fuel = fields.fuel_rate_kg_s[gears, cols] * fields.dt_s
    phases = int(fields.phase_index.max()) + 1
    fuel_by_phase = np.stack([fuel[:, fields.phase_index == k].sum(axis=1) for k in range(phases)], axis=1)
    gear_time = np.stack([(gears == g).sum(axis=1) for g in range(fields.gear_count + 1)], axis=1) * fields.dt_s

    up, down = shift_events(gears, fields.standstill)
    omega = fields.geared_speed_rad_s[gears, cols]
    post = np.where(up, omega, np.inf).min(axis=1)
    post = np.where(np.isfinite(post), post, np.nan)

    reserve = fields.reserve_nm[gears, cols]
    valid = fields.traction[None, :] & (gears > 0) & np.isfinite(reserve)
    r_min = np.full(s, np.nan)
    r_p5 = np.full(s, np.nan)
    r_mean = np.full(s, np.nan)
    for i in range(s):  # per row: np.nanpercentile over a whole batch is far slower than this
        values = reserve[i, valid[i]]
        if values.size:
            r_min[i] = values.min()
            r_p5[i] = np.percentile(values, 5)
            r_mean[i] = values.mean()

    return BatchResult(
        fuel_kg_by_phase=fuel_by_phase,
        gear_time_s=gear_time,
        upshifts=up.sum(axis=1),
        downshifts=down.sum(axis=1),
        min_post_upshift_speed_rad_s=post,
        reserve_min_nm=r_min,
        reserve_p5_nm=r_p5,
        reserve_mean_nm=r_mean,
        below_min_speed=fields.below_min_speed[gears, cols].sum(axis=1),
        above_full_load=fields.above_full_load[gears, cols].sum(axis=1),
        over_speed=fields.over_speed[gears, cols].sum(axis=1),
    )


def trace(fields: GearFields, gears: np.ndarray) -> dict[str, np.ndarray]:
    """Per-interval traces of one schedule, for plots and the per-sample reference."""
    cols = np.arange(fields.intervals)
    gears = np.asarray(gears)
    return {
        "time_s": fields.cycle.time_s[:-1],
        "speed_m_s": fields.speed_m_s,
        "force_n": fields.force_n,
        "gear": gears,
        "engine_speed_rad_s": fields.engine_speed_rad_s[gears, cols],
        "torque_nm": fields.torque_nm[gears, cols],
        "fuel_rate_kg_s": fields.fuel_rate_kg_s[gears, cols],
        "reserve_nm": fields.reserve_nm[gears, cols],
    }


def fuel_kg_by_phase(rates_kg_s: np.ndarray, fields) -> np.ndarray:
    """Fuel [kg] per schedule and phase of fuel rates (schedules, intervals) [kg/s], summed as
    :func:`evaluate` sums (so equal rates give equal fuel, bit for bit)."""
    fuel = np.atleast_2d(rates_kg_s) * fields.dt_s
    return np.stack([fuel[:, fields.phase_index == j].sum(axis=1) for j in range(int(fields.phase_index.max()) + 1)],
                    axis=1)


def cold_start_fuel(cold, fields, gears: np.ndarray) -> np.ndarray:
    """Fuel rates [kg/s] (schedules, intervals) of gear sequences run from a cold start.

    :param cold: the cycle's :class:`~gsi_assess.cold_start.ColdStartRun` (``Prepared.cold``).
    """
    return cold.simulate(fields, gears)[0]
