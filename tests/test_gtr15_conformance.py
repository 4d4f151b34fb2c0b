"""Conformance of gsi_assess.gtr15 with the 125 official GTR 15 reference cases.

Reference data: ``tests/data/gtr15/reference-cases.tar.xz`` (see SOURCES.md there),
extracted once per session by the ``gtr15_reference`` fixture: inputs in ``matlab/src``,
expected outputs in ``matlab/outs`` and the per-second gears in ``derived/gears_per_second.csv``. All 125 cases are computed once per
session (module fixture); the comparisons are parametrised per case so that a
failure names the case.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from gsi_assess.gtr15 import calculate_gears, load_cases

N_CASES = 125
CASES = list(range(1, N_CASES + 1))


def _table(path: Path) -> list[dict[str, str]]:
    with path.open(newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    header = [c.strip() for c in rows[0]]
    return [dict(zip(header, (f.strip() for f in r))) for r in rows[1:] if r]


@pytest.fixture(scope="module")
def reference(gtr15_reference):
    outs = gtr15_reference / "matlab" / "outs"
    case_result = {int(r["case"]): r for r in _table(outs / "case_result.txt")}
    phase_result: dict[int, list[dict[str, str]]] = {}
    for r in _table(outs / "phase_result.txt"):
        phase_result.setdefault(int(r["case"]), []).append(r)
    events: dict[int, list[tuple[int, int]]] = {}
    for r in _table(outs / "shift_condensed.txt"):
        text = r["gear_or_clutch"]
        gear = 0 if text == "MANUAL-NEUTRAL" else int(text.split("-")[1])
        events.setdefault(int(r["case"]), []).append((int(r["t"]), gear))
    gears: dict[int, list[int]] = {}
    speeds: dict[int, list[float]] = {}
    for r in _table(gtr15_reference / "derived" / "gears_per_second.csv"):
        c = int(r["case"])
        gears.setdefault(c, []).append(int(r["gear"]))
        speeds.setdefault(c, []).append(float(r["v_kmh"]))
    return {"case": case_result, "phase": phase_result, "events": events,
            "gears": {k: np.array(v) for k, v in gears.items()},
            "speeds": {k: np.array(v) for k, v in speeds.items()}}


@pytest.fixture(scope="module")
def results(gtr15_reference):
    cases = load_cases(gtr15_reference / "matlab" / "src")
    assert sorted(cases) == CASES
    return {no: calculate_gears(c.vehicle, c.trace_kmh, c.phase_lengths_s, c.settings)
            for no, c in cases.items()}


def _fmt_like(value: float, ref: str) -> str:
    """Format ``value`` with as many decimals as the reference string has."""
    decimals = len(ref.split(".")[1]) if "." in ref else 0
    return f"{value:.{decimals}f}"


@pytest.mark.parametrize("case", CASES)
def test_per_second_gears(case, results, reference):
    mine = results[case].gears
    ref = reference["gears"][case]
    assert len(mine) == len(ref), f"case {case}: {len(mine)} seconds, reference {len(ref)}"
    diff = np.flatnonzero(mine != ref)
    assert diff.size == 0, (
        f"case {case}: {diff.size} second(s) differ, first at t = {diff[:10].tolist()} s: "
        f"mine {mine[diff[:10]].tolist()} reference {ref[diff[:10]].tolist()}")


@pytest.mark.parametrize("case", CASES)
def test_applied_trace(case, results, reference):
    np.testing.assert_allclose(results[case].v_kmh, reference["speeds"][case], rtol=0, atol=1e-9)


@pytest.mark.parametrize("case", CASES)
def test_gear_change_events(case, results, reference):
    g = results[case].gears
    change = np.flatnonzero(np.diff(g)) + 1
    mine = [(0, int(g[0]))] + [(int(t), int(g[t])) for t in change]
    assert mine == reference["events"][case]


CASE_VALUES = {
    # reference column: function of the result
    "g_avg": lambda r: r.average_gear,
    "v_x_g_sum": lambda r: r.v_x_gear_sum,
    "n_max1": lambda r: r.n_max1_rpm,
    "n_max2": lambda r: r.n_max2_rpm,
    "n_max3": lambda r: r.n_max3_rpm,
    "n_max": lambda r: r.n_max_rpm,
    "v_max": lambda r: r.v_max_cycle_kmh,
    "v_max_c": lambda r: r.v_max_driven_kmh,
    "v_max_v": lambda r: r.v_max_vehicle_kmh,
    "g_v_max": lambda r: r.ng_vmax,
    "n_min1": lambda r: r.n_min_drive_rpm["1"],
    "n_min12": lambda r: r.n_min_drive_rpm["1to2"],
    "n_min2d": lambda r: r.n_min_drive_rpm["2d"],
    "n_min2": lambda r: r.n_min_drive_rpm["2"],
    "n_min3": lambda r: r.n_min_drive_rpm["set"],
    "d_cycle": lambda r: r.d_cycle_m,
    "v_sum": lambda r: r.v_sum_kmh,
    "r_max": lambda r: r.r_max,
}


@pytest.mark.parametrize("case", CASES)
def test_case_values(case, results, reference):
    ref = reference["case"][case]
    res = results[case]
    wrong = {col: (_fmt_like(fn(res), ref[col]), ref[col]) for col, fn in CASE_VALUES.items()
             if _fmt_like(fn(res), ref[col]) != ref[col]}
    assert not wrong, f"case {case}: (mine, reference) {wrong}"


@pytest.mark.parametrize("case", CASES)
def test_phase_results(case, results, reference):
    ref = reference["phase"][case]
    res = results[case]
    assert [int(r["phase"]) for r in ref] == list(range(1, len(res.phase_lengths_s) + 1))
    assert [int(r["t_cmp"]) for r in ref] == list(res.phase_lengths_s)
    assert [r["v_sum"] for r in ref] == [_fmt_like(x, r["v_sum"]) for x, r in zip(res.phase_v_sum_kmh, ref)]


def test_all_cases_computed(results):
    assert len(results) == N_CASES
