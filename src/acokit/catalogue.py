"""The catalogue of strategy plugins and named variants, fed by the ``acokit`` entry points.

Built-in strategies (the ``acokit_plugins`` package) arrive on the same path as a third-party
package: an entry point in group ``acokit`` names a module (or object) that implements
`acokit_register`, the one hook of the catalogue (its spec is here; `acokit.hookspecs` lists it
beside the phase hooks).

A package cannot take acokit down. Each entry point is imported and registers into a registry
of its own; it joins the catalogue only if both went cleanly (any ``Exception``, and
``SystemExit``, is caught) and none of its plugin or variant names is taken. Otherwise the
whole package is left out, with one line on stderr naming the distribution, the entry point
and the error, and the refusal is kept in ``Registry.refused``: looking up a name that is not
there appends it, so a command that needs the package fails with its error while every other
command works. The built-ins load first and so keep their names.
"""

from __future__ import annotations

import functools
import importlib.metadata
import sys
import threading
from collections.abc import Mapping
from typing import Any

import attrs
import pluggy

from acokit.errors import ConfigError, PluginError
from acokit.plugin import Plugin
from acokit.variant import PluginSpec, Variant, use_as_default_registry

ENTRY_POINT_GROUP = "acokit"
BUILTINS = "acokit_plugins"
"""The module of the built-in plugins' entry point, loaded before any other."""


@attrs.frozen
class PluginInfo:
    """A registered plugin class."""

    cls: type[Plugin]

    @property
    def origin(self) -> str:
        """Where the class came from (``"acokit 0.1.0"``), looked up when asked: it scans every
        installed package's files once, a third of a second that a solve does not need."""
        return _origin(self.cls)


@attrs.frozen
class Refusal:
    """A package of the ``acokit`` entry-point group that was left out of the catalogue."""

    package: str
    """The distribution and its version (``"acokit-foo 1.0"``), or the entry point when it
    has no distribution."""
    entry_point: str
    """The entry point as its package declares it (``"foo = acokit_foo"``)."""
    error: str
    """Why, in one line: the exception's type and message, or the names already taken."""
    names: frozenset[str] | None = None
    """The plugin and variant names it registered (refused for a name conflict), or None when
    it failed before they were known."""

    def warning(self) -> str:
        """The line printed on stderr when the catalogue loads."""
        return (f"acokit: warning: package {self.package} (entry point '{self.entry_point}') "
                f"failed to load; its plugins are left out: {self.error}")  # fmt: skip

    def note(self) -> str:
        """What a failed lookup appends."""
        return f"(package {self.package} failed to load: {self.error})"

    def concerns(self, name: str) -> bool:
        """Whether a lookup of ``name`` may have failed because of this package."""
        return self.names is None or name in self.names


class Registry:
    """Named plugin classes and variants; what `acokit_register` hooks fill.

    ``refused`` lists the entry-point packages the catalogue left out (``Refusal``: package,
    entry point, error); the error of an unknown plugin or variant name names them."""

    def __init__(self) -> None:
        self.plugins: dict[str, PluginInfo] = {}
        self.variants: dict[str, Variant] = {}
        self.refused: list[Refusal] = []

    def plugin(self, cls: type[Plugin]) -> None:
        """Register a strategy plugin class under ``cls.name``.

        Args:
            cls: a subclass of [`Plugin`][acokit.Plugin].

        Raises:
            PluginError: ``cls`` is no Plugin subclass, fails its own check, or its name is
                taken.
        """
        if not (isinstance(cls, type) and issubclass(cls, Plugin)):
            raise PluginError(f"registered plugin {cls!r} is not a subclass of acokit.Plugin")
        cls.check()
        if cls.name in self.plugins and self.plugins[cls.name].cls is not cls:
            raise PluginError(
                f"plugin name '{cls.name}' is registered twice "
                f"({self.plugins[cls.name].origin} and {_origin(cls)})"
            )
        self.plugins[cls.name] = PluginInfo(cls)

    def variant(
        self,
        name: str,
        plugins: list[str | tuple[str, dict[str, Any]]],
        description: str = "",
        source: str = "",
        approximation: bool = False,
    ) -> None:
        """Register a named composition of plugins (names or ``(name, params)`` pairs).

        Args:
            name: the variant's name.
            plugins: its plugins, in order.
            description: one line for ``acokit variants``.
            source: where the composition comes from (a paper, "acokit").
            approximation: the composition reconstructs a published one.

        Raises:
            PluginError: the name is registered twice.
        """
        if name in self.variants:
            raise PluginError(f"variant name '{name}' is registered twice")
        specs = tuple(PluginSpec.of(p) for p in plugins)
        self.variants[name] = Variant(name, specs, description, source, approximation, self)

    def plugin_class(self, name: str) -> type[Plugin]:
        """The plugin class registered as ``name``.

        Args:
            name: the plugin's name.

        Returns:
            The class.

        Raises:
            PluginError: no plugin of that name (the message lists the installed ones).
        """
        return self._lookup(self.plugins, name, "plugin", "installed plugins", PluginError).cls

    def get_variant(self, name: str) -> Variant:
        """The variant registered as ``name``.

        Args:
            name: the variant's name.

        Returns:
            The variant.

        Raises:
            ConfigError: no variant of that name (the message lists the known ones).
        """
        return self._lookup(self.variants, name, "variant", "known variants", ConfigError)

    def _lookup(self, table: dict[str, Any], name: str, what: str, listed: str,
                error: type[Exception]) -> Any:  # fmt: skip
        """``table[name]``, or ``error`` naming the unknown name, the names there are and the
        refused packages that may have held it."""
        if name in table:
            return table[name]
        notes = "".join(f" {r.note()}" for r in self.refused if r.concerns(name))
        raise error(f"unknown {what} '{name}'; {listed}: {', '.join(sorted(table))}{notes}")

    def copy(self) -> Registry:
        """A registry with the same plugins and variants, to extend without touching this one
        (tests register their own plugins in a copy of the catalogue).

        Returns:
            The copy.
        """
        other = Registry()
        other.plugins = dict(self.plugins)
        other.variants = {n: attrs.evolve(v, registry=other) for n, v in self.variants.items()}
        other.refused = list(self.refused)
        return other

    def __reduce_ex__(self, protocol: Any) -> Any:
        """The catalogue is sent to another process as a call of that process's own
        `catalogue` (its plugin classes would travel by name anyway): pickled whole, every
        plugin and variant would travel with each experiment task. Other registries (a
        test's copy) are pickled whole.

        Args:
            protocol: the pickle protocol.

        Returns:
            ``(catalogue, ())`` for the catalogue, else the default reduction.
        """
        if catalogue.cache_info().currsize and catalogue() is self:
            return catalogue, ()
        return super().__reduce_ex__(protocol)

    def load(self, module: Any) -> None:
        """Register plugins from an object implementing ``acokit_register`` (tests, scripts).

        Args:
            module: a module or object with an ``acokit_register(registry)`` hook.
        """
        pm = _manager()
        pm.register(module)
        pm.hook.acokit_register(registry=self)


@pluggy.HookspecMarker("acokit")
def acokit_register(registry: Registry) -> None:
    """Declare strategy plugins and named variants.

    Called once per process on every module of the ``acokit`` entry-point group.

    Args:
        registry: call ``registry.plugin(PluginClass)`` for each strategy plugin class and
            ``registry.variant(name, plugins=[...], description=..., source=...)`` for each
            named composition.
    """


def _manager() -> pluggy.PluginManager:
    pm = pluggy.PluginManager("acokit")
    pm.add_hookspecs(sys.modules[__name__])  # this module's one spec, acokit_register
    return pm


@functools.cache
def _distributions() -> Mapping[str, list[str]]:
    return importlib.metadata.packages_distributions()  # scans every installed file: once


def _origin(cls: type) -> str:
    top = cls.__module__.split(".")[0]
    dists = _distributions().get(top, [])
    for dist in dists:
        return f"{dist} {importlib.metadata.version(dist)}"
    return f"module {cls.__module__}"


def _one_line(exc: BaseException) -> str:
    """``"ModuleNotFoundError: No module named 'x'"``: type and message, on one line."""
    message = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {message}" if message else type(exc).__name__


def _package(ep: importlib.metadata.EntryPoint) -> str:
    dist = ep.dist
    if dist is None or not dist.metadata["Name"]:
        return f"entry point '{ep.name} = {ep.value}'"
    return f"{dist.metadata['Name']} {dist.version}"


def _entry_points() -> list[importlib.metadata.EntryPoint]:
    """The group's entry points, the built-ins first, then by distribution and name (so that
    which of two packages wins a name does not depend on the order of ``sys.path``)."""
    eps = importlib.metadata.entry_points(group=ENTRY_POINT_GROUP)
    return sorted(eps, key=lambda ep: (ep.module != BUILTINS, _package(ep).lower(), ep.name))


def _add_package(
    registry: Registry, ep: importlib.metadata.EntryPoint, owners: dict[tuple[str, str], str]
) -> Refusal | None:
    """Import one entry point and merge what it registers into ``registry``: all or nothing.
    ``owners`` maps ``("plugin" | "variant", name)`` to the package that holds it."""
    package, declared = _package(ep), f"{ep.name} = {ep.value}"
    scratch = Registry()
    try:
        scratch.load(ep.load())
    except (Exception, SystemExit) as exc:  # not KeyboardInterrupt: Ctrl-C still stops us
        return Refusal(package, declared, _one_line(exc))
    taken = [("plugin", n) for n, info in scratch.plugins.items()
             if n in registry.plugins and registry.plugins[n].cls is not info.cls]  # fmt: skip
    taken += [("variant", n) for n in scratch.variants if n in registry.variants]
    if taken:
        (kind, name), more = taken[0], len(taken) - 1
        error = f"{kind} name '{name}' is already registered by {owners[kind, name]}"
        if more:
            error += f" (and {more} more of its names are taken)"
        return Refusal(package, declared, error, frozenset([*scratch.plugins, *scratch.variants]))
    for name, info in scratch.plugins.items():
        registry.plugins.setdefault(name, info)
        owners.setdefault(("plugin", name), package)
    for name, variant in scratch.variants.items():
        registry.variants[name] = attrs.evolve(variant, registry=registry)
        owners["variant", name] = package
    return None


_loading = threading.local()


@functools.cache
def catalogue() -> Registry:
    """The process-wide catalogue, loaded once from the ``acokit`` entry-point group.

    A package that fails to import or register, or that registers a name already taken, is
    left out whole with one warning line on stderr (not a Python warning: under pytest's
    ``filterwarnings = error`` that would make the catalogue itself raise) and listed in
    ``refused``.

    Returns:
        The registry (the same object on every call).

    Raises:
        PluginError: a plugin's registration calls ``catalogue()`` itself.
    """
    if getattr(_loading, "active", False):  # a package's import or hook asked for it
        raise PluginError("acokit.catalogue() was called while the catalogue was loading")
    _loading.active = True
    try:
        registry = Registry()
        owners: dict[tuple[str, str], str] = {}
        for ep in _entry_points():
            refusal = _add_package(registry, ep, owners)
            if refusal is not None:
                registry.refused.append(refusal)
                print(refusal.warning(), file=sys.stderr)
    finally:
        _loading.active = False
    if not registry.plugins:
        print("acokit: no plugins found; is the acokit package installed?", file=sys.stderr)
    return registry


use_as_default_registry(catalogue)
