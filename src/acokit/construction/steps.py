"""The standard step functions: Ant System's random-proportional rule and ACS's
pseudo-random-proportional rule with its local update, as building blocks for new rules.

``P`` holds ``alpha`` and ``kill`` (1 = end the walk at a dead end, 0 = backtrack), and for
the pseudo-random rule ``q0``, for the local update ``xi`` and ``tau0_local``; see
[`acokit.construction.Rule`][acokit.construction.Rule]. Each rule's steps hold only what it
does: a step that the rule never takes (a local update with ``xi = 0``) would still run in
the compiled walk's loop.
"""

from __future__ import annotations

from numba import njit
from numba.extending import register_jitable

from acokit.construction.parts import Steps
from acokit.construction.points import BACKTRACK, KILL
from acokit.sampling import local_update, pseudo_random, roulette


# register_jitable, not @njit(inline="always"): compiled steps call it as a numba function,
# which LLVM inlines (the walks run as fast), and the plain-Python path, which runs the steps as
# Python, calls it as Python (a call from Python into a numba function, one per slot, would
# slow those walks). Inlined in numba's IR instead (an overload with inline="always"), the
# composed grid walk returned every ant as failed (numba 0.68).
@register_jitable
def transition(tau_alpha, eta_beta, turn):
    """The standard weight of a move, ``tau^alpha * eta_beta * turn``, multiplied in that
    order: the one place the formula is written, so every step built on it gives the same
    bits. ``tau_alpha`` comes powered by the caller, so that a step for alpha = 1 passes tau
    itself (the power costs even where it changes nothing); a factor a step has already
    taken into a table is passed as 1.0, which multiplies exactly (and compiles away).

    Args:
        tau_alpha: ``tau**alpha`` of the move.
        eta_beta: ``eta**beta`` times the edge factors of the move.
        turn: the turn factor of the move.

    Returns:
        The weight, float.
    """
    return tau_alpha * eta_beta * turn


@njit(inline="always")
def tabulate(ctx, P, A):
    """``ctx.table = tau**alpha * eta_beta``, once per call (tau does not change during
    the walk unless a step changes it: then use
    [`live_weight`][acokit.construction.steps.live_weight]).

    Args:
        ctx: the walk's state (the problem's walk context).
        P: the rule's parameters (``P.alpha``...).
        A: the rule's per-ant state.
    """
    tau, eta_beta, table = ctx.tau, ctx.eta_beta, ctx.table
    n, m = table.shape
    if P.alpha == 1.0:  # no power in the loop: tau as it is
        for i in range(n):
            for s in range(m):
                table[i, s] = transition(tau[i, s], eta_beta[i, s], 1.0)
    else:
        alpha = P.alpha
        for i in range(n):
            for s in range(m):
                table[i, s] = transition(tau[i, s] ** alpha, eta_beta[i, s], 1.0)


@njit(inline="always")
def table_weight(ctx, P, A, k, node, prev, s):
    """``tau^alpha * eta^beta * edge factors * turn[prev, s]`` from
    [`tabulate`][acokit.construction.steps.tabulate]'s table.

    Args:
        ctx: the walk's state (the problem's walk context).
        P: the rule's parameters (``P.alpha``...).
        A: the rule's per-ant state.
        k: the ant.
        node: the ant's node.
        prev: the slot of its last move (``n_slots``: none).
        s: the slot weighed.

    Returns:
        The weight, float, ``>= 0``.
    """
    return transition(ctx.table[node, s], 1.0, ctx.turn[prev, s])


@njit(inline="always")
def live_weight(ctx, P, A, k, node, prev, s):
    """The same weight, from tau as it is now (for rules whose steps change tau).

    Args:
        ctx: the walk's state (the problem's walk context).
        P: the rule's parameters (``P.alpha``...).
        A: the rule's per-ant state.
        k: the ant.
        node: the ant's node.
        prev: the slot of its last move (``n_slots``: none).
        s: the slot weighed.

    Returns:
        The weight, float, ``>= 0``.
    """
    return transition(ctx.tau[node, s] ** P.alpha, ctx.eta_beta[node, s], ctx.turn[prev, s])


@njit(inline="always")
def live_linear_weight(ctx, P, A, k, node, prev, s):
    """[`live_weight`][acokit.construction.steps.live_weight] for alpha = 1 (a separate step:
    with the power behind a branch on alpha, the compiler evaluated it for every slot anyway).

    Args:
        ctx: the walk's state (the problem's walk context).
        P: the rule's parameters (``P.alpha``...).
        A: the rule's per-ant state.
        k: the ant.
        node: the ant's node.
        prev: the slot of its last move (``n_slots``: none).
        s: the slot weighed.

    Returns:
        The weight, float, ``>= 0``.
    """
    return transition(ctx.tau[node, s], ctx.eta_beta[node, s], ctx.turn[prev, s])


@njit(inline="always")
def roulette_choice(ctx, P, A, k, weights, cum, total):
    """A move drawn in proportion to its weight (Ant System).

    Args:
        ctx: the walk's state (the problem's walk context).
        P: the rule's parameters (``P.alpha``...).
        A: the rule's per-ant state.
        k: the ant.
        weights: ``(S,)`` float64 weight per slot (0: illegal or visited).
        cum: ``(S,)`` float64 running sums of ``weights``.
        total: their sum, > 0.

    Returns:
        The chosen slot.
    """
    return roulette(weights, cum, total, ctx.rng)


@njit(inline="always")
def pseudo_random_choice(ctx, P, A, k, weights, cum, total):
    """The greedy move with probability ``P.q0`` (ties at random), else the roulette (ACS).

    Args:
        ctx: the walk's state (the problem's walk context).
        P: the rule's parameters (``P.alpha``...).
        A: the rule's per-ant state.
        k: the ant.
        weights: ``(S,)`` float64 weight per slot (0: illegal or visited).
        cum: ``(S,)`` float64 running sums of ``weights``.
        total: their sum, > 0.

    Returns:
        The chosen slot.
    """
    return pseudo_random(weights, cum, total, P.q0, ctx.rng)


@njit(inline="always")
def local_update_step(ctx, P, A, k, node, slot, target):
    """ACS's local update on the move just made, and on its mirror where pheromone is
    symmetric (the TSP); none for a move outside the node's slots.

    Args:
        ctx: the walk's state (the problem's walk context).
        P: the rule's parameters (``P.alpha``...).
        A: the rule's per-ant state.
        k: the ant.
        node: the node the ant left.
        slot: the slot of the move (-1: none of the node's slots).
        target: the node it moved to.
    """
    if slot >= 0:
        local_update(ctx.tau, node, slot, P.xi, P.tau0_local)
        back = ctx.mirror[node, slot]
        if back >= 0:
            local_update(ctx.tau, target, back, P.xi, P.tau0_local)


@njit(inline="always")
def dead_end_policy(ctx, P, A, k):
    """``KILL`` when ``P.kill`` is set, else ``BACKTRACK``.

    Args:
        ctx: the walk's state (the problem's walk context).
        P: the rule's parameters (``P.alpha``...).
        A: the rule's per-ant state.
        k: the ant.

    Returns:
        ``KILL`` or ``BACKTRACK``.
    """
    return KILL if P.kill > 0.0 else BACKTRACK


PROPORTIONAL = Steps(
    prepare=tabulate, weight=table_weight, choose=roulette_choice, dead_end=dead_end_policy
)
"""Ant System's rule: what [`acokit.construction.Rule`][acokit.construction.Rule] supplies by
default. ``PROPORTIONAL.replace(choose=my_choose)`` keeps the rest.
"""
PSEUDO_RANDOM = PROPORTIONAL.replace(choose=pseudo_random_choice)
"""ACS's transition without the local update (q0 > 0, xi = 0)."""
ACS = Steps(
    weight=live_linear_weight, choose=pseudo_random_choice, moved=local_update_step,
    dead_end=dead_end_policy, rewrites_routes=False,
)  # fmt: skip
"""ACS's transition with the local update (tau changes during the walk), for alpha = 1. The
update leaves the route alone, so the engine need not check the routes after the walk.
"""
ACS_ALPHA = ACS.replace(weight=live_weight)
"""The same as `ACS` for any alpha."""


def standard_steps(q0: float, xi: float, alpha: float = 1.0) -> Steps:
    """The standard rule's steps for these values (the fewest steps that do the job).

    Args:
        q0: ACS's probability of the greedy move (0: the roulette only).
        xi: ACS's local evaporation (0: no local update).
        alpha: the pheromone exponent.

    Returns:
        `PROPORTIONAL`, `PSEUDO_RANDOM`, `ACS` or `ACS_ALPHA`.
    """
    if xi > 0.0:
        return ACS if alpha == 1.0 else ACS_ALPHA
    return PSEUDO_RANDOM if q0 > 0.0 else PROPORTIONAL
