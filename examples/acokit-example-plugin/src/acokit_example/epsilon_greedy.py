"""A new construction rule: with probability epsilon a uniformly random legal move."""

import attrs
from numba import njit

import acokit
from acokit.sampling import draw, roulette
from acokit.validators import in_range


@njit(inline="always")
def is_free(ctx, k, node, s):
    """1 where slot ``s`` of ``node`` is a legal move to a cell that is not tabu for ant k
    (``visited`` 0: neither visited nor dropped from its route), else 0. Read from the
    walk's state, not from the weights: a legal move may weigh 0."""
    target = ctx.neighbors[node, s]
    return (target >= 0) & (ctx.visited[k, target + ctx.pad] == 0)


@njit(inline="always")
def uniform_free(ctx, k, n_slots):
    """One of ant k's legal unvisited moves, uniformly (the convention of
    :func:`acokit.sampling.uniform`: the ``int(u * count)``-th free slot).

    Written without an early return and without a scratch array: either, inlined into the
    walk, made the whole kernel 3-4x slower, even when this branch was never taken.
    """
    node = ctx.node_of[k]
    count = 0
    for s in range(n_slots):
        count += is_free(ctx, k, node, s)
    pick = min(int(draw(ctx.rng) * count), count - 1)
    choice = -1
    for s in range(n_slots):
        free = is_free(ctx, k, node, s)
        if free and pick == 0:
            choice = s
        pick -= free
    return choice


@njit(inline="always")
def epsilon_choice(ctx, P, A, k, weights, cum, total):
    """With probability ``P.epsilon`` a legal move uniformly at random, else the roulette.

    No draw is spent on the coin when epsilon is 0, so the walks are then those of the
    random-proportional rule, bit for bit. (The kernel asks only when some move is free.)
    """
    if P.epsilon > 0.0 and draw(ctx.rng) < P.epsilon:
        return uniform_free(ctx, k, weights.shape[0])
    return roulette(weights, cum, total, ctx.rng)


#: The standard steps of Ant System with the choice replaced.
EPSILON_GREEDY_STEPS = acokit.PROPORTIONAL.replace(choose=epsilon_choice)


@attrs.define(kw_only=True)
class EpsilonGreedy(acokit.Rule):
    """With probability ``epsilon`` the ant takes a uniformly random legal, unvisited move;
    otherwise it samples in proportion to ``tau^alpha eta^beta`` (the AS rule).

    Named after the epsilon-greedy exploration of reinforcement learning; its "greedy" half
    here is the random-proportional rule, not the argmax. ``alpha``, ``beta``, ``dead_end``
    and ``max_steps`` are those of every :class:`acokit.Rule`.
    """

    name = "epsilon-greedy"
    summary = "with probability epsilon a uniformly random legal move, else the AS rule"
    source = "acokit-example-plugin (epsilon-greedy exploration on top of the AS rule)"
    steps = EPSILON_GREEDY_STEPS

    epsilon: float = attrs.field(
        default=0.1, validator=in_range(0, 1, low_open=False, high_open=False)
    )

    def walk_params(self, colony):
        return {**super().walk_params(colony), "epsilon": self.epsilon}
