"""gsi-assess: how much fuel and CO2 does a gear shift indicator save?

The public API is small: :func:`gsi_assess.pipeline.run_assessment`, the
``hookimpl`` marker for plugins, and the typed results in
:mod:`gsi_assess.results`.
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

__all__ = ["PROJECT_NAME", "__version__", "hookimpl"]
