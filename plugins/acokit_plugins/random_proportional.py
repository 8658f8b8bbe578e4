"""The random-proportional transition rule of Ant System (PFACO paper eq. 3)."""

import attrs

import acokit
from acokit.plugin import non_negative, one_of, optional, positive_int


@attrs.define(kw_only=True)
class WalkRule(acokit.Plugin):
    """Fields every transition rule shares (not registered itself)."""

    alpha: float = attrs.field(default=1.0, validator=non_negative)
    beta: float = attrs.field(default=3.0, validator=non_negative)
    dead_end: str = attrs.field(default="backtrack", validator=one_of("backtrack", "kill"))
    max_steps: int | None = attrs.field(default=None, validator=optional(positive_int))

    def rule(self, q0: float, xi: float = 0.0, tau0_local: float = 0.0) -> acokit.TransitionRule:
        return acokit.TransitionRule(
            alpha=self.alpha, beta=self.beta, q0=min(max(q0, 0.0), 1.0), xi=xi,
            tau0_local=tau0_local, dead_end=self.dead_end, max_steps=self.max_steps,
        )  # fmt: skip


@attrs.define(kw_only=True)
class RandomProportional(WalkRule):
    """``p_ij = tau_ij^alpha eta_ij^beta / sum_l tau_il^alpha eta_il^beta`` over allowed moves.

    Allowed = not yet visited by this ant (tabu). Dead ends: ``backtrack`` (default; the ant
    steps back, the dead cell stays tabu, so every walk ends within twice the free cells)
    or ``kill``. ``max_steps`` caps moves plus backtracks (default: 2 x free cells + 2).
    """

    name = "random-proportional"
    claims = frozenset({"transition_rule"})
    summary = "AS rule: sample moves in proportion to tau^alpha * eta^beta"
    source = "Dorigo et al. 1996; PFACO paper eq. (3)"

    @acokit.hookimpl
    def acokit_transition_rule(self, colony):
        return self.rule(0.0)


PLUGINS = [RandomProportional]
