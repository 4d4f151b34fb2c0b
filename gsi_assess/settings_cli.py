"""``--settings FILE`` and ``--test-pki DIR``: the authority's choices on its command line.

Kept apart from :mod:`gsi_assess.settings` so that building the command line imports nothing
heavy; the settings file is read only when a command runs.
"""

from __future__ import annotations

from pathlib import Path

SETTINGS_FORMAT = "gsi-assess-authority-settings"


def add_arguments(parser) -> None:
    """Add ``--settings FILE`` and ``--test-pki DIR`` to an argparse (sub)command."""
    parser.add_argument("--settings", type=Path, default=None, metavar="FILE",
                        help=f"the authority's settings file ({SETTINGS_FORMAT}: the signing key, ...); "
                             "see `gsi-assess schema --settings`")
    parser.add_argument("--test-pki", type=Path, default=None, metavar="DIR",
                        help="sign with the TEST PKI in DIR, created there on first use (reports say they "
                             "are not approvals); for trying signed reports without a real key")


def from_args(args):
    """The :class:`~gsi_assess.settings.AuthoritySettings` that ``--settings``/``--test-pki`` give, or None
    when neither was given."""
    settings_file, test_pki = getattr(args, "settings", None), getattr(args, "test_pki", None)
    if settings_file is None and test_pki is None:
        return None
    from .settings import from_command_line

    return from_command_line(settings_file, test_pki)
