"""The base class of construction rules (the role ``construction``)."""

from __future__ import annotations

from typing import Any, ClassVar

import attrs

from acokit.construction.parts import Steps, WalkPart
from acokit.construction.steps import PROPORTIONAL
from acokit.plugin import Plugin, hookimpl
from acokit.ranges import Choice, Float
from acokit.validators import non_negative, one_of, optional, positive_int


@attrs.define(kw_only=True)
class Rule(Plugin):
    """A construction rule: the per-step logic of every walk (the role ``construction``).

    A subclass sets ``name`` (and ``summary``, ``source``), adds its parameters as attrs
    fields, and changes what it needs of:

    * ``steps``: the compiled step functions (default: `PROPORTIONAL`,
      the Ant System / ACS rule); ``PROPORTIONAL.replace(choose=my_choose)`` keeps the rest;
    * [`walk_params`][acokit.Rule.walk_params]: the values its step functions read as
      ``P.name``, per iteration.

    Fields shared by every rule: ``alpha`` and ``beta`` (exponents of pheromone and
    heuristic), ``dead_end`` (``"backtrack"``: pop the dead cell, which stays tabu, and
    choose again; ``"kill"``: the walk fails) and ``max_steps`` (moves plus backtracks per
    walk; None: the problem's default).
    """

    claims: ClassVar[frozenset[str]] = frozenset({"construction"})
    steps: ClassVar[Steps] = PROPORTIONAL

    alpha: float = attrs.field(
        default=1.0, validator=non_negative, metadata={"range": Float(0.0, 5.0)}
    )
    beta: float = attrs.field(
        default=3.0, validator=non_negative, metadata={"range": Float(0.0, 10.0)}
    )
    dead_end: str = attrs.field(
        default="backtrack",
        validator=one_of("backtrack", "kill"),
        metadata={"range": Choice(("backtrack", "kill"))},
    )
    max_steps: int | None = attrs.field(default=None, validator=optional(positive_int))
    _part: WalkPart | None = attrs.field(default=None, init=False, repr=False, eq=False)

    def walk_params(self, colony: Any) -> dict[str, float]:
        """``P`` of this iteration: the standard steps read ``alpha`` and ``kill`` (and
        ``q0``, ``xi``, ``tau0_local`` where they use them). Extend it in a subclass
        (``{**super().walk_params(colony), "epsilon": self.epsilon}``).

        Args:
            colony: the colony about to walk.

        Returns:
            ``{name: value}``, each read as ``P.name`` (float64).
        """
        return {"alpha": self.alpha, "kill": float(self.dead_end == "kill")}

    def walk_steps(self, colony: Any) -> Steps:
        """The steps of this iteration (default: the class's ``steps``).

        Args:
            colony: the colony about to walk.

        Returns:
            The step functions.
        """
        return self.steps

    @hookimpl
    def acokit_construction(self, colony: Any) -> WalkPart:
        """The rule's [`WalkPart`][acokit.WalkPart] for this iteration (the same object again while
        its steps and parameters do not change, so the engine validates it once).

        Args:
            colony: the colony about to walk.

        Returns:
            The part: the steps, ``P``, ``beta`` and ``max_steps``.
        """
        steps, params = self.walk_steps(colony), self.walk_params(colony)
        last = self._part  # the same part again while nothing changed: no re-validation
        if not (last is not None and last.steps is steps and last.params == params
                and last.beta == self.beta and last.max_steps == self.max_steps):  # fmt: skip
            last = self._part = WalkPart(
                self.name, steps, params, beta=self.beta, max_steps=self.max_steps
            )
        return last
