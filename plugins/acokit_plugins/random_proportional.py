"""The random-proportional transition rule of Ant System (PFACO paper eq. 3)."""

import attrs

import acokit
from acokit.plugin import non_negative, one_of


def _max_steps(instance, attribute, value):
    if value is not None and (isinstance(value, bool) or not isinstance(value, int) or value < 1):
        raise acokit.ConfigError(
            f"'max_steps' of plugin '{instance.name}' must be a whole number >= 1 or unset: {value!r}"
        )


@attrs.define(kw_only=True)
class RandomProportional(acokit.Plugin):
    """``p_ij = tau_ij^alpha eta_ij^beta / sum_l tau_il^alpha eta_il^beta`` over allowed moves.

    Allowed = not yet visited by this ant (tabu). Dead ends: ``backtrack`` (default; the ant
    steps back, the dead cell stays tabu, so every walk ends within twice the free cells)
    or ``kill``. ``max_steps`` caps moves plus backtracks (default: 2 x free cells + 2).
    """

    name = "random-proportional"
    claims = frozenset({"transition_rule"})
    summary = "AS rule: sample moves in proportion to tau^alpha * eta^beta"
    source = "Dorigo et al. 1996; PFACO paper eq. (3)"

    alpha: float = attrs.field(default=1.0, validator=non_negative)
    beta: float = attrs.field(default=3.0, validator=non_negative)
    dead_end: str = attrs.field(default="backtrack", validator=one_of("backtrack", "kill"))
    max_steps: int | None = attrs.field(default=None, validator=_max_steps)

    @acokit.hookimpl
    def acokit_transition_rule(self, colony):
        return acokit.TransitionRule(
            alpha=self.alpha, beta=self.beta, dead_end=self.dead_end, max_steps=self.max_steps
        )


PLUGINS = [RandomProportional]
