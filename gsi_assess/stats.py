"""Statistics of repeated Type 1 tests, carbon balance, and the model-validation trendline.

Everything here is a pure function of numbers. The units are the ones the
regulation and the study print, not SI: fuel mass in g, CO2/CO/HC in g/km,
distance in km, fuel consumption in l/100 km, fuel density in kg/l.

Statistical conventions (the study's, section 3 and Tables 4, 5 and 7):

* the standard deviation is the sample SD (denominator n - 1);
* CV = 100 * SD / mean [%], SEM = SD / sqrt(n) [g];
* a schedule is compared with the baseline by a two-tailed unpaired t-test,
  Student's pooled-variance test by default (it reproduces the study's
  p-values; Welch's does not, see tests/test_stats.py), Welch's on request;
* the saving is 100 * (mean_baseline - mean_candidate) / mean_baseline [%],
  positive when the candidate uses less fuel.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal, Protocol


class _TDistributions:
    """Student's and the non-central t distribution's tails from ``scipy.special``, imported on first use.

    These are the functions ``scipy.stats.t`` and ``scipy.stats.nct`` evaluate for arguments inside
    their domains (every call here is), so the values are the same to the bit (tests/test_stats.py
    holds them to scipy.stats), at a fraction of the import: ``scipy.special`` takes about 0.2 s,
    ``scipy.stats`` about 0.6 s more, and neither ``validate`` nor ``schema`` needs any of it.
    """

    def __init__(self) -> None:
        import numpy as np
        from scipy import special

        self._np, self._special = np, special
        # Boost's upper tail of the non-central t, which scipy.stats.nct.sf clips to [0, 1]; scipy.special
        # names it only privately, so without it the distribution object computes it.
        self._nct_sf = getattr(getattr(special, "_ufuncs", None), "_nct_sf", None)

    def student_sf(self, x: float, df: float) -> float:
        """P(T > x) for Student's t with ``df`` degrees of freedom (``scipy.stats.t.sf``)."""
        return float(self._special.stdtr(df, -x))

    def student_ppf(self, q: float, df: float) -> float:
        """The ``q`` quantile of Student's t, 0 < q < 1 (``scipy.stats.t.ppf``)."""
        return float(self._special.stdtrit(df, q))

    def noncentral_sf(self, x: float, df: float, nc: float) -> float:
        """P(T > x) for the non-central t with noncentrality ``nc`` (``scipy.stats.nct.sf``)."""
        if self._nct_sf is None:  # pragma: no cover - a scipy without Boost's non-central t
            from scipy import stats

            return float(stats.nct.sf(x, df, nc))
        with self._np.errstate(over="ignore"):
            return float(self._np.clip(self._nct_sf(x, df, nc), 0.0, 1.0))

    def noncentral_cdf(self, x: float, df: float, nc: float) -> float:
        """P(T <= x) for the non-central t (``scipy.stats.nct.cdf``)."""
        return float(self._special.nctdtr(df, nc, x))


_T: _TDistributions | None = None


def _t() -> _TDistributions:
    global _T
    if _T is None:
        _T = _TDistributions()
    return _T

# --------------------------------------------------------------------------------------
# Summary statistics
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class SampleSummary:
    """n, mean and spread of repeated measurements of one fuel quantity.

    Build it with :func:`summarize` from individual repeats or with
    :func:`from_published` from a published (n, mean, SD) triple; both give
    the same object, so every later statistic is the same either way.
    """

    n: int
    """Number of repeats [-]; at least 2, because a spread needs two values."""
    mean_g: float
    """Arithmetic mean of the repeats [g]; positive."""
    sd_g: float
    """Sample standard deviation, denominator n - 1 [g]; non-negative."""
    cv_pct: float = field(init=False)
    """Coefficient of variation, 100 * sd_g / mean_g [%]."""
    sem_g: float = field(init=False)
    """Standard error of the mean, sd_g / sqrt(n) [g]."""

    def __post_init__(self) -> None:
        if self.n < 2:
            raise ValueError(f"a sample summary needs n >= 2 repeats, got n = {self.n}")
        if not (math.isfinite(self.mean_g) and self.mean_g > 0):
            raise ValueError(f"the mean fuel must be a positive number of grams, got {self.mean_g}")
        if not (math.isfinite(self.sd_g) and self.sd_g >= 0):
            raise ValueError(f"the standard deviation must be a non-negative number of grams, got {self.sd_g}")
        # frozen dataclass: derived fields are set once here, never reassigned
        object.__setattr__(self, "cv_pct", 100.0 * self.sd_g / self.mean_g)
        object.__setattr__(self, "sem_g", self.sd_g / math.sqrt(self.n))

    @property
    def variance_g2(self) -> float:
        """Sample variance, denominator n - 1 [g²]."""
        return self.sd_g**2


def summarize(values_g: Sequence[float]) -> SampleSummary:
    """Summary of individual repeats [g each]; needs at least two values."""
    values = [float(v) for v in values_g]
    if len(values) < 2:
        raise ValueError(f"a sample summary needs at least 2 repeats, got {len(values)}")
    n = len(values)
    mean = math.fsum(values) / n
    variance = math.fsum((v - mean) ** 2 for v in values) / (n - 1)
    return SampleSummary(n=n, mean_g=mean, sd_g=math.sqrt(variance))


def from_published(n: int, mean_g: float, sd_g: float) -> SampleSummary:
    """Summary from published figures: n [-], mean [g] and sample SD [g]."""
    return SampleSummary(n=int(n), mean_g=float(mean_g), sd_g=float(sd_g))


def pooled_sd_g(a: SampleSummary, b: SampleSummary) -> float:
    """Pooled standard deviation of two samples [g] (weights n - 1 each)."""
    df = a.n + b.n - 2
    return math.sqrt(((a.n - 1) * a.variance_g2 + (b.n - 1) * b.variance_g2) / df)


# --------------------------------------------------------------------------------------
# t-test, saving and its confidence interval
# --------------------------------------------------------------------------------------

STUDENT_TEST_NAME = "Student's two-sample t-test, pooled variance, two-tailed"
WELCH_TEST_NAME = "Welch's unequal-variances t-test, two-tailed"


@dataclass(frozen=True)
class TTestResult:
    """Two-tailed unpaired t-test of a candidate schedule against the baseline."""

    test: str
    """Name of the test that was run (Student's or Welch's) [text]."""
    difference_g: float
    """mean_baseline - mean_candidate [g]; positive when the candidate saves fuel."""
    standard_error_g: float
    """Standard error of that difference [g]."""
    df: float
    """Degrees of freedom of the t distribution [-] (Welch-Satterthwaite for Welch's test)."""
    t_statistic: float
    """difference_g / standard_error_g [-]; infinite when the SE is zero and the means differ."""
    p_value: float
    """Two-tailed p-value [-], in [0, 1]."""


def _difference_standard_error_and_df(baseline: SampleSummary, candidate: SampleSummary,
                                      welch: bool) -> tuple[float, float]:
    if not welch:
        df = baseline.n + candidate.n - 2
        se = pooled_sd_g(baseline, candidate) * math.sqrt(1 / baseline.n + 1 / candidate.n)
        return se, float(df)
    var_mean_b = baseline.variance_g2 / baseline.n
    var_mean_c = candidate.variance_g2 / candidate.n
    se = math.sqrt(var_mean_b + var_mean_c)
    denominator = var_mean_b**2 / (baseline.n - 1) + var_mean_c**2 / (candidate.n - 1)
    # Welch-Satterthwaite is 0/0 when both spreads vanish; the pooled df is its natural limit
    df = (var_mean_b + var_mean_c) ** 2 / denominator if denominator > 0 else float(baseline.n + candidate.n - 2)
    return se, df


def t_test(baseline: SampleSummary, candidate: SampleSummary, *, welch: bool = False) -> TTestResult:
    """Two-tailed unpaired t-test of ``candidate`` against ``baseline``.

    Student's pooled-variance test by default, Welch's with ``welch=True``.
    The statistic is computed from (n, mean, SD) only, so raw repeats and
    published summaries give identical results; it equals
    :func:`scipy.stats.ttest_ind_from_stats` with the baseline first.
    When both SDs are zero the p-value is 0 if the means differ, else 1.
    """
    se, df = _difference_standard_error_and_df(baseline, candidate, welch)
    difference = baseline.mean_g - candidate.mean_g
    if se == 0:
        t_value = 0.0 if difference == 0 else math.copysign(math.inf, difference)
        p_value = 1.0 if difference == 0 else 0.0
    else:
        t_value = difference / se
        p_value = 2 * _t().student_sf(abs(t_value), df)
    return TTestResult(
        test=WELCH_TEST_NAME if welch else STUDENT_TEST_NAME,
        difference_g=difference, standard_error_g=se, df=df,
        t_statistic=t_value, p_value=min(1.0, p_value),
    )


@dataclass(frozen=True)
class Saving:
    """Fuel saving of a candidate schedule relative to the baseline, with its CI."""

    saving_pct: float
    """100 * (mean_baseline - mean_candidate) / mean_baseline [%]; positive = less fuel."""
    ci_low_pct: float
    """Lower end of the confidence interval of saving_pct [%]."""
    ci_high_pct: float
    """Upper end of the confidence interval of saving_pct [%]."""
    confidence: float
    """Two-sided confidence level of the interval [-], e.g. 0.95."""


def _check_confidence(confidence: float) -> None:
    if not 0 < confidence < 1:
        raise ValueError(f"the confidence level must lie strictly between 0 and 1, got {confidence}")


def saving_vs_baseline(baseline: SampleSummary, candidate: SampleSummary, *,
                       confidence: float = 0.95, welch: bool = False) -> Saving:
    """Saving [%] of ``candidate`` over ``baseline`` with a two-sided confidence interval.

    Method: the interval of the *difference of means* is taken from the same
    t distribution as :func:`t_test` (same standard error and degrees of
    freedom, Student's or Welch's), ``d ± t_{(1+c)/2, df} · SE``, and both ends
    are divided by the baseline mean and multiplied by 100. The baseline mean
    in the denominator is treated as exact: its relative uncertainty
    (SEM/mean, about 0.5 % for the study's data) would only rescale the
    interval by that fraction of itself, and leaving it out keeps the interval
    consistent with the p-value: it excludes 0 exactly when p < 1 - confidence.
    """
    _check_confidence(confidence)
    result = t_test(baseline, candidate, welch=welch)
    half_width = _t().student_ppf((1 + confidence) / 2, result.df) * result.standard_error_g
    scale = 100.0 / baseline.mean_g
    return Saving(
        saving_pct=result.difference_g * scale,
        ci_low_pct=(result.difference_g - half_width) * scale,
        ci_high_pct=(result.difference_g + half_width) * scale,
        confidence=confidence,
    )


def is_significant(p_value: float, confidence: float = 0.95) -> bool:
    """True when a two-tailed p-value is below the significance level 1 - confidence."""
    _check_confidence(confidence)
    return p_value < 1 - confidence


@dataclass(frozen=True)
class Comparison:
    """Everything an authority asks about one candidate schedule against the baseline."""

    baseline: SampleSummary
    """Baseline schedule's repeats [g]."""
    candidate: SampleSummary
    """Candidate schedule's repeats [g]."""
    t_test: TTestResult
    """The two-tailed t-test of candidate against baseline."""
    saving: Saving
    """Saving over the baseline [%] with its confidence interval."""
    significant: bool
    """p_value < 1 - confidence [-]."""


def compare(baseline: SampleSummary, candidate: SampleSummary, *,
            confidence: float = 0.95, welch: bool = False) -> Comparison:
    """t-test, saving with CI and significance of ``candidate`` against ``baseline``."""
    result = t_test(baseline, candidate, welch=welch)
    return Comparison(
        baseline=baseline, candidate=candidate, t_test=result,
        saving=saving_vs_baseline(baseline, candidate, confidence=confidence, welch=welch),
        significant=is_significant(result.p_value, confidence),
    )


# --------------------------------------------------------------------------------------
# Repeats needed: power of the two-sample t-test
# --------------------------------------------------------------------------------------

REPEATS_SEARCH_LIMIT = 1_000_000
"""Largest number of repeats per schedule :func:`repeats_for_power` will consider [-]."""


def power_two_sample(n_per_group: int, difference_g: float, sd_g: float, *,
                     confidence: float = 0.95) -> float:
    """Exact power [-] of the two-tailed pooled t-test with ``n_per_group`` repeats each.

    With equal n, df = 2n - 2 and the statistic follows a noncentral t
    distribution with noncentrality ``|difference| / (sd · sqrt(2/n))``; the
    power is the probability mass of that distribution beyond ``±t_crit``;
    both tails count, as they do in the two-tailed test itself (the far tail
    adds almost nothing). ``sd_g`` is the common (pooled) SD of one repeat [g].
    """
    _check_confidence(confidence)
    if n_per_group < 2:
        raise ValueError(f"a two-sample t-test needs at least 2 repeats per schedule, got {n_per_group}")
    if sd_g < 0:
        raise ValueError(f"the standard deviation must be non-negative, got {sd_g}")
    alpha = 1 - confidence
    if sd_g == 0:
        return 1.0 if difference_g != 0 else alpha
    df = 2 * n_per_group - 2
    noncentrality = abs(difference_g) / (sd_g * math.sqrt(2 / n_per_group))
    t = _t()
    t_critical = t.student_ppf(1 - alpha / 2, df)
    upper = t.noncentral_sf(t_critical, df, noncentrality)
    lower = t.noncentral_cdf(-t_critical, df, noncentrality)
    return upper + lower


def repeats_for_power(difference_g: float, sd_g: float, *, power: float = 0.8,
                      confidence: float = 0.95) -> int | None:
    """Smallest number of repeats per schedule [-] that detects ``difference_g`` with ``power``.

    Two-sided pooled t-test at significance 1 - ``confidence``, equal n in both
    groups, a common SD of one repeat ``sd_g`` [g], exact power from the
    noncentral t distribution (:func:`power_two_sample`), not the normal
    approximation ``n ≈ 2 (z_{1-α/2} + z_{power})² σ²/Δ²``, which is a few
    repeats too optimistic exactly in the small-n range of chassis-dyno
    programmes. Because the exact power grows with n, the smallest sufficient
    n is found by doubling n from 2 and then bisecting over the integers.
    Returns None when no n up to :data:`REPEATS_SEARCH_LIMIT` suffices (in
    particular when the difference is zero).
    """
    if not 0 < power < 1:
        raise ValueError(f"the power must lie strictly between 0 and 1, got {power}")
    if difference_g == 0:
        return None

    def enough(n: int) -> bool:
        return power_two_sample(n, difference_g, sd_g, confidence=confidence) >= power

    low, high = 1, 2  # invariant: n = low is insufficient (or impossible), n = high is the candidate
    while not enough(high):
        low, high = high, 2 * high
        if high > REPEATS_SEARCH_LIMIT:
            return None
    while high - low > 1:
        middle = (low + high) // 2
        if enough(middle):
            high = middle
        else:
            low = middle
    return high


def repeats_for_power_from_cv(saving_pct: float, cv_pct: float, *, power: float = 0.8,
                              confidence: float = 0.95) -> int | None:
    """:func:`repeats_for_power` for a saving [%] and an assumed CV of one test [%].

    Both percentages are taken relative to the same (baseline) mean, so the
    standardised effect is saving_pct / cv_pct; e.g. the predecessor study's
    nominal 2 % CV.
    """
    if cv_pct <= 0:
        raise ValueError(f"the coefficient of variation must be positive, got {cv_pct}")
    return repeats_for_power(saving_pct, cv_pct, power=power, confidence=confidence)


# --------------------------------------------------------------------------------------
# Carbon balance
# --------------------------------------------------------------------------------------

MOLAR_MASS_C_G_PER_MOL = 12.0107
"""Standard atomic weight of carbon [g/mol]."""
MOLAR_MASS_CO_G_PER_MOL = 28.0101
"""Molar mass of carbon monoxide [g/mol]."""
MOLAR_MASS_CO2_G_PER_MOL = 44.0095
"""Molar mass of carbon dioxide [g/mol]."""


class FuelProperties(Protocol):
    """What the carbon balance needs to know about the test fuel."""

    kind: str
    """"diesel" or "petrol" [text]."""
    density_kg_per_l: float
    """Density at 15 °C [kg/l]."""
    carbon_mass_fraction: float
    """Mass of carbon per mass of fuel [-], e.g. 0.86 for diesel."""


@dataclass(frozen=True)
class CarbonBalanceFormula:
    """The regulation's FC = (k / D) · (c_hc · HC + c_co · CO + c_co2 · CO2)."""

    k: float
    """Scale factor [(l/100 km)·(kg/l)/(g/km)]: 0.1 / carbon mass fraction of the reference fuel."""
    c_hc: float
    """Carbon mass fraction assigned to the HC emission [g C / g HC]."""
    c_co: float
    """Carbon mass fraction of CO [g C / g CO]."""
    c_co2: float
    """Carbon mass fraction of CO2 [g C / g CO2]."""


R101_FORMULAS: dict[str, CarbonBalanceFormula] = {
    # UN/ECE Regulation No 101, Annex 6, para. 1.4.3 (text as in force for the
    # NEDC programmes of the study's time, before the E5/B5 reference-fuel
    # amendment), identical to Directive 80/1268/EEC as amended by 1999/100/EC,
    # Annex VI: compression ignition FC = (0.1155/D)·[(0.866·HC)+(0.429·CO)+(0.273·CO2)],
    # positive ignition on petrol FC = (0.1154/D)·[(0.866·HC)+(0.429·CO)+(0.273·CO2)].
    # Cited from knowledge: the regulation text itself was not retrievable while
    # writing this; the HC/CO/CO2 coefficients are the ones of US 40 CFR 600.113-78.
    "diesel": CarbonBalanceFormula(k=0.1155, c_hc=0.866, c_co=0.429, c_co2=0.273),
    "petrol": CarbonBalanceFormula(k=0.1154, c_hc=0.866, c_co=0.429, c_co2=0.273),
}
"""R101 carbon-balance coefficients per fuel kind."""

BagMethod = Literal["r101", "carbon_mass_balance"]


def r101_formula(kind: str) -> CarbonBalanceFormula:
    """The R101 coefficients for ``kind`` ("diesel" or "petrol"); ValueError otherwise."""
    try:
        return R101_FORMULAS[kind]
    except KeyError:
        raise ValueError(
            f"UN/ECE R101 gives a fuel consumption formula for diesel and petrol, not for {kind!r}; "
            "use the carbon mass balance with the fuel's carbon mass fraction instead") from None


def fuel_consumption_l_per_100km(co2_g_km: float, co_g_km: float, hc_g_km: float,
                                 fuel: FuelProperties) -> float:
    """Fuel consumption [l/100 km] from bag results [g/km] by the R101 formula for ``fuel.kind``.

    ``FC = (k / D) · (0.866·HC + 0.429·CO + 0.273·CO2)`` with k = 0.1155 for
    diesel and 0.1154 for petrol and D the fuel density [kg/l] (see
    :data:`R101_FORMULAS` for the citation). The formula only uses the
    density; the carbon content is the one built into k.
    """
    formula = r101_formula(fuel.kind)
    _check_emissions(co2_g_km, co_g_km, hc_g_km)
    _check_positive(fuel.density_kg_per_l, "fuel density [kg/l]")
    carbon_weighted = formula.c_hc * hc_g_km + formula.c_co * co_g_km + formula.c_co2 * co2_g_km
    return formula.k / fuel.density_kg_per_l * carbon_weighted


def fuel_mass_g(consumption_l_per_100km: float, distance_km: float, density_kg_per_l: float) -> float:
    """Fuel mass [g] from consumption [l/100 km] over ``distance_km`` [km] at density [kg/l].

    ``m = FC · d · D`` with the unit factors written out:
    FC/100 [l/km] · d [km] · D [kg/l] · 1000 [g/kg] = 10 · FC · d · D.
    """
    _check_positive(distance_km, "distance [km]")
    _check_positive(density_kg_per_l, "fuel density [kg/l]")
    return 10.0 * consumption_l_per_100km * distance_km * density_kg_per_l


def fuel_mass_g_by_carbon_balance(co2_g_km: float, co_g_km: float, hc_g_km: float,
                                  distance_km: float, carbon_mass_fraction: float) -> float:
    """Fuel mass [g] over ``distance_km`` [km] from bag results [g/km], by carbon mass balance.

    All carbon leaving the tailpipe as CO2, CO or HC came from the fuel:
    ``m_fuel = d · (w_HC·HC + w_CO·CO + w_CO2·CO2) / w_C`` with the exact
    molar-mass ratios 12.0107/44.0095 and 12.0107/28.0101 for CO2 and CO, and
    the HC counted as unburnt fuel (w_HC = w_C, as the US carbon-balance
    formula of 40 CFR 600.113-08 does with its CWF·HC term). This is the
    general form of the R101 formula: with w_C = 0.1/0.1155 it reproduces the
    R101 diesel result to within 0.05 %.
    """
    _check_emissions(co2_g_km, co_g_km, hc_g_km)
    _check_positive(distance_km, "distance [km]")
    _check_carbon_fraction(carbon_mass_fraction)
    carbon_g_km = (carbon_mass_fraction * hc_g_km
                   + co_g_km * MOLAR_MASS_C_G_PER_MOL / MOLAR_MASS_CO_G_PER_MOL
                   + co2_g_km * MOLAR_MASS_C_G_PER_MOL / MOLAR_MASS_CO2_G_PER_MOL)
    return distance_km * carbon_g_km / carbon_mass_fraction


def fuel_mass_g_from_bag(co2_g_km: float, co_g_km: float, hc_g_km: float, distance_km: float,
                         fuel: FuelProperties, *, method: BagMethod = "r101") -> float:
    """Fuel mass [g] over one phase from its bag results [g/km] and driven distance [km].

    ``method="r101"`` applies the regulation's formula for ``fuel.kind`` and
    the fuel density (:func:`fuel_consumption_l_per_100km`, :func:`fuel_mass_g`);
    ``"carbon_mass_balance"`` uses ``fuel.carbon_mass_fraction`` instead
    (:func:`fuel_mass_g_by_carbon_balance`), which also covers fuels R101's
    two formulas do not.
    """
    if method == "r101":
        consumption = fuel_consumption_l_per_100km(co2_g_km, co_g_km, hc_g_km, fuel)
        return fuel_mass_g(consumption, distance_km, fuel.density_kg_per_l)
    if method == "carbon_mass_balance":
        return fuel_mass_g_by_carbon_balance(co2_g_km, co_g_km, hc_g_km, distance_km,
                                             fuel.carbon_mass_fraction)
    raise ValueError(f"unknown carbon-balance method {method!r}; use 'r101' or 'carbon_mass_balance'")


def co2_g_km_from_fuel(fuel_g: float, distance_km: float, carbon_mass_fraction: float) -> float:
    """CO2 [g/km] if all carbon of ``fuel_g`` [g] burnt to CO2 over ``distance_km`` [km].

    ``CO2 = m_fuel · w_C · 44.0095 / 12.0107 / d``. It is the inverse of
    :func:`fuel_mass_g_by_carbon_balance` for a bag with no CO and HC, and
    slightly above a measured bag CO2 in general, because the carbon of CO
    and HC is counted as CO2.
    """
    _check_non_negative(fuel_g, "fuel mass [g]")
    _check_positive(distance_km, "distance [km]")
    _check_carbon_fraction(carbon_mass_fraction)
    return fuel_g * carbon_mass_fraction * MOLAR_MASS_CO2_G_PER_MOL / MOLAR_MASS_C_G_PER_MOL / distance_km


def _check_positive(value: float, what: str) -> None:
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"the {what} must be positive, got {value}")


def _check_non_negative(value: float, what: str) -> None:
    if not (math.isfinite(value) and value >= 0):
        raise ValueError(f"the {what} must not be negative, got {value}")


def _check_emissions(co2_g_km: float, co_g_km: float, hc_g_km: float) -> None:
    _check_positive(co2_g_km, "CO2 emission [g/km]")
    _check_non_negative(co_g_km, "CO emission [g/km]")
    _check_non_negative(hc_g_km, "HC emission [g/km]")


def _check_carbon_fraction(carbon_mass_fraction: float) -> None:
    if not (math.isfinite(carbon_mass_fraction) and 0 < carbon_mass_fraction <= 1):
        raise ValueError(f"the carbon mass fraction must lie in (0, 1], got {carbon_mass_fraction}")


# --------------------------------------------------------------------------------------
# Trendline: measured = a · simulated + b
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Trendline:
    """Least-squares line measured = a · simulated + b (the study's Figure 6)."""

    a: float
    """Slope [g measured per g simulated]."""
    b: float
    """Intercept [g]."""
    r2: float | None
    """Coefficient of determination [-]; None when the measured values do not vary."""
    n_points: int
    """Number of schedules the line was fitted to [-]."""


def fit_trendline(simulated_g: Sequence[float], measured_g: Sequence[float]) -> Trendline:
    """Ordinary least-squares fit of measured [g] on simulated [g] fuel, one point per schedule.

    Needs at least two points with different simulated values; with exactly
    two the line passes through both and r2 = 1.
    """
    xs = [float(x) for x in simulated_g]
    ys = [float(y) for y in measured_g]
    if len(xs) != len(ys):
        raise ValueError(f"{len(xs)} simulated but {len(ys)} measured values")
    if len(xs) < 2:
        raise ValueError(f"a trendline needs at least 2 schedules with both values, got {len(xs)}")
    mean_x = math.fsum(xs) / len(xs)
    mean_y = math.fsum(ys) / len(ys)
    sxx = math.fsum((x - mean_x) ** 2 for x in xs)
    if sxx == 0:
        raise ValueError("a trendline needs schedules with different simulated fuel")
    sxy = math.fsum((x - mean_x) * (y - mean_y) for x, y in zip(xs, ys))
    slope = sxy / sxx
    intercept = mean_y - slope * mean_x
    return Trendline(a=slope, b=intercept, r2=_r_squared(xs, ys, slope, intercept), n_points=len(xs))


def _r_squared(xs: list[float], ys: list[float], slope: float, intercept: float) -> float | None:
    mean_y = math.fsum(ys) / len(ys)
    total = math.fsum((y - mean_y) ** 2 for y in ys)
    if total == 0:
        return None
    residual = math.fsum((y - (slope * x + intercept)) ** 2 for x, y in zip(xs, ys))
    return 1.0 - residual / total


def corrected_prediction_g(trendline: Trendline, simulated_g: float) -> float:
    """Measured-equivalent fuel [g] inferred for a simulated-only schedule: a · simulated + b."""
    return trendline.a * simulated_g + trendline.b


def saving_pct(baseline_g: float, candidate_g: float) -> float:
    """100 · (baseline - candidate) / baseline [%] for two single fuel values [g]."""
    _check_positive(baseline_g, "baseline fuel [g]")
    return 100.0 * (baseline_g - candidate_g) / baseline_g


def error_pct(simulated_g: float, measured_g: float) -> float:
    """Model error 100 · (simulated - measured) / measured [%], as in the study's Table 6."""
    _check_positive(measured_g, "measured fuel [g]")
    return 100.0 * (simulated_g - measured_g) / measured_g
