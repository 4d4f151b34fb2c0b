"""Specification of gsi_assess.stats against the study and textbook values.

"The study" is /work/shared/reference/gsi-methodology-paper.txt. Its tables
print means to 0.1 g and SDs to 0.01 g, so a p-value recomputed from them is
only known to within the range it takes over that rounding box. For Student's
pooled test |t| falls monotonically with each SD and rises with |mean
difference|, so the extremes of p over the box lie at its 16 corners;
``p_range_over_rounding`` computes exactly that range. A published p agrees
when its own rounding interval (e.g. 0.0767 -> [0.07665, 0.07675]) overlaps it.
"""

from __future__ import annotations

import itertools
import math
from types import SimpleNamespace

import pytest
from scipy import stats as sps

from gsi_assess import stats

MEAN_HALF_STEP_G = 0.05  # means printed to 0.1 g
SD_HALF_STEP_G = 0.005  # SDs printed to 0.01 g

# (n, mean [g], SD [g]) as printed in the study
TABLE4_TOTAL_HOT = {"STD": (6, 445.5, 4.90), "A": (4, 439.4, 4.31), "B": (5, 435.4, 5.23), "C": (5, 429.6, 2.71)}
# Table 5 prints no n; it breaks down Table 4's tests, so Table 4's n are used
TABLE5_PART1_HOT = {"STD": (6, 195.7, 2.13), "A": (4, 186.5, 2.40), "B": (5, 183.6, 3.15), "C": (5, 178.1, 1.05)}
TABLE5_PART2_HOT = {"STD": (6, 249.8, 3.51), "A": (4, 252.9, 2.67), "B": (5, 251.8, 4.67), "C": (5, 251.5, 1.69)}
TABLE7_COLD = {
    "part1": {"STD": (9, 229.8, 2.40), "C": (3, 208.0, 1.87)},
    "part2": {"STD": (9, 264.3, 3.92), "C": (3, 264.8, 0.62)},
    "total": {"STD": (9, 494.1, 4.89), "C": (3, 472.8, 1.65)},
}

# Table 6: measured and simulated NEDC fuel [g], both printed to 0.1 g
TABLE6_MEASURED_G = [445.5, 439.4, 435.4, 429.6]
TABLE6_SIMULATED_G = [441.0, 434.6, 432.7, 424.0]
TABLE6_ERROR_PCT = [-1.01, -1.08, -0.63, -1.31]
OPT_SIMULATED_G = 420.3  # section 4: "420.3 g by schedule OPT"


def summary(triple: tuple[int, float, float]) -> stats.SampleSummary:
    return stats.from_published(*triple)


def p_range_over_rounding(baseline: tuple[int, float, float], candidate: tuple[int, float, float],
                          *, welch: bool = False) -> tuple[float, float]:
    def shifted(triple, mean_sign, sd_sign):
        n, mean, sd = triple
        return stats.from_published(n, mean + mean_sign * MEAN_HALF_STEP_G, sd + sd_sign * SD_HALF_STEP_G)

    p_values = []
    for s_mb, s_sb, s_mc, s_sc in itertools.product((-1, 1), repeat=4):
        b, c = shifted(baseline, s_mb, s_sb), shifted(candidate, s_mc, s_sc)
        p_values.append(stats.t_test(b, c, welch=welch).p_value)
    return min(p_values), max(p_values)


def printed_interval(value: float, decimals: int) -> tuple[float, float]:
    half = 0.5 * 10.0**-decimals
    return value - half, value + half


def overlaps(a: tuple[float, float], b: tuple[float, float]) -> bool:
    return a[0] <= b[1] and b[0] <= a[1]


# --------------------------------------------------------------------------------------
# Summary statistics
# --------------------------------------------------------------------------------------


def test_summary_of_repeats_uses_sample_sd_with_n_minus_1():
    s = stats.summarize([10.0, 12.0, 14.0])
    assert s.n == 3
    assert s.mean_g == pytest.approx(12.0, abs=1e-12)
    assert s.sd_g == pytest.approx(2.0, abs=1e-12)  # sqrt((4+0+4)/(3-1)); hand-computed, exact


def test_cv_and_sem_follow_from_sd_mean_and_n():
    s = stats.summarize([10.0, 12.0, 14.0])
    assert s.cv_pct == pytest.approx(100 * 2.0 / 12.0, rel=1e-12)  # definition, exact
    assert s.sem_g == pytest.approx(2.0 / math.sqrt(3), rel=1e-12)  # definition, exact


@pytest.mark.parametrize(("schedule", "printed_cv_pct"), [("STD", 1.10), ("A", 0.98), ("B", 1.20), ("C", 0.63)])
def test_cv_reproduces_table4(schedule, printed_cv_pct):
    cv = summary(TABLE4_TOTAL_HOT[schedule]).cv_pct
    assert cv == pytest.approx(printed_cv_pct, abs=0.005)  # study Table 4, printed to 0.01 %


def test_published_summary_equals_summary_of_the_same_repeats():
    repeats = [440.1, 447.3, 451.0, 439.8, 446.2, 448.6]
    from_values = stats.summarize(repeats)
    published = stats.from_published(from_values.n, from_values.mean_g, from_values.sd_g)
    assert published == from_values  # same dataclass, field by field


def test_summary_rejects_a_single_repeat():
    with pytest.raises(ValueError, match="at least 2"):
        stats.summarize([445.5])
    with pytest.raises(ValueError, match="n >= 2"):
        stats.from_published(1, 445.5, 0.0)


# --------------------------------------------------------------------------------------
# t-test
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("welch", [False, True])
def test_t_test_from_summaries_equals_scipy_ttest_ind_from_stats(welch):
    b, c = summary(TABLE4_TOTAL_HOT["STD"]), summary(TABLE4_TOTAL_HOT["B"])
    ours = stats.t_test(b, c, welch=welch)
    reference = sps.ttest_ind_from_stats(b.mean_g, b.sd_g, b.n, c.mean_g, c.sd_g, c.n, equal_var=not welch)
    assert ours.t_statistic == pytest.approx(reference.statistic, rel=1e-12)  # same formula, float noise only
    assert ours.p_value == pytest.approx(reference.pvalue, rel=1e-10)


@pytest.mark.parametrize("welch", [False, True])
def test_t_test_from_raw_repeats_equals_scipy_ttest_ind(welch):
    baseline = [445.0, 451.2, 440.3, 447.9, 438.8, 449.8]
    candidate = [430.1, 427.7, 433.9, 426.0, 430.3]
    ours = stats.t_test(stats.summarize(baseline), stats.summarize(candidate), welch=welch)
    reference = sps.ttest_ind(baseline, candidate, equal_var=not welch)
    assert ours.p_value == pytest.approx(reference.pvalue, rel=1e-9)  # raw and summary paths agree


def test_t_test_is_named_after_the_variant_used():
    b, c = summary(TABLE4_TOTAL_HOT["STD"]), summary(TABLE4_TOTAL_HOT["A"])
    assert stats.t_test(b, c).test.startswith("Student's")
    assert stats.t_test(b, c, welch=True).test.startswith("Welch's")


def test_t_test_with_no_spread_is_decided_by_the_means_alone():
    same = stats.from_published(3, 100.0, 0.0)
    lower = stats.from_published(3, 99.0, 0.0)
    assert stats.t_test(same, same).p_value == 1.0
    assert stats.t_test(same, lower).p_value == 0.0


@pytest.mark.parametrize(("schedule", "published_p"), [("A", 0.0767), ("B", 0.0089)])
def test_student_p_value_reproduces_table4_within_rounding(schedule, published_p):
    low, high = p_range_over_rounding(TABLE4_TOTAL_HOT["STD"], TABLE4_TOTAL_HOT[schedule])
    # study Table 4, p printed to 4 decimals; tolerance = rounding box of the means and SDs
    assert overlaps((low, high), printed_interval(published_p, 4))


def test_student_p_value_of_table4_schedule_c_is_below_0_001():
    _, high = p_range_over_rounding(TABLE4_TOTAL_HOT["STD"], TABLE4_TOTAL_HOT["C"])
    assert high < 0.001  # study Table 4: "<0.001", everywhere in the rounding box


@pytest.mark.parametrize("schedule", ["A", "B", "C"])
def test_student_p_value_of_table5_part1_is_below_0_001(schedule):
    _, high = p_range_over_rounding(TABLE5_PART1_HOT["STD"], TABLE5_PART1_HOT[schedule])
    assert high < 0.001  # study Table 5, Part 1: "<0.001"


@pytest.mark.parametrize(("schedule", "published_p"), [("A", 0.19), ("B", 0.45), ("C", 0.35)])
def test_student_p_value_reproduces_table5_part2_within_rounding(schedule, published_p):
    low, high = p_range_over_rounding(TABLE5_PART2_HOT["STD"], TABLE5_PART2_HOT[schedule])
    # study Table 5, Part 2, p printed to 2 decimals; tolerance = rounding box
    assert overlaps((low, high), printed_interval(published_p, 2))


def test_student_p_value_reproduces_table7_part2_within_rounding():
    low, high = p_range_over_rounding(TABLE7_COLD["part2"]["STD"], TABLE7_COLD["part2"]["C"])
    # study Table 7, Part 2: 0.8281; the rounding box gives about [0.803, 0.868]
    assert overlaps((low, high), printed_interval(0.8281, 4))


@pytest.mark.parametrize("phase", ["part1", "total"])
def test_student_p_value_of_table7_part1_and_total_is_below_0_001(phase):
    _, high = p_range_over_rounding(TABLE7_COLD[phase]["STD"], TABLE7_COLD[phase]["C"])
    assert high < 0.001  # study Table 7 and section 3.2: "p < 0.001"


def test_study_used_students_test_not_welchs():
    # Welch's p for Table 4 schedule B stays within [0.0099, 0.0110] over the
    # rounding box, so it cannot be the printed 0.0089; Student's can (test above)
    low, high = p_range_over_rounding(TABLE4_TOTAL_HOT["STD"], TABLE4_TOTAL_HOT["B"], welch=True)
    assert not overlaps((low, high), printed_interval(0.0089, 4))
    low, high = p_range_over_rounding(TABLE7_COLD["part2"]["STD"], TABLE7_COLD["part2"]["C"], welch=True)
    assert not overlaps((low, high), printed_interval(0.8281, 4))  # Welch: about [0.67, 0.77]


# --------------------------------------------------------------------------------------
# Saving and its confidence interval
# --------------------------------------------------------------------------------------


SAVING_CASES = {
    "table4-A": (TABLE4_TOTAL_HOT, "A", 1.4), "table4-B": (TABLE4_TOTAL_HOT, "B", 2.3),
    "table4-C": (TABLE4_TOTAL_HOT, "C", 3.6),
    "table5-part1-A": (TABLE5_PART1_HOT, "A", 4.7), "table5-part1-B": (TABLE5_PART1_HOT, "B", 6.2),
    "table5-part1-C": (TABLE5_PART1_HOT, "C", 9.0),
    "table5-part2-A": (TABLE5_PART2_HOT, "A", -1.2), "table5-part2-B": (TABLE5_PART2_HOT, "B", -0.8),
    "table5-part2-C": (TABLE5_PART2_HOT, "C", -0.7),
    "table7-part1-C": (TABLE7_COLD["part1"], "C", 9.5), "table7-part2-C": (TABLE7_COLD["part2"], "C", -0.2),
    "table7-total-C": (TABLE7_COLD["total"], "C", 4.3),
}


@pytest.mark.parametrize(("table", "schedule", "printed_saving_pct"), SAVING_CASES.values(), ids=SAVING_CASES.keys())
def test_saving_reproduces_the_study_to_printed_precision(table, schedule, printed_saving_pct):
    saving = stats.saving_vs_baseline(summary(table["STD"]), summary(table[schedule]))
    assert saving.saving_pct == pytest.approx(printed_saving_pct, abs=0.05)  # study Tables 4, 5, 7: 0.1 %


def test_saving_ci_is_the_t_interval_of_the_difference_over_the_baseline_mean():
    b, c = summary(TABLE4_TOTAL_HOT["STD"]), summary(TABLE4_TOTAL_HOT["C"])
    saving = stats.saving_vs_baseline(b, c, confidence=0.95)
    # by hand: pooled SD over df = 9, SE = sp*sqrt(1/6+1/5), t_{0.975, 9}
    sp = math.sqrt((5 * 4.90**2 + 4 * 2.71**2) / 9)
    half = sps.t.ppf(0.975, 9) * sp * math.sqrt(1 / 6 + 1 / 5)
    assert saving.ci_low_pct == pytest.approx(100 * (15.9 - half) / 445.5, rel=1e-9)
    assert saving.ci_high_pct == pytest.approx(100 * (15.9 + half) / 445.5, rel=1e-9)


def test_saving_ci_excludes_zero_exactly_when_the_test_is_significant():
    baseline = summary(TABLE4_TOTAL_HOT["STD"])
    for schedule in ("A", "B", "C"):
        comparison = stats.compare(baseline, summary(TABLE4_TOTAL_HOT[schedule]), confidence=0.95)
        excludes_zero = comparison.saving.ci_low_pct > 0 or comparison.saving.ci_high_pct < 0
        assert excludes_zero == comparison.significant  # same t distribution for both


def test_significance_follows_the_confidence_level():
    # study section 3.1: A not significant at 95 %, B at 99 %, C at 99.9 %
    baseline = summary(TABLE4_TOTAL_HOT["STD"])
    p = {s: stats.t_test(baseline, summary(TABLE4_TOTAL_HOT[s])).p_value for s in "ABC"}
    assert not stats.is_significant(p["A"], 0.95)
    assert stats.is_significant(p["B"], 0.99)
    assert stats.is_significant(p["C"], 0.999)


# --------------------------------------------------------------------------------------
# Repeats needed for 80 % power
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize(("effect_size", "n_per_group"), [(0.5, 64), (0.8, 26)])
def test_repeats_for_power_match_cohens_table(effect_size, n_per_group):
    # Cohen (1988), Statistical Power Analysis, Table 2.4.1, two-tailed alpha 0.05,
    # power 0.80: n = 64 for d = 0.5 and 26 for d = 0.8 (G*Power's exact t gives
    # the same); exact integers, no tolerance
    assert stats.repeats_for_power(effect_size, 1.0, power=0.8, confidence=0.95) == n_per_group


def test_repeats_for_power_is_the_smallest_n_reaching_the_power():
    n = stats.repeats_for_power(15.9, 4.2, power=0.8)
    assert stats.power_two_sample(n, 15.9, 4.2) >= 0.8
    assert n == 2 or stats.power_two_sample(n - 1, 15.9, 4.2) < 0.8


def test_exact_power_needs_more_repeats_than_the_normal_approximation():
    # d = 1: normal approximation 2*(1.96+0.84)^2 = 15.7 -> 16; exact noncentral t: 17
    normal = 2 * (sps.norm.ppf(0.975) + sps.norm.ppf(0.8)) ** 2
    assert math.ceil(normal) == 16
    assert stats.repeats_for_power(1.0, 1.0) == 17


def test_predecessor_two_percent_cv_needs_six_repeats_for_a_3_6_percent_saving():
    # study section 1.1: one test per schedule, nominal CV 2 %; Table 4 C saves 3.6 %
    assert stats.repeats_for_power_from_cv(3.6, 2.0) == 6  # exact integer from the noncentral t


def test_no_number_of_repeats_detects_a_zero_difference():
    assert stats.repeats_for_power(0.0, 3.0) is None


# --------------------------------------------------------------------------------------
# Carbon balance
# --------------------------------------------------------------------------------------

DIESEL = SimpleNamespace(kind="diesel", density_kg_per_l=0.835, carbon_mass_fraction=0.1 / 0.1155)
PETROL = SimpleNamespace(kind="petrol", density_kg_per_l=0.745, carbon_mass_fraction=0.1 / 0.1154)


def test_r101_diesel_fuel_consumption_worked_example():
    # UN/ECE R101 Annex 6 (1999/100/EC text): FC = (0.1155/D)(0.866 HC + 0.429 CO + 0.273 CO2)
    # CO2 150.0, CO 0.20, HC 0.05 g/km, D 0.835 kg/l:
    # bracket = 0.0433 + 0.0858 + 40.95 = 41.0791; FC = 0.1155/0.835 * 41.0791 = 5.68220 l/100 km
    fc = stats.fuel_consumption_l_per_100km(150.0, 0.20, 0.05, DIESEL)
    assert fc == pytest.approx(5.68220, abs=5e-6)  # hand arithmetic to 6 significant figures


def test_r101_diesel_fuel_mass_over_a_phase_worked_example():
    # same bags over Part 2 (6.955 km): 5.68220/100 * 6.955 l * 0.835 kg/l = 0.329989 kg
    fuel = stats.fuel_mass_g_from_bag(150.0, 0.20, 0.05, 6.955, DIESEL)
    assert fuel == pytest.approx(329.989, abs=5e-4)  # hand arithmetic, 6 significant figures


def test_r101_petrol_uses_its_own_constant():
    # R101 petrol: 0.1154 instead of 0.1155, same HC/CO/CO2 coefficients
    # CO2 180.0, CO 1.00, HC 0.40 g/km, D 0.745: (0.1154/0.745)(0.3464 + 0.429 + 49.14) = 7.73186
    fc = stats.fuel_consumption_l_per_100km(180.0, 1.00, 0.40, PETROL)
    assert fc == pytest.approx(7.73186, abs=5e-6)  # hand arithmetic


def test_carbon_mass_balance_reproduces_the_us_epa_sample_calculation():
    # 40 CFR Part 600, Appendix II(a): HC 0.139, CO 1.59, CO2 317 g/mile give
    # 2421/(0.866 HC + 0.429 CO + 0.273 CO2) = 27.7 mpg, 2421 g of carbon per US
    # gallon of test gasoline with carbon mass fraction 0.866 (40 CFR 600.113-78)
    fuel_g_per_mile = stats.fuel_mass_g_by_carbon_balance(317.0, 1.59, 0.139, 1.0, 0.866)
    gallons_per_mile = fuel_g_per_mile * 0.866 / 2421.0
    assert 1 / gallons_per_mile == pytest.approx(27.7, abs=0.05)  # printed to 0.1 mpg


def test_general_carbon_balance_agrees_with_r101_for_the_r101_carbon_fraction():
    # 0.1155 = 0.1 / w_C; the only difference left is 0.273/0.429 vs exact molar ratios
    r101 = stats.fuel_mass_g_from_bag(150.0, 0.20, 0.05, 6.955, DIESEL, method="r101")
    general = stats.fuel_mass_g_from_bag(150.0, 0.20, 0.05, 6.955, DIESEL, method="carbon_mass_balance")
    assert general == pytest.approx(r101, rel=5e-4)  # coefficient rounding in R101 is < 0.05 %


def test_co2_from_fuel_inverts_the_carbon_balance_of_a_pure_co2_bag():
    fuel = stats.fuel_mass_g_by_carbon_balance(150.0, 0.0, 0.0, 6.955, 0.862)
    assert stats.co2_g_km_from_fuel(fuel, 6.955, 0.862) == pytest.approx(150.0, rel=1e-12)


def test_co2_from_fuel_formula():
    # CO2 = fuel * w_C * 44.0095 / 12.0107 / distance
    assert stats.co2_g_km_from_fuel(100.0, 10.0, 0.86) == pytest.approx(100 * 0.86 * 44.0095 / 12.0107 / 10, rel=1e-12)


def test_cold_start_co2_baseline_is_consistent_with_the_studys_abstract():
    # abstract: C saves "6.4 g CO2/km or 4.5 %" -> baseline CO2 in
    # [6.35/0.0455, 6.45/0.0445] = [139.6, 144.9] g/km; Table 7 STD 494.1 g over
    # the NEDC's 11.007 km (R83 Annex 4a: 4 x 1.013 + 6.955 km) with R101 diesel carbon
    co2 = stats.co2_g_km_from_fuel(494.1, 11.007, DIESEL.carbon_mass_fraction)
    assert 139.6 <= co2 <= 144.9


def test_r101_formula_exists_only_for_diesel_and_petrol():
    lpg = SimpleNamespace(kind="lpg", density_kg_per_l=0.54, carbon_mass_fraction=0.82)
    with pytest.raises(ValueError, match="carbon mass balance"):
        stats.fuel_consumption_l_per_100km(150.0, 0.2, 0.05, lpg)


# --------------------------------------------------------------------------------------
# Trendline (Table 6, Figure 6) and corrected prediction (section 4)
# --------------------------------------------------------------------------------------


def fits_over_rounding_box() -> list[stats.Trendline]:
    # all 2^8 corners of +-0.05 g on every printed Table 6 value
    fits = []
    for signs in itertools.product((-1, 1), repeat=8):
        xs = [x + s * MEAN_HALF_STEP_G for x, s in zip(TABLE6_SIMULATED_G, signs[:4])]
        ys = [y + s * MEAN_HALF_STEP_G for y, s in zip(TABLE6_MEASURED_G, signs[4:])]
        fits.append(stats.fit_trendline(xs, ys))
    return fits


def test_trendline_from_table6_matches_figure6_within_rounding():
    nominal = stats.fit_trendline(TABLE6_SIMULATED_G, TABLE6_MEASURED_G)
    assert nominal.a == pytest.approx(0.940, abs=5e-4)  # least squares of the printed values
    assert nominal.b == pytest.approx(30.4, abs=0.05)
    fits = fits_over_rounding_box()
    # Figure 6: y = 0.938x + 31.5 lies inside what the rounded inputs allow (a in ~[0.927, 0.953])
    assert min(f.a for f in fits) <= 0.938 <= max(f.a for f in fits)
    assert min(f.b for f in fits) <= 31.5 <= max(f.b for f in fits)


def test_trendline_r2_of_table6():
    assert stats.fit_trendline(TABLE6_SIMULATED_G, TABLE6_MEASURED_G).r2 == pytest.approx(0.970, abs=5e-4)


def test_corrected_opt_prediction_matches_section4_within_rounding():
    # section 4: OPT 420.3 g simulated -> 425.6 g inferred, a 4.5 % saving over STD's 445.5 g
    nominal = stats.fit_trendline(TABLE6_SIMULATED_G, TABLE6_MEASURED_G)
    predicted = stats.corrected_prediction_g(nominal, OPT_SIMULATED_G)
    assert predicted == pytest.approx(425.5, abs=0.05)  # from the printed Table 6 values
    corner_predictions = [stats.corrected_prediction_g(f, OPT_SIMULATED_G) for f in fits_over_rounding_box()]
    assert overlaps((min(corner_predictions), max(corner_predictions)), printed_interval(425.6, 1))
    assert stats.saving_pct(445.5, predicted) == pytest.approx(4.5, abs=0.05)  # printed to 0.1 %


@pytest.mark.parametrize("index", range(4))
def test_model_error_reproduces_table6_within_rounding(index):
    sim, meas = TABLE6_SIMULATED_G[index], TABLE6_MEASURED_G[index]
    errors = [stats.error_pct(sim + ds, meas + dm)
              for ds, dm in itertools.product((-MEAN_HALF_STEP_G, MEAN_HALF_STEP_G), repeat=2)]
    # Table 6 error printed to 0.01 %; inputs to 0.1 g
    assert overlaps((min(errors), max(errors)), printed_interval(TABLE6_ERROR_PCT[index], 2))


def test_trendline_needs_two_distinct_simulated_values():
    with pytest.raises(ValueError, match="at least 2"):
        stats.fit_trendline([441.0], [445.5])
    with pytest.raises(ValueError, match="different simulated"):
        stats.fit_trendline([441.0, 441.0], [445.5, 439.4])


# The tails are computed with scipy.special (scipy.stats is slow to import); they must be the very values
# scipy.stats.t and scipy.stats.nct give, bit for bit, over the arguments the statistics here use:
# degrees of freedom from 2 to ~60 (integer for Student's test, real for Welch's), |t| up to ~40,
# noncentralities up to ~30 and the two-sided quantiles of confidence levels.
T_ARGUMENTS = [(x, df, nc) for x in (0.0, 0.37, 1.96, 2.7764, 5.0, 12.5, 40.0)
               for df in (2.0, 3.0, 7.0, 9.42, 18.0, 61.3) for nc in (0.0, 0.8, 2.9, 7.5, 30.0)]


def _same(a: float, b: float) -> bool:
    """Equal to the bit, or both not a number (Boost gives NaN for some far lower tails)."""
    return a == b or (math.isnan(a) and math.isnan(b))


@pytest.mark.parametrize("x, df, nc", T_ARGUMENTS)
def test_t_tails_equal_scipy_stats_to_the_bit(x, df, nc):
    t = stats._t()
    assert _same(t.student_sf(x, df), float(sps.t.sf(x, df)))
    assert _same(t.noncentral_sf(x, df, nc), float(sps.nct.sf(x, df, nc)))
    assert _same(t.noncentral_cdf(-x, df, nc), float(sps.nct.cdf(-x, df, nc)))


@pytest.mark.parametrize("q", [0.5, 0.8, 0.9, 0.95, 0.975, 0.995, 0.9995])
@pytest.mark.parametrize("df", [2.0, 5.0, 9.42, 30.0])
def test_t_quantiles_equal_scipy_stats_to_the_bit(q, df):
    assert stats._t().student_ppf(q, df) == float(sps.t.ppf(q, df))
