"""Resource limits live in one module, are documented in the README, and only the authority changes them."""

from __future__ import annotations

from pathlib import Path

import pytest

from gsi_assess import limits
from gsi_assess.errors import UserError

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_limits_table_is_generated_from_the_module():
    text = README.read_text(encoding="utf-8")
    begin, end = "<!-- BEGIN LIMITS REFERENCE -->\n", "<!-- END LIMITS REFERENCE -->"
    assert text[text.index(begin) + len(begin):text.index(end)] == limits.reference_table() + "\n", \
        "run python -m gsi_assess.docs --update README.md"


def test_every_limit_is_a_documented_positive_whole_number():
    import dataclasses

    for f in dataclasses.fields(limits.Limits):
        assert isinstance(f.default, int) and f.default > 0, f.name
        assert f.metadata["unit"] and f.metadata["description"].endswith("."), f.name


@pytest.mark.parametrize("values, expected", [({"nodes": 5}, "unknown limit 'nodes'"),
                                              ({"yaml_nodes": 0}, "positive whole number"),
                                              ({"yaml_nodes": True}, "positive whole number"),
                                              ({"yaml_nodes": 2.5}, "positive whole number")])
def test_replacing_a_limit_is_checked(values, expected):
    with pytest.raises(UserError) as caught:
        limits.DEFAULT.replace(values)
    assert expected in caught.value.message


def test_command_line_assignments_are_parsed():
    assert limits.parse_assignments(["yaml_nodes=500_000", " schedules = 20"]) == {"yaml_nodes": 500_000,
                                                                                 "schedules": 20}
    with pytest.raises(UserError):
        limits.parse_assignments(["yaml_nodes"])
    with pytest.raises(UserError):
        limits.parse_assignments(["yaml_nodes=-1"])


def test_limits_apply_only_inside_their_scope():
    raised = limits.DEFAULT.replace({"schedules": 500})
    with limits.applied(raised):
        assert limits.active().schedules == 500
    assert limits.active().schedules == limits.DEFAULT.schedules


def test_a_refusal_names_the_estimate_the_limit_and_how_to_raise_it():
    message = limits.exceeded("dp_states", 123_456_789, "the estimated work")
    assert "123,456,789" in message and "dp_states = 20,000,000 states" in message and "--limit dp_states=" in message
