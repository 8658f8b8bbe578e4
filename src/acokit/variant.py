"""Variants: named, frozen compositions of plugins with their parameters."""

from __future__ import annotations

import tomllib
import warnings
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any

import attrs

from acokit.errors import ConfigError
from acokit.limits import loads_toml, read_file


def read_toml(path: str | Path, what: str) -> dict[str, Any]:
    """The table of a TOML file, or one ConfigError line saying why it cannot be read (a
    UTF-8 byte-order mark, which editors on Windows write, is dropped)."""
    data = read_file(path, what, ConfigError)
    try:
        return loads_toml(data.decode("utf-8-sig"), f"{what} file {path}", ConfigError)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{what} file {path} is not valid TOML: {exc}") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{what} file {path} is not UTF-8 text (byte {exc.start}): "
                          f"{exc.reason}") from None  # fmt: skip


def read_named_toml(path: str | Path, what: str) -> dict[str, Any]:
    """`read_toml`, with the key ``name`` set to the file's stem where the file gives none."""
    data = read_toml(path, what)
    data.setdefault("name", Path(path).stem)
    return data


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
        """From ``"name"``, ``("name", {params})``, ``{"name": ..., **params}`` or a spec.

        Args:
            item: the plugin entry.

        Returns:
            The spec.

        Raises:
            ConfigError: the entry is none of those.
        """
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
        """A copy with some parameters set.

        Args:
            **params: values by parameter name, over the current ones.

        Returns:
            The new spec.
        """
        return PluginSpec(self.name, tuple(sorted({**self.kwargs, **params}.items())))

    def __str__(self) -> str:
        inner = ", ".join(f"{k}={v!r}" for k, v in self.params)
        return f"{self.name}({inner})" if inner else self.name


#: What gives the registry of a variant that has none of its own: `acokit.catalogue` names
#: its ``catalogue`` here as it is defined (it builds variants, so this module, beneath it,
#: cannot import it), and ``acokit`` imports that module before anything can use a variant.
_default_registry: list[Callable[[], Any]] = []


def use_as_default_registry(find: Callable[[], Any]) -> None:
    """Make ``find()`` the registry of variants made without one (the catalogue's module
    calls it once, with ``catalogue``).

    Args:
        find: returns the registry.
    """
    _default_registry[:] = [find]


def _registry(variant: Variant | None, registry: Any) -> Any:
    """The registry to look plugin names up in: the one given, else the variant's own, else
    the catalogue of installed plugins."""
    found = registry if registry is not None else getattr(variant, "registry", None)
    return found if found is not None else _default_registry[0]()


def _hooks(cls: type) -> set[str]:
    return {
        n for n in dir(cls) if n.startswith("acokit_") and hasattr(getattr(cls, n), "acokit_impl")
    }


def _approximate(registry: Any, spec: PluginSpec) -> bool:
    """Whether a plugin says it approximates an unpublished rule (its source starts so)."""
    return registry.plugin_class(spec.name).source.lower().startswith("approximation")


def _warn_dropped(variant: Variant, item: Any, registry: Any) -> None:
    """Warn when adding ``item`` replaces a plugin that also did more than the roles taken
    over (replacing ``ltos`` by ``inverse-length`` drops LTOS's re-parenting)."""
    registry = _registry(variant, registry)
    new = registry.plugin_class(PluginSpec.of(item).name)
    for p in variant.plugins:
        old = registry.plugin_class(p.name)
        if old is new or not (new.claims & old.claims):
            continue
        dropped = sorted(_hooks(old) - _hooks(new))
        if dropped:
            warnings.warn(
                f"variant spec: adding '{new.name}' replaces '{old.name}', and with it "
                f"{', '.join(dropped)} (its other work); list '{old.name}' under remove to "
                "say that is meant",
                stacklevel=4,
            )


@attrs.frozen
class Variant:
    """A named composition of plugins; a colony's plugin manager holds exactly these.

    ``registry`` is the [`acokit.Registry`][acokit.Registry] the variant's plugin names
    come from (set by the registry that made it); the methods that look plugins up use it
    unless given another.

    A variant changed by [`with_plugin`][acokit.Variant.with_plugin],
    [`without`][acokit.Variant.without] or [`with_params`][acokit.Variant.with_params] keeps
    its ``base`` (the unchanged variant it came from) and the list of ``changes``, and takes
    its own description and source from them ("pfaco modified: + epsilon-greedy; - ltos";
    "composed from pfaco (Liu et al., ...)"), so that it is never labelled as its base.
    A variant TOML file holds the keys of [`from_mapping`][acokit.Variant.from_mapping]
    ([the schema](variants.md#the-variant-toml-schema)).

    Examples:
        Three ways to the same composition: changes to a named variant, a list of plugins,
        and a TOML file's keys:

        ```python
        import acokit

        pfaco = acokit.catalogue().get_variant("pfaco")
        mine = pfaco.without("psprs").with_plugin("all-ants").with_params({"rho": 0.3})
        print(mine.describe())
        print(mine.description)  # pfaco modified: - psprs; + all-ants; rho=0.3

        listed = acokit.Variant.compose(
            ["adpi", "edge-heuristic", "random-proportional", "ltos",
             ("evaporation", {"rho": 0.3}), "all-ants"],
            registry=acokit.catalogue(),
        )
        from_toml = acokit.Variant.from_mapping({
            "base": "pfaco", "remove": ["psprs"], "add": ["all-ants"],
            "params": {"rho": 0.3},
        })
        assert listed.plugins == mine.plugins == from_toml.plugins
        ```
    """

    name: str
    plugins: tuple[PluginSpec, ...]
    description: str = ""
    source: str = ""
    approximation: bool = False
    registry: Any = attrs.field(default=None, eq=False, repr=False)
    base: Variant | None = attrs.field(default=None, eq=False, repr=False)
    changes: tuple[str, ...] = attrs.field(default=(), eq=False)

    @classmethod
    def compose(cls, plugins: Iterable[Any], name: str = "custom", registry: Any = None) -> Variant:
        """A variant from a list of plugin names or ``(name, params)`` pairs.

        Args:
            plugins: the plugins, in order.
            name: the variant's name.
            registry: where plugin names are looked up (default: the catalogue).

        Returns:
            The variant.

        Raises:
            ConfigError: no plugin, or an entry that is no plugin name or table.
        """
        specs = tuple(PluginSpec.of(p) for p in plugins)
        if not specs:
            raise ConfigError("a variant needs at least one plugin")
        return cls(name, specs, registry=registry)

    @classmethod
    def from_mapping(
        cls, data: Mapping[str, Any], name: str = "custom", registry: Any = None
    ) -> Variant:
        """From a mapping with ``plugins = [...]`` or ``base = "pfaco"`` plus ``add``/``remove``
        and ``params`` (overrides routed to every plugin with that parameter), resolved in
        ``registry``.

        Args:
            data: the variant's keys (as in a variant TOML file).
            name: the variant's name, unless ``data`` has one.
            registry: where plugin names are looked up (default: the catalogue).

        Returns:
            The variant.

        Raises:
            ConfigError: an unknown or mistyped key, both or neither of ``base`` and ``plugins``,
                or a plugin or parameter that is refused.
        """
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
            base = _registry(None, registry).get_variant(data["base"])
            variant = attrs.evolve(
                base, name=name, registry=registry or base.registry, base=base.base or base
            )
        elif "plugins" in data:
            variant = cls.compose(_list(data, "plugins"), name, registry)
        else:
            raise ConfigError("variant spec needs 'plugins = [...]' or 'base = \"NAME\"'")
        for removed in _list(data, "remove"):
            variant = variant.without(removed)
        for added in _list(data, "add"):
            _warn_dropped(variant, added, registry)
            variant = variant.with_plugin(added, registry)
        params = data.get("params", {})
        if not isinstance(params, Mapping):
            raise ConfigError(f"variant spec key 'params' must be a table: {params!r}")
        variant = variant.with_params(params)
        return attrs.evolve(variant, description=data.get("description", variant.description))

    @classmethod
    def from_toml(cls, path: str | Path, registry: Any = None) -> Variant:
        """From a TOML file holding the keys of
        [`from_mapping`][acokit.variant.Variant.from_mapping].

        Args:
            path: the TOML file.
            registry: where plugin names are looked up (default: the catalogue).

        Returns:
            The variant, named after the file unless it says otherwise.

        Raises:
            ConfigError: the file is missing, too large or not valid TOML, or its keys are
                refused.
        """
        return cls.from_mapping(read_toml(path, "variant"), Path(path).stem, registry)

    def names(self) -> list[str]:
        """The plugins' names, in variant order.

        Returns:
            The names.
        """
        return [p.name for p in self.plugins]

    def without(self, name: str) -> Variant:
        """This variant minus one plugin (by name).

        Args:
            name: the plugin to drop.

        Returns:
            A new variant.

        Raises:
            ConfigError: the variant has no such plugin.
        """
        if name not in self.names():
            raise ConfigError(
                f"variant '{self.name}' has no plugin '{name}'; it has {', '.join(self.names())}"
            )
        kept = tuple(p for p in self.plugins if p.name != name)
        return self._changed(f"- {name}", plugins=kept)

    def with_plugin(self, item: Any, registry: Any = None) -> Variant:
        """Add a plugin, replacing those that claim any of the same roles (``as + adpi``).

        Args:
            item: a plugin name, ``(name, params)`` or a table with ``name``.
            registry: where plugin names are looked up (default: the catalogue).

        Returns:
            A new variant.
        """
        registry = _registry(self, registry)
        spec = PluginSpec.of(item)
        claims = registry.plugin_class(spec.name).claims
        kept = []
        placed = False
        for p in self.plugins:
            if p.name == spec.name or claims & registry.plugin_class(p.name).claims:
                if not placed:
                    kept.append(spec)
                    placed = True
            else:
                kept.append(p)
        if not placed:
            kept.append(spec)
        return self._changed(
            f"+ {spec}",
            plugins=tuple(kept),
            registry=registry,
            approximation=self.approximation or _approximate(registry, spec),
        )

    def with_params(self, overrides: Mapping[str, Any], registry: Any = None) -> Variant:
        """Override parameters: ``"plugin.param"`` targets one plugin, a bare ``"param"``
        every plugin of the variant that has it. A key no plugin takes is an error.

        Args:
            overrides: ``{"rho": 0.3, "as.alpha": 2}``.
            registry: where plugin names are looked up (default: the catalogue).

        Returns:
            A new variant.

        Raises:
            ConfigError: a key no plugin of the variant takes, or a value a plugin refuses.
        """
        if not overrides:
            return self
        registry = _registry(self, registry)
        specs = list(self.plugins)
        for key, value in overrides.items():
            target, _, param = key.rpartition(".")
            hits = [
                i
                for i, p in enumerate(specs)
                if (not target or p.name == target)
                and param in registry.plugin_class(p.name).parameter_names()
            ]
            if not hits:
                known = sorted(
                    f"{p.name}.{n}"
                    for p in specs
                    for n in registry.plugin_class(p.name).parameter_names()
                )
                raise ConfigError(
                    f"no plugin of variant '{self.name}' takes parameter '{key}'; "
                    f"parameters: {', '.join(known)}"
                )
            for i in hits:
                specs[i] = specs[i].updated(**{param: value})
        changed = ", ".join(f"{k}={v!r}" for k, v in overrides.items())
        return self._changed(changed, plugins=tuple(specs), registry=registry)

    def _changed(self, change: str, **fields: Any) -> Variant:
        """This variant with ``fields`` replaced, described as its base plus its changes."""
        base = self.base or self
        changes = (*self.changes, change)
        source = f"composed from {base.name}" + (f" ({base.source})" if base.source else "")
        return attrs.evolve(
            self, **fields, base=base, changes=changes, source=source,
            description=f"{base.name} modified: {'; '.join(changes)}",
        )  # fmt: skip

    def describe(self) -> str:
        """The composition in one line: ``"as + adpi(q=2.0)"``.

        Returns:
            The line.
        """
        return " + ".join(str(p) for p in self.plugins)
