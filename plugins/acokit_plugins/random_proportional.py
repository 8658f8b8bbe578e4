"""The random-proportional transition rule of Ant System (PFACO paper eq. 3)."""

import attrs

import acokit


@attrs.define(kw_only=True)
class RandomProportional(acokit.Rule):
    """``p_ij = tau_ij^alpha eta_ij^beta / sum_l tau_il^alpha eta_il^beta`` over allowed moves.

    Allowed = not yet visited by this ant (tabu). Dead ends: ``backtrack`` (default; the ant
    steps back, the dead cell stays tabu, so every walk ends within twice the free cells)
    or ``kill``. ``max_steps`` caps moves plus backtracks (default: 2 x free cells + 2).
    This is [`acokit.Rule`][acokit.Rule] as it is: the standard steps with q0 = 0 and no local
    update.
    """

    name = "random-proportional"
    summary = "AS rule: sample moves in proportion to tau^alpha * eta^beta"
    source = "Dorigo et al. 1996; PFACO paper eq. (3)"


PLUGINS = [RandomProportional]
