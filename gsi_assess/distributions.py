"""Names and versions of installed distributions, read from the head of their metadata file.

``importlib.metadata`` parses a distribution's whole metadata file as an e-mail message to give its
name or version (a few milliseconds for each, and the files of large packages are long); the core
metadata format puts both among the header lines at the top, which is all this reads. What it
returns is what ``Distribution.name`` and ``Distribution.version`` return.
"""

from __future__ import annotations

from importlib.metadata import Distribution, distribution


def _header(dist: Distribution, field: str) -> str | None:
    prefix = f"{field}:"
    for line in (dist.read_text("METADATA") or dist.read_text("PKG-INFO") or "").splitlines():
        if not line:  # the end of the headers
            break
        if line.startswith(prefix):
            return line[len(prefix):].strip()
    return None


def name_and_version(dist: Distribution) -> tuple[str, str]:
    """``(dist.name, dist.version)``."""
    name, version = _header(dist, "Name"), _header(dist, "Version")
    return (dist.name if name is None else name), (dist.version if version is None else version)


def installed_version(name: str) -> str:
    """The version of the installed distribution ``name`` (raises ``PackageNotFoundError`` if there is none)."""
    return name_and_version(distribution(name))[1]
