"""Where data files are found: gsi-assess's own (cycles/, templates/) and plugins' package resources.

gsi-assess's data: a wheel carries them as ``gsi_assess/_data/...`` (see
pyproject.toml); a source checkout or an editable install keeps them at the
top of the repository (:func:`data_dir`).

A plugin's files (fuel maps, traces, recordings) are **package resources**:
files inside the plugin's import package, shipped in its wheel (hatchling and
setuptools include them when they sit in the package folder). They are named
by package and relative path (:class:`PluginResource`), never by where the
package happens to be installed, so results.json — which records each one as
``{"package": ..., "path": ..., "sha256": ...}`` — is byte-identical wherever
the plugin is installed. A relative ``file:`` in a vehicle plugin's sections
resolves against its package this way.
"""

from __future__ import annotations

import atexit
import contextlib
import hashlib
import importlib.resources
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

from .errors import UserError

_PACKAGE_DIR = Path(__file__).resolve().parent


def data_dir(name: str) -> Path:
    """Directory of the packaged data set ``name`` (``"cycles"`` or ``"templates"``)."""
    for candidate in (_PACKAGE_DIR / "_data" / name, _PACKAGE_DIR.parent / name):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(f"gsi-assess data directory {name!r} is missing from the installation")


_EXTRACTED = contextlib.ExitStack()
"""Resources of zipped installations extracted to temporary files; removed when the process exits."""
atexit.register(_EXTRACTED.close)


def _clean_relative(path: str) -> str:
    """``path`` as a normalised relative POSIX path inside a package, or ValueError."""
    pure = PurePosixPath(str(path).replace("\\", "/"))
    if pure.is_absolute() or not pure.parts or any(part in ("..", "") for part in pure.parts):
        raise ValueError(f"{path!r} is not a relative path inside the package (no '..', not absolute)")
    return pure.as_posix()


@dataclass(frozen=True)
class PluginResource:
    """A file shipped inside an importable package, named independently of where it is installed."""

    package: str
    """Import name of the package, e.g. ``gsi_assess_examples``."""
    path: str
    """POSIX path relative to the package folder, e.g. ``maps/fuel_map.csv``."""

    def __str__(self) -> str:
        return f"{self.package}:{self.path}"

    def _traversable(self):
        return importlib.resources.files(self.package).joinpath(*PurePosixPath(self.path).parts)

    def exists(self) -> bool:
        """True if the package ships this file."""
        try:
            return self._traversable().is_file()
        except (ModuleNotFoundError, TypeError):
            return False

    def read_bytes(self) -> bytes:
        return self._traversable().read_bytes()

    def read_text(self, encoding: str = "utf-8") -> str:
        return self._traversable().read_text(encoding=encoding)

    def sha256(self) -> str:
        """SHA-256 of the file's bytes (hex)."""
        return hashlib.sha256(self.read_bytes()).hexdigest()

    def local_path(self) -> Path:
        """A path on this machine holding the file (the file itself for ordinary installs; an extracted
        copy, kept for the life of the process, for zipped ones)."""
        traversable = self._traversable()
        if isinstance(traversable, Path):
            return traversable
        return Path(_EXTRACTED.enter_context(importlib.resources.as_file(traversable)))


def package_root(package: str) -> Path:
    """The folder of an importable package (for listing its resources with glob patterns)."""
    root = importlib.resources.files(package)
    if not isinstance(root, Path):
        return Path(_EXTRACTED.enter_context(importlib.resources.as_file(root)))
    return root


def plugin_resource(package: str, path: str) -> PluginResource:
    """The resource ``path`` of ``package``; :class:`~gsi_assess.errors.UserError` if it is not shipped.

    Use it in a plugin to read its own data files::

        trace = plugin_resource(__package__, "traces/hill_loop.csv")
        text = trace.read_text()
    """
    try:
        clean = _clean_relative(path)
    except ValueError as exc:
        raise UserError(f"resource {path!r} of package {package!r}: {exc}") from None
    resource = PluginResource(package, clean)
    if not resource.exists():
        raise UserError(f"package {package!r} ships no file {clean!r}",
                        hint="a plugin's data files must sit inside its package folder and be included in "
                             "its wheel")
    return resource
