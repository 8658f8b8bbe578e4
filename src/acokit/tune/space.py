"""The configuration space of a tune, read from the plugins themselves.

- Each *role* of `acokit.plugin.ROLES` is fixed (the base variant's plugin) or open:
  its candidates are the installed plugins that claim it and support the problem. A plugin
  that claims several roles (`acs-global-update`: evaporation and deposit selection) is a
  candidate of the first of them, and fills the others when chosen.
- Each *extra* (a plugin that fills no role, such as `two-opt` or `shortcut`) may be switched
  on or off.
- Each parameter with a declared search range (`acokit.ranges`) of a chosen plugin is tuned,
  conditional on its plugin being chosen, unless the spec fixes it.

Optuna names the dimensions: a role by its name (`construction`), an extra as `use:NAME`, a
parameter as `PLUGIN.PARAM`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import attrs

from acokit.errors import ConfigError, PluginError
from acokit.plugin import ROLES, Plugin
from acokit.ranges import Choice, Float, Int, Range, check_range, check_value, range_of
from acokit.variant import PluginSpec, Variant


@attrs.frozen(eq=False)
class Space:
    """What a tune searches: open roles with their candidates, switchable extras, and the
    parameter ranges, around a base variant."""

    base: Variant
    kind: str
    registry: Any
    roles: dict[str, tuple[str, ...]]
    extras: tuple[str, ...]
    ranges: dict[str, Range]
    fixed: dict[str, Any]

    @classmethod
    def build(cls, base: Variant, kind: str, registry: Any, roles: Mapping[str, Any] | None = None,
              extras: list[str] | None = None, ranges: Mapping[str, Any] | None = None,
              fixed: Mapping[str, Any] | None = None, params: list[str] | None = None
              ) -> Space:  # fmt: skip
        """A space, or one ConfigError line naming the key, the rule and the value.

        Args:
            base: the variant the space varies.
            kind: the problem kind (``"grid"`` or ``"tsp"``): which plugins fit.
            registry: where plugin names are looked up.
            roles: per role, ``"open"`` (every installed plugin that fits), a list of plugins
                to choose among, or ``"fixed"`` (the base's).
            extras: plugins of no role that may be switched on or off.
            ranges: search ranges that replace the plugins' declared ones, by parameter.
            fixed: parameters held at a value, by name.
            params: the parameters tuned (default: every one with a range).

        Returns:
            The space.

        Raises:
            ConfigError: an unknown role, plugin or parameter, a plugin listed twice, or a
                parameter both fixed and ranged.
        """
        roles, extras, ranges, fixed = (
            dict(roles or {}),
            list(extras or []),
            dict(ranges or {}),
            dict(fixed or {}),
        )
        plugin_class = registry.plugin_class
        for name in base.names():
            _supports(plugin_class(name), kind, f"base variant '{base.name}'")
        unknown = sorted(set(roles) - set(ROLES))
        if unknown:
            raise ConfigError(f"tune spec key 'roles': unknown role '{unknown[0]}'; roles: "
                              f"{', '.join(ROLES)}")  # fmt: skip
        open_roles = [r for r in ROLES if r in roles and roles[r] != "fixed"]
        fixed_roles = set(ROLES) - set(open_roles)
        for name in base.names():
            claims = plugin_class(name).claims
            if claims & set(open_roles) and claims & fixed_roles:
                raise ConfigError(
                    f"tune spec key 'roles': base plugin '{name}' fills "
                    f"{', '.join(sorted(claims))}; open all of them or none")  # fmt: skip
        candidates = {r: _candidates(r, roles[r], open_roles, fixed_roles, kind, registry)
                      for r in open_roles}  # fmt: skip
        for name in extras:
            e = plugin_class(name)
            if e.claims:
                raise ConfigError(f"tune spec key 'extras': '{name}' fills role "
                                  f"{', '.join(sorted(e.claims))}; list it under 'roles'")  # fmt: skip
            _supports(e, kind, "tune spec key 'extras'")
        if len(set(extras)) != len(extras):
            raise ConfigError(f"tune spec key 'extras' lists a plugin twice: {extras!r}")
        space = cls(base, kind, registry, candidates, tuple(extras), {}, {})
        declared = {f"{p}.{a.name}": (plugin_class(p), a) for p in space.possible_plugins()
                    for a in attrs.fields(plugin_class(p)) if a.init}  # fmt: skip
        fields = _Fields(declared)
        for key, value in fixed.items():
            for cls_, field in fields.targets(key, "fixed"):
                why = check_value(cls_, field, value)
                if why:
                    raise ConfigError(f"tune spec key 'fixed': {why}")
        keys = fields.default_keys() if params is None else params
        tuned = {key: fields.range(key, "params") for key in keys if key not in fixed}
        for key, value in ranges.items():
            if key in fixed:
                raise ConfigError(f"tune spec: '{key}' is both fixed and given a range")
            fields.targets(key, "ranges")  # an unknown parameter: one line listing them
            if key not in tuned:
                raise ConfigError(f"tune spec key 'ranges': '{key}' is not tuned; tuned: "
                                  f"{', '.join(tuned) or '(none)'}")  # fmt: skip
            tuned[key] = _narrow(tuned[key], value, fields.targets(key, "ranges"), key)
        return attrs.evolve(space, ranges=tuned, fixed=fixed)

    def possible_plugins(self) -> list[str]:
        """Every plugin a configuration of this space may hold.

        Returns:
            Plugin names.
        """
        names = list(self.base.names())
        for cands in self.roles.values():
            names += cands
        names += self.extras
        return list(dict.fromkeys(names))

    def suggest(self, trial: Any) -> Variant:
        """The configuration an optuna trial proposes (define-by-run: a parameter is asked for
        only when its plugin is chosen).

        Args:
            trial: the optuna trial.

        Returns:
            The configuration.
        """
        chosen: dict[str, str] = {}
        for role in ROLES:
            if role in self.roles and role not in chosen:
                name = trial.suggest_categorical(role, list(self.roles[role]))
                chosen.update(dict.fromkeys(self.registry.plugin_class(name).claims, name))
        extras_on = {e for e in self.extras if trial.suggest_categorical(f"use:{e}", [False, True])}
        names = self._order(chosen, extras_on)
        values = {n: {**self._base_params(n)} for n in names}
        for settings, suggest in ((self.fixed, False), (self.ranges, True)):
            for key, setting in settings.items():
                hits = self._hits(key, names)
                if hits:
                    value = _suggest(trial, key, setting) if suggest else setting
                    for name, param in hits:
                        values[name][param] = value
        specs = tuple(PluginSpec(n, tuple(sorted(values[n].items()))) for n in names)
        return Variant(f"{self.base.name}-tuned", specs, registry=self.base.registry)

    def _hits(self, key: str, names: list[str]) -> list[tuple[str, str]]:
        """The (plugin, parameter) pairs of `names` that `key` sets: `PLUGIN.PARAM` one,
        a bare `PARAM` every plugin that takes it."""
        plugin, _, param = key.rpartition(".")
        return [(n, param) for n in names if (not plugin or n == plugin)
                and param in self.registry.plugin_class(n).parameter_names()]  # fmt: skip

    def variant(self, params: Mapping[str, Any]) -> Variant:
        """The configuration of a trial's `params` (as optuna stores them).

        Args:
            params: the trial's parameters, by optuna name.

        Returns:
            The configuration.
        """
        import optuna

        return self.suggest(optuna.trial.FixedTrial(dict(params)))

    def _order(self, chosen: dict[str, str], extras_on: set[str]) -> list[str]:
        """Plugins in the base's order, each open role's choice in the place of the base
        plugin it replaces; new ones after."""
        out: list[str] = []
        for name in self.base.names():
            claims = self.registry.plugin_class(name).claims
            if not claims:
                if name not in self.extras or name in extras_on:
                    out.append(name)
                continue
            first = next(r for r in ROLES if r in claims)
            out.append(chosen.get(first, name))
        out += [n for n in chosen.values() if n not in out]
        out += [e for e in self.extras if e in extras_on and e not in out]
        return list(dict.fromkeys(out))

    def _base_params(self, name: str) -> dict[str, Any]:
        return next((p.kwargs for p in self.base.plugins if p.name == name), {})

    def describe(self) -> list[str]:
        """One line per dimension, for `acokit tune` to print before it starts.

        Returns:
            The lines.
        """
        lines = [f"role {r}: {', '.join(c)}" for r, c in self.roles.items()]
        lines += [f"extra {e}: on/off" for e in self.extras]
        lines += [f"{k}: {r}" for k, r in self.ranges.items()]
        return lines


def _supports(cls: type[Plugin], kind: str, what: str) -> None:
    if cls.problems is not None and kind not in cls.problems:
        raise ConfigError(f"{what}: plugin '{cls.name}' works on {', '.join(sorted(cls.problems))} "
                          f"problems, not on {kind}")  # fmt: skip


def _candidates(role: str, value: Any, open_roles: list[str], fixed_roles: set[str], kind: str,
                registry: Any) -> tuple[str, ...]:  # fmt: skip
    """The plugins an open role may take: claiming it (first among the open roles), on this
    problem, and claiming no fixed role."""

    def fits(cls: type[Plugin]) -> bool:
        return (role in cls.claims and not (cls.claims & fixed_roles)
                and next(r for r in open_roles if r in cls.claims) == role
                and (cls.problems is None or kind in cls.problems))  # fmt: skip

    if value == "open":
        names = tuple(n for n, info in sorted(registry.plugins.items()) if fits(info.cls))
    elif isinstance(value, list) and value and all(isinstance(v, str) for v in value):
        for name in value:
            cls = registry.plugin_class(name)
            if not fits(cls):
                why = (f"does not claim it (claims: {', '.join(sorted(cls.claims)) or 'none'})"
                       if role not in cls.claims else "also fills a role that is fixed or listed "
                       "earlier" if cls.problems is None or kind in cls.problems
                       else f"works on {', '.join(sorted(cls.problems))} problems, not on {kind}")  # fmt: skip
                raise ConfigError(f"tune spec key 'roles.{role}': plugin '{name}' {why}")
        if len(set(value)) != len(value):
            raise ConfigError(f"tune spec key 'roles.{role}' lists a plugin twice: {value!r}")
        names = tuple(value)
    else:
        raise ConfigError(f"tune spec key 'roles.{role}' must be \"open\", \"fixed\" or a "
                          f"non-empty list of plugin names: {value!r}")  # fmt: skip
    if not names:
        raise ConfigError(
            f"tune spec key 'roles.{role}': no installed plugin can fill it on {kind}"
        )
    return names


@attrs.frozen
class _Fields:
    """The parameters of a space's plugins, by `PLUGIN.PARAM`; a bare `PARAM` stands for
    every plugin that takes it (one shared dimension, as `Variant.with_params` routes it)."""

    declared: dict[str, tuple[type, attrs.Attribute]]

    def targets(self, key: str, what: str) -> list[tuple[type, attrs.Attribute]]:
        found = [v for k, v in self.declared.items() if k == key or k.rpartition(".")[2] == key]
        if not found:
            raise ConfigError(f"tune spec key '{what}': no plugin of the space takes '{key}'; "
                              f"parameters: {', '.join(sorted(self.declared))}")  # fmt: skip
        return found

    def default_keys(self) -> list[str]:
        """Every parameter with a declared range: by its bare name when several plugins take
        it (MMAS's `rho` is one rate, wherever it is read), else as `PLUGIN.PARAM`."""
        ranged = [k for k, (_, a) in self.declared.items() if range_of(a) is not None]
        counts: dict[str, int] = {}
        for k in self.declared:
            counts[k.rpartition(".")[2]] = counts.get(k.rpartition(".")[2], 0) + 1
        keys = [k.rpartition(".")[2] if counts[k.rpartition(".")[2]] > 1 else k for k in ranged]
        return list(dict.fromkeys(keys))

    def range(self, key: str, what: str) -> Range:
        """The declared range of a key; of a bare key, the overlap of its plugins' ranges."""
        declared = [range_of(a) for _, a in self.targets(key, what)]
        ranges = [r for r in declared if r is not None]
        if len(ranges) < len(declared):
            raise ConfigError(f"tune spec key '{what}': '{key}' is no tunable parameter (a plugin "
                              "taking it declares no search range); fix it under 'fixed'")  # fmt: skip
        out = ranges[0]
        for r in ranges[1:]:
            out = _overlap(out, r, key)
        return out


def _overlap(a: Range, b: Range, key: str) -> Range:
    if isinstance(a, Choice) and isinstance(b, Choice):
        both = [v for v in a.options if v in b.options]
        if not both:
            raise ConfigError(f"tune spec: the plugins taking '{key}' share no choice ({a}, {b})")
        return Choice(both)
    if isinstance(a, Int) and isinstance(b, Int):
        return Int(*_bounds(a, b, key), a.log and b.log)
    if isinstance(a, Float) and isinstance(b, Float):
        return Float(*_bounds(a, b, key), a.log and b.log)
    raise ConfigError(f"tune spec: the plugins taking '{key}' declare ranges of different kinds "
                      f"({a}, {b}); tune them one by one as PLUGIN.{key}")  # fmt: skip


def _bounds(a: Float | Int, b: Float | Int, key: str) -> tuple[Any, Any]:
    """The overlap of two ranges of one kind, ``(low, high)``."""
    low, high = max(a.low, b.low), min(a.high, b.high)
    if low > high:
        raise ConfigError(f"tune spec: the ranges of the plugins taking '{key}' do not overlap "
                          f"({a}, {b}); tune them one by one as PLUGIN.{key}")  # fmt: skip
    return low, high


def _narrow(declared: Range, value: Any, targets: list, key: str) -> Range:
    what = f"tune spec key 'ranges.{key}'"
    r = declared.narrowed(value, what)
    for cls, field in targets:
        try:
            check_range(cls, field, r)
        except PluginError as exc:
            raise ConfigError(f"{what}: {str(exc).split(': ', 2)[-1]}") from None
    inside = (set(r.options) <= set(declared.options)
              if isinstance(r, Choice) and isinstance(declared, Choice) else
              not isinstance(r, Choice) and not isinstance(declared, Choice)
              and declared.low <= r.low and r.high <= declared.high)  # fmt: skip
    if not inside:
        raise ConfigError(f"{what}: {r} is outside the declared range {declared}")
    return r


def _suggest(trial: Any, key: str, r: Range) -> Any:
    if isinstance(r, Float):
        return trial.suggest_float(key, r.low, r.high, log=r.log)
    if isinstance(r, Int):
        return trial.suggest_int(key, r.low, r.high, log=r.log)
    return trial.suggest_categorical(key, list(r.options))
