"""UN GTR 15 Annex 2: gear selection for manual gearboxes (WLTP).

Rule ids R-… refer to ``shared/reference/gtr15-annex2-gearshift.md``. The
reference implementation (the MATLAB code that produced the 125 official
reference outputs, "S3" there) is the operational truth: where it departs from
the regulation text, this module follows it and says so in a comment marked
``[REF]``.

Entry point: :func:`calculate_gears`.

Order of application (R-ORDER, R-5a): initial gears (R-3.8, R-3.4, R-3.9), then two
rounds of 4(b) → 4(a) → delayed 4(b) dip removal → 4(c) → 4(c) → 4(d) → §5(b) →
4(e) → 4(f); then the average gear (R-5c) and the clutch states (R-6).

Readings that the reference outputs decided (each is marked ``[REF]`` where it is
implemented); with them all 125 reference cases match second by second:

* 4(a) runs each of its four rules as a separate scan per pass, until a pass
  changes nothing.
* R-4a.3 (first seconds of an acceleration) needs both of those seconds to
  accelerate, and does not act next to a 1-s dip flagged by 4(b) (case 29 t = 1424,
  cases 20/25 t = 1676).
* R-4a.4 (no skipping) does not count a step out of such a flagged dip (case 82
  t = 863).
* R-4f.4–6 need the third gear after the steady run to be > 0 and the two seconds up
  to the inserted 0 to decelerate (cases 31, 83 t = 1530; case 92 t = 1532).
* R-4f.2/3 (no gear 1 in a deceleration to standstill) is applied before the 4(f)
  scan as well as after it (case 114 t = 438–440).
* n_min_drive values are rounded half up on the binary double, without correcting
  representation error (1.15·850 → 977, as in case 4).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from gsi_assess.errors import UserError

from .annex1 import AppliedTrace, DownscaleWindow, apply_cycle_modifications, downscaling_factor
from .vehicle import Gtr15Vehicle, round_half_up

__all__ = [
    "Gtr15Settings",
    "Gtr15Result",
    "VehicleLimits",
    "calculate_gears",
    "vehicle_limits",
    "n95_high",
    "limit_speed_by_available_power",
    "available_power_curve",
    "KR",
    "DECEL_THRESHOLD_MS2",
]

KR = 1.03
"""Factor for the rotational inertia in the required power (R-3.2)."""

DECEL_THRESHOLD_MS2 = -0.1389
"""a_j below this selects n_min_drive_down (R-2.8) [m/s²]."""

CONST_EPS_KMH = 0.001
"""|v_{j+1} − v_j| below this counts as constant speed (R-3.3) [km/h]."""

# phase labels
STOP, CONST, ACC, DEC, UNDEF = 0, 1, 2, 3, 4


@dataclass(frozen=True)
class Gtr15Settings:
    """How a case is run (options of Annex 1 §8–9 and Annex 2).

    apply_downscaling
        Downscale the cycle with ``f_dsc`` (applied only if f_dsc > 0.010, R-7.2).
    f_dsc
        Downscaling factor [fraction].
    downscale_window
        The cycle class's downscaling window (R-7.1); needed when downscaling.
    v_cap_kmh
        Capped speed [km/h] (R-7.3); ``None`` = no capping.
    distance_compensation
        Insert samples at v_cap to compensate the capped distance (R-7.3).
    suppress_gear0
        Suppress the gear-0 insertions of 4(f) and §5(b) during downshifts (R-4f.8, R-5b).
    automatic_clutch
        Clutch operated automatically (R-1.3): the clutch markers are dropped, the gears do not change.
    exclude_crawler_gear
        Drop gear 1 as a crawler gear (R-2.9) and renumber the gears.
    compute_f_dsc
        With ``apply_downscaling``: use f_dsc computed by Annex 1 §8.3 (R-7.2) from
        ``downscale_window`` instead of the given ``f_dsc``.
    """

    apply_downscaling: bool = False
    f_dsc: float = 0.0
    downscale_window: DownscaleWindow | None = None
    v_cap_kmh: float | None = None
    distance_compensation: bool = True
    suppress_gear0: bool = False
    automatic_clutch: bool = False
    exclude_crawler_gear: bool = False
    compute_f_dsc: bool = False

    def __post_init__(self) -> None:
        if not 0.0 <= self.f_dsc < 1.0:
            raise UserError(f"f_dsc must be a fraction in [0, 1), got {self.f_dsc:g}", field="f_dsc")
        if self.v_cap_kmh is not None and not self.v_cap_kmh > 0:
            raise UserError(f"v_cap must be positive, got {self.v_cap_kmh:g} km/h", field="v_cap_kmh")
        if self.apply_downscaling and self.downscale_window is None and (self.f_dsc > 0 or self.compute_f_dsc):
            raise UserError("downscaling needs the downscaling window of the cycle class",
                            field="downscale_window", hint="e.g. annex1.DOWNSCALE_WINDOWS['class 3b']")


# ------------------------------------------------------------------------------------------------
# Vehicle pre-calculations (Annex 2 §2)
# ------------------------------------------------------------------------------------------------

def available_power_curve(vehicle: Gtr15Vehicle) -> tuple[np.ndarray, np.ndarray]:
    """(n [rpm], P_wot·(1 − (SM + ASM)) [kW]) per curve point (R-3.7).

    [REF] SM and ASM are applied to every curve point before interpolating.
    """
    n = np.asarray(vehicle.full_load_n_rpm, dtype=float)
    p = np.asarray(vehicle.full_load_p_kw, dtype=float)
    asm = np.zeros_like(p) if vehicle.full_load_asm is None else np.asarray(vehicle.full_load_asm, dtype=float)
    return n, p * (1.0 - (vehicle.safety_margin + asm))


def n95_high(vehicle: Gtr15Vehicle) -> float:
    """n_max1 = n95_high [rpm] (R-2.4).

    [REF] The 95 % level is 0.95·max(P_wot). If the last curve point is still at
    or above it, n95_high is the last curve speed; otherwise it is interpolated
    between the two points of the last crossing.
    """
    n = np.asarray(vehicle.full_load_n_rpm, dtype=float)
    p = np.asarray(vehicle.full_load_p_kw, dtype=float)
    level = 0.95 * p.max()
    if p[-1] >= level:
        result = float(n[-1])
    else:
        k = int(np.nonzero(p >= level)[0][-1])  # last point at/above the level; k+1 is below
        result = float(n[k] + (level - p[k]) * (n[k + 1] - n[k]) / (p[k + 1] - p[k]))
    if vehicle.n_lim_rpm is not None:
        p_lim = float(np.interp(vehicle.n_lim_rpm, n, p))
        if p_lim > 0.95 * vehicle.p_rated_kw:
            result = min(result, float(vehicle.n_lim_rpm))
    return result


@dataclass(frozen=True)
class VehicleLimits:
    """Speed limits of §2(g), (i) (R-2.4–R-2.6).

    n_max1_rpm
        n95_high [rpm].
    v_max_gear_kmh
        v_max per gear [km/h] (0.1 km/h grid; 0 where road load and available power never cross).
    ng_vmax
        The gear in which the vehicle reaches its maximum speed.
    v_max_vehicle_kmh
        v_max = v_max(ng_vmax) [km/h].
    """

    n_max1_rpm: float
    v_max_gear_kmh: tuple[float, ...]
    ng_vmax: int
    v_max_vehicle_kmh: float


V_GRID_KMH = np.arange(1, 5001) / 10.0
"""Speed grid of the v_max search: 0.1 … 500 km/h in steps of 0.1 (R-2.5)."""


def vehicle_limits(vehicle: Gtr15Vehicle) -> VehicleLimits:
    """n_max1, v_max per gear, ng_vmax and v_max (R-2.4, R-2.5).

    [REF] v_max(g) is the highest grid speed at which "road-load power < 90 % of
    P_wot(ndv_g·v)" changes truth value between that grid point and the next;
    outside the curve the available power counts as missing (so the condition is
    false). No ASM. ng_vmax is, going down from the top gear, the first g with
    v_max(g) ≥ v_max(g−1); the text's second condition is not applied.
    """
    n_curve = np.asarray(vehicle.full_load_n_rpm, dtype=float)
    p_curve = np.asarray(vehicle.full_load_p_kw, dtype=float)
    v = V_GRID_KMH
    p_rl = (vehicle.f0_n * v + vehicle.f1_n_per_kmh * v**2 + vehicle.f2_n_per_kmh2 * v**3) / 3600.0
    vmax = []
    for ndv in vehicle.ndv:
        n = ndv * v
        inside = (n >= n_curve[0]) & (n <= n_curve[-1])
        p_av = 0.9 * np.interp(n, n_curve, p_curve)
        ok = inside & (p_rl < p_av)
        change = np.nonzero(ok[:-1] != ok[1:])[0]
        vmax.append(float(v[change[-1]]) if change.size else 0.0)
    ng = vehicle.ng
    g_v = 1
    for g in range(ng, 1, -1):
        if vmax[g - 1] >= vmax[g - 2]:
            g_v = g
            break
    v_veh = vmax[g_v - 1]
    if vehicle.n_lim_rpm is not None and vehicle.n_lim_rpm < vehicle.ndv[g_v - 1] * v_veh:
        # an engine speed limit below the intersection sets ng_vmax = ng
        g_v = ng
        v_veh = float(vehicle.n_lim_rpm) / vehicle.ndv[ng - 1]
    return VehicleLimits(n95_high(vehicle), tuple(vmax), g_v, v_veh)


# ------------------------------------------------------------------------------------------------
# Result
# ------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Gtr15Result:
    """Result of :func:`calculate_gears`. Units in every field name or docstring.

    gears
        Gear per second (int); 0 = neutral, as in the reference outputs; −1 where no
        gear is possible by engine speed (R-PIT-3; the reference leaves NaN there).
        Seconds with the clutch disengaged keep their gear (see ``clutch_disengaged``),
        as in the reference outputs, which were made without merging the clutch state.
    clutch_disengaged
        Per second: clutch disengaged (R-6.1); all False with an automatic clutch (R-1.3).
    clutch_undefined
        Per second: clutch "undefined", between disengaged and engaged (R-3.6).
    v_kmh
        The applied (downscaled, capped, compensated) trace [km/h], 1 Hz from t = 0 s.
    a_ms2
        Acceleration per second [m/s²], forward difference, last sample 0 (R-3.1).
    p_required_kw
        Required power per second [kW] (R-3.2).
    average_gear
        Average gear over the seconds with v ≥ 1 km/h, gear 0 counted as 0, rounded
        half up to 4 decimals (R-5c).
    v_x_gear_sum
        Σ v·gear over the same seconds [km/h], rounded half up to 0.1 (R-5c).
    n_min_drive_rpm
        n_min_drive values [rpm] (R-2.8): ``"1"`` gear 1; ``"1to2"`` transition 1→2;
        ``"2d"`` gear 2 in a deceleration to standstill; ``"2"`` gear 2 otherwise;
        ``"set"`` gears > 2; and, where the vehicle gives them, ``"up"``, ``"down"``,
        ``"start_up"``, ``"start_down"``.
    n_max1_rpm, n_max2_rpm, n_max3_rpm, n_max_rpm
        n95_high; (n/v)(ng_vmax)·v_max,cycle; (n/v)(ng_vmax)·v_max; their maximum [rpm] (R-2.6).
    v_max_cycle_kmh
        Highest speed of the applied trace [km/h].
    v_max_vehicle_kmh
        v_max of the vehicle [km/h] (R-2.5).
    ng_vmax
        The gear of v_max (R-2.5).
    v_max_gear_kmh
        v_max per gear [km/h] (R-2.5).
    v_driven_kmh
        The applied trace as the vehicle can drive it in the computed gears (R-6.2): where
        even the chosen gear lacks power, the vehicle accelerates at full available power
        until it is back on the trace [km/h]. Gears and averages do not use it.
    v_max_driven_kmh
        Highest speed of ``v_driven_kmh`` [km/h] (the reference's ``v_max_c``).
    r_max
        max over the original trace of P_required/P_rated [-] (as the reference reports it).
    v_sum_kmh
        Σ v of the original trace [km/h] (Annex 1 checksum).
    d_cycle_m
        Distance of the applied trace, Σ v/3.6 over all samples [m] (R-7.4).
    trace
        What Annex 1 did (f_dsc, v_cap, samples added per phase, original phase checksums).
    phase_bounds
        (first, last) second of every phase in the applied trace.
    phase_lengths_s
        Phase lengths of the applied trace [s] (after distance compensation).
    phase_v_sum_kmh
        Σ v per phase of the original trace [km/h].
    phase_average_gear
        Average gear per phase (v ≥ 1 km/h, gear 0 counted), rounded half up to 4 decimals.
    corrections
        How often each correction changed a gear (diagnostics; keys are rule ids).
    """

    gears: np.ndarray
    clutch_disengaged: np.ndarray
    clutch_undefined: np.ndarray
    v_kmh: np.ndarray
    a_ms2: np.ndarray
    p_required_kw: np.ndarray
    average_gear: float
    v_x_gear_sum: float
    n_min_drive_rpm: dict[str, float]
    n_max1_rpm: float
    n_max2_rpm: float
    n_max3_rpm: float
    n_max_rpm: float
    v_max_cycle_kmh: float
    v_max_vehicle_kmh: float
    ng_vmax: int
    v_max_gear_kmh: tuple[float, ...]
    v_driven_kmh: np.ndarray
    v_max_driven_kmh: float
    r_max: float
    v_sum_kmh: float
    d_cycle_m: float
    trace: AppliedTrace
    phase_bounds: tuple[tuple[int, int], ...]
    phase_lengths_s: tuple[int, ...]
    phase_v_sum_kmh: tuple[float, ...]
    phase_average_gear: tuple[float, ...]
    corrections: dict[str, int] = field(default_factory=dict)

    @property
    def times_s(self) -> np.ndarray:
        """Time of every sample [s] (1 Hz, from 0)."""
        return np.arange(len(self.gears))


# ------------------------------------------------------------------------------------------------
# Per-second calculation (Annex 2 §3–5)
# ------------------------------------------------------------------------------------------------

def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) of every run of True in ``mask``."""
    m = np.concatenate(([False], np.asarray(mask, dtype=bool), [False]))
    d = np.diff(m.astype(np.int8))
    starts = np.nonzero(d == 1)[0]
    ends = np.nonzero(d == -1)[0] - 1
    return list(zip(starts.tolist(), ends.tolist()))


def _label_phases(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Phase label per sample and the "accelerating, any duration" flag (R-3.3, R-PIT-2).

    [REF] Labels use the forward difference Δ_j = v_{j+1} − v_j: standstill if
    v_j < 1 km/h, constant if |Δ| < 0.001, acceleration if Δ > 0, else
    deceleration; acceleration and deceleration runs of ≤ 2 samples become
    "undefined".
    """
    dv = np.append(np.diff(v), 0.0)
    lab = np.where(v < 1.0, STOP, np.where(np.abs(dv) < CONST_EPS_KMH, CONST, np.where(dv > 0, ACC, DEC)))
    for kind in (ACC, DEC):
        for s, e in _runs(lab == kind):
            if e - s + 1 <= 2:
                lab[s:e + 1] = UNDEF
    acc_any = (dv > 0) & (v >= 1.0)
    return lab, acc_any


class _Calc:
    """State of one gear calculation; every method is one step of Annex 2."""

    def __init__(self, vehicle: Gtr15Vehicle, v: np.ndarray, settings: Gtr15Settings,
                 limits: VehicleLimits, n_max2: float):
        self.veh = vehicle
        self.s = settings
        self.ng = ng = vehicle.ng
        self.ndv = ndv = np.asarray(vehicle.ndv, dtype=float)
        self.limits = limits
        self.n_idle = n_idle = vehicle.n_idle_rounded_rpm
        self.n_max1 = limits.n_max1_rpm
        self.n_max2 = n_max2
        self.corrections: dict[str, int] = {}
        self._init_trace(v)
        N = self.N
        # required power
        self.p_req = ((vehicle.f0_n * v + vehicle.f1_n_per_kmh * v**2 + vehicle.f2_n_per_kmh2 * v**3)
                      + KR * self.a * v * vehicle.test_mass_kg) / 3600.0

        # n_min_drive per second and gear
        nmin = np.empty((N, ng))
        nmin[:, 0] = n_idle
        if ng > 1:
            nmin[:, 1] = np.where(self.dec_to_stop, n_idle, round_half_up(0.9 * n_idle))
        if ng > 2:
            n3 = np.full(N, float(vehicle.n_min_drive_set))
            up = self.a >= DECEL_THRESHOLD_MS2
            if vehicle.n_min_drive_up_rpm is not None:
                n3 = np.where(up, np.maximum(n3, vehicle.n_min_drive_up_rpm), n3)
            if vehicle.n_min_drive_down_rpm is not None:
                n3 = np.where(~up, np.maximum(n3, vehicle.n_min_drive_down_rpm), n3)
            if vehicle.t_end_start_phase_s is not None:
                start = np.arange(N) <= vehicle.t_end_start_phase_s
                if vehicle.n_min_drive_start_up_rpm is not None:
                    n3 = np.where(start & up, np.maximum(n3, vehicle.n_min_drive_start_up_rpm), n3)
                if vehicle.n_min_drive_start_down_rpm is not None:
                    n3 = np.where(start & ~up, np.maximum(n3, vehicle.n_min_drive_start_down_rpm), n3)
            nmin[:, 2:] = np.floor(n3 + 0.5)[:, None]
        self.nmin = nmin

        # engine speeds, R-3.6 possible gears by engine speed
        n = v[:, None] * ndv[None, :]
        self.n = n
        moving = v >= 1.0
        gears = np.arange(1, ng + 1)
        n_upper = np.where(gears < limits.ng_vmax, self.n_max1, self.n_max2)[None, :]
        ps = moving[:, None] & (nmin <= n) & (n <= n_upper)
        ps[:, 0] |= moving & (n[:, 0] < nmin[:, 0])
        self.possible_speed = ps

        # low-speed handling: corrected speeds and clutch flags per gear
        n_curve, p_av_curve = available_power_curve(vehicle)
        self.n_curve, self.p_av_curve = n_curve, p_av_curve
        dec = (self.a < 0)[:, None]
        lo_dis = dec & (n < n_idle)
        lo_und = ~dec & (n < max(1.15 * n_idle, n_curve[0]))
        n_corr = np.where(lo_dis, n_idle, np.where(lo_und, np.maximum(1.15 * n_idle, n), n))
        self.dis_tab = lo_dis & ps
        self.und_tab = lo_und & ps & ~lo_dis

        # available power
        p_av = np.empty((N, ng))
        for i in range(ng):
            ni = n_corr[:, i]
            if i < 2:
                ni = np.maximum(ni, n_curve[0])
                if i == 1:
                    ni = np.maximum(ni, n_idle)
                pa = np.interp(ni, n_curve, p_av_curve)
                pa[ni > n_curve[-1]] = np.nan
            else:
                pa = np.interp(ni, n_curve, p_av_curve)
                hi = ni > n_curve[-1]
                if hi.any():  # linear extrapolation beyond the last curve point
                    slope = (p_av_curve[-1] - p_av_curve[-2]) / (n_curve[-1] - n_curve[-2])
                    pa[hi] = p_av_curve[-1] + slope * (ni[hi] - n_curve[-1])
                lo = ni < n_curve[0]
                if lo.any():
                    slope = (p_av_curve[1] - p_av_curve[0]) / (n_curve[1] - n_curve[0])
                    pa[lo] = p_av_curve[0] + slope * (ni[lo] - n_curve[0])
            p_av[:, i] = pa
        self.p_av = p_av

        # possible gears: speed-possible and, for gears > 2, enough power
        poss = ps.copy()
        if ng > 2:
            poss[:, 2:] &= p_av[:, 2:] >= self.p_req[:, None]
        # [REF] the gear with the largest available power among the speed-possible ones
        # (the higher gear on a tie) is always admitted, even if short of power
        pa_ps = np.where(ps & ~np.isnan(p_av), p_av, -np.inf)
        best = ng - 1 - np.argmax(pa_ps[:, ::-1], axis=1)
        has = ps.any(axis=1)
        rows = np.nonzero(has)[0]
        poss[rows, best[rows]] = True
        self.possible = poss
        anyp = poss.any(axis=1)
        self.i_max = np.where(anyp, ng - np.argmax(poss[:, ::-1], axis=1), 0)
        self.i_min = np.where(anyp, 1 + np.argmax(poss, axis=1), 0)

    def _init_trace(self, v: np.ndarray) -> None:
        """R-3.1 acceleration (forward difference, last sample 0) and R-3.3 phases."""
        self.v = v
        self.N = N = len(v)
        self.a = np.append(np.diff(v) / 3.6, 0.0)
        self.lab, self.acc_any = _label_phases(v)
        lab = self.lab
        self.acc_phases: list[tuple[int, int]] = _runs(lab == ACC)
        self.dec_phases: list[tuple[int, int]] = _runs(lab == DEC)
        self.acc_from_stop = np.zeros(N, dtype=bool)
        self.dec_to_stop = np.zeros(N, dtype=bool)
        self.acc_start = np.zeros(N, dtype=bool)
        for s_, e in self.acc_phases:
            self.acc_start[s_] = True
            if s_ > 0 and lab[s_ - 1] == STOP:
                self.acc_from_stop[s_:e + 1] = True
        for s_, e in self.dec_phases:
            if e + 1 < N and lab[e + 1] == STOP:
                self.dec_to_stop[s_:e + 1] = True
        self.lab_l = lab.tolist()

    @classmethod
    def from_gears(cls, gears: Sequence[int], v_kmh: Sequence[float], *, i_min: Sequence[int] | None = None,
                   i_max: Sequence[int] | None = None, suppress_gear0: bool = False) -> "_Calc":
        """A state holding given gears on a given trace, to exercise single corrections (tests).

        i_min/i_max default to 1 and the highest given gear at every moving second.
        Only the corrections of §4 (a)–(d), (f) and §5(b) can run on it.
        """
        self = cls.__new__(cls)
        self.s = Gtr15Settings(suppress_gear0=suppress_gear0)
        self.corrections = {}
        self._init_trace(np.asarray(v_kmh, dtype=float))
        self.g = [int(x) for x in gears]
        if len(self.g) != self.N:
            raise ValueError("gears and v_kmh must have the same length")
        top = max(self.g + [1])
        self.i_min_l = list(i_min) if i_min is not None else [1 if x >= 1 else 0 for x in self.v]
        self.i_max_l = list(i_max) if i_max is not None else [top if x >= 1 else 0 for x in self.v]
        self.dis0 = np.zeros(self.N, dtype=bool)
        self.dis4e = np.zeros(self.N, dtype=bool)
        self.dis_tab = np.zeros((self.N, top), dtype=bool)
        self.dips = []
        self.flag5b, self.ins5b, self.ins4f, self.done_4d = set(), set(), set(), set()
        return self

    # -- helpers ---------------------------------------------------------------------------------

    def _count(self, name: str) -> None:
        self.corrections[name] = self.corrections.get(name, 0) + 1

    # -- §3: initial gears -----------------------------------------------------------------------

    def initial_gears(self) -> None:
        N, v = self.N, self.v
        g = np.where(v >= 1.0, self.i_max, 0).astype(int)
        g[(v >= 1.0) & (self.i_max == 0)] = -1  # R-PIT-3: no gear possible by speed
        self.dis0 = np.zeros(N, dtype=bool)   # clutch disengaged on a gear set outside the tables
        for s_, e in self.acc_phases:
            if not self.acc_from_stop[s_]:
                continue
            # R-3.4 [REF]: gear 1 with the clutch disengaged from 1 s before the speed starts
            # to rise (the sample before the phase, extended back over creeping samples)
            k = s_ - 1
            while k - 1 >= 1 and self.a[k] > 0:
                k -= 1
            g[k:s_] = 1
            self.dis0[k:s_] = True
            # R-3.8 [REF]: the start of the phase is in gear 1 up to its first gear-2 sample
            j = s_
            while j <= e and g[j] != 2:
                g[j] = 1
                j += 1
        # R-3.9 [REF]: transition 1→2 needs n_2 ≥ round(1.15·n_idle)
        n12 = round_half_up(1.15 * self.n_idle)
        for j in range(1, N):
            if g[j - 1] == 1 and g[j] == 2 and self.n[j, 1] < n12 and self.possible_speed[j, 0]:
                g[j] = 1
        self.g = g.tolist()
        self.i_min_l = self.i_min.tolist()
        self.i_max_l = self.i_max.tolist()

    # -- §4(b) --------------------------------------------------------------------------------------

    def corr_4b(self) -> None:
        """R-4b.2 [REF]: downshifts during acceleration phases (gear 1 excluded)."""
        g, N = self.g, self.N
        self.dips: list[int] = []
        for s_, e in self.acc_phases:
            # 1. cap at (lowest later gear > 1) + 1
            m = 10**6
            for j in range(e, s_ - 1, -1):
                if g[j] > 1:
                    if g[j] > m + 1:
                        g[j] = m + 1
                        self._count("4b1")
                    m = min(m, g[j])
            # 2. a gear occurring twice in the trailing 10-s window caps everything before
            for j in range(s_, e + 1):
                x = g[j]
                if x > 1:
                    lo = max(s_, j - 9)
                    if g[lo:j + 1].count(x) >= 2:
                        for k in range(s_, j):
                            if g[k] > x:
                                g[k] = x
                                self._count("4b2")
            # 3. flag isolated 1-s dips for the delayed removal
            for j in range(s_, e + 1):
                if j >= 1 and j + 1 < N and g[j] > 1 and g[j - 1] > g[j] < g[j + 1]:
                    self.dips.append(j)
            # 4. flag a multi-gear drop into the phase for R-5b
            if s_ >= 1 and g[s_ - 1] - g[s_] > 1 and g[s_] > 0:
                self.flag5b.add(s_ - 1)

    def corr_4s(self) -> None:
        """R-4b.2 step 3 [REF]: remove flagged dips that survived 4(a) and lead to 6 higher gears."""
        g, N = self.g, self.N
        for j in self.dips:
            if g[j - 1] > g[j] < g[j + 1] and all(g[k] > g[j] for k in range(j + 1, min(N, j + 7))):
                g[j] = g[j - 1]
                self.dis0[j] = False
                self._count("4s")

    # -- §4(a) --------------------------------------------------------------------------------------

    def corr_4a(self) -> None:
        """R-4a.0 [REF]: repeat the 4(a) pass until nothing changes (at most 2·N passes)."""
        for _ in range(2 * self.N):
            if not self._corr_4a_pass():
                break

    def _corr_4a_pass(self) -> bool:
        """One 4(a) pass: each of R-4a.1 … R-4a.4 scans the whole trace in turn.

        Running every rule as its own forward scan makes the result independent of the
        order of the four rules on all 125 reference cases (interleaving them per second
        does not).
        """
        g, N, lab, imin = self.g, self.N, self.lab_l, self.i_min_l
        acc_any, acc_start = self.acc_any, self.acc_start
        dips = set(self.dips)

        def r4a1(j: int) -> bool:
            # R-4a.1 1-s upshift peak
            d1, d2 = g[j] - g[j - 1], g[j + 1] - g[j]
            if g[j - 1] > 0 and g[j + 1] > 0 and (d1, d2) in ((1, -1), (1, -2), (2, -1)) \
                    and g[j] - 1 >= max(imin[j], 1):
                g[j] -= 1
                return True
            return False

        def r4a2(j: int) -> bool:
            # R-4a.2 at least 2 s in upshift sequences: a 1-s gear reached by an upshift (or
            # kept at the first second of an acceleration) is extended over the next second
            nxt = g[j + 1]
            if lab[j] in (ACC, CONST) and g[j] > 0 and nxt > 0 and nxt != g[j]:
                up = g[j] > g[j - 1] or (g[j] == g[j - 1] and acc_start[j])
                # [REF] skipped directly after a downshift. (Its other exception, "a single
                # directly after another single", cannot arise in this sequential scan: the
                # earlier single has already been extended over j.)
                down_before = j >= 2 and g[j - 1] < g[j - 2]
                if up and not down_before:
                    # [REF] a higher next gear is lowered only if the gear is possible there
                    # (≥ i_min); a lower next gear is raised regardless of power
                    if (nxt > g[j] and g[j] >= imin[j + 1]) or (nxt < g[j] and g[j - 1] != g[j]):
                        g[j + 1] = g[j]
                        return True
            return False

        def r4a3(j: int) -> bool:
            # R-4a.3 first seconds of an acceleration
            if j >= 2 and acc_any[j] and acc_any[j - 1] and not acc_any[j - 2] and g[j - 2] >= g[j - 1] > 0 \
                    and g[j] == g[j - 1] + 1 and g[j] - 1 >= imin[j] and (j - 1) not in dips:
                g[j] -= 1
                return True
            return False

        def r4a4(j: int) -> bool:
            # R-4a.4 no skipping of gears on upshifts. [REF] Not out of a 1-s dip that 4(b)
            # has flagged for the delayed removal (the dip takes the gear before it later).
            if g[j - 1] > 0 and (j - 1) not in dips:
                limit = None
                if lab[j] == ACC and lab[j - 1] == ACC:
                    limit = 1
                elif lab[j] == CONST and lab[j - 1] == ACC:
                    limit = 2 if j + 6 <= N and all(lab[k] == CONST for k in range(j, j + 6)) else 1
                if limit is not None and g[j] - g[j - 1] > limit and g[j] - 1 >= imin[j]:
                    g[j] -= 1
                    return True
            return False

        changed = False
        for name, rule in (("4a1", r4a1), ("4a2", r4a2), ("4a3", r4a3), ("4a4", r4a4)):
            for j in range(1, N - 1):
                if rule(j):
                    changed = True
                    self._count(name)
        return changed

    # -- §4(c) --------------------------------------------------------------------------------------

    def corr_4c(self) -> None:
        """R-4c [REF]: short higher-gear sequences of 2…5 s."""
        g, N, imin = self.g, self.N, self.i_min_l
        j = 1
        while j < N:
            b = g[j - 1]
            i = g[j]
            if b > 0 and i > b:
                e = j
                while e + 1 < N and g[e + 1] == i:
                    e += 1
                L = e - j + 1
                after = g[e + 1] if e + 1 < N else None
                target = None
                if 2 <= L <= 5 and after is not None:
                    if i == b + 1 and 0 < after <= b:
                        target = b
                    elif i == b + 2 and after == b + 1:
                        target = b + 1
                if target is not None:
                    for k in range(j, e + 1):
                        g[k] = max(target, imin[k])
                    self._count("4c")
                j = e + 1
            else:
                j += 1

    # -- §4(d) --------------------------------------------------------------------------------------

    def corr_4d(self) -> None:
        """R-4d [REF]: no upshifts in decelerations."""
        g, N, lab = self.g, self.N, self.lab_l
        for s_, e in self.dec_phases:
            if s_ < 1:
                continue
            p = g[s_ - 1]
            if (s_, e) not in self.done_4d and p > 0:
                h = max(g[s_:min(e, s_ + 2) + 1])
                if h > p:
                    after = [g[k] for k in (e + 1, e + 2) if k < N]
                    if any(x < h or x == 0 for x in after):
                        cap = p if h == p + 1 else p + 1
                        for k in range(s_, e + 1):
                            if g[k] > cap:
                                g[k] = cap
                        self.done_4d.add((s_, e))
                        self._count("4d1")
            # running minimum over the phase (+1 sample if constant/accelerating at v ≥ 1), zeros ignored
            end = e
            if e + 1 < N and lab[e + 1] in (CONST, ACC) and self.v[e + 1] >= 1.0:
                end = e + 1
            m = None
            for k in range(s_, end + 1):
                if g[k] <= 0:
                    continue
                if m is not None and g[k] > m:
                    g[k] = m
                    self._count("4d2")
                m = g[k] if m is None else min(m, g[k])

    # -- §5(b) --------------------------------------------------------------------------------------

    def corr_5b(self, second_round: bool) -> None:
        """R-5b: a multi-gear downshift into an acceleration puts gear 0 before it."""
        g = self.g
        for p in sorted(self.flag5b):
            s_ = p + 1
            if g[p] > 0 and g[p] - g[s_] > 1 and g[s_] > 0:
                if self.s.suppress_gear0:
                    g[p] = g[s_]
                else:
                    g[p] = 0
                    self.dis0[p] = True
                    self.ins5b.add(p)
                self._count("5b")
        if second_round:
            # [REF] undo where the second round reduced the drop to one gear
            for p in sorted(self.ins5b):
                if g[p] == 0 and p >= 1 and g[p - 1] - g[p + 1] == 1:
                    g[p] = g[p - 1]
                    self.dis0[p] = False
                    self._count("5b_undo")

    # -- §4(e) --------------------------------------------------------------------------------------

    def corr_4e(self) -> None:
        """R-4e [REF]: gear 2 below 0.9·n_idle (n_idle before a stop) in decelerations: clutch disengaged."""
        g, N = self.g, self.N
        lim = np.where(self.dec_to_stop, self.n_idle, 0.9 * self.n_idle)
        self.dis4e = np.zeros(N, dtype=bool)
        for s_, e in self.dec_phases:
            for k in range(s_, e + 1):
                if g[k] == 2 and self.n[k, 1] < lim[k]:
                    self.dis4e[k] = True
                    if k >= 1 and not self.dis4e[k - 1] and g[k - 1] == 2:
                        # [REF] 1 or 2 s of gear 2 before the stretch are disengaged as well
                        r = k - 1
                        while r - 1 >= 0 and g[r - 1] == 2:
                            r -= 1
                        if k - r <= 2:
                            self.dis4e[r:k] = True

    # -- §4(f) --------------------------------------------------------------------------------------

    def _ext_standstill_from(self, j: int) -> bool:
        """Is sample j the start of an "extended standstill" (gear-0 samples up to a standstill)?"""
        g, v, N = self.g, self.v, self.N
        k = j
        while k < N and g[k] == 0:
            if v[k] < 1.0:
                return True
            k += 1
        return False

    def corr_4f(self) -> None:
        """R-4f [REF]: deceleration modifications.

        One forward scan; at each second j: R-4f.4–6 (a 0 for the 1–2-s downshift steps
        after ≥ 3 s in one gear, with R-4f.8 if asked), R-4f.7 after such a replacement,
        then R-4f.1 next to an extended standstill. Then the clean-ups: R-4f.2/3, gear 1 at
        the start of a deceleration to standstill, and the clutch of inserted zeros.
        """
        g, N, a, imax = self.g, self.N, self.a, self.i_max_l
        supp = self.s.suppress_gear0
        # R-4f.2/3 [REF] are applied before the scan as well as after it: the scan then sees
        # neutral instead of gear 1 at the end of decelerations to standstill, so that R-4f.7
        # does not build on a gear 1 that is about to vanish and R-4f.1 finds the standstill.
        # This reproduces the reference tool's change for vehicle 114 at t = 434–443
        # (5,5,5,4,4,3,2,1,1,1 → 5,5,5,0,0,0,0,0,0,0) without a special case.
        self._gear1_before_stop()
        for j in range(3, N - 2):
            replaced = False
            i = g[j - 1]
            # R-4f.4–6: after ≥ 3 s of gear i, the next three gears do not rise and the third
            # is below the first (so the first lasted 1 or 2 s): (g4, g5, g6) → (0, g6, g6).
            # This one pattern covers the 1-s (R-4f.4) and 2-s (R-4f.5) cases and the chains
            # of R-4f.6, including [REF]'s "last ≥ 3 below i" (vehicle 32: 6,6,6,5,2,2 →
            # 6,6,6,0,2,2). [REF] Only if g6 > 0 and the two seconds up to the 0 decelerate.
            if i > 0 and g[j - 2] == i and g[j - 3] == i and 0 < g[j] < i \
                    and g[j + 1] <= g[j] and 0 < g[j + 2] <= g[j + 1] and g[j + 2] < g[j] \
                    and a[j - 1] < 0 and a[j] < 0:
                k = g[j + 2]
                g[j] = 0
                g[j + 1] = k
                self.dis0[j] = True
                self.ins4f.add(j)
                replaced = True
                self._count("4f6")
                # R-4f.8 suppress gear 0 (option)
                if supp and i - 3 <= k:
                    g[j] = k
                    self.dis0[j] = False
                    self.ins4f.discard(j)
            # R-4f.7 extreme gearboxes, after a replacement
            if replaced and g[j] == 0 and j + 4 < N:
                i2 = g[j + 1]
                if i2 > 0 and g[j + 2] == i2 and g[j - 1] > i2 + 1:
                    for d in (1, 2):
                        kk = g[j + 4]
                        if g[j + 3] == i2 - d and 0 < kk <= i2 - d:
                            if 1 <= imax[j + 1] - (i2 - d) <= 2:
                                g[j + 1] = g[j + 2] = g[j + 3] = i2 - d
                            else:
                                g[j + 1] = 0
                                g[j + 2] = g[j + 3] = g[j + 4] = kk
                            self._count("4f7")
                            break
            # R-4f.1 last gear before a stop used ≤ 2 s → neutral
            if g[j] > 0 and j + 1 < N and g[j + 1] == 0 and self._ext_standstill_from(j + 1):
                r = j
                while r - 1 >= 0 and g[r - 1] == g[j]:
                    r -= 1
                if j - r + 1 <= 2:
                    for k in range(r, j + 1):
                        g[k] = 0
                        self.dis0[k] = False
                    self._count("4f1")
        # clean-ups after the scan
        self._gear1_before_stop()
        for s_, e in self.dec_phases:
            if not self.dec_to_stop[s_]:
                continue
            # [REF] gear 1 at the first sample, entered from a higher gear with the clutch engaged
            if g[s_] == 1 and s_ >= 1 and g[s_ - 1] > 1 and not self._disengaged(s_ - 1):
                g[s_] = 0
                self.dis0[s_] = True
                self._count("4f3a")
        # [REF] an inserted disengaged 0 directly followed by an engaged 0 → engaged
        for j in range(N - 1):
            if g[j] == 0 and self.dis0[j] and g[j + 1] == 0 and not self.dis0[j + 1]:
                self.dis0[j] = False

    def _gear1_before_stop(self) -> None:
        """R-4f.2/3: gear 1 from the 2nd sample of a deceleration to standstill → neutral."""
        g = self.g
        for s_, e in self.dec_phases:
            if not self.dec_to_stop[s_]:
                continue
            for k in range(s_ + 1, e + 1):
                if g[k] == 1:
                    g[k] = 0
                    self.dis0[k] = False
                    self._count("4f3")

    def _disengaged(self, j: int) -> bool:
        gj = self.g[j]
        if gj <= 0:
            return bool(self.dis0[j])
        return bool(self.dis0[j] or self.dis_tab[j, gj - 1] or self.dis4e[j])

    # -- driver -------------------------------------------------------------------------------------

    def run(self) -> None:
        self.initial_gears()
        self.flag5b: set[int] = set()
        self.ins5b: set[int] = set()
        self.ins4f: set[int] = set()
        self.done_4d: set[tuple[int, int]] = set()
        self.dis4e = np.zeros(self.N, dtype=bool)
        for rnd in range(2):  # R-5a, R-ORDER
            self.corr_4b()
            self.corr_4a()
            self.corr_4s()
            self.corr_4c()
            self.corr_4c()
            self.corr_4d()
            self.corr_5b(second_round=rnd == 1)
            self.corr_4e()
            self.corr_4f()


# ------------------------------------------------------------------------------------------------
# Entry point
# ------------------------------------------------------------------------------------------------

def _check_trace(trace_kmh: Sequence[float]) -> np.ndarray:
    try:
        v = np.asarray(trace_kmh, dtype=float)
    except (TypeError, ValueError):
        raise UserError("the speed trace must be a list of numbers [km/h]", field="trace") from None
    if v.ndim != 1 or v.size < 3:
        raise UserError("the speed trace needs at least 3 samples at 1 Hz", field="trace")
    if not np.all(np.isfinite(v)):
        raise UserError("the speed trace contains a missing or infinite value", field="trace")
    if np.any(v < 0):
        raise UserError(f"the speed trace contains a negative speed at t = {int(np.argmax(v < 0))} s",
                        field="trace")
    return v


def _avg(g: np.ndarray, v: np.ndarray) -> tuple[float, float]:
    """R-5c: average gear (4 dp) and Σ v·gear (0.1) over v ≥ 1 km/h, gear 0 counted as 0."""
    m = v >= 1.0
    gg = np.where(g > 0, g, 0)[m].astype(float)
    if not gg.size:
        return 0.0, 0.0
    return round_half_up(float(gg.sum()) / gg.size, 4), round_half_up(float((gg * v[m]).sum()), 1)


def limit_speed_by_available_power(vehicle: Gtr15Vehicle, v_kmh: np.ndarray, gears: np.ndarray) -> np.ndarray:
    """The trace as driven where the chosen gear lacks power (R-6.2; Annex 1 §8.4) [km/h].

    Walking forward: the acceleration needed to reach the next trace speed from the
    speed actually reached is checked against the available power (SM and ASM
    included) of that second's gear at that speed; if short, the vehicle accelerates
    with exactly the available power. Seconds in gear 0 (or below 0) are not limited.
    [REF] This is how the reference obtains ``v_max_c``; it does not change gears.
    """
    n_curve, p_curve = available_power_curve(vehicle)
    v = np.asarray(v_kmh, dtype=float)
    g = np.asarray(gears, dtype=int)
    out = v.copy()
    f0, f1, f2, tm = vehicle.f0_n, vehicle.f1_n_per_kmh, vehicle.f2_n_per_kmh2, vehicle.test_mass_kg
    ndv = np.asarray(vehicle.ndv, dtype=float)
    N = len(v)

    def short_of_power(j: int, vj: float) -> float | None:
        """The acceleration the available power allows at j, or None if it suffices."""
        gj = int(g[j])
        if gj <= 0 or vj <= 0:
            return None
        a = (v[j + 1] - vj) / 3.6
        f_rl = f0 * vj + f1 * vj**2 + f2 * vj**3
        p_av = float(np.interp(ndv[gj - 1] * vj, n_curve, p_curve))
        if (f_rl + KR * a * vj * tm) / 3600.0 > p_av:
            return (p_av * 3600.0 - f_rl) / (KR * tm * vj)
        return None

    # seconds that lack power on the unreduced trace (vectorised); the walk only starts there
    a_all = np.append(np.diff(v) / 3.6, 0.0)
    gi = np.clip(g - 1, 0, len(ndv) - 1)
    p_av_all = np.interp(ndv[gi] * v, n_curve, p_curve)
    p_req = (f0 * v + f1 * v**2 + f2 * v**3 + KR * a_all * v * tm) / 3600.0
    cand = np.flatnonzero((g > 0) & (v > 0) & (p_req > p_av_all))
    cand = cand[cand < N - 1]
    j_done = -1
    for j0 in cand.tolist():
        if j0 <= j_done:
            continue
        j = j0
        while j < N - 1:
            a = short_of_power(j, out[j])
            if a is None:
                out[j + 1] = v[j + 1]
                if out[j] == v[j]:
                    break
            else:
                out[j + 1] = out[j] + a * 3.6
            j += 1
        j_done = j
    return out


def calculate_gears(
    vehicle: Gtr15Vehicle,
    trace_kmh: Sequence[float],
    phases: Sequence[int] | None = None,
    settings: Gtr15Settings | None = None,
) -> Gtr15Result:
    """Compute the GTR 15 Annex 2 gear for every second of a cycle.

    :param vehicle: the vehicle (:class:`Gtr15Vehicle`).
    :param trace_kmh: the *original* cycle trace at 1 Hz from t = 0 [km/h]; Annex 1
        downscaling, capping and distance compensation are applied here as
        ``settings`` asks.
    :param phases: the phase lengths [s] (e.g. 589, 433, 455, 323 for WLTC class 3;
        the last sample then belongs to no phase); ``None`` = one phase of all samples.
    :param settings: run options (:class:`Gtr15Settings`); default = none.
    :raises UserError: bad input, or a full-load curve that does not span
        [n_min_drive_set, n_max] (R-2.7).
    """
    settings = settings or Gtr15Settings()
    v0 = _check_trace(trace_kmh)
    if phases is None:
        phases = (len(v0),)
    if settings.exclude_crawler_gear:
        # gear 1 is dropped and the gears are renumbered (the eligibility conditions
        # of §2(j) are the manufacturer's and the authority's business, not checked here)
        if vehicle.ng < 2:
            raise UserError("cannot exclude the crawler gear of a 1-gear box", field="exclude_crawler_gear")
        from dataclasses import replace
        vehicle = replace(vehicle, ndv=tuple(vehicle.ndv[1:]))

    f_dsc = 0.0
    if settings.apply_downscaling:
        f_dsc = settings.f_dsc
        if settings.compute_f_dsc:
            f_dsc = downscaling_factor(vehicle, settings.downscale_window)
    applied = apply_cycle_modifications(
        v0, phases,
        f_dsc=f_dsc,
        window=settings.downscale_window,
        v_cap_kmh=settings.v_cap_kmh,
        distance_compensation=settings.distance_compensation,
    )
    v = applied.v_kmh

    limits = vehicle_limits(vehicle)
    ng_vmax, v_max_veh = limits.ng_vmax, limits.v_max_vehicle_kmh
    v_max_cycle = float(v.max())
    ndv_v = vehicle.ndv[ng_vmax - 1]
    n_max2 = ndv_v * v_max_cycle          # R-2.6 (S1 prints ndv(ng), defines ndv(ng_vmax); [REF] ng_vmax)
    n_max3 = ndv_v * v_max_veh
    if vehicle.n_lim_rpm is not None:
        # R-2.6 [REF]: n_max2 and n_max3 are capped at n_lim; the n_max3 cap also sets
        # ng_vmax = ng and v_max = n_lim / ndv_ng
        n_max2 = min(n_max2, vehicle.n_lim_rpm)
        if n_max3 > vehicle.n_lim_rpm:
            n_max3 = float(vehicle.n_lim_rpm)
            ng_vmax = vehicle.ng
            v_max_veh = float(vehicle.n_lim_rpm) / vehicle.ndv[-1]
            limits = VehicleLimits(limits.n_max1_rpm, limits.v_max_gear_kmh, ng_vmax, v_max_veh)
    n_max = max(limits.n_max1_rpm, n_max2, n_max3)
    n_last = vehicle.full_load_n_rpm[-1]
    if n_last < n_max - 1e-9:
        raise UserError(
            f"the full-load curve ends at {n_last:g} rpm, below n_max = {n_max:.2f} rpm",
            field="full_load_n_rpm",
            hint="extend the curve up to n_max = max(n95_high, (n/v)(ng_vmax)·v_max,cycle, "
                 "(n/v)(ng_vmax)·v_max) (GTR 15 Annex 2 §2(h))")

    calc = _Calc(vehicle, v, settings, limits, n_max2)
    calc.run()
    g = np.asarray(calc.g, dtype=int)

    # clutch states of the final gears
    N = len(g)
    rows = np.arange(N)
    gi = np.clip(g - 1, 0, vehicle.ng - 1)
    geared = g > 0
    dis = np.where(geared, calc.dis_tab[rows, gi] | calc.dis0 | calc.dis4e, calc.dis0)
    und = geared & calc.und_tab[rows, gi] & ~dis
    if settings.automatic_clutch:
        dis = np.zeros(N, dtype=bool)
        und = np.zeros(N, dtype=bool)

    avg, vxg = _avg(g, v)
    phase_avg = tuple(_avg(g[a:b + 1], v[a:b + 1])[0] for a, b in applied.phase_bounds)
    nset = vehicle.n_min_drive_set
    ni = vehicle.n_idle_rounded_rpm
    n_min = {"1": ni, "1to2": round_half_up(1.15 * ni), "2d": ni, "2": round_half_up(0.9 * ni), "set": nset}
    for key, val in (("up", vehicle.n_min_drive_up_rpm), ("down", vehicle.n_min_drive_down_rpm),
                     ("start_up", vehicle.n_min_drive_start_up_rpm),
                     ("start_down", vehicle.n_min_drive_start_down_rpm)):
        if val is not None:
            n_min[key] = max(nset, round_half_up(val))

    v_driven = limit_speed_by_available_power(vehicle, v, g)
    a0 = np.append(np.diff(v0) / 3.6, 0.0)
    p0 = (vehicle.f0_n * v0 + vehicle.f1_n_per_kmh * v0**2 + vehicle.f2_n_per_kmh2 * v0**3
          + KR * a0 * v0 * vehicle.test_mass_kg) / 3600.0
    return Gtr15Result(
        gears=g,
        clutch_disengaged=dis,
        clutch_undefined=und,
        v_kmh=v,
        a_ms2=calc.a,
        p_required_kw=calc.p_req,
        average_gear=avg,
        v_x_gear_sum=vxg,
        n_min_drive_rpm=n_min,
        n_max1_rpm=limits.n_max1_rpm,
        n_max2_rpm=n_max2,
        n_max3_rpm=n_max3,
        n_max_rpm=n_max,
        v_max_cycle_kmh=v_max_cycle,
        v_max_vehicle_kmh=v_max_veh,
        ng_vmax=ng_vmax,
        v_max_gear_kmh=limits.v_max_gear_kmh,
        v_driven_kmh=v_driven,
        v_max_driven_kmh=float(v_driven.max()),
        r_max=float(p0.max() / vehicle.p_rated_kw),
        v_sum_kmh=round_half_up(float(v0.sum()), 1),
        d_cycle_m=float(v.sum() / 3.6),
        trace=applied,
        phase_bounds=applied.phase_bounds,
        phase_lengths_s=applied.phase_lengths_s,
        phase_v_sum_kmh=applied.phase_v_sum_kmh,
        phase_average_gear=phase_avg,
        corrections=dict(calc.corrections),
    )
