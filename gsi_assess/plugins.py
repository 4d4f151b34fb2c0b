"""Plugin discovery and the registry of everything plugins contribute.

Order of loading (built in a function, never at import time):

1. the hook specifications (:mod:`gsi_assess.hookspecs`);
2. the built-in plugins (:data:`BUILTIN_PLUGINS`), registered exactly as a third party's would be;
3. every entry point in the group ``gsi_assess`` (installed distributions), by name;
4. modules named in the environment variable ``GSI_ASSESS_PLUGINS``
   (comma-separated import paths; handy for trying a plugin without
   installing it);
5. plugin objects passed in by the caller (tests, embedding applications).

Discovery fails soft and loud. A plugin is **skipped, with one warning
naming it** (entry-point name, distribution, version) and every reason, when
it cannot be imported; when a function named like a hook lacks
``@gsi_assess.hookimpl``; when pluggy refuses to register it (its hook
arguments do not match the specification) or one of its hooks matches no
specification; when a hook raises, returns something other than a list of
the kind's specs, or returns a spec that breaks its contract
(:class:`~gsi_assess.contract.SpecError`). The other plugins still load, and
a dossier naming an item of a skipped plugin gets an error naming the plugin
and why it was skipped.

Two plugins giving the same name are both kept: ``gsi-assess plugins`` shows
the clash, a dossier using the bare name gets an error naming both
distributions, and a qualified name ``distribution:name`` (or
``plugin:name``) chooses one. Two distributions with the same entry-point
name both load (the second is registered as ``distribution:entry-point``).

Set ``GSI_ASSESS_TRACE=1`` to have pluggy trace every hook call to stderr and
to see the traceback of a plugin that fails during a run.
"""

from __future__ import annotations

import contextlib
import difflib
import importlib
import os
import re
import sys
import warnings
from dataclasses import dataclass
from importlib.metadata import entry_points
from typing import Any, Iterable, Iterator

import pluggy

from . import PROJECT_NAME, __version__, builtins, hookimpl, hookspecs
from .contract import KINDS, QUALIFIER_SEPARATOR, Kind, SpecError, kind
from .distributions import name_and_version
from .errors import PluginNotFound, UserError

BUILTIN_PLUGINS = builtins.MODULES
"""Modules of the built-in plugins, in registration order (what each offers: :mod:`gsi_assess.builtins`)."""

BUILTIN_DISTRIBUTION = "gsi-assess"
ENV_PLUGINS = "GSI_ASSESS_PLUGINS"
ENV_TRACE = "GSI_ASSESS_TRACE"
HOOK_PREFIX = "gsi_assess_"
"""Every hook's name starts with this; a plugin's function so named must be a marked hook implementation."""


class PluginLoadWarning(UserWarning):
    """A plugin could not be loaded or contributed something unusable, and was skipped."""


class PluginClash(PluginNotFound):
    """A dossier used a name that several plugins provide, without saying which."""


class PluginFault(UserError):
    """A plugin's callable raised or returned something outside its contract during a run."""


def tracing() -> bool:
    """True when ``GSI_ASSESS_TRACE`` asks for hook tracing and plugin tracebacks."""
    return os.environ.get(ENV_TRACE, "").strip().lower() not in ("", "0", "no", "false")


@dataclass(frozen=True)
class Provider:
    """Who supplied a registry entry."""

    plugin: str
    """Name of the plugin: its entry-point name (the module path for built-ins and env-var modules)."""
    distribution: str
    """Distribution that ships it (``gsi-assess`` for built-ins)."""
    version: str
    """Version of that distribution."""

    @property
    def builtin(self) -> bool:
        return self.distribution == BUILTIN_DISTRIBUTION and self.plugin in BUILTIN_PLUGINS

    def describe(self) -> str:
        """``plugin 'x' (distribution 1.2.3)``, for messages."""
        return f"plugin {self.plugin!r} ({self.distribution} {self.version})"


@dataclass(frozen=True)
class Entry:
    """One registered item."""

    kind: str
    name: str
    spec: Any
    provider: Provider

    @property
    def qualified_name(self) -> str:
        """``distribution:name``: the name that picks this entry even when another plugin has the same."""
        return f"{self.provider.distribution}{QUALIFIER_SEPARATOR}{self.name}"

    @property
    def description(self) -> str:
        """The item's one-line description (its spec's)."""
        return getattr(self.spec, "description", "")


class DeferredEntry(Entry):
    """A built-in item, listed from its declaration (:mod:`gsi_assess.builtins`); its spec is made, by
    importing the module and calling its hooks, the first time ``spec`` is asked for."""

    def __init__(self, kind_key: str, name: str, description: str, provider: Provider,
                 contributions: "_DeferredContributions") -> None:
        for attr, value in (("kind", kind_key), ("name", name), ("provider", provider),
                            ("_description", description), ("_contributions", contributions)):
            object.__setattr__(self, attr, value)

    def __getattr__(self, attr: str) -> Any:  # only reached while ``spec`` is not yet an attribute
        if attr != "spec":
            raise AttributeError(attr)
        spec = object.__getattribute__(self, "_contributions").spec(self.kind, self.name)
        object.__setattr__(self, "spec", spec)
        return spec

    @property
    def description(self) -> str:
        return object.__getattribute__(self, "_description")


@dataclass(frozen=True)
class BrokenPlugin:
    """A plugin discovery skipped, and why."""

    provider: Provider
    reasons: tuple[str, ...]
    withheld: tuple[tuple[str, str], ...] = ()
    """(kind, name) of the items it offered that were not registered because the plugin was skipped."""

    def message(self) -> str:
        return f"{self.provider.describe()} was skipped: " + "; ".join(self.reasons)


def _normalise(name: str) -> str:
    """Distribution names compare as PEP 503 says: case and runs of - _ . do not matter."""
    return re.sub(r"[-_.]+", "-", name).lower()


class Registry:
    """Everything the loaded plugins offer, by kind and name."""

    def __init__(self, manager: pluggy.PluginManager, broken: Iterable[BrokenPlugin] = ()) -> None:
        self.manager = manager
        self._entries: dict[str, dict[str, list[Entry]]] = {k.key: {} for k in KINDS}
        self.broken: list[BrokenPlugin] = list(broken)
        """Plugins that were skipped, with the reasons (``gsi-assess plugins`` lists them)."""

    def _add(self, entry: Entry) -> None:
        self._entries[entry.kind].setdefault(entry.name, []).append(entry)

    # ---------------------------------------------------------------- lookup
    def names(self, kind_key: str) -> list[str]:
        """Registered names of a kind, sorted."""
        return sorted(self._entries[kind_key])

    def entries(self, kind_key: str) -> list[Entry]:
        """Registered entries of a kind, sorted by name (then distribution, where names clash)."""
        return [e for n in self.names(kind_key) for e in
                sorted(self._entries[kind_key][n], key=lambda e: (e.provider.distribution, e.provider.plugin))]

    def clashes(self) -> list[tuple[str, str, list[Entry]]]:
        """(kind, name, entries) of every name more than one plugin provides."""
        return [(k.key, name, list(found)) for k in KINDS for name, found in sorted(self._entries[k.key].items())
                if len(found) > 1]

    def entry(self, kind_key: str, name: str, *, field: str | None = None, file: str | None = None) -> Entry:
        """The entry ``name`` (or ``distribution:name``) of a kind.

        An unknown name lists the installed ones (and any skipped plugin that
        offered it); a name several plugins provide is refused, naming their
        distributions and the qualified names that choose one.
        """
        label = kind(kind_key).label
        qualifier, _, bare = name.rpartition(QUALIFIER_SEPARATOR)
        found = self._entries[kind_key].get(bare, [])
        if qualifier:
            wanted = _normalise(qualifier)
            found = [e for e in found if wanted in (_normalise(e.provider.distribution), _normalise(e.provider.plugin))]
        if len(found) == 1:
            return found[0]
        if len(found) > 1:
            providers = " and ".join(f"{e.provider.distribution} {e.provider.version} (plugin {e.provider.plugin!r})"
                                     for e in found)
            choices = ", ".join(repr(e.qualified_name) for e in found)
            if len({e.provider.distribution for e in found}) < len(found):
                choices = ", ".join(repr(f"{e.provider.plugin}{QUALIFIER_SEPARATOR}{e.name}") for e in found)
            raise PluginClash(f"{label} {bare!r} is provided by {len(found)} plugins: {providers}", field=field,
                              file=file, hint=f"name the one you mean: {choices}")
        withheld = [b for b in self.broken if (kind_key, bare) in b.withheld]
        if withheld:
            raise PluginNotFound(f"{label} {bare!r} comes from {withheld[0].provider.describe()}, which was "
                                 f"skipped: {'; '.join(withheld[0].reasons)}", field=field, file=file,
                                 hint="fix or update that plugin (`gsi-assess plugins` lists what failed)")
        if qualifier and bare in self._entries[kind_key]:
            offered = ", ".join(repr(e.qualified_name) for e in self._entries[kind_key][bare])
            raise PluginNotFound(f"no {label} {bare!r} from {qualifier!r}", field=field, file=file,
                                 hint=f"installed: {offered}")
        installed = ", ".join(self.names(kind_key)) or "none"
        hint = f"installed: {installed}; `gsi-assess plugins` lists them with their distributions"
        if self.broken:
            hint += "; skipped because broken: " + ", ".join(b.provider.describe() for b in self.broken)
        raise PluginNotFound(f"unknown {label} {name!r}", field=field, file=file, hint=hint)

    def get(self, kind_key: str, name_or_spec: Any, **where) -> Any:
        """The spec registered as ``name_or_spec``, or ``name_or_spec`` itself if it is not a string."""
        if isinstance(name_or_spec, str):
            return self.entry(kind_key, name_or_spec, **where).spec
        return name_or_spec

    def as_records(self) -> list[dict]:
        """Every entry as a JSON-ready record (for ``gsi-assess plugins --json``)."""
        clashing = {(k, n) for k, n, _ in self.clashes()}
        return [
            {"kind": k.key, "name": e.name, "description": e.description,
             "plugin": e.provider.plugin, "distribution": e.provider.distribution, "version": e.provider.version,
             "qualified_name": e.qualified_name, "clash": (k.key, e.name) in clashing}
            for k in KINDS for e in self.entries(k.key)
        ]


# ------------------------------------------------------------------- runtime
@contextlib.contextmanager
def guarded(entry: Entry, what: str, *, field: str | None = None, file: str | None = None,
            passthrough: tuple[type[BaseException], ...] = ()) -> Iterator[None]:
    """Run a plugin's callable; a third-party plugin's unexpected exception becomes a :class:`PluginFault`
    naming the plugin, its distribution and version (exit 2, no traceback unless ``GSI_ASSESS_TRACE``).

    User errors pass through unchanged, as do ``passthrough`` exceptions (signals such as
    :class:`~gsi_assess.shifting.NotApplicable`). A built-in's exception is a bug of gsi-assess and
    propagates as it is.
    """
    try:
        yield
    except (UserError, *passthrough):
        raise
    except Exception as exc:
        if entry.provider.builtin:
            raise
        raise fault(entry, what, f"{type(exc).__name__}: {exc}", field=field, file=file) from exc


def fault(entry: Entry, what: str, problem: str, *, field: str | None = None, file: str | None = None) -> PluginFault:
    """A :class:`PluginFault`: ``entry``'s plugin broke its contract in ``what`` (e.g. ``build()``)."""
    return PluginFault(f"{kind(entry.kind).label} {entry.name!r} from {entry.provider.describe()} failed in "
                       f"{what}: {problem}", field=field, file=file,
                       hint="the plugin is at fault, not the dossier: update it or tell its authors"
                            + ("" if tracing() else f"; {ENV_TRACE}=1 shows the traceback"))


# ----------------------------------------------------------------- discovery
def _unmarked_hooks(plugin: Any) -> list[str]:
    """Reasons for functions named like hooks that pluggy would silently ignore (no ``@hookimpl``)."""
    reasons = []
    known = [k.hook for k in KINDS]
    marker = f"{PROJECT_NAME}_impl"
    for attr in sorted(dir(plugin)):
        if not attr.startswith(HOOK_PREFIX):
            continue
        try:
            value = getattr(plugin, attr)
        except Exception:  # noqa: BLE001 - a property raising is no hook either
            continue
        if not callable(value) or hasattr(value, marker):
            continue
        if attr in known:
            reasons.append(f"{attr}() is not marked @gsi_assess.hookimpl, so it would be ignored")
        else:
            reasons.append(_no_such_hook(attr, marked=False))
    return reasons


def _no_such_hook(name: str, *, marked: bool = True) -> str:
    known = [k.hook for k in KINDS]
    close = difflib.get_close_matches(name, known, n=1)
    text = f"{name}() matches no hook" + (" (and is not marked @gsi_assess.hookimpl)" if not marked else "")
    return text + (f"; did you mean {close[0]}?" if close else f"; hooks are {', '.join(known)}")


def _contributions(manager: pluggy.PluginManager, plugin: Any, others: list[Any]
                   ) -> tuple[list[tuple[Kind, Any]], list[str], list[tuple[str, str]]]:
    """Every spec ``plugin`` contributes (called through pluggy, so tracing shows the calls), what is wrong
    with them, and the (kind, name) of everything it offered, valid or not."""
    items: list[tuple[Kind, Any]] = []
    reasons: list[str] = []
    offered: list[tuple[str, str]] = []
    for k in KINDS:
        hook = getattr(manager.hook, k.hook)
        if not any(impl.plugin is plugin for impl in hook.get_hookimpls()):
            continue
        caller = manager.subset_hook_caller(k.hook, remove_plugins=others) if others else hook
        try:
            results = caller()
        except SpecError as exc:
            reasons.append(f"{k.hook}() built an invalid {k.spec_type.__name__}: {exc}")
            continue
        except Exception as exc:  # noqa: BLE001 - a broken plugin must not take the others down
            reasons.append(f"{k.hook}() raised {type(exc).__name__}: {exc}")
            continue
        for contributed in results:  # pluggy drops None results: an empty hook is fine
            for thing in contributed if isinstance(contributed, (list, tuple)) else [contributed]:
                if isinstance(getattr(thing, "name", None), str):
                    offered.append((k.key, thing.name))
            if isinstance(contributed, k.spec_type) or not isinstance(contributed, (list, tuple)):
                reasons.append(f"{k.hook}() returned {type(contributed).__name__}, expected a list of "
                               f"{k.spec_type.__name__}" + (" (wrap it: return [spec])"
                                                            if isinstance(contributed, k.spec_type) else ""))
                continue
            for i, spec in enumerate(contributed):
                if not isinstance(spec, k.spec_type):
                    reasons.append(f"{k.hook}() item {i} is a {type(spec).__name__}, expected "
                                   f"{k.spec_type.__module__.replace('.contract', '')}.{k.spec_type.__name__}")
                    continue
                try:
                    spec.validate()
                except SpecError as exc:
                    reasons.append(f"{k.hook}() item {i}: {exc}")
                    continue
                items.append((k, spec))
    seen: set[tuple[str, str]] = set()
    for k, spec in items:
        if (k.key, spec.name) in seen:
            reasons.append(f"it offers {k.label} {spec.name!r} twice")
        seen.add((k.key, spec.name))
    return items, reasons, offered


class _BuiltinPlugin:
    """A built-in module as pluggy sees it before the module is imported: one hook implementation per
    kind the module declares (:func:`gsi_assess.builtins.offers`), which imports the module and calls
    the module's own hook."""

    def __init__(self, module_name: str, kind_keys: Iterable[str]) -> None:
        self.__name__ = module_name
        for k in map(kind, kind_keys):
            setattr(self, k.hook, self._forwarding(module_name, k.hook))

    @staticmethod
    def _forwarding(module_name: str, hook_name: str):
        @hookimpl
        def forward():
            return getattr(importlib.import_module(module_name), hook_name)()

        forward.__name__ = forward.__qualname__ = hook_name
        return forward


class _DeferredContributions:
    """The specs of one built-in plugin, made on first use and checked against its declaration."""

    def __init__(self, manager: pluggy.PluginManager, plugin: _BuiltinPlugin, declared: dict[str, dict[str, str]]
                 ) -> None:
        self.manager = manager
        self.plugin = plugin
        self.declared = declared
        self._specs: dict[tuple[str, str], Any] | None = None

    def spec(self, kind_key: str, name: str) -> Any:
        if self._specs is None:
            self._specs = self._make()
        return self._specs[(kind_key, name)]

    def _make(self) -> dict[tuple[str, str], Any]:
        others = [p for p in self.manager.get_plugins() if p is not self.plugin]
        items, reasons, _ = _contributions(self.manager, self.plugin, others)
        made = {(k.key, spec.name): spec for k, spec in items}
        declared = {(k, n): d for k, names in self.declared.items() for n, d in names.items()}
        wrong = sorted(key for key in set(made) | set(declared)
                       if key not in made or made[key].description != declared.get(key))
        if reasons or wrong:  # a bug of gsi-assess, not of the user's installation
            raise RuntimeError(f"built-in plugin {self.plugin.__name__} does not offer what gsi_assess.builtins "
                               f"declares: " + "; ".join(reasons + [f"{k} {n!r}" for k, n in wrong]))
        return made


class _Discovery:
    """One run of discovery: registers plugins one by one, keeping the good and naming the bad."""

    def __init__(self) -> None:
        self.manager = pluggy.PluginManager(PROJECT_NAME)
        self.manager.add_hookspecs(hookspecs)
        if tracing():
            self.manager.trace.root.setwriter(sys.stderr.write)
            self.manager.enable_tracing()
        self.registry = Registry(self.manager)
        self.plugins: list[Any] = []

    def add(self, name: str, load, provider: Provider) -> None:
        if self.manager.has_plugin(name):
            name = f"{provider.distribution}{QUALIFIER_SEPARATOR}{name}"
        if self.manager.has_plugin(name):
            self._skip(provider, [f"a plugin named {name!r} is already registered"])
            return
        try:
            plugin = load()
        except Exception as exc:  # noqa: BLE001 - named and skipped, the rest still load
            self._skip(provider, [f"it failed to load: {type(exc).__name__}: {exc}"])
            return
        reasons = _unmarked_hooks(plugin)
        if reasons:
            self._skip(provider, reasons)
            return
        try:
            self.manager.register(plugin, name=name)
        except pluggy.PluginValidationError as exc:
            self._skip(provider, [f"pluggy refused it: {' '.join(str(exc).split())}"])
            return
        except ValueError as exc:  # already registered under another name
            self._skip(provider, [str(exc)])
            return
        unknown = [hc.name for hc in (self.manager.get_hookcallers(plugin) or []) if hc.spec is None]
        if unknown:
            self.manager.unregister(plugin)
            self._skip(provider, [_no_such_hook(n) for n in sorted(unknown)])
            return
        items, reasons, offered = _contributions(self.manager, plugin, self.plugins)
        if reasons:
            self.manager.unregister(plugin)
            self._skip(provider, reasons, withheld=tuple(offered))
            return
        self.plugins.append(plugin)
        for k, spec in items:
            self.registry._add(Entry(k.key, spec.name, spec, provider))

    def add_builtin(self, module_name: str) -> None:
        """Register a built-in module from its declaration; its hooks run when one of its specs is used."""
        declared = builtins.offers(module_name)
        plugin = _BuiltinPlugin(module_name, declared)
        self.manager.register(plugin, name=module_name)
        self.plugins.append(plugin)
        provider = Provider(module_name, BUILTIN_DISTRIBUTION, __version__)
        contributions = _DeferredContributions(self.manager, plugin, declared)
        for kind_key, names in declared.items():
            for name, description in names.items():
                self.registry._add(DeferredEntry(kind_key, name, description, provider, contributions))

    def _skip(self, provider: Provider, reasons: list[str], withheld: tuple = ()) -> None:
        broken = BrokenPlugin(provider, tuple(reasons), withheld)
        self.registry.broken.append(broken)
        warnings.warn(broken.message(), PluginLoadWarning, stacklevel=4)

    def finish(self) -> Registry:
        try:
            self.manager.check_pending()  # every hook implementation left matches a specification
        except pluggy.PluginValidationError as exc:  # pragma: no cover - add() unregisters such plugins
            warnings.warn(str(exc), PluginLoadWarning, stacklevel=3)
        return self.registry


def build_registry(extra_plugins: Iterable[Any] = (), *, load_entry_points: bool = True) -> Registry:
    """Build a plugin manager with every plugin loaded and return its registry."""
    discovery = _Discovery()
    for module_name in BUILTIN_PLUGINS:
        discovery.add_builtin(module_name)

    if load_entry_points:
        found = sorted(entry_points(group=PROJECT_NAME),
                       key=lambda e: (e.name, getattr(getattr(e, "dist", None), "name", "") or ""))
        for ep in found:
            dist = getattr(ep, "dist", None)
            provider = Provider(ep.name, *(name_and_version(dist) if dist is not None else ("unknown", "unknown")))
            discovery.add(ep.name, ep.load, provider)

    for module_name in filter(None, (m.strip() for m in os.environ.get(ENV_PLUGINS, "").split(","))):
        discovery.add(module_name, lambda m=module_name: importlib.import_module(m),
                      Provider(module_name, f"{ENV_PLUGINS} module", "unversioned"))

    for plugin in extra_plugins:
        name = getattr(plugin, "__name__", None) or type(plugin).__name__
        discovery.add(name, lambda p=plugin: p, Provider(name, "registered at runtime", "unversioned"))

    return discovery.finish()
