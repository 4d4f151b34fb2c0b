"""The YAML loader treats every document as untrusted: bounded before it expands, plain types only."""

from __future__ import annotations

import os

import pytest

from gsi_assess import limits
from gsi_assess.errors import UserError
from gsi_assess.yamlsource import parse_yaml, read_yaml

BOMB = "\n".join(
    ["a: &a [x, x, x, x, x, x, x, x, x]"]
    + [f"{b}: &{b} [{', '.join([f'*{a}'] * 9)}]" for a, b in zip("abcdefgh", "bcdefghi")]
)
"""Billion laughs: nine levels of nine aliases, 9⁹ strings once expanded, 90 lines as written."""


def _refused(text: str) -> UserError:
    with pytest.raises(UserError) as caught:
        parse_yaml(text, path="d.yaml")
    return caught.value


def test_plain_document_reads_into_plain_values():
    doc = parse_yaml("a: &x [1, 2.5]\nb: *x\nc: true\nd: null\ne: text\n", path="d.yaml")
    assert doc.data == {"a": [1, 2.5], "b": [1, 2.5], "c": True, "d": None, "e": "text"}


def test_dates_stay_text_so_an_impossible_date_is_a_field_error_not_a_crash():
    assert parse_yaml("report_date: 2026-13-45\nok: 2026-12-12\n", path="d.yaml").data == {
        "report_date": "2026-13-45", "ok": "2026-12-12"}


def test_alias_bomb_is_refused_before_anything_expands_it():
    error = _refused(BOMB)
    assert "yaml_nodes" in error.message and "aliases expanded" in error.message and error.line is not None


def test_recursive_alias_is_refused():
    assert "recursive" in _refused("a: &a [1, *a]\n").message


def test_alias_count_is_capped():
    text = "a: &a 1\nb: [" + ", ".join(["*a"] * (limits.DEFAULT.yaml_aliases + 1)) + "]\n"
    assert "yaml_aliases" in _refused(text).message


@pytest.mark.parametrize("text", ["a: " + "[" * 5000 + "]" * 5000,
                                  "".join("  " * i + "k:\n" for i in range(5000))],
                         ids=["flow", "block"])
def test_deep_nesting_is_refused_without_recursing(text):
    error = _refused(text)
    assert "nesting" in error.message


@pytest.mark.parametrize("key", ["1", "true", "null", "on", "2026-01-01", "[a, b]"])
def test_keys_must_be_text(key):
    error = _refused(f"? {key}\n: value\n")
    assert "is not text" in error.message and error.line == 1


@pytest.mark.parametrize("tag", ["!!set {a, b}", "!!binary aGVsbG8=", "!!omap [a: 1]", "!!pairs [a: 1]",
                                 "!!python/object/apply:os.system [ls]", "!!python/name:os.system ''",
                                 "!custom x"])
def test_only_plain_tags_are_allowed(tag):
    error = _refused(f"a:\n  b: {tag}\n")
    assert "is not allowed" in error.message and error.field == "a.b" and error.line == 2


def test_duplicate_keys_are_refused_with_both_lines():
    error = _refused("a: 1\nb: 2\na: 3\n")
    assert "duplicate key 'a'" in error.message and "line 1" in error.message and error.line == 3


def test_long_text_is_refused_with_its_field_and_the_limit():
    error = _refused("remarks:\n  - " + "x" * (limits.DEFAULT.text_chars + 1) + "\n")
    assert error.field == "remarks[0]" and "text_chars" in error.message and "xxxx" not in str(error)


def test_huge_integer_is_refused_not_converted():
    assert "digits" in _refused("n: " + "9" * 5000 + "\n").message


def test_limits_come_from_the_authority_not_the_document():
    text = "a: [" + ", ".join(["1"] * 50) + "]\n"
    with limits.applied(limits.DEFAULT.replace({"yaml_nodes": 20})):
        assert "yaml_nodes" in _refused(text).message
    assert parse_yaml(text, path="d.yaml").data["a"] == [1] * 50


def test_file_above_the_size_limit_is_refused_before_it_is_read(tmp_path):
    path = tmp_path / "big.yaml"
    with open(path, "wb") as handle:
        handle.truncate(limits.DEFAULT.yaml_file_bytes + 1)  # sparse: nothing to parse, only its size
    with pytest.raises(UserError) as caught:
        read_yaml(path, what="dossier")
    assert "yaml_file_bytes" in caught.value.message and "too large" in caught.value.message


def test_fifo_is_refused_without_blocking(tmp_path):
    path = tmp_path / "dossier.yaml"
    os.mkfifo(path)
    with pytest.raises(UserError) as caught:
        read_yaml(path, what="dossier")
    assert "FIFO" in caught.value.message


def test_directory_is_refused(tmp_path):
    with pytest.raises(UserError) as caught:
        read_yaml(tmp_path, what="dossier")
    assert "directory" in caught.value.message


def test_pseudo_files_are_refused():
    with pytest.raises(UserError) as caught:
        read_yaml("/proc/self/environ", what="dossier")
    assert "special file" in caught.value.message


def test_malformed_yaml_names_the_line():
    error = _refused("a: 1\nb: [1, 2\nc: 3\n")
    assert error.message.startswith("malformed YAML") and error.line is not None


def test_a_bom_is_ignored():
    assert parse_yaml("\ufeffa: 1\n", path="d.yaml").data == {"a": 1}
