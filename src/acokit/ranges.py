"""Search ranges of plugin parameters, for automatic configuration (`acokit tune`).

A parameter declares the range a tuner may search in its attrs field's metadata:

    rho: float = attrs.field(default=0.2, validator=in_range(0, 1),
                             metadata={"range": Float(0.01, 0.99, log=True)})

`Float` and `Int` are closed intervals (`log=True` samples the logarithm uniformly),
`Choice` a list of values. A range lies inside what the field's validator accepts:
`check_ranges`, run when a plugin registers (`acokit.Plugin.check`), refuses one that does
not, so a tuner never proposes a value the plugin would refuse. A parameter
without a range is never tuned: it keeps its default, or the value the spec fixes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import attrs

from acokit.errors import ConfigError, PluginError

KEY = "range"


def _finite(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


@attrs.frozen
class Float:
    """Real numbers in `[low, high]`, on a log scale with `log=True` (then `low > 0`)."""

    low: float
    high: float
    log: bool = False

    def __attrs_post_init__(self) -> None:
        _check_bounds(self)

    def narrowed(self, value: Any, what: str) -> Float:
        """The range a tune spec gives instead (``ranges = {"pfaco.rho" = [0.1, 0.5]}``).

        Args:
            value: the spec's range, ``[low, high]`` or ``{low, high, log}``.
            what: the spec key, for messages.

        Returns:
            The new range.

        Raises:
            ConfigError: ``value`` is no range.
        """
        low, high, log = _bounds_of(value, what, self.log)
        return Float(float(low), float(high), log)

    def values(self) -> tuple[Any, ...]:
        """Values to check against the validator: both ends, then the middle.

        Returns:
            ``(low, high, middle)``.
        """
        mid = math.sqrt(self.low * self.high) if self.log else (self.low + self.high) / 2
        return (self.low, self.high, mid)

    def __str__(self) -> str:
        return f"[{self.low:g}, {self.high:g}]{' log' if self.log else ''}"


@attrs.frozen
class Int:
    """Whole numbers in `[low, high]`, on a log scale with `log=True` (then `low >= 1`)."""

    low: int
    high: int
    log: bool = False

    def __attrs_post_init__(self) -> None:
        _check_bounds(self)

    def narrowed(self, value: Any, what: str) -> Int:
        """The range a tune spec gives instead, of whole numbers.

        Args:
            value: the spec's range, ``[low, high]`` or ``{low, high, log}``.
            what: the spec key, for messages.

        Returns:
            The new range.

        Raises:
            ConfigError: ``value`` is no range of whole numbers.
        """
        low, high, log = _bounds_of(value, what, self.log)
        if not all(isinstance(v, int) and not isinstance(v, bool) for v in (low, high)):
            raise ConfigError(
                f"{what}: an integer parameter's range needs whole numbers: {value!r}"
            )
        return Int(low, high, log)

    def values(self) -> tuple[Any, ...]:
        """Values to check against the validator: both ends, then the middle.

        Returns:
            ``(low, high, middle)``.
        """
        return (self.low, self.high, (self.low + self.high) // 2)

    def __str__(self) -> str:
        return f"[{self.low}, {self.high}] whole{' log' if self.log else ''}"


@attrs.frozen
class Choice:
    """One of a list of values (strings, numbers or booleans)."""

    # a function, not the tuple type, as converter: the type checker reads its argument type
    options: tuple[Any, ...] = attrs.field(converter=lambda values: tuple(values))

    def __attrs_post_init__(self) -> None:
        if not self.options:
            raise ConfigError("a Choice range needs at least one value")
        if len(set(map(repr, self.options))) != len(self.options):
            raise ConfigError(f"a Choice range lists a value twice: {list(self.options)!r}")

    def narrowed(self, value: Any, what: str) -> Choice:
        """The options a tune spec keeps: a non-empty list of some of these.

        Args:
            value: the options kept.
            what: the spec key, for messages.

        Returns:
            The new choice.

        Raises:
            ConfigError: ``value`` is no non-empty list, or holds a value that is no option.
        """
        if not isinstance(value, list) or not value:
            raise ConfigError(f"{what}: a choice parameter is narrowed by a non-empty list of "
                              f"its values {list(self.options)!r}: {value!r}")  # fmt: skip
        outside = [v for v in value if v not in self.options]
        if outside:
            raise ConfigError(f"{what}: {outside[0]!r} is not one of {list(self.options)!r}")
        return Choice(value)

    def values(self) -> tuple[Any, ...]:
        """Values to check against the validator: every option.

        Returns:
            The options.
        """
        return self.options

    def __str__(self) -> str:
        return "{" + ", ".join(map(repr, self.options)) + "}"


Range = Float | Int | Choice


def _check_bounds(r: Float | Int) -> None:
    name = type(r).__name__
    if not (_finite(r.low) and _finite(r.high)):
        raise ConfigError(f"a {name} range needs finite numbers: {r.low!r}, {r.high!r}")
    if r.low > r.high:
        raise ConfigError(f"a {name} range is empty: low {r.low!r} > high {r.high!r}")
    if r.log and r.low <= 0:
        raise ConfigError(f"a log-scale {name} range needs low > 0: {r.low!r}")


def _bounds_of(value: Any, what: str, log: bool) -> tuple[Any, Any, bool]:
    """`[low, high]` or `{low, high, log}` from a spec."""
    if isinstance(value, Sequence) and not isinstance(value, str) and len(value) == 2:
        low, high = value
    elif (
        isinstance(value, dict)
        and set(value) <= {"low", "high", "log"}
        and {"low", "high"} <= set(value)
    ):
        low, high, log = value["low"], value["high"], value.get("log", log)
    else:
        raise ConfigError(f"{what}: a numeric range is [LOW, HIGH] or {{ low = .., high = .. }}: "
                          f"{value!r}")  # fmt: skip
    if not (_finite(low) and _finite(high)):
        raise ConfigError(f"{what}: range bounds must be finite numbers: {value!r}")
    if low > high:
        raise ConfigError(f"{what}: the range is empty (low {low!r} > high {high!r})")
    return low, high, bool(log)


def range_of(field: attrs.Attribute) -> Range | None:
    """The search range an attrs field declares, or None."""
    return field.metadata.get(KEY)


def tunable(cls: type) -> dict[str, Range]:
    """The parameters of a plugin class that declare a range, by name, in field order.

    Args:
        cls: a plugin class.

    Returns:
        ``{parameter: range}``.
    """
    return {a.name: a.metadata[KEY] for a in attrs.fields(cls) if a.init and KEY in a.metadata}


def check_value(cls: type, field: attrs.Attribute, value: Any) -> str:
    """Why the field's validator refuses `value` ("" when it accepts it)."""
    if field.validator is None:
        return ""
    holder = type("Holder", (), {"name": getattr(cls, "name", cls.__name__)})()
    try:
        field.validator(holder, field, value)
    except (ConfigError, TypeError, ValueError) as exc:
        return str(exc)
    return ""


def check_ranges(cls: Any) -> None:
    """Refuse a plugin class whose declared range holds a value its validator refuses.

    Args:
        cls: a plugin class.

    Raises:
        PluginError: a range that is no `Range`, or one holding a value the parameter's
            validator refuses.
    """
    for field in attrs.fields(cls):
        r = field.metadata.get(KEY)
        if r is None:
            continue
        if not isinstance(r, Float | Int | Choice):
            raise PluginError(f"plugin '{cls.name}': the range of '{field.name}' must be an "
                              f"acokit.ranges Float, Int or Choice: {r!r}")  # fmt: skip
        check_range(cls, field, r)


def check_range(cls: Any, field: attrs.Attribute, r: Range) -> None:
    for value in r.values():
        why = check_value(cls, field, value)
        if why:
            raise PluginError(f"plugin '{cls.name}': range {r} of '{field.name}' holds a value "
                              f"its validator refuses: {why}")  # fmt: skip
