"""The standard step functions: Ant System's random-proportional rule and ACS's
pseudo-random-proportional rule with its local update, as building blocks for new rules.

``P`` holds ``alpha``, ``q0``, ``xi``, ``tau0_local`` and ``kill`` (1 = end the walk at a
dead end, 0 = backtrack); see :class:`acokit.construction.Rule`.
"""

from __future__ import annotations

from numba import njit

from acokit.construction.parts import Steps
from acokit.construction.points import BACKTRACK, KILL
from acokit.sampling import local_update, pseudo_random


@njit(inline="always")
def tabulate(ctx, P, A):
    """``ctx.table = tau**alpha * eta_beta`` once per call, unless the local update changes
    tau during the walk (``xi > 0``): then :func:`proportional_weight` reads tau itself."""
    if P.xi > 0.0:
        return
    tau, eta_beta, table = ctx.tau, ctx.eta_beta, ctx.table
    n, m = table.shape
    if P.alpha == 1.0:
        for i in range(n):
            for s in range(m):
                table[i, s] = tau[i, s] * eta_beta[i, s]
    else:
        alpha = P.alpha
        for i in range(n):
            for s in range(m):
                table[i, s] = tau[i, s] ** alpha * eta_beta[i, s]


@njit(inline="always")
def proportional_weight(ctx, P, A, k, node, prev, s):
    """``tau^alpha * eta^beta * edge factors * turn[prev, s]``."""
    if P.xi > 0.0:
        tau = ctx.tau[node, s]
        p = tau if P.alpha == 1.0 else tau**P.alpha
        return p * ctx.eta_beta[node, s] * ctx.turn[prev, s]
    return ctx.table[node, s] * ctx.turn[prev, s]


@njit(inline="always")
def pseudo_random_choice(ctx, P, A, k, weights, cum, total):
    """The greedy move with probability ``P.q0``, else the roulette (q0 = 0: Ant System)."""
    return pseudo_random(weights, cum, total, P.q0, ctx.rng)


@njit(inline="always")
def local_update_step(ctx, P, A, k, node, slot, target):
    """ACS's local update on the move just made (and on its mirror, where pheromone is
    symmetric, as on the TSP); nothing when ``P.xi == 0``."""
    if P.xi > 0.0 and slot >= 0:
        local_update(ctx.tau, node, slot, P.xi, P.tau0_local)
        back = ctx.mirror[node, slot]
        if back >= 0:
            local_update(ctx.tau, target, back, P.xi, P.tau0_local)


@njit(inline="always")
def dead_end_policy(ctx, P, A, k):
    """``KILL`` when ``P.kill`` is set, else ``BACKTRACK``."""
    return KILL if P.kill > 0.0 else BACKTRACK


#: The AS/ACS rule: what :class:`acokit.construction.Rule` supplies by default.
PROPORTIONAL = Steps(
    prepare=tabulate,
    weight=proportional_weight,
    choose=pseudo_random_choice,
    moved=local_update_step,
    dead_end=dead_end_policy,
)
