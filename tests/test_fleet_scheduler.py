"""``gsi-assess batch --scheduler``: a scheduler and a worker started as separate processes (loopback only)."""

from __future__ import annotations

import importlib.util
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
START_TIMEOUT_S = 90.0
STOP_TIMEOUT_S = 20.0


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _stop(proc: subprocess.Popen) -> None:
    """Ask the process (and the children it started in its own session) to stop; kill it if it does not."""
    if proc.poll() is not None:
        return
    try:
        os.killpg(proc.pid, signal.SIGTERM)
    except ProcessLookupError:
        return
    try:
        proc.wait(timeout=STOP_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait(timeout=STOP_TIMEOUT_S)


def _spawn(args: list[str], log: Path, cwd: Path) -> subprocess.Popen:
    env = {k: v for k, v in os.environ.items() if not k.startswith("DASK_")}
    with open(log, "wb") as fh:
        return subprocess.Popen([sys.executable, "-m", *args], stdout=fh, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, start_new_session=True, env=env, cwd=cwd)


def _start(tmp_path: Path, workers: int):
    """A scheduler on 127.0.0.1 and ``workers`` worker processes; returns (address, processes) once all are up."""
    from distributed import Client

    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    logs = tmp_path / "logs"
    logs.mkdir(exist_ok=True)
    procs = [_spawn(["distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", str(port),
                     "--no-dashboard", "--no-show"], logs / "scheduler.log", tmp_path)]
    try:
        for k in range(workers):
            procs.append(_spawn(["distributed.cli.dask_worker", address, "--host", "127.0.0.1", "--nworkers", "1",
                                 "--nthreads", "1", "--no-dashboard", "--local-directory",
                                 str(tmp_path / f"worker-space-{k}"), "--death-timeout", "60"],
                                logs / f"worker-{k}.log", tmp_path))
        deadline = time.monotonic() + START_TIMEOUT_S
        client = None
        while client is None:
            if any(p.poll() is not None for p in procs):
                raise RuntimeError("a dask process exited early:\n" + "".join(
                    f.read_text(errors="replace") for f in sorted(logs.iterdir())))
            try:
                client = Client(address, timeout=5, set_as_default=False)
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.5)
        try:
            if workers:
                client.wait_for_workers(workers, timeout=max(1.0, deadline - time.monotonic()))
        finally:
            client.close()
    except BaseException:
        for p in reversed(procs):
            _stop(p)
        raise
    return address, procs


@pytest.fixture
def cluster(tmp_path):
    """``dask scheduler`` and one ``dask worker``, each in its own process group; always torn down."""
    address, procs = _start(tmp_path, workers=1)
    try:
        yield address
    finally:
        for p in reversed(procs):
            _stop(p)


def _fleet(folder: Path, count: int) -> Path:
    spec = importlib.util.spec_from_file_location("make_fleet_for_scheduler_test",
                                                  REPO / "examples" / "fleet" / "make_fleet.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    fleet = module.write_fleet(folder, count=count, seed=11, search=False)
    for path in (folder / "dossiers").glob("*.yaml"):
        d = yaml.safe_load(path.read_text(encoding="utf-8"))
        d["outputs"] = {"writers": ["json"]}
        path.write_text(yaml.safe_dump(d, sort_keys=False), encoding="utf-8")
    return fleet


def test_batch_runs_on_an_existing_cluster_through_scheduler(cluster, tmp_path, monkeypatch, capsys, registry):
    import gsi_assess.cli as cli
    from gsi_assess.fleet.manifest import read_manifest
    from gsi_assess.pipeline import run_assessment

    fleet = _fleet(tmp_path / "in", 2)
    out = tmp_path / "out"
    assert cli.main(["batch", str(fleet), "--scheduler", cluster, "-o", str(out), "-v"]) == 0
    captured = capsys.readouterr()
    assert f"cluster at {cluster} with 1 worker(s)" in captured.err
    assert "2 ran, 0 up to date, 0 failed" in captured.out
    import pandas as pd

    table = pd.read_csv(out / "fleet-summary.csv")
    assert list(table["dossier"]) == ["v001", "v002"] and set(table["status"]) == {"ok"}
    for key in ("v001", "v002"):
        manifest = read_manifest(out / "dossiers" / key)
        assert manifest is not None and "results.json" in manifest["outputs"]
        single = run_assessment(tmp_path / "in" / "dossiers" / f"{key}.yaml", registry=registry, write=False).result
        base = single.cycles["nedc_automatic"].schedules[single.baseline]
        assert table.loc[table["dossier"] == key, "baseline_fuel_g"].item() == base.fuel_g["total"]

    # A second run on the same cluster finds everything up to date.
    assert cli.main(["batch", str(fleet), "--scheduler", cluster, "-o", str(out)]) == 0
    assert "0 ran, 2 up to date" in capsys.readouterr().out


def test_unreachable_scheduler_is_a_user_error():
    from gsi_assess.errors import UserError
    from gsi_assess.fleet.cluster import dask_client

    address = f"tcp://127.0.0.1:{_free_port()}"
    started = time.monotonic()
    with pytest.raises(UserError, match="cannot connect to the Dask scheduler"):
        with dask_client(address, connect_timeout_s=1.0):
            pass
    assert time.monotonic() - started < 30


def test_scheduler_without_workers_is_a_user_error(tmp_path):
    from gsi_assess.errors import UserError
    from gsi_assess.fleet.cluster import dask_client

    address, procs = _start(tmp_path, workers=0)
    try:
        with pytest.raises(UserError, match="has no workers"):
            with dask_client(address, connect_timeout_s=1.0):
                pass
    finally:
        for p in reversed(procs):
            _stop(p)
