"""GTR 15 Annex 1 cycle modifications the gear calculation needs (rules R-7.x).

Downscaling (§8, R-7.1/R-7.2), speed capping and distance compensation (§9,
R-7.3) turn the WLTC trace of a class into the *applicable* trace, on which
Annex 2 computes the gears. Speeds are km/h at 1 Hz, times are sample indices
(= seconds).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from gsi_assess.errors import UserError

from .vehicle import Gtr15Vehicle, round_half_up, round_half_up_array

__all__ = [
    "DownscaleWindow",
    "DOWNSCALE_WINDOWS",
    "DSC_THRESHOLD",
    "AppliedTrace",
    "downscale",
    "downscaling_factor",
    "apply_cycle_modifications",
]

DSC_THRESHOLD = 0.010
"""Downscaling is applied only for f_dsc strictly above this value (Annex 1 §8.3, R-7.2)."""


@dataclass(frozen=True)
class DownscaleWindow:
    """The downscaling window of a cycle class (Annex 1 §8.2, R-7.1/R-7.2).

    t_beg_s, t_max_s, t_end_s
        Start of the window, second of the maximum speed, end of the window [s].
    r0, a1, b1
        Coefficients of the downscaling factor f_dsc = a1·r_max + b1 for r_max ≥ r0 [-].
    t_pmax_s
        The fixed second at which r_max is evaluated (§8.3) [s].
    v_pmax_kmh, a_pmax_ms2
        Speed [km/h] and acceleration [m/s²] the regulation tabulates for that second.
    """

    t_beg_s: int
    t_max_s: int
    t_end_s: int
    r0: float
    a1: float
    b1: float
    t_pmax_s: int
    v_pmax_kmh: float
    a_pmax_ms2: float


DOWNSCALE_WINDOWS: dict[str, DownscaleWindow] = {
    "class 1": DownscaleWindow(651, 848, 906, 0.978, 0.680, -0.665, 764, 61.4, 0.22),
    "class 2": DownscaleWindow(1520, 1725, 1742, 0.866, 0.606, -0.525, 1574, 109.9, 0.36),
    "class 3a": DownscaleWindow(1533, 1724, 1762, 0.867, 0.588, -0.510, 1566, 111.9, 0.50),
    "class 3b": DownscaleWindow(1533, 1724, 1762, 0.867, 0.588, -0.510, 1566, 111.9, 0.50),
}
"""Annex 1 §8.2/8.3 values per WLTC class (R-7.1, R-7.2)."""


def downscaling_factor(vehicle: Gtr15Vehicle, window: DownscaleWindow) -> float:
    """f_dsc of Annex 1 §8.3 (R-7.2), rounded half up to 3 decimals; 0 below r0.

    P_req,max = (f0·v + f1·v² + f2·v³ + 1.03·TM·v·a)/3600 with the speed and
    acceleration the regulation tabulates for the class's fixed second (e.g.
    111.9 km/h and 0.50 m/s² at t = 1566 s for class 3); r_max = P_req,max/P_rated.
    The reference cases give f_dsc; this reproduces the Access tool's ``f_dsc_req``.
    """
    v = window.v_pmax_kmh
    a = window.a_pmax_ms2
    p = (vehicle.f0_n * v + vehicle.f1_n_per_kmh * v**2 + vehicle.f2_n_per_kmh2 * v**3
         + 1.03 * vehicle.test_mass_kg * v * a) / 3600.0
    r_max = p / vehicle.p_rated_kw
    if r_max < window.r0:
        return 0.0
    return round_half_up(window.a1 * r_max + window.b1, 3)


def downscale(trace_kmh: np.ndarray, f_dsc: float, window: DownscaleWindow) -> np.ndarray:
    """Downscale the window of ``trace_kmh`` by ``f_dsc`` (Annex 1 §8.2, R-7.1).

    Computed in double precision; the caller rounds the whole trace to 0.1 km/h
    afterwards (the reference implementation does it that way).
    """
    v = np.asarray(trace_kmh, dtype=float).copy()
    vo = np.asarray(trace_kmh, dtype=float)
    tb, tm, te = window.t_beg_s, window.t_max_s, window.t_end_s
    if not 0 <= tb < tm < te < len(v) - 1:
        raise UserError(f"downscaling window {tb}/{tm}/{te} s does not fit a trace of {len(v)} samples",
                        field="downscaling")
    a = np.diff(vo) / 3.6  # a_orig,i = (v_{i+1} − v_i)/3.6 (speed in m/s per s)
    for i in range(tb, tm):
        v[i + 1] = v[i] + a[i] * (1.0 - f_dsc) * 3.6
    v_ref = vo[te + 1]
    f_corr = (v[tm] - v_ref) / (vo[tm] - v_ref)
    for i in range(tm + 1, te + 1):
        v[i] = v[i - 1] + a[i - 1] * f_corr * 3.6
    return v


@dataclass(frozen=True)
class AppliedTrace:
    """The applicable trace and what was done to it.

    v_kmh
        Applicable speed trace [km/h], 1 Hz.
    phase_bounds
        (first, last) sample index of every phase in ``v_kmh`` (the last sample
        of the cycle belongs to no phase, as in the reference data).
    phase_lengths_s
        Phase lengths after distance compensation [s].
    phase_v_sum_kmh
        Σ v of every phase of the *original* trace [km/h] (Annex 1 Table A1/13 checksums).
    downscaled
        Whether downscaling was applied.
    f_dsc
        The factor used (0 when not applied).
    v_cap_kmh
        The capped speed, or ``None``.
    n_add
        Samples added by distance compensation, per phase.
    """

    v_kmh: np.ndarray
    phase_bounds: tuple[tuple[int, int], ...]
    phase_lengths_s: tuple[int, ...]
    phase_v_sum_kmh: tuple[float, ...]
    downscaled: bool
    f_dsc: float
    v_cap_kmh: float | None
    n_add: tuple[int, ...]


def apply_cycle_modifications(
    trace_kmh: Sequence[float],
    phase_lengths_s: Sequence[int],
    *,
    f_dsc: float = 0.0,
    window: DownscaleWindow | None = None,
    v_cap_kmh: float | None = None,
    distance_compensation: bool = True,
) -> AppliedTrace:
    """Build the applicable trace (Annex 1 §8–9; R-7.1, R-7.3).

    1. Downscale if ``f_dsc`` > 0.010 (``window`` required), round all speeds to
       0.1 km/h half away from zero.
    2. Cap at ``v_cap_kmh`` if given.
    3. With ``distance_compensation``, insert per phase
       n_add = round((Σv_downscaled − Σv_capped)/v_cap) samples at v_cap right
       after the last capped sample of the phase. The reference implementation
       sums the 1 Hz speeds per phase (not the trapezoid of the text); both agree
       because every phase starts and ends at standstill.
    """
    v0 = np.asarray(trace_kmh, dtype=float)
    lengths = [int(x) for x in phase_lengths_s]
    if any(x <= 0 for x in lengths) or sum(lengths) > len(v0):
        raise UserError(f"phase lengths {lengths} do not fit a trace of {len(v0)} samples", field="phases")
    starts = np.cumsum([0] + lengths[:-1])
    bounds0 = [(int(s), int(s + n - 1)) for s, n in zip(starts, lengths)]
    v_sum = tuple(round_half_up(float(v0[a:b + 1].sum()), 1) for a, b in bounds0)

    downscaled = f_dsc > DSC_THRESHOLD
    if downscaled:
        if window is None:
            raise UserError("downscaling needs the window of the cycle class", field="downscaling")
        v = downscale(v0, f_dsc, window)
    else:
        v = v0.copy()
    v = round_half_up_array(v, 1)

    n_add = [0] * len(lengths)
    if v_cap_kmh is not None and v_cap_kmh > 0:
        vc = np.minimum(v, v_cap_kmh)
        if distance_compensation:
            pieces: list[np.ndarray] = []
            new_lengths = []
            prev = 0
            for k, (a, b) in enumerate(bounds0):
                capped = np.nonzero(v[a:b + 1] > v_cap_kmh)[0]
                seg = vc[a:b + 1]
                if capped.size:
                    diff = float(v[a:b + 1].sum() - seg.sum())
                    n_add[k] = int(round_half_up(diff / v_cap_kmh))
                    last = a + int(capped[-1])
                    # everything before the last capped sample, the insert, the rest
                    pieces.append(vc[prev:last + 1])
                    pieces.append(np.full(n_add[k], float(v_cap_kmh)))
                    prev = last + 1
                new_lengths.append(lengths[k] + n_add[k])
            pieces.append(vc[prev:])
            v = np.concatenate(pieces)
            lengths = new_lengths
        else:
            v = vc
    starts = np.cumsum([0] + lengths[:-1])
    bounds = tuple((int(s), int(s + n - 1)) for s, n in zip(starts, lengths))
    return AppliedTrace(
        v_kmh=v,
        phase_bounds=bounds,
        phase_lengths_s=tuple(lengths),
        phase_v_sum_kmh=v_sum,
        downscaled=downscaled,
        f_dsc=f_dsc if downscaled else 0.0,
        v_cap_kmh=v_cap_kmh if v_cap_kmh else None,
        n_add=tuple(n_add),
    )
