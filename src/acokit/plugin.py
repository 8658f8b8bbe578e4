"""The base class of strategy plugins and the validators for their parameters.

A strategy plugin is an attrs class whose fields are its parameters and whose methods marked
``@acokit.hookimpl`` implement phase hooks. A colony makes a fresh instance per run, so an
instance may keep per-run state in private fields (``attrs.field(init=False)``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, ClassVar

import attrs
import pluggy

from acokit.errors import ConfigError, PluginError

hookimpl = pluggy.HookimplMarker("acokit")

#: Roles that exactly one plugin of a variant must fill, with the hook that fills each.
ROLES: dict[str, str] = {
    "initial_pheromone": "acokit_initial_pheromone",
    "heuristic": "acokit_heuristic",
    "transition_rule": "acokit_transition_rule",
    "evaporation": "acokit_evaporate",
    "deposit_selection": "acokit_deposit_selection",
    "deposit_amount": "acokit_deposit_amount",
}


class Plugin:
    """Base of every strategy plugin.

    Class attributes a subclass sets:
        name: the name variants use (``"adpi"``).
        claims: roles of :data:`ROLES` this plugin fills; two plugins of a variant may not
            claim the same role.
        problems: problem kinds it works on (``{"grid"}``), or None for any problem.
        summary: one line for ``acokit plugins``.
        source: where the rule comes from; say "approximation" when it is not the published
            algorithm.
    """

    name: ClassVar[str]
    claims: ClassVar[frozenset[str]] = frozenset()
    problems: ClassVar[frozenset[str] | None] = None
    summary: ClassVar[str] = ""
    source: ClassVar[str] = ""

    @classmethod
    def parameter_names(cls) -> list[str]:
        return [a.name for a in attrs.fields(cls) if a.init]

    @classmethod
    def defaults(cls) -> dict[str, Any]:
        return {a.name: a.default for a in attrs.fields(cls) if a.init}

    @classmethod
    def from_params(cls, params: Mapping[str, Any]) -> Plugin:
        """Build an instance, refusing unknown keys and invalid values with one clear line."""
        unknown = sorted(set(params) - set(cls.parameter_names()))
        if unknown:
            raise ConfigError(
                f"plugin '{cls.name}' has no parameter {', '.join(map(repr, unknown))}; "
                f"its parameters: {', '.join(cls.parameter_names()) or '(none)'}"
            )
        try:
            return cls(**params)
        except TypeError as exc:
            raise ConfigError(f"plugin '{cls.name}': {exc}") from None

    def params(self) -> dict[str, Any]:
        return {name: getattr(self, name) for name in self.parameter_names()}

    @classmethod
    def check(cls) -> None:
        """Refuse a plugin class that fills a role's hook without claiming the role."""
        for role, hook in ROLES.items():
            if hasattr(cls, hook) and role not in cls.claims:
                raise PluginError(
                    f"plugin '{cls.name}' implements {hook} but does not claim role '{role}'"
                )
        unknown = set(cls.claims) - set(ROLES)
        if unknown:
            raise PluginError(f"plugin '{cls.name}' claims unknown roles {sorted(unknown)}")


def _fail(instance: Any, attribute: attrs.Attribute, rule: str, value: Any) -> None:
    raise ConfigError(f"'{attribute.name}' of plugin '{instance.name}' must be {rule}: {value!r}")


def _number(instance: Any, attribute: attrs.Attribute, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        _fail(instance, attribute, "a number", value)
    if not math.isfinite(value):
        _fail(instance, attribute, "finite", value)
    return float(value)


def in_range(low: float, high: float, *, low_open: bool = True, high_open: bool = True):
    """Validator: a finite number in the interval, e.g. ``in_range(0, 1)`` is ``(0, 1)``."""
    text = f"{'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"

    def validate(instance: Any, attribute: attrs.Attribute, value: Any) -> None:
        v = _number(instance, attribute, value)
        if v < low or v > high or (low_open and v == low) or (high_open and v == high):
            _fail(instance, attribute, f"in {text}", value)

    return validate


def positive(instance: Any, attribute: attrs.Attribute, value: Any) -> None:
    """Validator: a finite number > 0."""
    if _number(instance, attribute, value) <= 0:
        _fail(instance, attribute, "> 0", value)


def non_negative(instance: Any, attribute: attrs.Attribute, value: Any) -> None:
    """Validator: a finite number >= 0."""
    if _number(instance, attribute, value) < 0:
        _fail(instance, attribute, ">= 0", value)


def positive_int(instance: Any, attribute: attrs.Attribute, value: Any) -> None:
    """Validator: a whole number >= 1."""
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        _fail(instance, attribute, "a whole number >= 1", value)


def flag(instance: Any, attribute: attrs.Attribute, value: Any) -> None:
    """Validator: true or false (a string such as "no" is refused, not read as truthy)."""
    if not isinstance(value, bool):
        _fail(instance, attribute, "true or false", value)


def optional(validator):
    """Validator: None, or a value that passes ``validator``."""

    def validate(instance: Any, attribute: attrs.Attribute, value: Any) -> None:
        if value is not None:
            validator(instance, attribute, value)

    return validate


def one_of(*choices: str):
    """Validator: one of the given strings."""

    def validate(instance: Any, attribute: attrs.Attribute, value: Any) -> None:
        if value not in choices:
            _fail(instance, attribute, f"one of {', '.join(choices)}", value)

    return validate
