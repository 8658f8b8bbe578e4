"""Variants: named, frozen compositions of plugins with their parameters."""

from __future__ import annotations

import tomllib
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import attrs

from acokit.errors import ConfigError


def read_toml(path: str | Path, what: str) -> dict[str, Any]:
    """The table of a TOML file, or one ConfigError line saying why it cannot be read."""
    path = Path(path)
    try:
        return tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ConfigError(f"{what} file not found: {path}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{what} file {path} is not valid TOML: {exc}") from None
    except (OSError, UnicodeDecodeError, ValueError) as exc:  # ValueError: a NUL in the name
        raise ConfigError(f"{what} file {path} cannot be read: {exc}") from None


def _list(data: Mapping[str, Any], key: str) -> list[Any]:
    value = data.get(key, [])
    if not isinstance(value, list):
        raise ConfigError(f"variant spec key '{key}' must be a list: {value!r}")
    return value


@attrs.frozen
class PluginSpec:
    """One plugin of a variant: its name and the parameters that differ from its defaults."""

    name: str
    params: tuple[tuple[str, Any], ...] = ()

    @classmethod
    def of(cls, item: Any) -> PluginSpec:
        """From ``"name"``, ``("name", {params})``, ``{"name": ..., **params}`` or a spec."""
        if isinstance(item, PluginSpec):
            return item
        if isinstance(item, str):
            return cls(item)
        if isinstance(item, tuple) and len(item) == 2 and isinstance(item[0], str):
            return cls(item[0], tuple(sorted(dict(item[1]).items())))
        if isinstance(item, Mapping) and isinstance(item.get("name"), str):
            params = {k: v for k, v in item.items() if k != "name"}
            return cls(item["name"], tuple(sorted(params.items())))
        raise ConfigError(f"a plugin entry must be a name or a table with 'name': {item!r}")

    @property
    def kwargs(self) -> dict[str, Any]:
        return dict(self.params)

    def updated(self, **params: Any) -> PluginSpec:
        return PluginSpec(self.name, tuple(sorted({**self.kwargs, **params}.items())))

    def __str__(self) -> str:
        inner = ", ".join(f"{k}={v!r}" for k, v in self.params)
        return f"{self.name}({inner})" if inner else self.name


@attrs.frozen
class Variant:
    """A named composition of plugins; a colony's plugin manager holds exactly these."""

    name: str
    plugins: tuple[PluginSpec, ...]
    description: str = ""
    source: str = ""
    approximation: bool = False

    @classmethod
    def compose(cls, plugins: Iterable[Any], name: str = "custom") -> Variant:
        """A variant from a list of plugin names or ``(name, params)`` pairs."""
        specs = tuple(PluginSpec.of(p) for p in plugins)
        if not specs:
            raise ConfigError("a variant needs at least one plugin")
        return cls(name, specs)

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], name: str = "custom") -> Variant:
        """From a mapping with ``plugins = [...]`` or ``base = "pfaco"`` plus ``add``/``remove``
        and ``params`` (overrides routed to every plugin with that parameter)."""
        from acokit.catalogue import catalogue

        allowed = {"name", "base", "plugins", "add", "remove", "params", "description"}
        unknown = sorted(set(data) - allowed)
        if unknown:
            raise ConfigError(
                f"variant spec has unknown key {', '.join(map(repr, unknown))}; "
                f"allowed: {', '.join(sorted(allowed))}"
            )
        for key in ("name", "base", "description"):
            if not isinstance(data.get(key, ""), str):
                raise ConfigError(f"variant spec key '{key}' must be a string: {data[key]!r}")
        name = data.get("name", name)
        if "base" in data and "plugins" in data:
            raise ConfigError("variant spec takes 'base' or 'plugins', not both")
        if "base" in data:
            variant = attrs.evolve(catalogue().get_variant(data["base"]), name=name)
        elif "plugins" in data:
            variant = cls.compose(_list(data, "plugins"), name)
        else:
            raise ConfigError("variant spec needs 'plugins = [...]' or 'base = \"NAME\"'")
        for removed in _list(data, "remove"):
            variant = variant.without(removed)
        for added in _list(data, "add"):
            variant = variant.with_plugin(added)
        params = data.get("params", {})
        if not isinstance(params, Mapping):
            raise ConfigError(f"variant spec key 'params' must be a table: {params!r}")
        variant = variant.with_params(params)
        return attrs.evolve(variant, description=data.get("description", variant.description))

    @classmethod
    def from_toml(cls, path: str | Path) -> Variant:
        """From a TOML file holding the keys of :meth:`from_mapping`."""
        return cls.from_mapping(read_toml(path, "variant"), name=Path(path).stem)

    def names(self) -> list[str]:
        return [p.name for p in self.plugins]

    def without(self, name: str) -> Variant:
        """This variant minus one plugin (by name)."""
        if name not in self.names():
            raise ConfigError(
                f"variant '{self.name}' has no plugin '{name}'; it has {', '.join(self.names())}"
            )
        return attrs.evolve(self, plugins=tuple(p for p in self.plugins if p.name != name))

    def with_plugin(self, item: Any) -> Variant:
        """Add a plugin, replacing those that claim any of the same roles (``as + adpi``)."""
        from acokit.catalogue import catalogue

        spec = PluginSpec.of(item)
        claims = catalogue().plugin_class(spec.name).claims
        kept = []
        placed = False
        for p in self.plugins:
            if p.name == spec.name or claims & catalogue().plugin_class(p.name).claims:
                if not placed:
                    kept.append(spec)
                    placed = True
            else:
                kept.append(p)
        if not placed:
            kept.append(spec)
        return attrs.evolve(self, plugins=tuple(kept))

    def with_params(self, overrides: Mapping[str, Any]) -> Variant:
        """Override parameters: ``"plugin.param"`` targets one plugin, a bare ``"param"``
        every plugin of the variant that has it. A key no plugin takes is an error."""
        from acokit.catalogue import catalogue

        specs = list(self.plugins)
        for key, value in overrides.items():
            target, _, param = key.rpartition(".")
            hits = [
                i
                for i, p in enumerate(specs)
                if (not target or p.name == target)
                and param in catalogue().plugin_class(p.name).parameter_names()
            ]
            if not hits:
                known = sorted(
                    f"{p.name}.{n}" for p in specs for n in catalogue().plugin_class(p.name).parameter_names()
                )
                raise ConfigError(
                    f"no plugin of variant '{self.name}' takes parameter '{key}'; "
                    f"parameters: {', '.join(known)}"
                )
            for i in hits:
                specs[i] = specs[i].updated(**{param: value})
        return attrs.evolve(self, plugins=tuple(specs))

    def describe(self) -> str:
        return " + ".join(str(p) for p in self.plugins)
