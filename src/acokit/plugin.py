"""The base class of strategy plugins (validators for their parameters:
[`acokit.validators`][acokit.validators]).

A strategy plugin is an attrs class whose fields are its parameters and whose methods marked
``@acokit.hookimpl`` implement phase hooks. A colony makes a fresh instance per run, so an
instance may keep per-run state in private fields (``attrs.field(init=False)``).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from typing import Any, ClassVar

import attrs
import pluggy

from acokit.errors import ConfigError, PluginError
from acokit.ranges import check_ranges

hookimpl = pluggy.HookimplMarker("acokit")
"""The decorator of a plugin's hook methods (pluggy's marker for the ``acokit`` project):
``@acokit.hookimpl`` on a method named after a hook (`acokit.hookspecs`) makes the
colony call it at that point of every iteration.
"""

#: Roles that exactly one plugin of a variant must fill, with the hook that fills each.
ROLES: dict[str, str] = {
    "initial_pheromone": "acokit_initial_pheromone",
    "heuristic": "acokit_heuristic",
    "construction": "acokit_construction",
    "evaporation": "acokit_evaporate",
    "deposit_selection": "acokit_deposit_selection",
    "deposit_amount": "acokit_deposit_amount",
}


class Plugin:
    """Base of every strategy plugin.

    A subclass sets the class attributes below; its attrs fields are its parameters.

    Attributes:
        name: the name variants use (``"adpi"``); unique among installed plugins.
        claims: roles of `ROLES` this plugin fills; two plugins of a variant may not
            claim the same role.
        problems: the problem kinds it works on, or None (the default) for any problem:
            the values of [`Problem.kind`][acokit.problem.Problem], ``"grid"``
            ([`GridProblem`][acokit.GridProblem]) and ``"tsp"``
            ([`TSPProblem`][acokit.tsp.TSPProblem]) for acokit's own, or the kind of a
            problem class of your own. A variant with a plugin that does not work on the
            problem is refused when the colony is built.
        summary: one line for ``acokit plugins``.
        source: where the rule comes from; say "approximation" when it is not the published
            algorithm.
    """

    name: ClassVar[str]
    claims: ClassVar[frozenset[str]] = frozenset()
    problems: ClassVar[frozenset[str] | None] = None
    summary: ClassVar[str] = ""
    source: ClassVar[str] = ""
    #: Set by attrs on each plugin class (a plugin is an attrs class: its fields are its
    #: parameters); declared here for the type checker.
    __attrs_attrs__: ClassVar[tuple[attrs.Attribute, ...]]

    @classmethod
    def parameter_names(cls) -> list[str]:
        """The plugin's parameters: its attrs fields set at construction, in field order.

        Returns:
            The names.
        """
        # mypy takes a class's __hash__ for its instances' (unbound): a class is hashable
        return list(_init_fields(cls))  # type: ignore[arg-type]

    @classmethod
    def defaults(cls) -> dict[str, Any]:
        """Each parameter's default value.

        Returns:
            ``{name: default}``.
        """
        return {a.name: a.default for a in attrs.fields(cls) if a.init}

    @classmethod
    def from_params(cls, params: Mapping[str, Any]) -> Plugin:
        """Build an instance, refusing unknown keys and invalid values with one clear line.

        Args:
            params: values by parameter name; missing ones take their defaults.

        Returns:
            The plugin instance.

        Raises:
            ConfigError: an unknown key, or a value its validator refuses.
        """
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
        """This instance's parameter values.

        Returns:
            ``{name: value}``.
        """
        return {name: getattr(self, name) for name in self.parameter_names()}

    @classmethod
    def check(cls) -> None:
        """Refuse a plugin class that fills a role's hook without claiming the role, or that
        declares a search range its validator refuses (`acokit.ranges`).

        Raises:
            PluginError: the class claims an unknown role, fills a role's hook without claiming
                it, or declares a search range its validator refuses.
        """
        for role, hook in ROLES.items():
            if hasattr(cls, hook) and role not in cls.claims:
                raise PluginError(
                    f"plugin '{cls.name}' implements {hook} but does not claim role '{role}'"
                )
        unknown = set(cls.claims) - set(ROLES)
        if unknown:
            raise PluginError(f"plugin '{cls.name}' claims unknown roles {sorted(unknown)}")
        check_ranges(cls)


@functools.cache
def _init_fields(cls: type) -> tuple[str, ...]:
    """A plugin class's parameters (its fields set by ``__init__``): asked on every run."""
    return tuple(a.name for a in attrs.fields(cls) if a.init)
