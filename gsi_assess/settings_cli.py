"""``--settings FILE``, ``--test-pki DIR``, ``--limit NAME=VALUE``, ``--allow-dir DIR``: the authority's
choices on its command line.

Kept apart from :mod:`gsi_assess.settings` so that building the command line imports nothing
heavy; the settings file is read only when a command runs.
"""

from __future__ import annotations

from pathlib import Path

SETTINGS_FORMAT = "gsi-assess-authority-settings"


def add_arguments(parser) -> None:
    """Add the authority's options to an argparse (sub)command: its settings file, a test PKI, resource
    limits and allowed folders."""
    add_resource_arguments(parser)
    parser.add_argument("--settings", type=Path, default=None, metavar="FILE",
                        help=f"the authority's settings file ({SETTINGS_FORMAT}: signing key, limits, allowed folders); "
                             "see `gsi-assess schema --settings`")
    parser.add_argument("--test-pki", type=Path, default=None, metavar="DIR",
                        help="sign with the TEST PKI in DIR, created there on first use (reports say they "
                             "are not approvals); for trying signed reports without a real key")


def add_resource_arguments(parser) -> None:
    """``--limit NAME=VALUE`` and ``--allow-dir DIR`` (both repeatable)."""
    parser.add_argument("--limit", action="append", default=[], metavar="NAME=VALUE",
                        help="raise (or lower) a resource limit for this run, e.g. --limit schedules=200 "
                             "(the README's Limits table lists them); repeatable")
    parser.add_argument("--allow-dir", action="append", default=[], type=Path, metavar="DIR",
                        help="let dossiers name files in DIR too (by default only files in each dossier's "
                             "own folder tree); repeatable")


def from_args(args):
    """The :class:`~gsi_assess.settings.AuthoritySettings` the authority's options give, or None when none
    was given."""
    settings_file, test_pki = getattr(args, "settings", None), getattr(args, "test_pki", None)
    limit_items, allowed = getattr(args, "limit", None) or [], getattr(args, "allow_dir", None) or []
    if settings_file is None and test_pki is None and not limit_items and not allowed:
        return None
    from .limits import parse_assignments
    from .settings import from_command_line

    return from_command_line(settings_file, test_pki, limits=parse_assignments(limit_items), allowed_dirs=allowed)
