"""Where the package's data (cycles/, templates/) is found.

A wheel carries them as ``gsi_assess/_data/...`` (see pyproject.toml); a source
checkout or an editable install keeps them at the top of the repository.
"""

from __future__ import annotations

from pathlib import Path

_PACKAGE_DIR = Path(__file__).resolve().parent


def data_dir(name: str) -> Path:
    """Directory of the packaged data set ``name`` (``"cycles"`` or ``"templates"``)."""
    for candidate in (_PACKAGE_DIR / "_data" / name, _PACKAGE_DIR.parent / name):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(f"gsi-assess data directory {name!r} is missing from the installation")
