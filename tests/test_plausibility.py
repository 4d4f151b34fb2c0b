"""Plausibility checks: implausible inputs and results are warned with their figure (results.json and the
report's cover), impossible ones refused with file, field and line."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from markupsafe import escape

from gsi_assess.cli import main
from gsi_assess.models.lookup import fuel_map_from_function, write_fuel_map
from gsi_assess.plausibility import co2_band_g_km

RPM = np.arange(800.0, 4751.0, 50.0)
TORQUE = np.arange(0.0, 201.0, 5.0)
AIR_DENSITY = 100_000 / (287.05 * 293.15)  # kg/m³ at 100 kPa, 20 °C (ideal gas), by hand


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def _dossier(tmp_path, registry, *, vehicle_edit=None, model=None, writers=("json",), name="dossier.yaml"):
    """The example's NEDC with STD and C, an inline Berlingo (edited), no search or measurements."""
    from conftest import EXAMPLE

    supplied = registry.get("vehicle", "berlingo").load()
    if vehicle_edit:
        vehicle_edit(supplied["vehicle"])
    dossier = yaml.safe_load(EXAMPLE.read_text())
    dossier["vehicle"] = supplied["vehicle"]
    dossier["model"] = model or supplied["model"]
    dossier["schedules"] = [s for s in dossier["schedules"] if s["name"] in ("STD", "C")]
    for key in ("search", "measurements", "statistics"):
        dossier.pop(key, None)
    dossier["outputs"] = {"writers": list(writers)}
    path = tmp_path / name
    path.write_text(yaml.safe_dump(dossier, sort_keys=False, allow_unicode=True))
    return path


def _map_lines(truth, scale=1.0):
    fm = fuel_map_from_function(lambda w, t: truth.fuel_rate_kg_s(w, t) * scale, RPM, TORQUE, ["test map"])
    return fm


def _write_map(tmp_path, fm, edits=()):
    """Write the map, then set cells: edits = ((rpm, torque, g/s), ...); returns the file and each edit's line."""
    path = write_fuel_map(tmp_path / "map.csv", fm)
    lines = path.read_text().splitlines()
    where = []
    for rpm, torque, value in edits:
        k = next(i for i, line in enumerate(lines) if line.startswith(f"{rpm:g},{torque:g},"))
        lines[k] = f"{rpm:g},{torque:g},{value:g}"
        where.append(k + 1)
    path.write_text("\n".join(lines) + "\n")
    return path, where


@pytest.fixture(scope="module")
def truth(registry):
    return registry.get("vehicle", "berlingo").truth_engine()


# ------------------------------------------------------------------ road load
def test_f2_in_n_per_m_s2_is_refused_by_validate_naming_field_line_and_drag_area(registry, tmp_path, capsys):
    # The reported case: the van's 0.576 N/(m/s)² typed into f2_N_per_kmh2 (it ran to 20.4 l/100 km).
    def edit(v):
        v["road_load"]["f2_N_per_kmh2"] = 0.576

    path = _dossier(tmp_path, registry, vehicle_edit=edit)
    assert main(["validate", str(path)]) == 2
    message = _one_line_error(capsys)
    cda = 2 * 0.576 * 3.6**2 / AIR_DENSITY  # 12.6 m², beyond 2.55 m × 4.0 m × Cd 1.2 = 12.2 m²
    assert "dossier.yaml:" in message and "vehicle.road_load.f2_N_per_kmh2" in message
    assert f"C_d·A = 2·F2/ρ = {cda:.1f} m²" in message and "more than any road vehicle" in message
    assert "F2 looks like N/(m/s)²: in N/(km/h)² it would be 0.04444" in message


@pytest.fixture(scope="module")
def warned(registry, truth, tmp_path_factory):
    """One run with a unit slip in F2 (a car's 0.35 N/(m/s)²) and in F0 (kgf), and a map with a cell below
    idle fuelling and a cell where fuel falls with torque; JSON and HTML written."""
    from gsi_assess.pipeline import run_assessment

    tmp = tmp_path_factory.mktemp("warned")
    map_path, lines = _write_map(tmp, _map_lines(truth), edits=((1500, 40, 0.05), (2500, 100, 0.9)))

    def edit(v):
        v["road_load"]["f2_N_per_kmh2"] = 0.35
        v["road_load"]["f0_N"] = 15.3

    path = _dossier(tmp, registry, vehicle_edit=edit, model={"backend": "lookup", "file": map_path.name},
                    writers=("json", "html"))
    outcome = run_assessment(path, outdir=tmp / "OUT", registry=registry)
    return outcome, lines, (tmp / "OUT" / "report.html").read_text(encoding="utf-8")


def _warning(outcome, code):
    found = [w for w in outcome.result.warnings if w.code == code]
    assert len(found) == 1, [w.code for w in outcome.result.warnings]
    return found[0]


def test_a_drag_area_no_car_has_is_warned_with_the_figure_and_the_unit_slip(warned):
    w = _warning(warned[0], "ROAD_LOAD_DRAG_AREA")
    assert w.value == pytest.approx(2 * 0.35 * 3.6**2 / AIR_DENSITY, rel=1e-9)  # 7.63 m²
    assert w.field == "vehicle.road_load.f2_N_per_kmh2" and w.line is not None
    assert w.expected == [0.25, 5.0] and "7.63 m²" in w.message and "÷ 12.96" in w.message


def test_f0_in_kgf_is_warned_as_a_rolling_resistance_no_tyre_has(warned):
    w = _warning(warned[0], "ROAD_LOAD_ROLLING")
    assert w.value == pytest.approx(15.3 / (1454 * 9.80665), rel=1e-9)  # 0.00107
    assert "F0 looks like kgf" in w.message and w.field == "vehicle.road_load.f0_N"


def test_a_map_cell_below_idle_fuelling_is_warned_naming_file_and_line(warned):
    outcome, lines, _ = warned
    w = _warning(outcome, "MAP_CELL_BELOW_IDLE")
    assert w.file == "map.csv" and w.line == lines[0] and w.value == pytest.approx(0.05)
    assert "1500 rpm and 40 N·m" in w.message and "uses the idle fuelling there" in w.message


def test_fuel_falling_with_torque_is_warned_naming_the_line(warned):
    outcome, lines, _ = warned
    w = _warning(outcome, "MAP_FUEL_FALLS_WITH_TORQUE")
    # The edited cell at 2500 rpm, 100 N·m needs less fuel than the one at 95 N·m: the fall is into it.
    assert w.file == "map.csv" and w.line == lines[1] and "from 95 to 100 N·m at 2500 rpm" in w.message


def test_every_warning_is_on_the_report_cover_with_its_figure_and_in_full_on_the_verdict_page(warned):
    outcome, _, html = warned
    cover = html[html.index('<section class="cover">'):html.index("</section>")]
    verdict_page = html[html.index("<h2>Summary</h2>"):html.index("<h2>1. Vehicle")]
    assert "Caveats of this assessment" in cover
    assert len(outcome.result.warnings) >= 4
    for w in outcome.result.warnings:
        assert f"{w.code} {w.value:.3g}" in cover, w.code
        assert str(escape(w.message)) in verdict_page, w.code


def test_validate_prints_the_input_warnings(registry, truth, tmp_path, capsys):
    map_path, _ = _write_map(tmp_path, _map_lines(truth), edits=((1500, 40, 0.05),))
    path = _dossier(tmp_path, registry, model={"backend": "lookup", "file": map_path.name})
    assert main(["validate", str(path)]) == 0
    err = capsys.readouterr().err
    assert "gsi-assess: warning: [MAP_CELL_BELOW_IDLE]" in err


# ------------------------------------------------------------------ units in map files
def test_a_fuel_g_h_column_is_a_unit_mistake_not_a_missing_column(truth, registry, tmp_path, capsys):
    path = write_fuel_map(tmp_path / "map.csv", _map_lines(truth))
    text = path.read_text().splitlines()
    header = next(i for i, line in enumerate(text) if line.startswith("speed_rpm"))
    text[header] = "speed_rpm,torque_Nm,fuel_g_h"
    path.write_text("\n".join(text) + "\n")
    dossier = _dossier(tmp_path, registry, model={"backend": "lookup", "file": "map.csv"})
    assert main(["validate", str(dossier)]) == 2
    message = _one_line_error(capsys)
    assert f"map.csv:{header + 1}:" in message and "fuel_g_h" in message and "missing" not in message
    assert "is in a unit gsi-assess does not read" in message and "divide g/h by 3600" in message


def test_a_map_in_kg_s_is_refused(truth, registry, tmp_path, capsys):
    path, _ = _write_map(tmp_path, _map_lines(truth, scale=1e-3))
    dossier = _dossier(tmp_path, registry, model={"backend": "lookup", "file": path.name})
    assert main(["validate", str(dossier)]) == 2
    assert "looks like kg/s" in _one_line_error(capsys)


# ------------------------------------------------------------------ results
def test_co2_band_follows_the_eu_limit_value_lines():
    # Hand: N1, 175 + 0.093 (1429 − 1706) = 149.239 g/km; M1, 130 + 0.0457 (1429 − 1372) = 132.605 g/km.
    band, ref, line, _ = co2_band_g_km("N1", 1429.0)
    assert line == "N1" and ref == pytest.approx(149.239) and band == pytest.approx((0.4 * 149.239, 3 * 149.239))
    _, ref, line, _ = co2_band_g_km("M1", 1429.0)
    assert line == "M1" and ref == pytest.approx(132.6049)


def test_a_fuel_map_in_kg_h_read_as_g_s_is_outside_the_co2_band(truth, registry, tmp_path):
    from gsi_assess.pipeline import run_assessment

    path, _ = _write_map(tmp_path, _map_lines(truth, scale=3.6))  # kg/h values in the g/s column
    outcome = run_assessment(_dossier(tmp_path, registry, model={"backend": "lookup", "file": path.name}),
                             registry=registry, write=False)
    w = _warning(outcome, "CO2_OUTSIDE_BAND")
    std = outcome.result.cycles["nedc_automatic"].schedules["STD"]
    assert w.value == pytest.approx(max(s.co2_g_km["total"] for s in
                                        outcome.result.cycles["nedc_automatic"].schedules.values()))
    assert w.value > w.expected[1] and f"STD {std.co2_g_km['total']:.0f} g/km" in w.message
    assert "N1 vehicle of 1429 kg in running order" in w.message  # kerb 1354 + 75 kg


def test_fuel_too_low_for_the_wheel_work_is_impossible(truth, registry, tmp_path):
    from gsi_assess.pipeline import run_assessment

    path, _ = _write_map(tmp_path, _map_lines(truth, scale=1 / 3))
    outcome = run_assessment(_dossier(tmp_path, registry, model={"backend": "lookup", "file": path.name}),
                             registry=registry, write=False)
    w = _warning(outcome, "EFFICIENCY_IMPOSSIBLE")
    fields = outcome.artefacts["nedc_automatic"].fields
    # Independent: positive tractive work over fuel energy (43.1 MJ/kg), the highest over the schedules.
    work = float((np.maximum(fields.force_n, 0) * fields.speed_m_s)[fields.traction].sum() * fields.dt_s)
    best = max(work / (s.fuel_g["total"] / 1000 * 43.1e6)
               for s in outcome.result.cycles["nedc_automatic"].schedules.values())
    assert w.value == pytest.approx(best * 100, rel=1e-9) and w.value > 45


def test_the_examples_trigger_no_check(example_outcome):
    assert example_outcome.result.warnings == []
