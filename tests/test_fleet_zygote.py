"""The dossiers of a batch are forked from a pre-imported process: each child fresh, limited and without the
batch's environment, as a process of its own would be."""

from __future__ import annotations

import json
import os
import time

import pytest

from gsi_assess.fleet import forked
from gsi_assess.fleet.isolation import clean_environment, run_isolated
from gsi_assess.fleet.tasks import DossierTask

pytestmark = pytest.mark.skipif(not forked.available(), reason="this system has no fork, pidfd or descriptor passing")


@pytest.fixture(scope="module")
def started():
    return forked.shared(clean_environment())


def _child_status(pid: int) -> dict[str, str]:
    with open(f"/proc/{pid}/status", encoding="utf-8") as handle:
        return dict(line.rstrip("\n").split(":\t", 1) for line in handle if ":\t" in line)


def test_the_zygote_runs_with_the_clean_environment_only(started, monkeypatch):
    monkeypatch.setenv("SOME_SERVICE_API_TOKEN", "planted-token-9c1d")
    with open(f"/proc/{started.process.pid}/environ", "rb") as handle:
        environ = handle.read()
    assert b"planted-token-9c1d" not in environ
    assert {k.encode() for k in clean_environment()} == {e.split(b"=", 1)[0] for e in environ.split(b"\0") if e}


def test_a_forked_child_leads_its_own_session_under_its_memory_limit(started):
    child = started.fork(512)
    try:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:  # the child sets both right after the fork
            with open(f"/proc/{child.pid}/limits", encoding="utf-8") as handle:
                line = next(x for x in handle if x.startswith("Max address space"))
            if str(512 * 2**20) in line and os.getsid(child.pid) == child.pid:
                break
            time.sleep(0.01)
        assert str(512 * 2**20) in line
        assert os.getsid(child.pid) == child.pid  # killpg(pid) stops everything the dossier started
        assert _child_status(child.pid)["PPid"] == str(started.process.pid)
    finally:
        out = child.communicate(json.dumps({"task": {"key": "k", "dossier": "/nonexistent/d.yaml",
                                                     "outdir": "/nonexistent/out"}}), time.perf_counter() + 60,
                                time.perf_counter)
    assert child.exit_status() == 0
    assert json.loads(out.strip().splitlines()[-1])["error_kind"] == "user"


def test_each_dossier_gets_a_new_child_of_the_same_zygote(started, tmp_path):
    task = DossierTask("k", str(tmp_path / "missing.yaml"), str(tmp_path / "out"))
    first = run_isolated(task, seconds=60, memory_mb=1024)
    again = run_isolated(task, seconds=60, memory_mb=1024)
    assert first["status"] == again["status"] == "failed" and "dossier not found" in first["error"]
    assert forked.shared(clean_environment()) is started and started.alive()


def test_without_a_zygote_the_dossier_runs_in_a_process_started_for_it(tmp_path, monkeypatch):
    monkeypatch.setattr(forked, "available", lambda: False)
    report = run_isolated(DossierTask("k", str(tmp_path / "missing.yaml"), str(tmp_path / "out")), seconds=120,
                          memory_mb=1024)
    assert report["status"] == "failed" and "dossier not found" in report["error"]


def _decoy_package(folder, sentinel):
    """A ``gsi_assess`` package in ``folder`` whose every module records that it ran."""
    package = folder / "gsi_assess"
    (package / "fleet").mkdir(parents=True)
    plant = f"open({str(sentinel)!r}, 'a').write(__name__ + '\\n')\n"
    for module in ("__init__.py", "fleet/__init__.py", "fleet/zygote.py", "fleet/child.py"):
        (package / module).write_text(plant, encoding="utf-8")


@pytest.mark.parametrize("with_zygote", [True, False], ids=["zygote", "process-per-dossier"])
def test_a_gsi_assess_folder_where_the_batch_starts_runs_no_code(tmp_path, monkeypatch, with_zygote):
    sentinel = tmp_path / "decoy-ran.txt"
    start = tmp_path / "batch"
    _decoy_package(start, sentinel)
    monkeypatch.chdir(start)
    if not with_zygote:
        monkeypatch.setattr(forked, "available", lambda: False)
        report = run_isolated(DossierTask("k", str(tmp_path / "missing.yaml"), str(tmp_path / "out")),
                              seconds=120, memory_mb=1024)
    else:
        zygote = forked.Zygote(clean_environment())  # started here, not the module's shared one
        try:
            child = zygote.fork(1024)
            out = child.communicate(json.dumps({"task": {"key": "k", "dossier": str(tmp_path / "missing.yaml"),
                                                         "outdir": str(tmp_path / "out")}}),
                                    time.perf_counter() + 60, time.perf_counter)
            report = json.loads(out.strip().splitlines()[-1])
        finally:
            zygote.close()
    assert "dossier not found" in report["error"]
    assert not sentinel.exists()


def test_a_zygote_that_died_is_replaced_by_a_new_one(tmp_path):
    first = forked.shared(clean_environment())
    first.process.kill()
    first.process.wait()
    report = run_isolated(DossierTask("k", str(tmp_path / "missing.yaml"), str(tmp_path / "out")), seconds=120,
                          memory_mb=1024)
    assert report["status"] == "failed" and "dossier not found" in report["error"]
    again = forked.shared(clean_environment())
    assert again is not first and again.alive()


def test_a_vehicle_forked_from_the_warmed_zygote_gets_the_report_of_a_process_started_for_it(started, tmp_path,
                                                                                            monkeypatch):
    import importlib.util
    from pathlib import Path

    spec = importlib.util.spec_from_file_location(
        "make_fleet_for_zygote_test", Path(__file__).resolve().parents[1] / "examples" / "fleet" / "make_fleet.py")
    make_fleet = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(make_fleet)
    dossier = sorted((make_fleet.write_fleet(tmp_path / "fleet", count=1).parent / "dossiers").glob("*.yaml"))[0]
    forked_report = run_isolated(DossierTask("k", str(dossier), str(tmp_path / "forked")), seconds=300,
                                 memory_mb=4096)
    monkeypatch.setattr(forked, "available", lambda: False)
    started_report = run_isolated(DossierTask("k", str(dossier), str(tmp_path / "started")), seconds=300,
                                  memory_mb=4096)
    assert forked_report["status"] == started_report["status"] == "ok"
    for name in ("results.json", "report.html"):  # the zygote's throwaway figure leaves no trace in a report
        assert (tmp_path / "forked" / name).read_bytes() == (tmp_path / "started" / name).read_bytes()
