"""A writer's ``start``: run for every writer before the first write, released when the writers are done or fail."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
import yaml

from gsi_assess import hookimpl
from gsi_assess.contract import ReportWriterSpec, RunCache
from gsi_assess.errors import UserError


class RecordingWriters:
    """Two writers, ``first`` and ``second``, that note when they start, write and are released."""

    def __init__(self, fail_in: str | None = None) -> None:
        self.events: list[str] = []
        self.fail_in = fail_in

    def _writer(self, name: str) -> ReportWriterSpec:
        def start(report):
            self.events.append(f"start {name}")
            report.cache.on_close(lambda: self.events.append(f"release {name}"))

        def write(report, staging):
            self.events.append(f"write {name}")
            if name == self.fail_in:
                raise report.error(f"{name} refuses on purpose", field="outputs.writers")
            (staging / f"{name}.txt").write_text(name, encoding="utf-8")
            return [f"{name}.txt"]

        return ReportWriterSpec(name, write, f"records its calls ({name})", start=start)

    @hookimpl
    def gsi_assess_report_writers(self):
        return [self._writer("first"), self._writer("second")]


@pytest.fixture(scope="module")
def light_dossier(tmp_path_factory) -> Path:
    """A light dossier (no search) whose writers are ``first`` and ``second``."""
    from conftest import light_dossier

    path, dossier = light_dossier(tmp_path_factory.mktemp("start"), seed=5)
    dossier["outputs"] = {"writers": ["first", "second"]}
    path.write_text(yaml.safe_dump(dossier, sort_keys=False), encoding="utf-8")
    return path


def _run(dossier: Path, out: Path, writers: RecordingWriters):
    from gsi_assess.pipeline import run_assessment
    from gsi_assess.plugins import build_registry

    return run_assessment(dossier, outdir=out, registry=build_registry([writers]))


def test_every_writer_starts_before_the_first_writes_and_is_released_after_the_last(light_dossier, tmp_path):
    writers = RecordingWriters()
    outcome = _run(light_dossier, tmp_path / "out", writers)
    assert writers.events == ["start first", "start second", "write first", "write second",
                              "release second", "release first"]
    assert sorted(p.name for p in outcome.files) == ["first.txt", "second.txt"]


def test_what_writers_started_is_released_when_a_writer_fails(light_dossier, tmp_path):
    writers = RecordingWriters(fail_in="first")
    with pytest.raises(UserError, match="first refuses on purpose"):
        _run(light_dossier, tmp_path / "out", writers)
    assert writers.events == ["start first", "start second", "write first", "release second", "release first"]
    assert not (tmp_path / "out").exists()


def test_closing_the_run_cache_runs_every_release_and_raises_the_first_error():
    cache, released = RunCache(), []

    def broken():
        released.append("broken")
        raise OSError("cannot release")

    cache.on_close(lambda: released.append("first"))
    cache.on_close(broken)
    cache.on_close(lambda: released.append("last"))
    with pytest.raises(OSError, match="cannot release"):
        cache.close()
    assert released == ["last", "broken", "first"]
    cache.close()  # released once: nothing runs again
    assert released == ["last", "broken", "first"]


def test_a_start_taking_no_report_is_refused_when_the_writer_is_declared():
    from gsi_assess.contract import SpecError

    with pytest.raises(SpecError, match="start"):
        ReportWriterSpec("bad", lambda report, staging: [], "bad start", start=lambda: None).validate()


@pytest.fixture()
def signed_report(example_outcome, tmp_path):
    """The example's report input with a TEST signing key and a fresh run cache."""
    from gsi_assess.settings import from_command_line
    from gsi_assess.signing.authority import load_authority_signer

    signing = from_command_line(None, tmp_path / "pki").signing
    signer = load_authority_signer(signing, prompt=False, say=None)
    return dataclasses.replace(example_outcome.report, signer=signer, signing=signing, cache=RunCache())


def test_a_problem_met_while_starting_the_pdf_is_reported_by_its_write(signed_report, tmp_path, monkeypatch):
    from gsi_assess.report import pdf_report

    calls = []

    def refuse(report):
        calls.append("attachments")
        raise UserError("an input holds a private key", file="dossier.yaml")

    monkeypatch.setattr(pdf_report, "attachments_for", refuse)
    pdf_report.start_pdf(signed_report)  # says nothing: the writer's write reports it
    assert pdf_report._STARTED not in signed_report.cache
    with pytest.raises(UserError, match="an input holds a private key"):
        pdf_report.write_pdf(signed_report, tmp_path)
    signed_report.cache.close()
    assert calls == ["attachments", "attachments"]
    assert not (tmp_path / pdf_report.REPORT_FILE).exists()


def test_the_pdf_started_ahead_is_the_one_written(signed_report, tmp_path, monkeypatch):
    from gsi_assess.report import pdf_report

    pdf_report.start_pdf(signed_report)
    rendering, html, _ = signed_report.cache.get(pdf_report._STARTED, lambda: None)
    assert rendering._sent and 'class="cover"' in html
    monkeypatch.setattr(pdf_report, "_document", lambda *a: pytest.fail("the document was built a second time"))
    assert pdf_report.write_pdf(signed_report, tmp_path) == [pdf_report.REPORT_FILE]
    signed_report.cache.close()
    assert (tmp_path / pdf_report.REPORT_FILE).read_bytes().startswith(b"%PDF-")
