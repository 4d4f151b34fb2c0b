"""A report's helper process: the same value as computing it here, and errors raised as if there were none."""

from __future__ import annotations

import os

import pytest

from gsi_assess.report.background import Background, second_core_free

needs_fork = pytest.mark.skipif(not hasattr(os, "fork"), reason="no os.fork on this platform")


@needs_fork
def test_a_forked_helper_computes_the_value_in_another_process():
    helper = Background(lambda: (os.getpid(), [1.5, "x"]), fork=True)
    assert helper.forked
    pid, payload = helper.result()
    assert pid != os.getpid()
    assert payload == [1.5, "x"]


def test_without_a_helper_the_value_is_computed_here():
    helper = Background(lambda: os.getpid(), fork=False)
    assert not helper.forked
    assert helper.result() == os.getpid()


@needs_fork
def test_an_error_in_the_helper_is_raised_here_by_computing_again():
    calls = []

    def compute():
        calls.append(os.getpid())
        raise ValueError("bad figure input")

    helper = Background(compute, fork=True)
    with pytest.raises(ValueError, match="bad figure input"):
        helper.result()
    assert calls == [os.getpid()]  # the parent's own attempt (the child's list is its own copy)


@needs_fork
def test_a_value_that_cannot_be_sent_back_is_computed_here():
    parent = os.getpid()
    helper = Background(lambda: (lambda: None) if os.getpid() != parent else "here", fork=True)  # a lambda: no pickle
    assert helper.result() == "here"


@needs_fork
def test_closing_reaps_the_helper():
    helper = Background(lambda: __import__("time").sleep(30), fork=True)
    pid = helper._pid
    helper.close()
    with pytest.raises(ChildProcessError):
        os.waitpid(pid, os.WNOHANG)


@needs_fork
def test_a_helper_forks_no_helper_of_its_own():
    helper = Background(lambda: (second_core_free(), Background(os.getpid).forked), fork=True)
    assert helper.result() == (False, False)


@needs_fork
def test_the_figures_a_helper_draws_are_the_ones_drawn_here(example_outcome, monkeypatch):
    import dataclasses

    from gsi_assess.contract import RunCache
    from gsi_assess.report import background, html_report

    keys = [("html_report", k) for k in ("figures", "calibration_figures", "uncertainty_figures")]
    with_helper = dataclasses.replace(example_outcome.report, cache=RunCache())
    html_report.draw_figures(with_helper)
    assert all(key in with_helper.cache for key in keys)  # the helper's figures are cached for every writer
    monkeypatch.setattr(background, "second_core_free", lambda: False)
    alone = dataclasses.replace(example_outcome.report, cache=RunCache())
    for key, draw in zip(keys, (html_report._figures, html_report._calibration_figures,
                                html_report._uncertainty_figures)):
        assert with_helper.cache.get(key, None) == draw(alone)


@needs_fork
def test_a_helper_warms_up_while_its_input_is_prepared_then_computes_from_it(tmp_path):
    mark = tmp_path / "warm"
    helper = Background(lambda data: (os.getpid(), mark.exists(), data * 2), takes_input=True,
                        warm_up=lambda: mark.write_text("imported"), fork=True)
    helper.send(21)
    pid, warmed, value = helper.result()
    assert (pid != os.getpid(), warmed, value) == (True, True, 42)


def test_without_a_helper_the_input_is_computed_from_here():
    helper = Background(lambda data: (os.getpid(), data), takes_input=True, fork=False)
    helper.send("html")
    assert helper.result() == (os.getpid(), "html")


@needs_fork
def test_an_input_that_cannot_be_sent_is_computed_from_here():
    helper = Background(lambda data: (os.getpid(), data()), takes_input=True, fork=True)
    helper.send(lambda: "here")  # a lambda: no pickle
    assert helper.result() == (os.getpid(), "here")


def test_a_batch_dossier_process_forks_no_helper(monkeypatch):
    from gsi_assess.report import background

    monkeypatch.setattr(background, "_one_core", False)
    if not second_core_free():
        pytest.skip("no second core here to leave free")
    background.one_core()
    assert not second_core_free()
    assert not Background(os.getpid).forked


@needs_fork
def test_what_the_parent_holds_is_frozen_out_of_the_collector_while_its_helper_lives():
    import gc

    gc.unfreeze()  # a process where nothing else froze its objects
    kept = [[] for _ in range(1000)]  # container objects, tracked by the cyclic collector
    helper = Background(lambda: gc.get_freeze_count(), fork=True)
    frozen_here = gc.get_freeze_count()
    in_child = helper.result()
    assert frozen_here >= len(kept) and in_child >= len(kept)
    assert gc.get_freeze_count() == 0  # reaped: the collector may free cycles among them again


@needs_fork
def test_objects_another_part_froze_stay_frozen_after_a_helper():
    import gc

    gc.unfreeze()
    gc.freeze()  # as a batch's zygote does before it forks
    try:
        frozen = gc.get_freeze_count()
        Background(lambda: None, fork=True).result()
        assert gc.get_freeze_count() == frozen
    finally:
        gc.unfreeze()


@needs_fork
def test_the_templates_are_compiled_while_the_helper_draws(example_outcome, monkeypatch):
    import dataclasses

    from gsi_assess.contract import RunCache
    from gsi_assess.report import html_report

    html_report.environment.cache_clear()
    try:
        report = dataclasses.replace(example_outcome.report, cache=RunCache())
        html_report.draw_figures(report)
        env = html_report.environment()
        monkeypatch.setattr(env, "compile", lambda *a, **k: pytest.fail("a template was compiled after the figures"))
        assert 'class="cover"' in html_report.render_html(report)
    finally:
        html_report.environment.cache_clear()
