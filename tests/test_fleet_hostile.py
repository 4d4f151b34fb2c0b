"""A batch survives hostile members: each dossier in its own limited process; nothing of the environment
reaches the fleet outputs; the Dask dashboard takes no fixed port."""

from __future__ import annotations

import importlib.util
import os
from pathlib import Path

import numpy as np
import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]

PLANTED = {
    "GSI_ASSESS_KEY_PASSPHRASE": "planted-passphrase-7f3a",
    "SOME_SERVICE_API_TOKEN": "planted-token-9c1d",
    "BUILD_LABEL": "zebra-orchid-42-planted",
}
"""Environment variables of the authority's machine that no fleet output may show."""


@pytest.fixture(scope="module")
def hostile_fleet(tmp_path_factory):
    """Two good dossiers and hostile ones: one that works too long, one that needs too much memory, one that
    tries to read the process environment through a symlinked trip file, and three refused when resolved
    (a NaN mass, a trip whose header holds the passphrase's value, an alias bomb)."""
    folder = tmp_path_factory.mktemp("hostile")
    spec = importlib.util.spec_from_file_location("make_fleet_hostile", REPO / "examples" / "fleet" / "make_fleet.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    fleet = module.write_fleet(folder, count=2, seed=11, search=False)
    doc = yaml.safe_load(fleet.read_text(encoding="utf-8"))
    base = yaml.safe_load((folder / doc["dossiers"][0]["dossier"]).read_text(encoding="utf-8"))
    for entry in doc["dossiers"]:
        path = folder / entry["dossier"]
        d = yaml.safe_load(path.read_text(encoding="utf-8"))
        d["outputs"] = {"writers": ["json"]}
        path.write_text(yaml.safe_dump(d, sort_keys=False), encoding="utf-8")

    def add(key: str, dossier: dict) -> None:
        dossier["outputs"] = {"writers": ["json"]}
        (folder / "dossiers" / f"{key}.yaml").write_text(yaml.safe_dump(dossier, sort_keys=False), encoding="utf-8")
        doc["dossiers"].append({"dossier": f"dossiers/{key}.yaml", "registrations": 100, "id": key})

    # A grid of 181^4 = 1.07 billion schedules, within the limits this authority set: minutes of work.
    add("too-long", dict(base, search=[{"strategy": "grid", "step_rpm": 5, "above_rpm": 450, "below_rpm": 450,
                                        "chosen_name": "OPT"}]))
    # A 13.9-hour recorded trip (the cycle_samples limit): a few hundred MB more than a NEDC run.
    t = np.arange(0.0, 49_990.0)
    speed = np.clip(60.0 + 50.0 * np.sin(t / 300.0), 0.0, None)
    (folder / "dossiers" / "long-trip.csv").write_text(
        "time_s,speed_kmh\n" + "\n".join(f"{a:.0f},{b:.2f}" for a, b in zip(t, speed)) + "\n", encoding="utf-8")
    add("too-big", dict(base, cycles=[{"name": "csv", "file": "long-trip.csv", "label": "trip", "baseline": "TD"}],
                        schedules=base["schedules"] + [{"name": "TD", "strategy": "typical_driver"}]))
    # A trip file that is the process environment.
    os.symlink("/proc/self/environ", folder / "dossiers" / "environ.csv")
    add("reads-environ", dict(base, cycles=[{"name": "csv", "file": "environ.csv"}] + base["cycles"]))
    # Dossiers refused when resolved, in their own processes like the rest.
    add("nan-mass", dict(base, vehicle=dict(base["vehicle"], test_mass_kg=float("nan"))))
    (folder / "dossiers" / "secret.csv").write_text(  # a header carrying a value of the authority's environment
        f"GSI_ASSESS_KEY_PASSPHRASE={PLANTED['GSI_ASSESS_KEY_PASSPHRASE']},speed_kmh\n0,0\n1,1\n", encoding="utf-8")
    add("echoes-a-secret", dict(base, cycles=[{"name": "csv", "file": "secret.csv"}] + base["cycles"]))
    add("alias-bomb", dict(base))
    bomb = "\n".join(["bomb:", "  a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
                     + [f"  a{k}: &a{k} [{', '.join([f'*a{k - 1}'] * 10)}]" for k in range(1, 9)])
    path = folder / "dossiers" / "alias-bomb.yaml"
    path.write_text(path.read_text(encoding="utf-8") + bomb + "\n", encoding="utf-8")
    fleet.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return fleet


@pytest.fixture(scope="module")
def hostile_run(hostile_fleet, tmp_path_factory):
    from gsi_assess.cli import main

    out = tmp_path_factory.mktemp("hostile-out") / "out"
    settings = out.parent / "authority.yaml"
    # Per-dossier limits for the test: a good dossier needs about 2 s and 200 MiB of address space. The
    # authority allows large grids, so that the long-working dossier passes resolution and meets the time limit.
    settings.write_text("format: gsi-assess-authority-settings\nformat_version: 1\n"
                        "limits: {dossier_seconds: 15, dossier_memory_mb: 380, grid_schedules: 2000000000}\n",
                        encoding="utf-8")
    saved = {k: os.environ.get(k) for k in PLANTED}
    os.environ.update(PLANTED)
    try:
        code = main(["batch", str(hostile_fleet), "-o", str(out), "--workers", "2", "--settings", str(settings),
                     "--quiet"])
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    return code, out


def _records(out: Path) -> dict:
    import json

    return {d["key"]: d for d in json.loads((out / "fleet-batch.json").read_text(encoding="utf-8"))["dossiers"]}


def test_hostile_members_fail_with_the_limit_they_hit_and_the_rest_complete(hostile_run):
    code, out = hostile_run
    assert code == 4
    records = _records(out)
    assert [records[k]["status"] for k in ("v001", "v002")] == ["ran", "ran"]
    assert "time limit dossier_seconds = 15 s" in records["too-long"]["error"]
    assert "memory limit dossier_memory_mb = 380 MiB" in records["too-big"]["error"]
    assert records["reads-environ"]["status"] == "failed" and "cycles[0].file" in records["reads-environ"]["error"]
    assert "vehicle.test_mass_kg" in records["nan-mass"]["error"]
    assert "secret.csv" in records["echoes-a-secret"]["error"]
    assert "yaml_nodes" in records["alias-bomb"]["error"]
    assert {k: r["status"] for k, r in records.items() if k not in ("v001", "v002")} == {
        k: "failed" for k in ("too-long", "too-big", "reads-environ", "nan-mass", "echoes-a-secret", "alias-bomb")}
    assert (out / "dossiers" / "v001" / "results.json").is_file()


def test_no_environment_value_reaches_any_fleet_output(hostile_run):
    _, out = hostile_run
    outputs = [p for p in out.rglob("*") if p.is_file()]
    assert {p.name for p in outputs} >= {"fleet-summary.csv", "fleet-summary.parquet", "fleet-report.html",
                                         "fleet-batch.json"}
    for path in outputs:
        data = path.read_bytes()
        for name, value in PLANTED.items():
            assert value.encode() not in data, f"{name}'s value is in {path}"


def test_a_dossiers_process_starts_without_the_batchs_environment():
    from gsi_assess.fleet.isolation import clean_environment

    env = clean_environment({**PLANTED, "PATH": "/usr/bin", "LC_ALL": "C", "HOME": "/root"})
    assert env == {"PATH": "/usr/bin", "LC_ALL": "C", "HOME": "/root"}


def test_redaction_removes_secret_looking_values_from_what_a_batch_records():
    from gsi_assess.fleet.redact import REDACTED, redact, secret_values

    values = secret_values({**PLANTED, "HOME": "/home/authority", "SHORT": "abc"})
    report = {"error": f"bad header 'GSI_ASSESS_KEY_PASSPHRASE={PLANTED['GSI_ASSESS_KEY_PASSPHRASE']}'",
              "rows": [{"vehicle": PLANTED["BUILD_LABEL"]}], "path": "/home/authority/x.yaml"}
    cleaned = redact(report, values)
    assert PLANTED["GSI_ASSESS_KEY_PASSPHRASE"] not in str(cleaned) and REDACTED in cleaned["error"]
    assert cleaned["rows"][0]["vehicle"] == REDACTED
    assert cleaned["path"] == "/home/authority/x.yaml"  # where things are is not a secret


def test_the_local_cluster_takes_no_fixed_dashboard_port():
    import socket

    from gsi_assess.fleet.cluster import dask_client

    blocker = socket.socket()
    try:
        blocker.bind(("127.0.0.1", 0))
        blocker.listen()
        with dask_client(workers=1, processes=False) as client:
            port = client.scheduler_info()["services"].get("dashboard")
        assert port != 8787
    finally:
        blocker.close()


def test_local_workers_start_without_the_start_folder_on_their_path(tmp_path, monkeypatch):
    from gsi_assess.fleet.cluster import dask_client

    monkeypatch.chdir(tmp_path)
    with dask_client(workers=1, processes=True) as client:
        seen = client.run(lambda: __import__("sys").flags.safe_path)
    # Python's -P (PYTHONSAFEPATH) in the worker's interpreter: its start (python -c) did not put ''
    # (the start folder) first on sys.path.
    assert list(seen.values()) == [True]
