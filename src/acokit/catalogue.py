"""The catalogue of strategy plugins and named variants, fed by the ``acokit`` entry points.

Built-in strategies (the ``acokit_plugins`` package) arrive on the same path as a third-party
package: an entry point in group ``acokit`` names a module (or object) that implements
`acokit.hookspecs.acokit_register`.
"""

from __future__ import annotations

import functools
import importlib.metadata
import sys
from typing import Any

import attrs
import pluggy

from acokit import hookspecs
from acokit import variant as variant_module
from acokit.errors import ConfigError, PluginError
from acokit.plugin import Plugin
from acokit.variant import PluginSpec, Variant

ENTRY_POINT_GROUP = "acokit"


@attrs.frozen
class PluginInfo:
    """A registered plugin class."""

    cls: type[Plugin]

    @property
    def origin(self) -> str:
        """Where the class came from (``"acokit 0.1.0"``), looked up when asked: it scans every
        installed package's files once, a third of a second that a solve does not need."""
        return _origin(self.cls)


class Registry:
    """Named plugin classes and variants; what `acokit_register` hooks fill."""

    def __init__(self) -> None:
        self.plugins: dict[str, PluginInfo] = {}
        self.variants: dict[str, Variant] = {}

    def plugin(self, cls: type[Plugin]) -> None:
        """Register a strategy plugin class under ``cls.name``."""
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
        """Register a named composition of plugins (names or ``(name, params)`` pairs)."""
        if name in self.variants:
            raise PluginError(f"variant name '{name}' is registered twice")
        specs = tuple(PluginSpec.of(p) for p in plugins)
        self.variants[name] = Variant(name, specs, description, source, approximation, self)

    def plugin_class(self, name: str) -> type[Plugin]:
        try:
            return self.plugins[name].cls
        except KeyError:
            raise PluginError(
                f"unknown plugin '{name}'; installed plugins: {', '.join(sorted(self.plugins))}"
            ) from None

    def get_variant(self, name: str) -> Variant:
        try:
            return self.variants[name]
        except KeyError:
            raise ConfigError(
                f"unknown variant '{name}'; known variants: {', '.join(sorted(self.variants))}"
            ) from None

    def copy(self) -> Registry:
        """A registry with the same plugins and variants, to extend without touching this one
        (tests register their own plugins in a copy of the catalogue)."""
        other = Registry()
        other.plugins = dict(self.plugins)
        other.variants = {n: attrs.evolve(v, registry=other) for n, v in self.variants.items()}
        return other

    def __reduce_ex__(self, protocol: Any) -> Any:
        """The catalogue is sent to another process as a call of that process's own
        `catalogue` (its plugin classes would travel by name anyway): pickled whole, it made
        each experiment task 13 KB and half a millisecond to send. Other registries (a
        test's copy) are pickled whole."""
        if catalogue.cache_info().currsize and catalogue() is self:
            return catalogue, ()
        return super().__reduce_ex__(protocol)

    def load(self, module: Any) -> None:
        """Register plugins from an object implementing ``acokit_register`` (tests, scripts)."""
        pm = _manager()
        pm.register(module)
        pm.hook.acokit_register(registry=self)


def _manager() -> pluggy.PluginManager:
    pm = pluggy.PluginManager("acokit")
    pm.add_hookspecs(hookspecs)
    return pm


@functools.cache
def _distributions() -> dict[str, list[str]]:
    return importlib.metadata.packages_distributions()  # scans every installed file: once


def _origin(cls: type) -> str:
    top = cls.__module__.split(".")[0]
    dists = _distributions().get(top, [])
    for dist in dists:
        return f"{dist} {importlib.metadata.version(dist)}"
    return f"module {cls.__module__}"


@functools.cache
def catalogue() -> Registry:
    """The process-wide catalogue, loaded once from the ``acokit`` entry-point group."""
    pm = _manager()
    try:
        pm.load_setuptools_entrypoints(ENTRY_POINT_GROUP)
    except Exception as exc:  # a broken third-party package must be named, not crash us raw
        raise PluginError(
            f"loading entry points of group '{ENTRY_POINT_GROUP}' failed: {exc}"
        ) from exc
    registry = Registry()
    pm.hook.acokit_register(registry=registry)
    if not registry.plugins:
        print("acokit: no plugins found; is the acokit package installed?", file=sys.stderr)
    return registry


variant_module.default_registry = catalogue
