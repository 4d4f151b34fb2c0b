"""Packages whose names are imported on first use, so that importing a package stays cheap.

A package lists what it exports and from which of its modules; :func:`lazy_exports` gives it the
module-level ``__getattr__`` (PEP 562) that imports a module the first time one of its names is
asked for. This keeps ``gsi-assess --help`` from importing numpy, WeasyPrint or Dask.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping
from typing import Any


def lazy_exports(package: str, exports: Mapping[str, str]) -> Callable[[str], Any]:
    """The ``__getattr__`` of ``package``: ``exports`` maps each public name to its submodule."""

    def __getattr__(name: str) -> Any:
        module = exports.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(f"{package}.{module}"), name)
        setattr(sys.modules[package], name, value)  # the next lookup is a plain attribute
        return value

    return __getattr__
