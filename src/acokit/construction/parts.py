"""What a plugin hands to the walk: its compiled step functions and this iteration's values."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from typing import Any

import attrs

from acokit.construction.context import WalkContext, lacking
from acokit.errors import PluginError

#: Step points any plugin may supply (called for each contributor, in variant order).
SHARED_POINTS = ("prepare", "begin", "moved", "end")
#: Step points only the construction rule supplies (one decision each).
RULE_POINTS = ("weight", "choose", "dead_end")
POINTS = ("prepare", "begin", "weight", "choose", "moved", "dead_end", "end")


def _function(instance: Any, attribute: attrs.Attribute, value: Any) -> None:
    if value is not None and not callable(value):
        raise PluginError(f"walk step '{attribute.name}' must be a function or None: {value!r}")


def _names(value: Iterable[str]) -> tuple[str, ...]:
    return tuple(value)


def _fields(instance: Any, attribute: attrs.Attribute, value: Any) -> None:
    if not all(isinstance(f, str) and f.isidentifier() for f in value):
        raise PluginError(f"ant_fields must be a tuple of identifiers: {value!r}")


@attrs.frozen
class Steps:
    """The step functions a plugin contributes to every walk (see
    [`acokit.construction.points`][acokit.construction.points] for what each receives and returns).

    Define one instance per plugin class, at module level, from module-level functions:
    the engine composes one kernel per combination of ``Steps`` objects and caches it on
    disk, keyed by the functions' source. Functions may be numba ``@njit`` functions
    (``inline="always"`` is best for small ones) or plain Python, which the compiled path
    compiles and the plain-Python path runs as they are.

    Attributes:
        prepare: once per call of the kernel, before any ant moves; None: nothing to do.
        begin: when an ant starts (e.g. draw its own parameters into ``A[k]``).
        weight: the weight of one candidate move (rule only).
        choose: the choice among the weighted moves (rule only).
        moved: after each move (rewrite the route, update pheromone).
        dead_end: what an ant does when it has no legal move (rule only).
        end: when an ant stops.
        ant_fields: names of the per-ant float64 fields of ``A``.
        sequential: ants walk one after another instead of one move each per round (for
            rules whose ant k depends on the finished walks of ants 0..k-1). Rule only.
        python: run the whole walk as plain Python, these functions as they are (for
            prototyping a rule before compiling it: the same walks, uncompiled).
        rewrites_routes: the ``moved`` step may rewrite the route (default: whether there is
            a ``moved`` step). The engine then checks every route legal after the walk;
            False where the step only reads the route (ACS's local update), which spares
            the check. [`replace`][acokit.Steps.replace] with a new ``moved``
            resets it to the default.
    """

    prepare: Callable | None = attrs.field(default=None, validator=_function)
    begin: Callable | None = attrs.field(default=None, validator=_function)
    weight: Callable | None = attrs.field(default=None, validator=_function)
    choose: Callable | None = attrs.field(default=None, validator=_function)
    moved: Callable | None = attrs.field(default=None, validator=_function)
    dead_end: Callable | None = attrs.field(default=None, validator=_function)
    end: Callable | None = attrs.field(default=None, validator=_function)
    ant_fields: tuple[str, ...] = attrs.field(default=(), converter=_names, validator=_fields)
    sequential: bool = False
    python: bool = False
    rewrites_routes: bool = attrs.field(
        default=attrs.Factory(lambda self: self.moved is not None, takes_self=True)
    )

    def supplied(self) -> dict[str, Callable]:
        """The points this object supplies, by name.

        Returns:
            ``{point: step function}`` of the points that are not None, in `POINTS` order.
        """
        return {p: f for p in POINTS if (f := getattr(self, p)) is not None}

    def replace(self, **changes: Any) -> Steps:
        """A copy with some step functions replaced (``RULE.replace(choose=my_choose)``).

        Args:
            **changes: new values by field name; a new ``moved`` sets ``rewrites_routes`` unless
                it is given too.

        Returns:
            The copy; this one is frozen and stays as it is.
        """
        if "moved" in changes and "rewrites_routes" not in changes:  # a new step: the default
            changes["rewrites_routes"] = changes["moved"] is not None
        return attrs.evolve(self, **changes)


@attrs.frozen
class WalkPart:
    """One plugin's contribution to this iteration's walks.

    Attributes:
        plugin: the contributing plugin's name (for error messages).
        steps: its step functions.
        params: this iteration's values, read in the step functions as ``P.name``
            (float64: write ``int(P.depth)`` where an integer is meant).
        beta: exponent of the heuristic in ``ctx.eta_beta`` (construction rule only).
        max_steps: moves plus backtracks allowed per walk, None for the problem's default
            (construction rule only).
    """

    plugin: str
    steps: Steps
    params: Mapping[str, float] = attrs.field(factory=dict)
    beta: float = 1.0
    max_steps: int | None = None

    def __attrs_post_init__(self) -> None:
        if not isinstance(self.steps, Steps):
            raise PluginError(
                f"plugin '{self.plugin}' must give acokit.Steps as its walk steps: {self.steps!r}"
            )
        for key, value in self.params.items():
            ok = isinstance(key, str) and key.isidentifier()
            if not ok or isinstance(value, bool | str) or not _finite(value):
                raise PluginError(
                    f"plugin '{self.plugin}' walk parameter {key!r} must be a finite number "
                    f"under an identifier: {value!r}"
                )
        if not _finite(self.beta):
            raise PluginError(f"plugin '{self.plugin}' beta must be finite: {self.beta!r}")
        if self.max_steps is not None and (
            isinstance(self.max_steps, bool) or not isinstance(self.max_steps, int)
            or self.max_steps < 1
        ):  # fmt: skip
            raise PluginError(
                f"plugin '{self.plugin}' max_steps must be a whole number >= 1: {self.max_steps!r}"
            )


def _finite(value: Any) -> bool:
    try:
        return math.isfinite(float(value))
    except (TypeError, ValueError):
        return False


def check_composition(
    rule: WalkPart, extensions: list[WalkPart], context: WalkContext | None = None
) -> None:
    """Refuse a rule without a weight or choice, extensions that decide for the rule, and
    (given the problem's ``context``) a part whose step functions read a field of ``ctx``
    that the problem's walk does not offer."""
    for point in ("weight", "choose"):
        if getattr(rule.steps, point) is None:
            raise PluginError(f"construction rule '{rule.plugin}' supplies no '{point}' step")
    for part in extensions:
        taken = [p for p in RULE_POINTS if getattr(part.steps, p) is not None]
        if taken:
            raise PluginError(
                f"plugin '{part.plugin}' supplies walk step {', '.join(map(repr, taken))}, "
                "which only the construction rule may"
            )
        if part.steps.sequential:
            raise PluginError(
                f"plugin '{part.plugin}' asks for sequential ants; only the construction rule may"
            )
    if context is None:
        return
    for part in (rule, *extensions):
        missing = lacking(part.steps, context)
        if missing:
            raise PluginError(
                f"plugin '{part.plugin}' reads {', '.join('ctx.' + f for f in missing)}, which "
                f"the {context.name} does not offer (its fields: {', '.join(context.fields)})"
            )
