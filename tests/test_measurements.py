"""Specification of the dossier's measurements section and its results.

"The study" is /work/shared/reference/gsi-methodology-paper.txt; its Tables 4,
5 and 7 are in examples/berlingo/measurements-study.yaml as summaries. The
rounding tolerance on p-values is the one justified in tests/test_stats.py:
the range of p over the corners of the rounding box of the printed means
(0.1 g) and SDs (0.01 g).
"""

from __future__ import annotations

import copy
import itertools
from pathlib import Path
from types import SimpleNamespace

import pytest
import yaml

from gsi_assess import stats
from gsi_assess.errors import UserError
from gsi_assess.measurements import MeasurementsSection, assess_measurements, parse_measurements, validate_model

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "berlingo" / "measurements-study.yaml"
SCHEDULES = ["STD", "A", "B", "C", "OPT"]
NEDC_KM = {"part1": 4.052, "part2": 6.955}  # R83 Annex 4a: 4 x 1.013 km urban, 6.955 km extra-urban
DIESEL = SimpleNamespace(kind="diesel", density_kg_per_l=0.835, carbon_mass_fraction=0.1 / 0.1155)


def study_section() -> dict:
    return yaml.safe_load(EXAMPLE.read_text(encoding="utf-8"))["measurements"]


def assess(section, **options):
    kwargs = {"fuel": DIESEL, "baseline": "STD", "schedule_names": SCHEDULES, "phase_distance_km": NEDC_KM}
    return assess_measurements(section, **{**kwargs, **options})


def fuel_test(test_id, schedule, part1_g, part2_g, start="hot"):
    return {"schedule": schedule, "start": start, "test_id": test_id,
            "part1": {"fuel_g": part1_g}, "part2": {"fuel_g": part2_g}}


def bag(co2, co, hc, km):
    return {"co2_g_km": co2, "co_g_km": co, "hc_g_km": hc, "distance_km": km}


def two_schedule_tests() -> list[dict]:
    std = [(195.1, 250.3), (197.9, 246.8), (193.4, 252.0), (196.6, 249.1), (198.0, 253.4), (193.2, 247.2)]
    c = [(178.8, 251.0), (177.1, 253.3), (179.4, 250.2), (176.9, 249.9), (178.3, 253.1)]
    tests = [fuel_test(f"STD-{i}", "STD", *parts) for i, parts in enumerate(std)]
    return tests + [fuel_test(f"C-{i}", "C", *parts) for i, parts in enumerate(c)]


def p_range_over_rounding(baseline, candidate):
    p_values = []
    for sm_b, ss_b, sm_c, ss_c in itertools.product((-1, 1), repeat=4):
        b = stats.from_published(baseline[0], baseline[1] + 0.05 * sm_b, baseline[2] + 0.005 * ss_b)
        c = stats.from_published(candidate[0], candidate[1] + 0.05 * sm_c, candidate[2] + 0.005 * ss_c)
        p_values.append(stats.t_test(b, c).p_value)
    return min(p_values), max(p_values)


# --------------------------------------------------------------------------------------
# The study's tables from the example dossier
# --------------------------------------------------------------------------------------

STUDY_SAVINGS = {  # (start, phase, schedule): saving printed in the study [%]
    ("hot", "total", "A"): 1.4, ("hot", "total", "B"): 2.3, ("hot", "total", "C"): 3.6,  # Table 4
    ("hot", "part1", "A"): 4.7, ("hot", "part1", "B"): 6.2, ("hot", "part1", "C"): 9.0,  # Table 5
    ("hot", "part2", "A"): -1.2, ("hot", "part2", "B"): -0.8, ("hot", "part2", "C"): -0.7,  # Table 5
    ("cold", "part1", "C"): 9.5, ("cold", "part2", "C"): -0.2, ("cold", "total", "C"): 4.3,  # Table 7
}


@pytest.mark.parametrize(("key", "printed_pct"), STUDY_SAVINGS.items(), ids=["-".join(k) for k in STUDY_SAVINGS])
def test_example_dossier_reproduces_the_studys_savings(key, printed_pct):
    start, phase, schedule = key
    result = assess(study_section())[start][phase][schedule]
    assert result["saving_pct"] == pytest.approx(printed_pct, abs=0.05)  # printed to 0.1 %


STUDY_P_VALUES = {  # (start, phase, schedule): p printed in the study, decimals printed
    ("hot", "total", "A"): (0.0767, 4), ("hot", "total", "B"): (0.0089, 4),  # Table 4
    ("hot", "part2", "A"): (0.19, 2), ("hot", "part2", "B"): (0.45, 2), ("hot", "part2", "C"): (0.35, 2),  # Table 5
    ("cold", "part2", "C"): (0.8281, 4),  # Table 7
}


@pytest.mark.parametrize(("key", "printed"), STUDY_P_VALUES.items(), ids=["-".join(k) for k in STUDY_P_VALUES])
def test_example_dossier_reproduces_the_studys_p_values_within_rounding(key, printed):
    start, phase, schedule = key
    results = assess(study_section())[start][phase]
    as_triple = lambda e: (e["n"], e["mean_g"], e["sd_g"])  # noqa: E731
    low, high = p_range_over_rounding(as_triple(results["STD"]), as_triple(results[schedule]))
    p_value, decimals = printed
    half = 0.5 * 10.0**-decimals
    assert low <= results[schedule]["p_value"] <= high  # the tool's p lies in the rounding range
    assert low <= p_value + half and p_value - half <= high  # and so does the printed one


@pytest.mark.parametrize("key", [("hot", "total", "C"), ("hot", "part1", "A"), ("hot", "part1", "B"),
                                 ("hot", "part1", "C"), ("cold", "part1", "C"), ("cold", "total", "C")],
                         ids="-".join)
def test_example_dossier_gives_p_below_0_001_where_the_study_prints_it(key):
    start, phase, schedule = key
    assert assess(study_section())[start][phase][schedule]["p_value"] < 0.001  # Tables 4, 5, 7: "<0.001"


def test_significance_uses_the_dossiers_confidence_level():
    hot = assess(study_section(), confidence=0.95)["hot"]["total"]
    # study section 3.1: A not significant at 95 %, B and C significant
    assert [hot[s]["significant"] for s in "ABC"] == [False, True, True]


def test_extra_urban_differences_are_not_significant_at_90_percent():
    results = assess(study_section(), confidence=0.90)
    # study sections 3.1 and 3.2: Part 2 differences "not significant at the 90% confidence level"
    assert not any(results["hot"]["part2"][s]["significant"] for s in "ABC")
    assert not results["cold"]["part2"]["C"]["significant"]


def test_results_carry_every_field_of_issue_5():
    entry = assess(study_section())["hot"]["total"]["C"]
    assert set(entry) >= {"n", "mean_g", "sd_g", "cv_pct", "sem_g", "saving_pct", "saving_ci_pct", "p_value",
                          "significant", "co2_g_km", "co2_saving_g_km", "test", "repeats_for_80pct_power"}
    assert len(entry["saving_ci_pct"]) == 2


def test_baseline_has_zero_saving_and_no_p_value():
    entry = assess(study_section())["hot"]["total"]["STD"]
    assert entry["saving_pct"] == 0
    assert entry["p_value"] is None
    assert entry["co2_saving_g_km"] == 0


def test_results_are_grouped_by_start_then_phase_then_schedule():
    results = assess(study_section())
    assert list(results) == ["hot", "cold"]
    assert list(results["hot"]) == ["part1", "part2", "total"]
    assert list(results["cold"]["total"]) == ["STD", "C"]  # Table 7: only STD and C were cold-tested


def test_default_test_is_students_and_welch_is_named_when_chosen():
    assert assess(study_section())["hot"]["total"]["A"]["test"].startswith("Student's")
    assert assess(study_section(), welch=True)["hot"]["total"]["A"]["test"].startswith("Welch's")


def test_schedule_a_would_need_eleven_repeats_to_show_its_saving():
    # Table 4: A saves 1.4 % with SDs ~4.5 g; exact noncentral-t planning at 80 % power
    assert assess(study_section())["hot"]["total"]["A"]["repeats_for_80pct_power"] == 11
    assert assess(study_section())["hot"]["total"]["C"]["repeats_for_80pct_power"] <= 5  # already shown with 5


def test_co2_from_summaries_is_derived_from_fuel_by_carbon_mass_balance():
    cold = assess(study_section())["cold"]["total"]
    expected = stats.co2_g_km_from_fuel(494.1, 4.052 + 6.955, DIESEL.carbon_mass_fraction)
    assert cold["STD"]["co2_g_km"] == pytest.approx(expected, rel=1e-12)  # same formula, float noise only
    assert cold["STD"]["co2_source"] == "fuel"
    # fuel-derived CO2 is proportional to fuel, so its saving is the fuel saving (4.3 %),
    # 6.1 g/km; the study's 6.4 g/km (4.5 %) came from measured bag CO2, not printed in its tables
    assert cold["C"]["co2_saving_pct"] == pytest.approx(cold["C"]["saving_pct"], rel=1e-12)
    assert cold["C"]["co2_saving_g_km"] == pytest.approx(6.14, abs=0.005)


# --------------------------------------------------------------------------------------
# Individual tests
# --------------------------------------------------------------------------------------


def test_individual_tests_and_their_summaries_give_identical_statistics():
    tests = two_schedule_tests()
    summaries = []
    for schedule in ("STD", "C"):
        mine = [t for t in tests if t["schedule"] == schedule]
        by_phase = {"part1": [t["part1"]["fuel_g"] for t in mine], "part2": [t["part2"]["fuel_g"] for t in mine]}
        by_phase["total"] = [a + b for a, b in zip(by_phase["part1"], by_phase["part2"])]
        for phase, values in by_phase.items():
            s = stats.summarize(values)
            summaries.append({"schedule": schedule, "start": "hot", "phase": phase,
                              "n": s.n, "mean_fuel_g": s.mean_g, "sd_fuel_g": s.sd_g})
    from_tests = assess({"tests": tests})
    from_summaries = assess({"summaries": summaries})
    for phase in ("part1", "part2", "total"):
        for schedule in ("STD", "C"):
            a, b = from_tests["hot"][phase][schedule], from_summaries["hot"][phase][schedule]
            assert a.keys() == b.keys()
            for name in a:
                if isinstance(a[name], float):
                    assert a[name] == pytest.approx(b[name], rel=1e-12, abs=1e-15), name  # float noise only
                elif isinstance(a[name], list):
                    assert a[name] == pytest.approx(b[name], rel=1e-12), name
                else:
                    assert a[name] == b[name], name


def test_total_of_a_test_is_part1_plus_part2():
    tests = two_schedule_tests()
    results = assess({"tests": tests})["hot"]
    std = [t for t in tests if t["schedule"] == "STD"]
    expected = sum(t["part1"]["fuel_g"] + t["part2"]["fuel_g"] for t in std) / len(std)
    assert results["total"]["STD"]["mean_g"] == pytest.approx(expected, rel=1e-12)


def test_bag_results_give_the_fuel_of_the_r101_formula():
    tests = []
    for i, co2 in enumerate((175.0, 177.0, 176.0)):
        tests.append({"schedule": "STD", "start": "cold", "test_id": f"S{i}",
                      "part1": bag(co2, 0.40, 0.06, 4.05), "part2": bag(co2 - 55.0, 0.02, 0.01, 6.96)})
        tests.append({"schedule": "C", "start": "cold", "test_id": f"C{i}",
                      "part1": bag(co2 - 16.0, 0.45, 0.07, 4.06), "part2": bag(co2 - 55.0, 0.02, 0.01, 6.95)})
    results = assess({"tests": tests})["cold"]
    expected_part1 = [stats.fuel_mass_g_from_bag(c, 0.40, 0.06, 4.05, DIESEL) for c in (175.0, 177.0, 176.0)]
    assert results["part1"]["STD"]["mean_g"] == pytest.approx(sum(expected_part1) / 3, rel=1e-12)
    assert results["part1"]["STD"]["co2_source"] == "bag"
    assert results["part1"]["STD"]["co2_g_km"] == pytest.approx(176.0, rel=1e-12)  # mean of the bag CO2
    # total CO2 [g/km] weights the parts by their driven distance
    assert results["total"]["STD"]["co2_g_km"] == pytest.approx((176.0 * 4.05 + 121.0 * 6.96) / 11.01, rel=1e-12)


def test_carbon_mass_balance_option_uses_the_fuels_carbon_fraction():
    tests = [{"schedule": s, "start": "hot", "test_id": f"{s}{i}",
              "part1": bag(160.0 + i - (8 if s == "C" else 0), 0.3, 0.05, 4.05), "part2": {"fuel_g": 250.0 + i}}
             for s in ("STD", "C") for i in range(3)]
    results = assess({"fuel_from_bags": "carbon_mass_balance", "tests": tests})["hot"]
    expected = [stats.fuel_mass_g_by_carbon_balance(160.0 + i, 0.3, 0.05, 4.05, DIESEL.carbon_mass_fraction)
                for i in range(3)]
    assert results["part1"]["STD"]["mean_g"] == pytest.approx(sum(expected) / 3, rel=1e-12)
    assert results["total"]["STD"]["co2_source"] == "fuel"  # part2 had no bag, so no bag total


def test_a_validated_section_is_accepted_as_well_as_raw_data():
    section = parse_measurements(study_section())
    assert isinstance(section, MeasurementsSection)
    assert assess(section) == assess(study_section())


# --------------------------------------------------------------------------------------
# Bad input: a UserError naming the entry
# --------------------------------------------------------------------------------------


def raises_user_error(section, **options) -> UserError:
    with pytest.raises(UserError) as caught:
        assess(section, **options)
    return caught.value


def test_negative_fuel_names_the_field():
    tests = two_schedule_tests()
    tests[3]["part2"]["fuel_g"] = -250.0
    error = raises_user_error({"tests": tests})
    assert error.field == "measurements.tests[3].part2.fuel_g"


def test_summary_with_fewer_than_two_repeats_names_the_field():
    section = study_section()
    section["summaries"][2]["n"] = 1
    assert raises_user_error(section).field == "measurements.summaries[2].n"


def test_schedule_not_in_the_dossier_names_the_entry():
    tests = two_schedule_tests()
    tests[7]["schedule"] = "D"
    error = raises_user_error({"tests": tests})
    assert error.field == "measurements.tests[7].schedule"
    assert "'D'" in error.message


def test_missing_baseline_measurements_name_the_first_orphan_entry():
    section = study_section()
    section["summaries"] = [s for s in section["summaries"] if not (s["start"] == "cold" and s["schedule"] == "STD")]
    error = raises_user_error(section)
    first_cold_c = next(i for i, s in enumerate(section["summaries"]) if s["start"] == "cold")
    assert error.field == f"measurements.summaries[{first_cold_c}]"
    assert "baseline 'STD'" in error.message


def test_baseline_that_is_not_a_dossier_schedule_is_reported():
    error = raises_user_error(study_section(), baseline="REF")
    assert error.field == "measurements"
    assert "'REF'" in error.message


def test_missing_phase_names_the_phase():
    tests = two_schedule_tests()
    del tests[0]["part2"]
    assert raises_user_error({"tests": tests}).field == "measurements.tests[0].part2"


def test_invalid_start_condition_names_the_field():
    tests = two_schedule_tests()
    tests[1]["start"] = "warm"
    assert raises_user_error({"tests": tests}).field == "measurements.tests[1].start"


def test_phase_with_both_fuel_and_bag_results_is_rejected():
    tests = two_schedule_tests()
    tests[2]["part1"].update(bag(150.0, 0.2, 0.05, 4.05))
    error = raises_user_error({"tests": tests})
    assert error.field == "measurements.tests[2].part1"
    assert "not both" in error.message


def test_incomplete_bag_results_list_what_is_missing():
    tests = two_schedule_tests()
    tests[2]["part1"] = {"co2_g_km": 150.0, "co_g_km": 0.2}
    error = raises_user_error({"tests": tests})
    assert error.field == "measurements.tests[2].part1"
    assert "hc_g_km" in error.message and "distance_km" in error.message


def test_a_single_test_of_a_schedule_is_not_enough_for_a_t_test():
    tests = two_schedule_tests() + [fuel_test("B-0", "B", 183.0, 251.0)]
    error = raises_user_error({"tests": tests})
    assert error.field == f"measurements.tests[{len(tests) - 1}]"


def test_duplicate_test_ids_are_rejected():
    tests = two_schedule_tests()
    tests[4]["test_id"] = tests[1]["test_id"]
    assert raises_user_error({"tests": tests}).field == "measurements.tests[4].test_id"


def test_same_group_as_tests_and_summary_is_ambiguous():
    section = {"tests": two_schedule_tests(),
               "summaries": [{"schedule": "C", "start": "hot", "phase": "total", "n": 5,
                              "mean_fuel_g": 429.6, "sd_fuel_g": 2.71}]}
    assert raises_user_error(section).field == "measurements.summaries[0]"


def test_two_summaries_of_the_same_group_are_rejected():
    section = study_section()
    section["summaries"].append(copy.deepcopy(section["summaries"][1]))
    assert raises_user_error(section).field == f"measurements.summaries[{len(section['summaries']) - 1}]"


def test_misspelt_field_is_rejected():
    tests = two_schedule_tests()
    tests[0]["part1"]["fuel_gram"] = tests[0]["part1"].pop("fuel_g")
    error = raises_user_error({"tests": tests})
    assert error.field == "measurements.tests[0].part1.fuel_gram"
    assert "spelling" in error.hint


def test_r101_bag_conversion_for_an_unsupported_fuel_names_the_phase():
    lpg = SimpleNamespace(kind="lpg", density_kg_per_l=0.54, carbon_mass_fraction=0.82)
    tests = [{"schedule": s, "start": "hot", "test_id": f"{s}{i}",
              "part1": bag(150.0, 0.2, 0.05, 4.05), "part2": {"fuel_g": 250.0}}
             for s in ("STD", "C") for i in range(2)]
    error = raises_user_error({"tests": tests}, fuel=lpg)
    assert error.field == "measurements.tests[0].part1"
    assert "carbon_mass_balance" in error.hint


def test_empty_section_is_reported():
    assert raises_user_error({"tests": [], "summaries": []}).field == "measurements"


# --------------------------------------------------------------------------------------
# Model validation (Table 6, Figure 6, section 4)
# --------------------------------------------------------------------------------------

TABLE6_SIMULATED = {"STD": {"total": 441.0}, "A": {"total": 434.6}, "B": {"total": 432.7},
                    "C": {"total": 424.0}, "OPT": {"total": 420.3}}  # Table 6; OPT from section 4


def test_validation_reports_table6_errors():
    validation = validate_model(TABLE6_SIMULATED, assess(study_section()))
    # Table 6: -1.01 % for STD; (441.0 - 445.5)/445.5 = -1.0101 %, exact for these inputs
    assert validation["errors"]["hot"]["STD"]["total"]["error_pct"] == pytest.approx(-1.01, abs=0.005)


def test_validation_fits_figure6_trendline_and_corrects_opt():
    validation = validate_model(TABLE6_SIMULATED, assess(study_section()))
    trend = validation["trendline"]
    # Figure 6: y = 0.938x + 31.5; the printed Table 6 values give 0.940x + 30.4,
    # inside the rounding range checked in tests/test_stats.py
    assert trend["a"] == pytest.approx(0.938, abs=0.015)
    assert trend["n_points"] == 4
    opt = validation["corrected_predictions"]["OPT"]
    assert opt["predicted_g"] == pytest.approx(425.6, abs=0.2)  # section 4: 425.6 g; rounding range [425.3, 425.6]
    assert opt["saving_pct"] == pytest.approx(4.5, abs=0.05)  # section 4: 4.5 %, printed to 0.1 %


def test_validation_uses_hot_starts_only_by_default():
    hot_only = validate_model(TABLE6_SIMULATED, assess(study_section()))
    assert hot_only["starts"] == ["hot"]
    with_cold = validate_model(TABLE6_SIMULATED, assess(study_section()), hot_start_only=False)
    assert with_cold["starts"] == ["hot", "cold"]
    assert with_cold["trendline"]["n_points"] == 6  # 4 hot + cold STD and C


def test_only_unmeasured_schedules_get_corrected_predictions():
    validation = validate_model(TABLE6_SIMULATED, assess(study_section()))
    assert list(validation["corrected_predictions"]) == ["OPT"]


def test_validation_compares_each_part_that_both_sides_have():
    simulated = {"STD": {"part1": 193.0, "part2": 248.0, "total": 441.0}, "C": {"total": 424.0}}
    errors = validate_model(simulated, assess(study_section()))["errors"]["hot"]
    assert set(errors["STD"]) == {"part1", "part2", "total"}
    assert set(errors["C"]) == {"total"}
    assert errors["STD"]["part1"]["error_pct"] == pytest.approx(100 * (193.0 - 195.7) / 195.7, rel=1e-12)


def test_no_trendline_from_a_single_schedule():
    validation = validate_model({"STD": {"total": 441.0}, "OPT": {"total": 420.3}}, assess(study_section()))
    assert validation["trendline"] is None
    assert validation["corrected_predictions"] == {}
