"""The plugin-author kit (examples/plugins/): installed as a third party installs it — a wheel, not an
editable checkout — it runs the example dossier that uses one item of every kind of plugin.

The kit is built into a wheel once and installed into two folders (``pip install --target``); the
example dossier is run with each on ``PYTHONPATH``, in a child process, as a user would run it.
"""

from __future__ import annotations

import csv
import hashlib
import json
import os
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from gsi_assess.precision import round_floats

REPO = Path(__file__).resolve().parents[1]
KIT = REPO / "examples" / "plugins" / "gsi-assess-example-plugins"
KIT_PACKAGE = KIT / "gsi_assess_example_plugins"
DOSSIER = REPO / "examples" / "plugins" / "dossier.yaml"
DISTRIBUTION = "gsi-assess-example-plugins"

pytestmark = pytest.mark.installs

KIT_ITEMS = {
    ("vehicle", "example-car"), ("cycle", "hill_loop"), ("vehicle_model", "willans"),
    ("shift_strategy", "rpm_band"), ("search_strategy", "random_thresholds"), ("report_writer", "schedule_csv"),
    ("driver_model", "glance"),
}
"""One item of each of the seven kinds."""


@dataclass(frozen=True)
class KitRun:
    site: Path
    """Folder the wheel was installed into."""
    imported_from: Path
    """Where the child process imported the kit's package from."""
    out: Path
    process: subprocess.CompletedProcess

    def results(self) -> dict:
        return json.loads((self.out / "results.json").read_text(encoding="utf-8"))


def _pip(*args: str) -> None:
    subprocess.run([sys.executable, "-m", "pip", "--disable-pip-version-check", "-q", *args], check=True)


@pytest.fixture(scope="module")
def kit_runs(tmp_path_factory) -> list[KitRun]:
    """The example dossier run with the kit installed from its wheel into two different folders."""
    root = tmp_path_factory.mktemp("kit")
    _pip("wheel", "--no-deps", "-w", str(root / "wheel"), str(KIT))
    (wheel,) = (root / "wheel").glob("*.whl")
    runs = []
    for i, place in enumerate(("site-a", "elsewhere/deeper/site-b")):
        site = root / place
        _pip("install", "--no-deps", "--no-index", "--target", str(site), str(wheel))
        env = {**os.environ, "PYTHONPATH": str(site)}
        where = subprocess.run([sys.executable, "-c", "import gsi_assess_example_plugins as p; print(p.__file__)"],
                               env=env, capture_output=True, text=True, check=True).stdout.strip()
        out = root / f"out-{i}"
        process = subprocess.run([sys.executable, "-m", "gsi_assess", "run", str(DOSSIER), "-o", str(out), "-q"],
                                 env=env, capture_output=True, text=True)
        runs.append(KitRun(site, Path(where), out, process))
    return runs


@pytest.fixture(scope="module")
def results(kit_runs) -> dict:
    return kit_runs[0].results()


def test_the_kit_is_used_from_its_installed_wheel(kit_runs):
    for run in kit_runs:
        assert run.imported_from.is_relative_to(run.site), run.imported_from


def test_the_dossier_using_every_kind_runs(kit_runs):
    for run in kit_runs:
        assert run.process.returncode == 0, run.process.stderr
        assert "Traceback" not in run.process.stderr
        assert sorted(p.name for p in run.out.iterdir() if not p.name.startswith(".")) == [
            "report.html", "results.json", "schedules.csv"]


def test_results_name_the_kit_for_one_item_of_every_kind(results):
    used = {(p["kind"], p["name"]) for p in results["plugins"] if p["distribution"] == DISTRIBUTION}
    assert used == KIT_ITEMS


def test_the_search_result_block_is_carried_with_its_plugin(results):
    (block,) = results["search"]
    assert (block["strategy"], block["plugin"], block["distribution"]) == (
        "random_thresholds", "example_search", DISTRIBUTION)
    assert block["proposed"] == ["RND"]
    assert block["seed"] == 7 and block["samples"] == 300
    assert 0 < block["viable"] <= block["samples"]


def test_the_searched_schedule_is_simulated_on_every_cycle(results):
    best = results["search"][0]["best"]
    for key, cycle in results["cycles"].items():
        rnd = cycle["schedules"]["RND"]
        assert (rnd["origin"], rnd["strategy"]) == ("search", "speed_thresholds"), key
        assert rnd["parameters"]["upshift_kmh"] == best["upshift_kmh"], key
        assert rnd["meets_constraints"], key


def test_the_search_and_the_pipeline_agree_on_the_proposal_s_fuel(results):
    # The search evaluated its schedules itself; the pipeline simulated the proposal again through the
    # shift-strategy registry. Same gears, same physics: the same fuel to results.json's 0.001 g.
    best = results["search"][0]["best"]
    searched = results["search"][0]["cycle"]
    assert results["cycles"][searched]["schedules"]["RND"]["fuel_g"] == best["fuel_g"]


def test_the_report_shows_the_searched_schedule_on_every_cycle(kit_runs, results):
    html = (kit_runs[0].out / "report.html").read_text(encoding="utf-8")
    sections = re.split(r"<h2>4\.\d+\. Simulated results: ", html)[1:]
    assert [s.split("</h2>", 1)[0] for s in sections] == list(results["cycles"])
    for section, (key, cycle) in zip(sections, results["cycles"].items()):
        fuel_table = re.search(r"<table>.*?</table>", section.split("<h2>", 1)[0], flags=re.S).group(0)
        row = re.search(r"<tr><td>RND</td>(.*?)</tr>", fuel_table, flags=re.S)
        assert row is not None, key
        fuel = cycle["schedules"]["RND"]["fuel_g"]
        expected = [f"{fuel[phase['name']]:.1f}" for phase in cycle["phases"]] + [f"{fuel['total']:.1f}"]
        assert re.findall(r'<td class="num">([-0-9.]+)', row.group(1))[:len(expected)] == expected, key


def test_the_csv_writer_gives_the_numbers_of_results_json(kit_runs, results):
    with (kit_runs[0].out / "schedules.csv").open(encoding="utf-8", newline="") as handle:
        rows = list(csv.DictReader(handle))
    expected = [(c, s) for c, cycle in results["cycles"].items() for s in cycle["schedules"]]
    assert [(r["cycle"], r["schedule"]) for r in rows] == expected
    for row in rows:
        schedule = results["cycles"][row["cycle"]]["schedules"][row["schedule"]]
        assert (row["origin"], row["strategy"]) == (schedule["origin"], schedule["strategy"])
        assert row["meets_constraints"] == ("yes" if schedule["meets_constraints"] else "no")
        for column in ("fuel_g", "fuel_l_per_100km", "co2_g_km", "saving_pct", "co2_saving_g_km"):
            # Rounded as results.json rounds a field of that name: then equal, number for number.
            assert round_floats({column: float(row[column])})[column] == schedule[column]["total"], column
        post = round_floats({"min_post_upshift_rpm": float(row["min_post_upshift_rpm"])})
        assert post["min_post_upshift_rpm"] == schedule["min_post_upshift_rpm"]


def test_results_are_byte_identical_wherever_the_kit_is_installed(kit_runs):
    first, second = ((run.out / "results.json").read_bytes() for run in kit_runs)
    assert first == second


def test_results_name_no_install_location(kit_runs):
    for run in kit_runs:
        text = (run.out / "results.json").read_text(encoding="utf-8")
        assert str(run.site) not in text
        assert str(run.site.parent) not in text


def test_the_kit_s_data_files_are_recorded_by_package_path_and_sha256(results):
    recorded = {i["path"]: i for i in results["inputs"] if i["package"] == "gsi_assess_example_plugins"}
    assert sorted(recorded) == ["data/fuel_map.csv", "data/hill_loop.csv"]
    for path, entry in recorded.items():
        assert entry["sha256"] == hashlib.sha256((KIT_PACKAGE / path).read_bytes()).hexdigest()


def test_the_rpm_band_schedule_never_lands_below_its_downshift_speed(results):
    # rpm_band shifts up only when the next gear keeps the engine at downshift_rpm (1100) or above.
    for key, cycle in results["cycles"].items():
        assert cycle["schedules"]["RPM"]["min_post_upshift_rpm"] >= 1100.0, key


def test_the_hill_loop_is_the_distance_of_its_waypoints(results):
    # Independent computation: the trapezoidal integral of the waypoints themselves (the 1 Hz trace
    # interpolates them linearly between whole seconds, so the two are equal to rounding).
    lines = [l for l in (KIT_PACKAGE / "data" / "hill_loop.csv").read_text().splitlines() if not l.startswith("#")]
    waypoints = np.array([[float(x) for x in l.split(",")] for l in lines[1:]])
    distance_km = np.trapezoid(waypoints[:, 1] / 3.6, waypoints[:, 0]) / 1000.0
    cycle = results["cycles"]["hill_loop"]
    assert cycle["distance_km"] == pytest.approx(distance_km, abs=1e-6)
    assert [(p["name"], p["kind"]) for p in cycle["phases"]] == [("urban", "urban"), ("rural", "rural")]


def test_the_willans_backend_gives_the_hand_computed_fuel_rate(monkeypatch):
    # Independent computation at 2000 rpm and 92 N·m net (100 N·m brake at η_dl 0.92), with the
    # dossier's figures: FMEP 0.9 + 2 × 0.2 = 1.3 bar; friction torque 1.3e5 Pa × 1.896e-3 m³ / (4π)
    # = 19.614 N·m; indicated power 209.440 rad/s × 119.614 N·m = 25 052 W; plus 500 W of accessories,
    # over 0.44 × 42.937 MJ/kg: 1.35251 g/s (a brake-specific 232 g/kWh, in the range of the measured map).
    monkeypatch.syspath_prepend(str(KIT))
    import yaml

    from gsi_assess.dossier import VehicleSection
    from gsi_assess_example_plugins.backend import WillansModel, WillansParams

    section = yaml.safe_load((KIT_PACKAGE / "example_car.yaml").read_text(encoding="utf-8"))["vehicle"]
    params = WillansParams(backend="willans", displacement_l=1.896, indicated_efficiency=0.44, fmep_bar=0.9,
                           fmep_bar_per_1000rpm=0.2, accessory_power_W=500.0, driveline_efficiency=0.92,
                           lower_heating_value_MJ_kg=42.937)
    model = WillansModel(params, VehicleSection.model_validate(section).to_vehicle())
    rate = model.engine_fuel_rate_kg_s(np.array([2000 * 2 * np.pi / 60]), np.array([92.0]))
    assert rate[0] * 1000.0 == pytest.approx(1.35251, rel=1e-5)


def test_listing_the_plugins_with_the_kit_installed_imports_no_numpy(kit_runs):
    # Hooks run whenever the registry is built: the kit imports numpy only where it computes.
    probe = ("import sys; from gsi_assess.cli import main; main(['plugins']); "
             "print('LOADED=' + ','.join(m for m in ('numpy', 'gsi_assess_example_plugins.search') if m in sys.modules))")
    env = {**os.environ, "PYTHONPATH": str(kit_runs[0].site)}
    out = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, text=True, check=True).stdout
    assert "random_thresholds" in out
    assert out.strip().splitlines()[-1] == "LOADED=gsi_assess_example_plugins.search"


def test_the_kit_passes_the_conformance_check(kit_runs):
    # As a plugin author runs it: the one-line check of docs/plugins.md, on the installed wheel, with the
    # example dossier (computed twice: byte-identical, no absolute path).
    code = ("from gsi_assess.testing import check_plugin; "
            f"report = check_plugin({DISTRIBUTION!r}, dossiers=[{str(DOSSIER)!r}]); print(report)")
    env = {**os.environ, "PYTHONPATH": str(kit_runs[0].site)}
    process = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert process.returncode == 0, process.stdout + process.stderr
    assert "7 item(s) checked, 0 problem(s)" in process.stdout
