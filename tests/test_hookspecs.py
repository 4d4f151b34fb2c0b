"""The hook specifications are one documented contract."""

from __future__ import annotations

import inspect

from gsi_assess import hookspecs
from gsi_assess.contract import KINDS
from gsi_assess.plugins import build_registry


def _hooks():
    return [f for name, f in inspect.getmembers(hookspecs, inspect.isfunction) if name.startswith("gsi_assess_")]


def test_every_hook_is_typed_and_documented():
    for hook in _hooks():
        assert hook.__doc__ and "Called" in hook.__doc__ and ":returns:" in hook.__doc__, hook.__name__
        assert inspect.signature(hook).return_annotation is not inspect.Signature.empty, hook.__name__


def test_every_hook_feeds_a_registry_kind():
    assert sorted(k.hook for k in KINDS) == sorted(h.__name__ for h in _hooks())


def test_every_hook_is_in_the_readme():
    from conftest import REPO

    readme = (REPO / "README.md").read_text(encoding="utf-8")
    for hook in _hooks():
        assert f"`{hook.__name__}()`" in readme, f"README does not document {hook.__name__}"


def test_hookspecs_are_registered_on_a_fresh_manager():
    registry = build_registry(load_entry_points=False)
    for hook in _hooks():
        assert hasattr(registry.manager.hook, hook.__name__)


def _between(text, name):
    begin, end = f"<!-- BEGIN {name} -->\n", f"<!-- END {name} -->"
    return text[text.index(begin) + len(begin):text.index(end)]


def test_readme_references_are_generated_from_the_models():
    from conftest import REPO
    from gsi_assess.docs import dossier_reference, results_reference, settings_reference

    readme = (REPO / "README.md").read_text(encoding="utf-8")
    assert _between(readme, "DOSSIER REFERENCE") == dossier_reference(), "run python -m gsi_assess.docs"
    assert _between(readme, "RESULTS REFERENCE") == results_reference(), "run python -m gsi_assess.docs"
    assert _between(readme, "SETTINGS REFERENCE") == settings_reference(), "run python -m gsi_assess.docs"
