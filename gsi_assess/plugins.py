"""The plugin manager and the registry of everything plugins contribute.

Order of loading (built in a function, never at import time):

1. the hook specifications (:mod:`gsi_assess.hookspecs`);
2. the built-in plugins, registered exactly as a third party's would be;
3. every entry point in the group ``gsi_assess`` (installed distributions);
4. modules named in the environment variable ``GSI_ASSESS_PLUGINS``
   (comma-separated import paths; handy for trying a plugin without
   installing it);
5. plugin objects passed in by the caller (tests, embedding applications).

A plugin that fails to load is named in a warning and skipped; the rest still
load. A name registered twice keeps its first registration (so a third party
cannot silently replace a built-in) and the second is named in a warning.
"""

from __future__ import annotations

import importlib
import os
import warnings
from dataclasses import dataclass
from importlib.metadata import entry_points
from typing import Any, Iterable

import pluggy

from . import PROJECT_NAME, __version__, hookspecs
from .errors import PluginNotFound

BUILTIN_PLUGINS = (
    "gsi_assess.builtins.cycles",
    "gsi_assess.builtins.more_cycles",
    "gsi_assess.builtins.models",
    "gsi_assess.builtins.calibration",
    "gsi_assess.builtins.strategies",
    "gsi_assess.builtins.more_strategies",
    "gsi_assess.builtins.search",
    "gsi_assess.builtins.writers",
)
"""Modules of the built-in plugins, in registration order."""

ENV_PLUGINS = "GSI_ASSESS_PLUGINS"

KINDS = {
    "cycle": "gsi_assess_cycles",
    "vehicle_model": "gsi_assess_vehicle_models",
    "vehicle": "gsi_assess_vehicles",
    "shift_strategy": "gsi_assess_shift_strategies",
    "search_strategy": "gsi_assess_search_strategies",
    "report_writer": "gsi_assess_report_writers",
}
"""Registry kind → the hook that supplies it."""

KIND_LABELS = {
    "cycle": "cycle",
    "vehicle_model": "vehicle-model backend",
    "vehicle": "vehicle",
    "shift_strategy": "shift strategy",
    "search_strategy": "search strategy",
    "report_writer": "report writer",
}


class PluginLoadWarning(UserWarning):
    """A plugin could not be loaded or contributed something unusable."""


@dataclass(frozen=True)
class Provider:
    """Who supplied a registry entry."""

    plugin: str
    """Name the plugin is registered under."""
    distribution: str
    """Distribution that ships it (``gsi-assess`` for built-ins)."""
    version: str
    """Version of that distribution."""


@dataclass(frozen=True)
class Entry:
    """One registered item."""

    kind: str
    name: str
    spec: Any
    provider: Provider


class Registry:
    """Everything the loaded plugins offer, by kind and name."""

    def __init__(self, manager: pluggy.PluginManager, providers: dict[str, Provider]) -> None:
        self.manager = manager
        self._entries: dict[str, dict[str, Entry]] = {kind: {} for kind in KINDS}
        for kind, hook_name in KINDS.items():
            hook = getattr(manager.hook, hook_name)
            # get_hookimpls() lists implementations in registration order: built-ins first.
            for impl in hook.get_hookimpls():
                provider = providers.get(impl.plugin_name) or Provider(impl.plugin_name, "unknown", "unknown")
                try:
                    contributed = impl.function() or []
                except Exception as exc:  # a broken plugin must not take the others down
                    warnings.warn(f"plugin {impl.plugin_name!r} ({provider.distribution}) failed in "
                                  f"{hook_name}: {exc}", PluginLoadWarning, stacklevel=2)
                    continue
                for spec in contributed:
                    self._add(kind, spec, provider)

    def _add(self, kind: str, spec: Any, provider: Provider) -> None:
        name = getattr(spec, "name", None)
        if not isinstance(name, str) or not name:
            warnings.warn(f"plugin {provider.plugin!r} contributed a {KIND_LABELS[kind]} without a name; ignored",
                          PluginLoadWarning, stacklevel=3)
            return
        existing = self._entries[kind].get(name)
        if existing is not None:
            warnings.warn(f"{KIND_LABELS[kind]} {name!r} from plugin {provider.plugin!r} is already provided by "
                          f"{existing.provider.plugin!r}; keeping the first", PluginLoadWarning, stacklevel=3)
            return
        self._entries[kind][name] = Entry(kind, name, spec, provider)

    def names(self, kind: str) -> list[str]:
        """Registered names of ``kind``, sorted."""
        return sorted(self._entries[kind])

    def entries(self, kind: str) -> list[Entry]:
        """Registered entries of ``kind``, sorted by name."""
        return [self._entries[kind][n] for n in self.names(kind)]

    def entry(self, kind: str, name: str, *, field: str | None = None, file: str | None = None) -> Entry:
        """The entry ``name`` of ``kind``; an unknown name lists the installed ones."""
        try:
            return self._entries[kind][name]
        except KeyError:
            installed = ", ".join(self.names(kind)) or "none"
            raise PluginNotFound(
                f"unknown {KIND_LABELS[kind]} {name!r}",
                field=field, file=file,
                hint=f"installed: {installed}; `gsi-assess plugins` lists them with their distributions",
            ) from None

    def get(self, kind: str, name_or_spec: Any, **where) -> Any:
        """The spec registered as ``name_or_spec``, or ``name_or_spec`` itself if it is not a string."""
        if isinstance(name_or_spec, str):
            return self.entry(kind, name_or_spec, **where).spec
        return name_or_spec

    def as_records(self) -> list[dict]:
        """Every entry as a JSON-ready record (for ``gsi-assess plugins --json``)."""
        return [
            {"kind": kind, "name": e.name, "description": getattr(e.spec, "description", ""),
             "plugin": e.provider.plugin, "distribution": e.provider.distribution, "version": e.provider.version}
            for kind in KINDS for e in self.entries(kind)
        ]


def build_registry(extra_plugins: Iterable[Any] = (), *, load_entry_points: bool = True) -> Registry:
    """Build a plugin manager with every plugin loaded and return its registry."""
    manager = pluggy.PluginManager(PROJECT_NAME)
    manager.add_hookspecs(hookspecs)
    providers: dict[str, Provider] = {}

    for module_name in BUILTIN_PLUGINS:
        module = importlib.import_module(module_name)
        manager.register(module, name=module_name)
        providers[module_name] = Provider(module_name, "gsi-assess", __version__)

    if load_entry_points:
        for ep in sorted(entry_points(group=PROJECT_NAME), key=lambda e: e.name):
            dist = getattr(ep, "dist", None)
            dist_name = dist.name if dist is not None else "unknown"
            dist_version = dist.version if dist is not None else "unknown"
            _register_safely(manager, providers, ep.name, lambda ep=ep: ep.load(),
                             Provider(ep.name, dist_name, dist_version), f"entry point {ep.name!r} ({dist_name})")

    for module_name in filter(None, (m.strip() for m in os.environ.get(ENV_PLUGINS, "").split(","))):
        _register_safely(manager, providers, module_name, lambda m=module_name: importlib.import_module(m),
                         Provider(module_name, f"{ENV_PLUGINS} module", "unversioned"),
                         f"module {module_name!r} from {ENV_PLUGINS}")

    for plugin in extra_plugins:
        name = getattr(plugin, "__name__", None) or type(plugin).__name__
        _register_safely(manager, providers, name, lambda p=plugin: p,
                         Provider(name, "registered at runtime", "unversioned"), f"plugin {name!r}")

    return Registry(manager, providers)


def _register_safely(manager, providers, name, load, provider: Provider, label: str) -> None:
    if manager.has_plugin(name):
        warnings.warn(f"{label}: a plugin named {name!r} is already registered; skipped",
                      PluginLoadWarning, stacklevel=3)
        return
    try:
        plugin = load()
        manager.register(plugin, name=name)
    except Exception as exc:
        warnings.warn(f"{label} failed to load and was skipped: {type(exc).__name__}: {exc}",
                      PluginLoadWarning, stacklevel=3)
        return
    providers[name] = provider
