"""The vehicle data that UN GTR 15 Annex 2 needs (rule R-2 of the reference description).

Units are part of every field name and docstring: power in kW, engine speed in
rpm (min⁻¹), vehicle speed in km/h, mass in kg, road-load coefficients in N,
N/(km/h) and N/(km/h)², margins as fractions (0.10 = 10 %).

:class:`Gtr15Vehicle` validates itself on construction and raises
:class:`gsi_assess.errors.UserError` with the offending ``field`` and a
``hint`` for everything a user can get wrong.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from gsi_assess.errors import UserError

__all__ = ["Gtr15Vehicle", "round_half_up", "round_half_up_array", "RATED_POWER_TOLERANCE_KW"]

RATED_POWER_TOLERANCE_KW = 0.05
"""How far the peak of the full-load curve may sit below the declared rated power [kW].

Rated power is declared to 0.1 kW; a curve whose maximum rounds to the declared
value (e.g. 66.66 kW for a declared 66.7 kW, vehicle 55 of the reference set)
reaches it.
"""


def round_half_up(x: float, ndigits: int = 0) -> float:
    """Round half up, as GTR 15 §7 prescribes (R-PIT-1).

    Python's :func:`round` rounds half to even and gives e.g. 1212 for 1212.5;
    this gives 1213. Negative values round half away from zero. The rounding is
    done on the binary double exactly as the reference implementation's
    ``round`` does it, without any tolerance: ``1.15 * 850`` is 977.4999… in
    double precision and the reference outputs show 977 for it (case 4), so no
    "paper" tie correction is applied.
    """
    scale = 10.0 ** ndigits
    y = abs(float(x)) * scale
    r = math.floor(y)
    if y - r >= 0.5:
        r += 1
    return math.copysign(r / scale, x) if r else 0.0


def round_half_up_array(x: np.ndarray, ndigits: int = 0) -> np.ndarray:
    """Vectorised :func:`round_half_up` (half away from zero, no tolerance)."""
    scale = 10.0 ** ndigits
    y = np.abs(np.asarray(x, dtype=float)) * scale
    r = np.floor(y)
    r = r + (y - r >= 0.5)
    return np.copysign(r / scale, x)


def _finite(name: str, value: float, *, positive: bool = True, hint: str | None = None) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise UserError(f"must be a number, got {value!r}", field=name, hint=hint) from None
    if not math.isfinite(v):
        raise UserError(f"must be a finite number, got {value!r}", field=name, hint=hint)
    if positive and v <= 0:
        raise UserError(f"must be greater than 0, got {v:g}", field=name, hint=hint)
    return v


def _optional_rpm(name: str, value: float | None) -> float | None:
    if value is None or value == 0:
        return None
    return _finite(name, value, hint="give an engine speed in rpm, or leave it out")


@dataclass(frozen=True)
class Gtr15Vehicle:
    """A vehicle as GTR 15 Annex 2 §2 describes it.

    Required data
    -------------
    p_rated_kw
        Rated (maximum net) engine power P_rated [kW] (Annex 2 §2(a)).
    n_rated_rpm
        Rated engine speed n_rated [rpm]: the speed of P_rated on the curve (§2(b)).
    n_idle_rpm
        Idling speed n_idle [rpm] (§2(c), R-2.1). ``None`` is rejected with a clear error.
    ndv
        (n/v)_i per forward gear i = 1…ng [rpm per km/h], gear 1 first; must
        decrease strictly (R-2.2).
    full_load_n_rpm, full_load_p_kw
        Full-load power curve P_wot(n): engine speeds [rpm] (strictly increasing)
        and power [kW] (§2(h), R-2.7).
    test_mass_kg
        Test mass TM [kg] (§2(l)).
    f0_n, f1_n_per_kmh, f2_n_per_kmh2
        Road-load coefficients f0 [N], f1 [N/(km/h)], f2 [N/(km/h)²] (§2(f)).

    Optional data
    -------------
    full_load_asm
        Additional safety margin ASM per curve point [fraction, 0…0.5] (§3.4,
        R-2.10); ``None`` = no ASM.
    safety_margin
        Safety margin SM [fraction]; 0.10 in the regulation (R-2.10).
    n_min_drive_set_rpm
        n_min_drive_set for gears > 2 [rpm]; ``None`` = computed as
        n_idle + 0.125·(n_rated − n_idle), rounded half up (R-2.8). A given value
        must not be below the computed one.
    n_min_drive_up_rpm, n_min_drive_down_rpm
        Manufacturer's n_min_drive for gears > 2 in acceleration/constant speed
        (a ≥ −0.1389 m/s²) and in deceleration [rpm] (R-2.8); ``None`` = none.
    n_min_drive_start_up_rpm, n_min_drive_start_down_rpm
        The same for the start phase t ≤ ``t_end_start_phase_s`` [rpm].
    t_end_start_phase_s
        End of the start phase [s]; ``None`` = no start phase.
    n_lim_rpm
        Engine speed limit n_lim [rpm] (§2(i)); ``None`` = none.
    name
        Free text for messages.
    """

    p_rated_kw: float
    n_rated_rpm: float
    n_idle_rpm: float | None
    ndv: Sequence[float]
    full_load_n_rpm: Sequence[float]
    full_load_p_kw: Sequence[float]
    test_mass_kg: float
    f0_n: float
    f1_n_per_kmh: float
    f2_n_per_kmh2: float
    full_load_asm: Sequence[float] | None = None
    safety_margin: float = 0.10
    n_min_drive_set_rpm: float | None = None
    n_min_drive_up_rpm: float | None = None
    n_min_drive_down_rpm: float | None = None
    n_min_drive_start_up_rpm: float | None = None
    n_min_drive_start_down_rpm: float | None = None
    t_end_start_phase_s: float | None = None
    n_lim_rpm: float | None = None
    name: str = field(default="", compare=False)

    def __post_init__(self) -> None:  # noqa: C901 - a flat list of checks reads best
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731 - frozen dataclass
        set_("p_rated_kw", _finite("p_rated_kw", self.p_rated_kw, hint="rated power in kW"))
        set_("n_rated_rpm", _finite("n_rated_rpm", self.n_rated_rpm, hint="rated engine speed in rpm"))
        if self.n_idle_rpm is None:
            raise UserError("idle speed is missing", field="n_idle_rpm",
                            hint="give the idling speed n_idle in rpm (GTR 15 Annex 2 §2(c))")
        set_("n_idle_rpm", _finite("n_idle_rpm", self.n_idle_rpm, hint="idling speed in rpm"))
        if self.n_idle_rpm >= self.n_rated_rpm:
            raise UserError(f"idle speed {self.n_idle_rpm:g} rpm is not below rated speed "
                            f"{self.n_rated_rpm:g} rpm", field="n_idle_rpm")
        # gears
        try:
            ndv = tuple(float(x) for x in self.ndv)
        except (TypeError, ValueError):
            raise UserError("n/v values must be numbers", field="ndv") from None
        if not ndv:
            raise UserError("no gears given", field="ndv", hint="give n/v [rpm per km/h] for every gear, gear 1 first")
        for i, x in enumerate(ndv):
            _finite(f"ndv[{i}]", x, hint="n/v in rpm per km/h")
        for i in range(1, len(ndv)):
            if not ndv[i] < ndv[i - 1]:
                raise UserError(
                    f"n/v must decrease strictly from gear to gear, but gear {i + 1} has "
                    f"{ndv[i]:g} rpm/(km/h) after {ndv[i - 1]:g} for gear {i}",
                    field=f"ndv[{i}]", hint="list the gears from 1st (highest n/v) upwards (R-2.2)")
        set_("ndv", ndv)
        # full-load curve
        try:
            n = np.asarray(self.full_load_n_rpm, dtype=float)
            p = np.asarray(self.full_load_p_kw, dtype=float)
        except (TypeError, ValueError):
            raise UserError("full-load curve values must be numbers", field="full_load_n_rpm") from None
        if n.ndim != 1 or n.size < 2 or n.shape != p.shape:
            raise UserError("the full-load curve needs at least 2 points and as many powers as speeds",
                            field="full_load_p_kw")
        if not (np.all(np.isfinite(n)) and np.all(np.isfinite(p))):
            raise UserError("the full-load curve contains a missing or infinite value", field="full_load_p_kw")
        bad = np.nonzero(np.diff(n) <= 0)[0]
        if bad.size:
            i = int(bad[0]) + 1
            raise UserError(f"full-load curve speeds must increase strictly; point {i} has {n[i]:g} rpm "
                            f"after {n[i - 1]:g} rpm", field=f"full_load_n_rpm[{i}]")
        if np.any(p < 0):
            i = int(np.nonzero(p < 0)[0][0])
            raise UserError(f"full-load power must not be negative, got {p[i]:g} kW",
                            field=f"full_load_p_kw[{i}]")
        if p.max() < self.p_rated_kw - RATED_POWER_TOLERANCE_KW:
            raise UserError(
                f"the full-load power curve does not reach the rated power: its maximum is "
                f"{p.max():g} kW, rated power is {self.p_rated_kw:g} kW",
                field="full_load_p_kw",
                hint="the curve must include the rated-power point (GTR 15 Annex 2 §2(h))")
        if not n[0] <= self.n_rated_rpm <= n[-1]:
            raise UserError(f"rated speed {self.n_rated_rpm:g} rpm lies outside the full-load curve "
                            f"({n[0]:g}…{n[-1]:g} rpm)", field="n_rated_rpm")
        set_("full_load_n_rpm", tuple(n.tolist()))
        set_("full_load_p_kw", tuple(p.tolist()))
        if self.full_load_asm is not None:
            a = np.asarray(self.full_load_asm, dtype=float)
            if a.shape != n.shape:
                raise UserError("ASM needs one value per full-load curve point", field="full_load_asm")
            if not np.all(np.isfinite(a)) or np.any(a < 0) or np.any(a > 0.5):
                raise UserError("ASM must be a fraction between 0 and 0.5 at every curve point",
                                field="full_load_asm", hint="0.10 = 10 %")
            set_("full_load_asm", tuple(a.tolist()))
        # mass, road load, margin
        set_("test_mass_kg", _finite("test_mass_kg", self.test_mass_kg, hint="test mass in kg"))
        for k in ("f0_n", "f1_n_per_kmh", "f2_n_per_kmh2"):
            v = _finite(k, getattr(self, k), positive=False)
            if v < 0:
                raise UserError(f"road-load coefficient must not be negative, got {v:g}", field=k)
            set_(k, v)
        if self.f0_n == 0 and self.f1_n_per_kmh == 0 and self.f2_n_per_kmh2 == 0:
            raise UserError("all road-load coefficients are 0", field="f0_n")
        sm = _finite("safety_margin", self.safety_margin, positive=False)
        if not 0 <= sm < 1:
            raise UserError(f"safety margin must be a fraction in [0, 1), got {sm:g}",
                            field="safety_margin", hint="0.10 = 10 %")
        set_("safety_margin", sm)
        # n_min_drive
        for k in ("n_min_drive_set_rpm", "n_min_drive_up_rpm", "n_min_drive_down_rpm",
                  "n_min_drive_start_up_rpm", "n_min_drive_start_down_rpm", "n_lim_rpm"):
            set_(k, _optional_rpm(k, getattr(self, k)))
        computed = self.computed_n_min_drive_set_rpm
        if self.n_min_drive_set_rpm is not None and self.n_min_drive_set_rpm < computed:
            raise UserError(f"n_min_drive_set {self.n_min_drive_set_rpm:g} rpm is below the minimum "
                            f"n_idle + 0.125·(n_rated − n_idle) = {computed:g} rpm",
                            field="n_min_drive_set_rpm")
        nset = self.n_min_drive_set
        for k in ("n_min_drive_up_rpm", "n_min_drive_down_rpm",
                  "n_min_drive_start_up_rpm", "n_min_drive_start_down_rpm"):
            v = getattr(self, k)
            if v is not None and v > 2 * nset:
                raise UserError(f"{v:g} rpm is above 2·n_min_drive_set = {2 * nset:g} rpm",
                                field=k, hint="GTR 15 Annex 2 §2(k)(3) allows at most twice n_min_drive_set")
        if self.t_end_start_phase_s is not None:
            t = _finite("t_end_start_phase_s", self.t_end_start_phase_s, positive=False)
            set_("t_end_start_phase_s", None if t == 0 else t)
        if n[0] > nset:
            raise UserError(f"the full-load curve starts at {n[0]:g} rpm, above n_min_drive_set "
                            f"{nset:g} rpm", field="full_load_n_rpm[0]",
                            hint="the first curve point must be at or below n_min_drive_set (R-2.7)")

    # --- derived values -------------------------------------------------------------------------

    @property
    def ng(self) -> int:
        """Number of forward gears."""
        return len(self.ndv)

    @property
    def n_idle_rounded_rpm(self) -> float:
        """n_idle rounded half up to 10 rpm (R-2.1)."""
        return round_half_up(float(self.n_idle_rpm) / 10.0) * 10.0

    @property
    def computed_n_min_drive_set_rpm(self) -> float:
        """n_idle + 0.125·(n_rated − n_idle), rounded half up to 1 rpm (R-2.8, R-PIT-1)."""
        ni = self.n_idle_rounded_rpm
        return round_half_up(ni + 0.125 * (self.n_rated_rpm - ni))

    @property
    def n_min_drive_set(self) -> float:
        """n_min_drive_set [rpm]: the given value, else the computed one (R-2.8)."""
        if self.n_min_drive_set_rpm is not None:
            return round_half_up(self.n_min_drive_set_rpm)
        return self.computed_n_min_drive_set_rpm
