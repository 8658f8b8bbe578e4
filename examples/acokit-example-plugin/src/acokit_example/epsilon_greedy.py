"""A new construction rule: with probability epsilon a random legal move."""

import attrs
from numba import njit

import acokit
from acokit.ranges import Float
from acokit.sampling import draw
from acokit.validators import in_range


@njit(inline="always")
def epsilon_weight(ctx, P, A, k, node, prev, s):
    """The AS weight of slot ``s`` (as `acokit.construction.table_weight`),
    or 1 on every slot in a step where ant k explores.

    The coin is tossed once per step, at its first slot: the kernel
    evaluates the weight of every slot in slot order. Exploring, every slot
    weighs 1 and the kernel zeroes the illegal and tabu ones, so the roulette
    draws uniformly among the legal moves, those whose AS weight is 0
    included. No coin is tossed when epsilon is 0: the walks are then those
    of the random-proportional rule, bit for bit.
    """
    if s == 0:
        explore = P.epsilon > 0.0 and draw(ctx.rng) < P.epsilon
        A[k].explore = 1.0 if explore else 0.0
    if A[k].explore > 0.0:
        return 1.0
    # tau^alpha eta^beta (tabulated) times the turn factor
    return ctx.table[node, s] * ctx.turn[prev, s]


#: Ant System's steps (table, roulette, dead-end policy), the weight replaced.
EPSILON_GREEDY_STEPS = acokit.PROPORTIONAL.replace(
    weight=epsilon_weight, ant_fields=("explore",)
)


@attrs.define(kw_only=True)
class EpsilonGreedy(acokit.Rule):
    """With probability ``epsilon`` the ant takes a uniformly random legal,
    unvisited move; otherwise it samples in proportion to
    ``tau^alpha eta^beta`` (the AS rule).

    Named after the epsilon-greedy exploration of reinforcement learning;
    its "greedy" half here is the random-proportional rule, not the argmax.
    ``alpha``, ``beta``, ``dead_end`` and ``max_steps`` are those of every
    `acokit.Rule`. Whether ant k explored in its last step is
    ``walks.ant_state["epsilon-greedy"].explore[k]``.
    """

    name = "epsilon-greedy"
    summary = "with probability epsilon a random legal move, else the AS rule"
    source = "acokit plugin guide (epsilon-greedy exploration on the AS rule)"
    steps = EPSILON_GREEDY_STEPS

    epsilon: float = attrs.field(
        default=0.1,
        validator=in_range(0, 1, low_open=False, high_open=False),
        metadata={"range": Float(0.0, 0.5)},
    )

    def walk_params(self, colony):
        return {**super().walk_params(colony), "epsilon": self.epsilon}
