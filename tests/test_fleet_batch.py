"""``gsi-assess batch`` on a small fleet and an in-process Dask cluster: summary, failures, re-runs, outputs."""

from __future__ import annotations

import importlib.util
import json
import math
import shutil
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]


def make_fleet_module():
    spec = importlib.util.spec_from_file_location("make_fleet_for_tests", REPO / "examples" / "fleet" / "make_fleet.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def small_fleet(folder: Path, count: int = 3, *, writers=("json",), broken: bool = False) -> Path:
    """``count`` light variants (no search; json writer only unless told) and their fleet file."""
    mf = make_fleet_module()
    fleet = mf.write_fleet(folder, count=count, seed=7, search=False)
    doc = yaml.safe_load(fleet.read_text(encoding="utf-8"))
    for entry in doc["dossiers"]:
        path = folder / entry["dossier"]
        d = yaml.safe_load(path.read_text(encoding="utf-8"))
        d["outputs"] = {"writers": list(writers)}
        path.write_text(yaml.safe_dump(d, sort_keys=False), encoding="utf-8")
    if broken:
        bad = folder / "dossiers" / "broken.yaml"
        d = yaml.safe_load((folder / doc["dossiers"][0]["dossier"]).read_text(encoding="utf-8"))
        d["vehicle"]["test_mass_kg"] = -1.0
        bad.write_text(yaml.safe_dump(d, sort_keys=False), encoding="utf-8")
        doc["dossiers"].insert(1, {"dossier": "dossiers/broken.yaml", "registrations": 999, "id": "broken"})
        fleet.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return fleet


@pytest.fixture(scope="module")
def client():
    from gsi_assess.fleet.cluster import dask_client

    with dask_client(workers=1, processes=False, threads_per_worker=2) as c:
        yield c


@pytest.fixture(scope="module")
def fleet_run(tmp_path_factory, client):
    """A fleet of 3 variants and one broken dossier, run once."""
    from gsi_assess.fleet import run_batch

    root = tmp_path_factory.mktemp("fleet")
    fleet = small_fleet(root / "in", 3, broken=True)
    outcome = run_batch([fleet], outdir=root / "out", client=client, progress=None)
    return fleet, outcome


def test_summary_equals_single_runs_vehicle_for_vehicle(fleet_run, registry):
    from gsi_assess.pipeline import run_assessment

    fleet, outcome = fleet_run
    doc = yaml.safe_load(fleet.read_text(encoding="utf-8"))
    rows = {r["dossier"]: r for r in outcome.summary.rows}
    checked = without = 0
    for entry in doc["dossiers"]:
        if entry["id"] == "broken":
            continue
        single = run_assessment(fleet.parent / entry["dossier"], registry=registry, write=False).result
        row = rows[entry["id"]]
        cycle = single.cycles["nedc_automatic"]
        base = cycle.schedules[single.baseline]
        assert row["status"] == "ok" and row["cycle"] == "nedc_automatic"
        assert row["registrations"] == entry["registrations"]
        assert row["vehicle"] == entry["vehicle"] and row["variant"] == entry["variant"]
        assert row["baseline"] == single.baseline and row["gsi_schedule"] == single.gsi_schedule
        assert row["baseline_fuel_g"] == base.fuel_g["total"]
        assert row["baseline_l_per_100km"] == base.fuel_l_per_100km["total"]
        assert row["baseline_co2_g_km"] == base.co2_g_km["total"]
        assert row["measured_significant"] is None  # no measurements in these dossiers
        if single.gsi_schedule is None:  # no schedule meets the constraints
            assert row["gsi_fuel_g"] is None and row["co2_saving_g_km"] is None
            without += 1
        else:
            gsi = cycle.schedules[single.gsi_schedule]
            assert row["gsi_fuel_g"] == gsi.fuel_g["total"]
            assert row["gsi_l_per_100km"] == gsi.fuel_l_per_100km["total"]
            assert row["gsi_co2_g_km"] == gsi.co2_g_km["total"]
            assert row["saving_pct"] == gsi.saving_pct["total"]
            assert row["co2_saving_g_km"] == gsi.co2_saving_g_km["total"]
            assert row["gsi_meets_constraints"] is True
        checked += 1
    assert checked == 3
    assert without == 3 - outcome.summary.stats[0].with_gsi


def test_broken_dossier_is_reported_and_the_others_complete(fleet_run):
    _, outcome = fleet_run
    statuses = {d.item.key: d.status for d in outcome.dossiers}
    assert statuses == {"v001": "ran", "broken": "failed", "v002": "ran", "v003": "ran"}
    broken = next(d for d in outcome.dossiers if d.status == "failed")
    assert broken.error_kind == "user"
    assert "vehicle.test_mass_kg" in broken.error and "greater than 0" in broken.error
    assert not outcome.ok
    row = next(r for r in outcome.summary.rows if r["dossier"] == "broken")
    assert row["status"] == "failed" and row["error"] == broken.error and row["registrations"] == 999
    assert outcome.summary.failures[0]["dossier"] == "broken"
    assert not (outcome.outdir / "dossiers" / "broken" / "fleet-manifest.json").exists()


def test_weighted_mean_and_share_of_target(fleet_run):
    _, outcome = fleet_run
    ok = [r for r in outcome.summary.rows if r["status"] == "ok"]
    expected = math.fsum(r["registrations"] * (r["co2_saving_g_km"] or 0.0) for r in ok) \
        / sum(r["registrations"] for r in ok)
    stats = outcome.summary.stats[0]
    assert stats.weighted_co2_saving_g_km == pytest.approx(expected, rel=1e-12)
    assert stats.share_of_target_pct == pytest.approx(expected / 10.0 * 100.0, rel=1e-12)
    assert stats.variants == 3 and stats.registrations == sum(r["registrations"] for r in ok)
    assert outcome.summary.failed_registrations == 999


def test_fleet_outputs_csv_parquet_html_and_no_staging_left(fleet_run):
    import pandas as pd

    _, outcome = fleet_run
    out = outcome.outdir
    names = sorted(p.name for p in out.iterdir())
    assert names == [".gsi-assess-outputs.json", "dossiers", "fleet-batch.json", "fleet-report.html",
                     "fleet-summary.csv", "fleet-summary.parquet"]
    csv = pd.read_csv(out / "fleet-summary.csv")
    parquet = pd.read_parquet(out / "fleet-summary.parquet")
    assert list(csv["dossier"]) == ["v001", "broken", "v002", "v003"]
    assert list(parquet.columns) == list(csv.columns)
    ok = parquet[parquet["status"] == "ok"]
    frame = outcome.summary.dataframe()
    pd.testing.assert_series_equal(ok["co2_saving_g_km"].reset_index(drop=True),
                                   frame[frame["status"] == "ok"]["co2_saving_g_km"].reset_index(drop=True))
    pd.testing.assert_series_equal(csv.loc[csv["status"] == "ok", "baseline_fuel_g"].reset_index(drop=True),
                                   ok["baseline_fuel_g"].reset_index(drop=True))  # CSV keeps full precision
    assert parquet["measured_significant"].isna().all()
    html = (out / "fleet-report.html").read_text(encoding="utf-8")
    stats = outcome.summary.stats[0]
    assert "<svg" in html and "Annex A" in html and "Regulation (EC) No 443/2009" in html
    assert f"{stats.weighted_co2_saving_g_km:.2f}" in html
    assert "broken" in html and "vehicle.test_mass_kg" in html
    record = json.loads((out / "fleet-batch.json").read_text(encoding="utf-8"))
    assert record["counts"] == {"ran": 3, "skipped": 0, "failed": 1}
    for key in ("v001", "v002", "v003"):
        folder = out / "dossiers" / key
        assert sorted(p.name for p in folder.iterdir()) == [".gsi-assess-outputs.json", "fleet-manifest.json",
                                                            "results.json"]


def test_fleet_html_is_deterministic_and_has_a_pdf_mode(fleet_run):
    from gsi_assess.fleet import render_fleet_html

    _, outcome = fleet_run
    first = render_fleet_html(outcome.summary)
    assert first == render_fleet_html(outcome.summary)
    assert first == (outcome.outdir / "fleet-report.html").read_text(encoding="utf-8")
    pdf_html = render_fleet_html(outcome.summary, for_pdf=True)
    assert "@page :first" in pdf_html and "@page :first" not in first


def test_rerun_skips_unchanged_and_reruns_changed(tmp_path, client):
    from gsi_assess.fleet import run_batch

    fleet = small_fleet(tmp_path / "in", 3)
    out = tmp_path / "out"
    first = run_batch([fleet], outdir=out, client=client, progress=None)
    assert [d.status for d in first.dossiers] == ["ran"] * 3

    again = run_batch([fleet], outdir=out, client=client, progress=None)
    assert [d.status for d in again.dossiers] == ["skipped"] * 3
    assert again.summary.rows == first.summary.rows

    changed = tmp_path / "in" / "dossiers" / "v002.yaml"
    changed.write_text(changed.read_text(encoding="utf-8").replace("hz: 10", "hz: 5"), encoding="utf-8")
    (out / "dossiers" / "v003" / "results.json").unlink()  # an output that went missing
    third = run_batch([fleet], outdir=out, client=client, progress=None)
    assert [d.status for d in third.dossiers] == ["skipped", "ran", "ran"]
    assert third.dossiers[1].reason == "the dossier changed"
    assert third.dossiers[2].reason == "output results.json is missing or changed"
    assert third.summary.rows[0] == first.summary.rows[0]
    assert third.summary.rows[1]["baseline_fuel_g"] != first.summary.rows[1]["baseline_fuel_g"]

    forced = run_batch([fleet], outdir=out, client=client, progress=None, force=True)
    assert [d.status for d in forced.dossiers] == ["ran"] * 3


def test_rerun_also_notices_a_changed_input_file_and_tool_version(tmp_path, client, monkeypatch):
    from gsi_assess.fleet import manifest, run_batch

    fleet = small_fleet(tmp_path / "in", 1)
    dossier = tmp_path / "in" / "dossiers" / "v001.yaml"
    d = yaml.safe_load(dossier.read_text(encoding="utf-8"))
    model = d.pop("model")
    model.pop("backend")
    (dossier.parent / "model.yaml").write_text(yaml.safe_dump(model), encoding="utf-8")
    d["model"] = {"backend": "quadratic", "file": "model.yaml"}
    dossier.write_text(yaml.safe_dump(d, sort_keys=False), encoding="utf-8")
    out = tmp_path / "out"
    assert run_batch([fleet], outdir=out, client=client, progress=None).ok
    m = manifest.read_manifest(out / "dossiers" / "v001")
    assert [i["role"] for i in m["inputs"]] == ["dossier", "model.file"]
    assert manifest.why_stale(dossier, out / "dossiers" / "v001") is None

    (dossier.parent / "model.yaml").write_text(yaml.safe_dump({**model, "source": "changed"}), encoding="utf-8")
    assert manifest.why_stale(dossier, out / "dossiers" / "v001") == "input model.yaml changed"
    run_batch([fleet], outdir=out, client=client, progress=None)
    assert manifest.why_stale(dossier, out / "dossiers" / "v001") is None
    monkeypatch.setattr(manifest, "__version__", "99.0")
    assert "gsi-assess" in manifest.why_stale(dossier, out / "dossiers" / "v001")


def test_internal_errors_are_recorded_not_raised(tmp_path, monkeypatch):
    import gsi_assess.pipeline
    from gsi_assess.fleet.tasks import DossierTask, assess_dossier

    def boom(*args, **kwargs):
        raise RuntimeError("kaput")

    monkeypatch.setattr(gsi_assess.pipeline, "run_assessment", boom)
    report = assess_dossier(DossierTask(key="x", dossier=str(tmp_path / "x.yaml"), outdir=str(tmp_path / "o"),
                                        isolated=False))  # in this process, where the monkeypatch holds
    assert report["status"] == "failed" and report["error_kind"] == "internal"
    assert report["error"] == "internal error: RuntimeError: kaput"
    assert "Traceback" in report["traceback"]


def test_files_mode_counts_each_variant_once(tmp_path, client):
    from gsi_assess.fleet import run_batch

    small_fleet(tmp_path / "in", 2)
    outcome = run_batch([tmp_path / "in" / "dossiers"], outdir=tmp_path / "out", client=client, progress=None)
    assert not outcome.summary.weighted
    rows = outcome.summary.rows
    assert [r["registrations"] for r in rows] == [None, None]
    assert rows[0]["vehicle"] == "Citroen Berlingo" and "FD" in rows[0]["variant"]
    mean = ((rows[0]["co2_saving_g_km"] or 0.0) + (rows[1]["co2_saving_g_km"] or 0.0)) / 2
    assert outcome.summary.stats[0].weighted_co2_saving_g_km == pytest.approx(mean, rel=1e-12)


def test_summary_rows_read_measurements_where_present():
    from gsi_assess.fleet.tasks import summary_rows

    schedule = {"fuel_g": {"total": 400.0}, "fuel_l_per_100km": {"total": 4.5}, "co2_g_km": {"total": 120.0},
                "saving_pct": {"total": 3.0}, "co2_saving_g_km": {"total": 3.7}, "meets_constraints": True}
    base = {**schedule, "saving_pct": {"total": 0.0}, "co2_saving_g_km": {"total": 0.0}}
    result = {"baseline": "STD", "gsi_schedule": "C",
              "cycles": {"nedc_automatic": {"baseline": "STD", "start": "hot",
                                            "schedules": {"STD": base, "C": schedule}}}}
    [row] = summary_rows(result)
    assert row["measured_significant"] is None and row["gsi_fuel_g"] == 400.0
    result["measurements"] = {"hot": {"total": {"C": {"saving_pct": 2.5, "p_value": 0.01, "significant": True}}}}
    [row] = summary_rows(result)
    assert (row["measured_saving_pct"], row["measured_p_value"], row["measured_significant"]) == (2.5, 0.01, True)
    result["gsi_schedule"] = None
    [row] = summary_rows(result)
    assert row["gsi_schedule"] is None and row["co2_saving_g_km"] is None and row["baseline_co2_g_km"] == 120.0


def _batch_on_one_in_process_worker(monkeypatch) -> None:
    """Make the batch command run on one in-process Dask worker (keeps a CLI test fast)."""
    from gsi_assess.fleet import batch

    real = batch.run_batch

    def in_process(*args, **kwargs):
        from gsi_assess.fleet.cluster import dask_client

        with dask_client(workers=1, processes=False) as c:
            return real(*args, client=c, **{k: v for k, v in kwargs.items() if k not in ("scheduler", "workers")})

    monkeypatch.setattr(batch, "run_batch", in_process)


def test_cli_batch_exit_codes(tmp_path, monkeypatch, capsys):
    import gsi_assess.cli as cli

    fleet = small_fleet(tmp_path / "in", 1, broken=True)
    _batch_on_one_in_process_worker(monkeypatch)
    assert cli.main(["batch", str(fleet), "-o", str(tmp_path / "out"), "--verbose"]) == 4
    captured = capsys.readouterr()
    assert "FAILED broken" in captured.err and "batch: [" in captured.err
    assert "1 ran, 0 up to date, 1 failed" in captured.out


def test_a_member_file_refused_for_what_it_is_fails_alone_and_the_batch_exits_4(tmp_path, monkeypatch, capsys):
    """An oversized member and a FIFO member fail with their reasons, never run; the good one completes."""
    import os

    import gsi_assess.cli as cli
    from gsi_assess.limits import DEFAULT

    fleet = small_fleet(tmp_path / "in", 1)
    doc = yaml.safe_load(fleet.read_text(encoding="utf-8"))
    folder = fleet.parent / "dossiers"
    good = (fleet.parent / doc["dossiers"][0]["dossier"]).read_text(encoding="utf-8")
    # A valid dossier padded with a comment to one byte above yaml_file_bytes (refused before it is read).
    padding = DEFAULT.yaml_file_bytes + 1 - len(good.encode()) - 3
    (folder / "big.yaml").write_text(good + "\n# " + "x" * padding, encoding="utf-8")
    assert (folder / "big.yaml").stat().st_size == DEFAULT.yaml_file_bytes + 1
    os.mkfifo(folder / "pipe.yaml")  # reading it would block for ever
    doc["dossiers"] += [{"dossier": "dossiers/big.yaml", "registrations": 50, "id": "big"},
                        {"dossier": "dossiers/pipe.yaml", "registrations": 60, "id": "pipe"}]
    fleet.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    _batch_on_one_in_process_worker(monkeypatch)
    out = tmp_path / "out"

    assert cli.main(["batch", str(fleet), "-o", str(out), "--quiet"]) == 4

    captured = capsys.readouterr()
    assert "Traceback" not in captured.err + captured.out
    assert "FAILED big" in captured.err and "FAILED pipe" in captured.err
    assert "1 ran, 0 up to date, 2 failed" in captured.out
    record = {d["key"]: d for d in json.loads((out / "fleet-batch.json").read_text(encoding="utf-8"))["dossiers"]}
    assert {k: r["status"] for k, r in record.items()} == {"v001": "ran", "big": "failed", "pipe": "failed"}
    assert (out / "dossiers" / "v001" / "results.json").is_file()
    assert (out / "dossiers" / "v001" / "fleet-manifest.json").is_file()
    big, pipe = record["big"], record["pipe"]
    assert "dossiers[1].dossier" in big["error"] and "above the limit yaml_file_bytes" in big["error"]
    assert "dossiers[2].dossier" in pipe["error"] and "FIFO" in pipe["error"]
    assert big["error_kind"] == pipe["error_kind"] == "user" and big["traceback"] is None
    assert not (out / "dossiers" / "big").exists() and not (out / "dossiers" / "pipe").exists()  # never run
    import csv

    with (out / "fleet-summary.csv").open(encoding="utf-8", newline="") as fh:
        rows = {r["dossier"]: r for r in csv.DictReader(fh)}
    assert rows["v001"]["status"] == "ok" and rows["v001"]["baseline_co2_g_km"]
    assert (rows["big"]["status"], rows["big"]["error"], rows["big"]["registrations"]) == ("failed", big["error"], "50")
    assert (rows["pipe"]["status"], rows["pipe"]["error"]) == ("failed", pipe["error"])


def test_a_member_refused_on_a_rerun_leaves_no_manifest_that_would_skip_it_later(tmp_path, client):
    import os

    from gsi_assess.fleet import run_batch

    fleet = small_fleet(tmp_path / "in", 1)
    dossier = fleet.parent / "dossiers" / "v001.yaml"
    assert run_batch([fleet], outdir=tmp_path / "out", client=client, progress=None).ok
    manifest = tmp_path / "out" / "dossiers" / "v001" / "fleet-manifest.json"
    assert manifest.is_file()
    kept = tmp_path / "v001.yaml"
    dossier.rename(kept)
    os.mkfifo(dossier)
    second = run_batch([fleet], outdir=tmp_path / "out", client=client, progress=None)
    assert [(d.status, d.error_kind) for d in second.dossiers] == [("failed", "user")]
    assert "FIFO" in second.dossiers[0].error and not manifest.exists()
    dossier.unlink()
    kept.rename(dossier)
    third = run_batch([fleet], outdir=tmp_path / "out", client=client, progress=None)
    assert [(d.status, d.reason) for d in third.dossiers] == [("ran", "no manifest from an earlier run")]


def test_fleet_report_goes_through_the_pdf_renderer(fleet_run, tmp_path):
    """The hook for a signed fleet report: render_fleet_html(for_pdf=True) → signing.pdf.render_pdf."""
    import datetime as dt

    from gsi_assess.fleet import render_fleet_html
    from gsi_assess.signing.pdf import render_pdf

    _, outcome = fleet_run
    html = render_fleet_html(outcome.summary, for_pdf=True)
    csv = (outcome.outdir / "fleet-summary.csv").read_bytes()
    pdf = render_pdf(html, base_url=str(tmp_path), attachments=[("fleet-summary.csv", csv, "fleet summary")],
                     fixed_time=dt.datetime(2026, 12, 12, tzinfo=dt.timezone.utc))
    assert pdf.startswith(b"%PDF")


def _outcome(item, status, rows=(), error=None):
    from gsi_assess.fleet.batch import DossierOutcome

    return DossierOutcome(item=item, status=status, outdir=Path("/nowhere"), rows=list(rows), error=error,
                          identity={"vehicle": "Van", "variant": "", "report_number": "R"})


def _row(saving, gsi="C"):
    return {"cycle": "nedc_automatic", "baseline": "STD", "gsi_schedule": gsi, "baseline_fuel_g": 400.0,
            "gsi_fuel_g": None if gsi is None else 390.0, "baseline_l_per_100km": 4.5,
            "gsi_l_per_100km": None if gsi is None else 4.4, "baseline_co2_g_km": 120.0,
            "gsi_co2_g_km": None if gsi is None else 120.0 - saving, "saving_pct": None if gsi is None else 2.0,
            "co2_saving_g_km": None if gsi is None else saving, "gsi_meets_constraints": None if gsi is None else True,
            "measured_saving_pct": None, "measured_p_value": None, "measured_significant": None}


def test_fleet_report_edge_cases_render(tmp_path):
    """All failed; registrations adding up to 0; a variant without GSI schedule."""
    from gsi_assess.fleet import render_fleet_html
    from gsi_assess.fleet.batch import build_summary, write_fleet_outputs
    from gsi_assess.fleet.fleetfile import BatchInput, BatchItem, FleetFile

    fleet = FleetFile.model_validate({"format": "gsi-assess-fleet", "format_version": 1,
                                      "dossiers": [{"dossier": "a.yaml", "registrations": 0}]})
    a = BatchItem(key="a", dossier=tmp_path / "a.yaml", registrations=0)
    b = BatchItem(key="b", dossier=tmp_path / "b.yaml", registrations=0)
    batch = BatchInput(items=[a, b], fleet=fleet, source=tmp_path / "fleet.yaml", ignored=[])

    failed = build_summary(batch, [_outcome(a, "failed", error="x: bad"), _outcome(b, "failed", error="y: bad")])
    assert failed.stats == [] and len(failed.failures) == 2
    assert "No dossier could be assessed" in render_fleet_html(failed)
    files = write_fleet_outputs(failed, tmp_path / "out")
    assert [f.name for f in files] == ["fleet-summary.csv", "fleet-summary.parquet", "fleet-report.html"]

    zero = build_summary(batch, [_outcome(a, "ran", [_row(4.0)]), _outcome(b, "ran", [_row(0.0, gsi=None)])])
    stats = zero.stats[0]
    assert stats.weighted_co2_saving_g_km is None and stats.share_of_target_pct is None
    assert stats.with_gsi == 1 and stats.min_co2_saving_g_km == 0.0 and stats.max_co2_saving_g_km == 4.0
    assert "add up to 0" in render_fleet_html(zero)

    weighted = build_summary(batch, [_outcome(BatchItem(key="a", dossier=a.dossier, registrations=3), "ran",
                                              [_row(4.0)]),
                                     _outcome(BatchItem(key="b", dossier=b.dossier, registrations=1), "ran",
                                              [_row(0.0, gsi=None)])])
    assert weighted.stats[0].weighted_co2_saving_g_km == pytest.approx(3.0)  # (3 × 4 + 1 × 0) / 4
    html = render_fleet_html(weighted)
    assert "1 variant(s) have no schedule that meets" in html


def test_fleet_report_is_signed_when_the_fleet_file_asks(tmp_path, client):
    from gsi_assess.fleet import run_batch
    from gsi_assess.settings import test_pki_settings
    from gsi_assess.signing.verify import extract_attachments, verify_pdf

    fleet = small_fleet(tmp_path / "in", 2)
    doc = yaml.safe_load(fleet.read_text(encoding="utf-8"))
    doc["signed_pdf"] = True
    fleet.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    settings = test_pki_settings(tmp_path / "authority-pki")
    outcome = run_batch([fleet], outdir=tmp_path / "out", client=client, progress=None, settings=settings)
    pdf = tmp_path / "out" / "fleet-report.pdf"
    assert outcome.ok and pdf.is_file()
    report = verify_pdf(pdf, trust_roots=[tmp_path / "authority-pki" / "root.pem"])
    assert report.ok, report.problems
    files = extract_attachments(pdf.read_bytes())
    assert fleet.name in files and "fleet-summary.csv" in files


def test_the_signature_block_of_a_signed_fleet_report_covers_no_text(tmp_path, client):
    from gsi_assess.fleet import run_batch
    from gsi_assess.settings import test_pki_settings
    from pdf_pages import words_under_the_signature

    if shutil.which("pdftotext") is None:
        pytest.skip("poppler's pdftotext is not installed (apt-get install poppler-utils)")
    fleet = small_fleet(tmp_path / "in", 2)
    doc = yaml.safe_load(fleet.read_text(encoding="utf-8"))
    doc["signed_pdf"] = True
    fleet.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    outcome = run_batch([fleet], outdir=tmp_path / "out", client=client, progress=None,
                        settings=test_pki_settings(tmp_path / "authority-pki"))
    assert outcome.ok
    page, covered, read = words_under_the_signature(tmp_path / "out" / "fleet-report.pdf", tmp_path)
    assert read > 30  # the first page's text was read
    assert covered == [], f"the signature block on page {page} covers {covered}"


def test_a_signed_fleet_report_without_a_configured_key_is_refused_before_any_work(tmp_path, client):
    from gsi_assess.errors import UserError
    from gsi_assess.fleet import run_batch

    fleet = small_fleet(tmp_path / "in", 1)
    doc = yaml.safe_load(fleet.read_text(encoding="utf-8"))
    doc["signed_pdf"] = True
    fleet.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    with pytest.raises(UserError, match="signed_pdf.*no signing key is configured"):
        run_batch([fleet], outdir=tmp_path / "out", client=client, progress=None)
    assert not (tmp_path / "out").exists()


def test_a_fleet_file_cannot_name_the_signing_key(tmp_path, client):
    from gsi_assess.errors import UserError
    from gsi_assess.fleet import run_batch

    fleet = small_fleet(tmp_path / "in", 1)
    doc = yaml.safe_load(fleet.read_text(encoding="utf-8"))
    doc["signing"] = {"test_pki": str(tmp_path / "planted")}
    fleet.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    with pytest.raises(UserError, match="`signing` is not accepted") as info:
        run_batch([fleet], outdir=tmp_path / "out", client=client, progress=None)
    assert info.value.field == "signing" and info.value.line is not None
    assert not (tmp_path / "planted").exists() and not (tmp_path / "out").exists()
