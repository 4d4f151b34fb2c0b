"""gsi-assess: how much fuel and CO2 does a gear shift indicator save?

The public API: :func:`run`, :func:`load` and :func:`read_results` (:mod:`gsi_assess.api`), whose
:class:`Results` hold the typed results (:mod:`gsi_assess.results`) and give them as pandas
DataFrames; the ``hookimpl`` marker for plugins. Names are imported on first use, so
``import gsi_assess`` stays cheap.
"""

from importlib.metadata import PackageNotFoundError, version as _dist_version

import pluggy

PROJECT_NAME = "gsi_assess"
"""Name of the pluggy project and of the entry-point group plugins register under."""

hookimpl = pluggy.HookimplMarker(PROJECT_NAME)
"""Marker for hook implementations: ``@gsi_assess.hookimpl``."""

try:
    __version__ = _dist_version("gsi-assess")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0.0.0+source"

from .lazy import lazy_exports

_EXPORTS = {"Assessment": "api", "Results": "api", "load": "api", "read_results": "api", "run": "api"}

__all__ = ["PROJECT_NAME", "__version__", "hookimpl", *sorted(_EXPORTS)]

__getattr__ = lazy_exports(__name__, _EXPORTS)
