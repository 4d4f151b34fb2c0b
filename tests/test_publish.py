"""Publishing outputs: a lock per output folder, atomic publication, stale staging cleaned, I/O errors as exit 2."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from gsi_assess.cli import main
from gsi_assess.publish import JOURNAL, LOCK_FILE, MARKER, OUTPUTS_MANIFEST, publishing


SLOW_WRITER = '''
import os, time
from pathlib import Path
from gsi_assess import hookimpl
from gsi_assess.contract import ReportWriterSpec

def _slow(report, staging):
    (staging / "partial.txt").write_text("half a report")
    Path(os.environ["SLOW_WRITER_READY"]).write_text(str(os.getpid()))
    time.sleep(float(os.environ.get("SLOW_WRITER_SECONDS", "60")))
    if os.environ.get("SLOW_WRITER_FAILS"):
        raise RuntimeError("slow writer fails on purpose")
    return ["partial.txt"]

@hookimpl
def gsi_assess_report_writers():
    return [ReportWriterSpec("slow", _slow, "renders slowly on purpose")]
'''


@pytest.fixture(scope="module")
def light(tmp_path_factory):
    """Two light dossiers (no search) that differ only in their report number, and a slow writer plugin."""
    from conftest import light_dossier

    folder = tmp_path_factory.mktemp("light")
    _, base = light_dossier(folder, seed=3)
    dossiers = {}
    for tag in ("A", "B"):
        d = dict(base, assessment={**base["assessment"], "report_number": f"RUN-{tag}"},
                 outputs={"writers": ["json", "html"]})
        path = folder / f"run-{tag}.yaml"
        path.write_text(yaml.safe_dump(d, sort_keys=False), encoding="utf-8")
        dossiers[tag] = path
    slow = dict(base, outputs={"writers": ["json", "html", "slow"]})
    dossiers["slow"] = folder / "slow.yaml"
    dossiers["slow"].write_text(yaml.safe_dump(slow, sort_keys=False), encoding="utf-8")
    (folder / "slow_writer.py").write_text(SLOW_WRITER, encoding="utf-8")
    return folder, dossiers


def _env(folder: Path, **extra) -> dict:
    env = dict(os.environ, GSI_ASSESS_PLUGINS="slow_writer", SLOW_WRITER_READY=str(folder / "ready"),
               PYTHONPATH=os.pathsep.join([str(folder), os.environ.get("PYTHONPATH", "")]))
    env.update({k: str(v) for k, v in extra.items()})
    return env


def _start(dossier: Path, out: Path, env: dict) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "gsi_assess", str(dossier), "-o", str(out)], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for(path: Path, proc: subprocess.Popen) -> None:
    for _ in range(1200):  # bounded: 120 s at most, so a broken run cannot stall the suite
        if path.exists():
            return
        if proc.poll() is not None:
            pytest.fail(f"the run ended before its writer started: {proc.communicate()}")
        time.sleep(0.1)
    proc.kill()
    pytest.fail("the slow writer never started")


def _report_number(out: Path) -> tuple[str, str]:
    results = json.loads((out / "results.json").read_text(encoding="utf-8"))["assessment"]["report_number"]
    html = (out / "report.html").read_text(encoding="utf-8")
    return results, "RUN-A" if "RUN-A" in html else "RUN-B" if "RUN-B" in html else "?"


def _leftovers(out: Path) -> list[str]:
    return sorted(p.name for p in out.iterdir() if p.name.startswith(".gsi-") and p.name != OUTPUTS_MANIFEST)


def _manifest_matches(out: Path) -> bool:
    import hashlib

    m = json.loads((out / OUTPUTS_MANIFEST).read_text(encoding="utf-8"))
    return all(hashlib.sha256((out / n).read_bytes()).hexdigest() == m["sha256"][n] for n in m["files"])


def test_sigkill_while_rendering_then_a_new_run_leaves_nothing_stale(light, tmp_path):
    folder, dossiers = light
    out = tmp_path / "out"
    assert main([str(dossiers["A"]), "-o", str(out)]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    env = _env(folder, SLOW_WRITER_READY=tmp_path / "ready")
    proc = _start(dossiers["slow"], out, env)
    _wait_for(tmp_path / "ready", proc)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=60)
    stale = [p for p in out.iterdir() if p.name.startswith(".gsi-staging-")]
    assert len(stale) == 1 and (stale[0] / MARKER).is_file() and (stale[0] / "partial.txt").is_file()
    assert {p.name: p.read_bytes() for p in out.iterdir() if p.is_file() and p.name != LOCK_FILE} == before

    assert main([str(dossiers["B"]), "-o", str(out)]) == 0
    assert _leftovers(out) == []  # no staging folder, no lock, no journal
    assert _report_number(out) == ("RUN-B", "RUN-B") and _manifest_matches(out)


def test_a_run_killed_while_publishing_is_completed_by_the_next_one(tmp_path):
    out = tmp_path / "out"
    with publishing(out) as stage:
        (stage.path / "results.json").write_text("old results")
        (stage.path / "report.html").write_text("old report")
    child = f'''
import os
from gsi_assess import publish
real = os.replace
def dying_replace(a, b):
    if str(a).endswith("report.html"):
        os._exit(9)  # killed between two renames of the publication
    return real(a, b)
publish.os.replace = dying_replace
with publish.publishing({str(out)!r}) as stage:
    (stage.path / "report.html").write_text("new report")
    (stage.path / "results.json").write_text("new results")
    stage.order = ["results.json", "report.html"]
'''
    assert subprocess.run([sys.executable, "-c", child]).returncode == 9
    assert (out / JOURNAL).is_file()
    assert (out / "results.json").read_text() == "new results" and (out / "report.html").read_text() == "old report"

    with publishing(out) as stage:  # the next run into the folder completes the killed one first
        assert (out / "report.html").read_text() == "new report" and not (out / JOURNAL).exists()
        (stage.path / "results.json").write_text("newest results")
    assert (out / "results.json").read_text() == "newest results"
    assert not (out / "report.html").exists()  # not part of this publication: the folder holds one set
    assert _leftovers(out) == [] and _manifest_matches(out)


@contextlib.contextmanager
def _watching(out: Path):
    """Read the folder's results.json and report.html every few milliseconds while the body runs, as a
    reader of the published outputs would: what each read found ('absent', the report number, or for
    the report 'complete'/'partial')."""
    import threading

    seen = {"results": [], "reports": []}
    stop = threading.Event()

    def read(name: str) -> bytes | None:
        try:
            return (out / name).read_bytes()
        except (FileNotFoundError, NotADirectoryError):
            return None

    def watch() -> None:
        while not stop.wait(0.005):
            data = read("results.json")
            try:
                seen["results"].append("absent" if data is None else
                                       json.loads(data)["assessment"]["report_number"])
            except ValueError:
                seen["results"].append("partial")
            html = read("report.html")
            seen["reports"].append("absent" if html is None else
                                   "complete" if html.rstrip().endswith(b"</html>") else "partial")

    thread = threading.Thread(target=watch, daemon=True)
    thread.start()
    try:
        yield seen
    finally:
        stop.set()
        thread.join()


def test_two_concurrent_runs_into_one_folder_never_mix_or_delete_a_report(light, tmp_path):
    folder, dossiers = light
    out = tmp_path / "out"
    env = _env(folder, SLOW_WRITER_READY=tmp_path / "ready", SLOW_WRITER_SECONDS=3, SLOW_WRITER_FAILS=1)
    failing = _start(dossiers["slow"], out, env)  # creates the folder, holds it, then fails
    _wait_for(tmp_path / "ready", failing)
    good = [_start(dossiers[tag], out, env) for tag in ("A", "B")]
    with _watching(out) as seen:
        results = [p.communicate(timeout=300) + (p.returncode,) for p in [failing, *good]]
    assert seen["results"] and seen["results"][0] == "absent"  # published while watched
    first = seen["results"].index(next(r for r in seen["results"] if r != "absent"))
    assert "absent" not in seen["results"][first:], "results.json was deleted after it was published"
    assert set(seen["results"][first:]) <= {"RUN-A", "RUN-B"}, "a partial results.json was seen"
    assert set(seen["reports"]) <= {"absent", "complete"}, "a partial report.html was seen"
    assert results[0][2] == 2 and "slow writer fails on purpose" in results[0][1]  # a plugin fault: exit 2
    assert [r[2] for r in results[1:]] == [0, 0], results
    assert any("waiting for" in r[1] for r in results[1:])
    numbers = _report_number(out)
    assert numbers[0] == numbers[1] and numbers[0] in ("RUN-A", "RUN-B")  # one run's complete set
    assert not (out / "partial.txt").exists() and _leftovers(out) == [] and _manifest_matches(out)


def test_sigterm_is_handled_like_sigint(light, tmp_path):
    folder, dossiers = light
    out = tmp_path / "out"
    proc = _start(dossiers["slow"], out, _env(folder, SLOW_WRITER_READY=tmp_path / "ready"))
    _wait_for(tmp_path / "ready", proc)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "interrupted" in err and "Traceback" not in err
    assert not out.exists()  # it created the folder, and left nothing in it


def test_output_naming_a_file_is_refused_before_computing(light, tmp_path, monkeypatch, capsys):
    import gsi_assess.pipeline as pipeline

    _, dossiers = light
    monkeypatch.setattr(pipeline, "compute", lambda plan: pytest.fail("computed into an unusable folder"))
    target = tmp_path / "a-file"
    target.write_text("not a folder")
    assert main([str(dossiers["A"]), "-o", str(target)]) == 2
    err = capsys.readouterr().err
    assert "is a file, not a folder" in err and "Traceback" not in err
    assert target.read_text() == "not a folder"


def test_a_nearly_full_disk_is_refused_before_computing(light, tmp_path, monkeypatch, capsys):
    import shutil as shutil_module

    import gsi_assess.pipeline as pipeline

    _, dossiers = light
    monkeypatch.setattr(pipeline, "compute", lambda plan: pytest.fail("computed onto a full disk"))
    usage = shutil_module.disk_usage(tmp_path)
    monkeypatch.setattr("gsi_assess.publish.shutil.disk_usage", lambda p: usage._replace(free=1 << 20))
    assert main([str(dossiers["A"]), "-o", str(tmp_path / "out")]) == 2
    assert "no space" in capsys.readouterr().err and not (tmp_path / "out").exists()


def test_a_disk_filling_up_while_writing_is_a_clear_io_error(light, tmp_path):
    # RLIMIT_FSIZE makes the kernel refuse file writes past 20 kB, as a full disk would (EFBIG).
    _, dossiers = light
    out = tmp_path / "out"
    out.mkdir()
    (out / "earlier.txt").write_text("earlier run")
    child = ("import resource, signal, sys\n"
             "signal.signal(signal.SIGXFSZ, signal.SIG_IGN)\n"
             "resource.setrlimit(resource.RLIMIT_FSIZE, (20_000, 20_000))\n"
             "from gsi_assess.cli import main\n"
             f"sys.exit(main([{str(dossiers['A'])!r}, '-o', {str(out)!r}]))\n")
    proc = subprocess.run([sys.executable, "-c", child], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2, proc.stderr
    assert "cannot write the assessment outputs: File too large" in proc.stderr and "Traceback" not in proc.stderr
    assert sorted(p.name for p in out.iterdir()) == ["earlier.txt"]


def test_a_read_only_output_folder_is_refused_before_computing(light, tmp_path):
    _, dossiers = light
    out = tmp_path / "ro"
    out.mkdir()
    script = (f"mount --bind -o ro {out} {out} && exec {sys.executable} -m gsi_assess {dossiers['A']} -o {out}")
    probe = subprocess.run(["unshare", "-m", "sh", "-c", f"mount --bind -o ro {out} {out}"], capture_output=True)
    if probe.returncode != 0:
        pytest.skip("cannot make a read-only bind mount here (needs unshare -m and mount)")
    proc = subprocess.run(["unshare", "-m", "sh", "-c", script], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2, proc.stderr
    assert "Read-only file system" in proc.stderr and "Traceback" not in proc.stderr


def test_staging_folders_without_our_marker_are_left_alone(tmp_path):
    out = tmp_path / "out"
    foreign = out / ".gsi-staging-not-ours"
    foreign.mkdir(parents=True)
    (foreign / "data.txt").write_text("someone else's")
    with publishing(out) as stage:
        (stage.path / "results.json").write_text("{}")
    assert (foreign / "data.txt").read_text() == "someone else's"
