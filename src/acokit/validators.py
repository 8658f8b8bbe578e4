"""Validators for plugin parameters (attrs fields): one clear line naming the parameter,
the plugin, the rule and the value, e.g. ``'rho' of plugin 'evaporation' must be in (0, 1): 1.5``.

Each validator carries its rule as ``rule`` (``"(0, 1)"``, ``">= 1"``), which ``acokit plugins
NAME`` shows; [`rule_of`][acokit.validators.rule_of] reads it from any field's validator."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import attrs

from acokit.errors import ConfigError
from acokit.limits import MAX_INT


def _with_rule(validator: Callable[..., None], rule: str) -> Callable[..., None]:
    """``validator`` with the rule it enforces attached (`rule_of` reads it)."""
    validator.rule = rule  # type: ignore[attr-defined]  # a function takes attributes
    return validator


def _fail(instance: Any, attribute: attrs.Attribute, rule: str, value: Any) -> None:
    raise ConfigError(f"'{attribute.name}' of plugin '{instance.name}' must be {rule}: {value!r}")


def _number(instance: Any, attribute: attrs.Attribute, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        _fail(instance, attribute, "a number", value)
    if not math.isfinite(value):
        _fail(instance, attribute, "finite", value)
    return float(value)


def in_range(low: float, high: float, *, low_open: bool = True, high_open: bool = True):
    """Validator: a finite number in the interval, e.g. ``in_range(0, 1)`` is ``(0, 1)``.

    Args:
        low: the lower end.
        high: the upper end.
        low_open: whether ``low`` itself is refused.
        high_open: whether ``high`` itself is refused.

    Returns:
        An attrs validator (its ``rule`` says the interval).
    """
    text = f"{'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"

    def validate(instance: Any, attribute: attrs.Attribute, value: Any) -> None:
        v = _number(instance, attribute, value)
        if v < low or v > high or (low_open and v == low) or (high_open and v == high):
            _fail(instance, attribute, f"in {text}", value)

    return _with_rule(validate, text)


def positive(instance: Any, attribute: attrs.Attribute, value: Any) -> None:
    """Validator: a finite number > 0.

    Args:
        instance: the attrs instance being built.
        attribute: the field.
        value: its value.

    Raises:
        ConfigError: the value is refused (one line naming the field and the rule).
    """
    if _number(instance, attribute, value) <= 0:
        _fail(instance, attribute, "> 0", value)


def non_negative(instance: Any, attribute: attrs.Attribute, value: Any) -> None:
    """Validator: a finite number >= 0.

    Args:
        instance: the attrs instance being built.
        attribute: the field.
        value: its value.

    Raises:
        ConfigError: the value is refused (one line naming the field and the rule).
    """
    if _number(instance, attribute, value) < 0:
        _fail(instance, attribute, ">= 0", value)


def positive_int(instance: Any, attribute: attrs.Attribute, value: Any) -> None:
    """Validator: a whole number >= 1 (and at most `MAX_INT`: kernels hold it as int64).

    Args:
        instance: the attrs instance being built.
        attribute: the field.
        value: its value.

    Raises:
        ConfigError: the value is refused (one line naming the field and the rule).
    """
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        _fail(instance, attribute, "a whole number >= 1", value)
    if value > MAX_INT:
        _fail(instance, attribute, f"at most the limit MAX_INT = {MAX_INT}", value)


def flag(instance: Any, attribute: attrs.Attribute, value: Any) -> None:
    """Validator: true or false (a string such as "no" is refused, not read as truthy).

    Args:
        instance: the attrs instance being built.
        attribute: the field.
        value: its value.

    Raises:
        ConfigError: the value is refused (one line naming the field and the rule).
    """
    if not isinstance(value, bool):
        _fail(instance, attribute, "true or false", value)


def optional(validator):
    """Validator: None, or a value that passes ``validator``.

    Args:
        validator: an attrs validator.

    Returns:
        An attrs validator.
    """

    def validate(instance: Any, attribute: attrs.Attribute, value: Any) -> None:
        if value is not None:
            validator(instance, attribute, value)

    inner = rule_of(validator)
    return _with_rule(validate, f"{inner} or None" if inner else "")


def one_of(*choices: str):
    """Validator: one of the given strings.

    Args:
        *choices: the allowed strings.

    Returns:
        An attrs validator.
    """

    def validate(instance: Any, attribute: attrs.Attribute, value: Any) -> None:
        if value not in choices:
            _fail(instance, attribute, f"one of {', '.join(choices)}", value)

    return _with_rule(validate, f"one of {', '.join(choices)}")


_with_rule(positive, "> 0")
_with_rule(non_negative, ">= 0")
_with_rule(positive_int, "whole number >= 1")
_with_rule(flag, "true or false")


def rule_of(validator: Any) -> str:
    """The readable rule of an attrs field's validator ("" when it has none we know);
    the rules of ``attrs.validators.and_`` (a list of validators) joined by "and".

    Args:
        validator: an attrs validator, or None.

    Returns:
        The rule, e.g. ``"> 0"``.
    """
    if validator is None:
        return ""
    parts = getattr(validator, "_validators", None)  # attrs' and_ keeps its members here
    if parts is not None:
        return " and ".join(filter(None, map(rule_of, parts)))
    return getattr(validator, "rule", "")
