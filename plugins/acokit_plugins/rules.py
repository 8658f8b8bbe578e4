"""Two construction rules written as ordinary plugins on acokit's public author surface.

* ``look-ahead``: a move's weight includes the best legal continuation from its target,
  so moves into cells with no way on (pockets, dead ends) are avoided before they are made;
* ``heterogeneous``: a heterogeneous colony; each ant draws its own alpha and beta at the
  start of its walk (per-ant state) and weighs every move with them.

Both are acokit's own compositions of known ideas, not published algorithms.
"""

import attrs
from numba import njit

import acokit
from acokit.construction import transition
from acokit.sampling import draw
from acokit.validators import non_negative

SOURCE = "acokit (look-ahead and heterogeneous-colony ideas; not a published algorithm)"


@njit(inline="always")
def _look_ahead_weight(ctx, P, A, k, node, prev, s):
    """``table[node, s]`` times the best ``table[j, s2]`` of a legal, unvisited move from
    the target j (not back to node), to the power ``P.depth_weight``; 0 when j has no way
    on, unless j is the goal (then its best move counts as the continuation)."""
    j = ctx.neighbors[node, s]
    if j < 0:
        return 0.0
    best = 0.0
    for s2 in range(ctx.neighbors.shape[1]):
        t = ctx.neighbors[j, s2]
        if t >= 0 and t != node and (j == ctx.goal or not ctx.visited[k, t + ctx.pad]):
            best = max(best, ctx.table[j, s2])
    # the continuation multiplies the table's tau^alpha eta_beta before the turn factor
    return transition(ctx.table[node, s] * best**P.depth_weight, 1.0, ctx.turn[prev, s])


LOOK_AHEAD = acokit.PROPORTIONAL.replace(weight=_look_ahead_weight)


@attrs.define(kw_only=True)
class LookAhead(acokit.Rule):
    """``p_ij ~ w_ij * (max_l w_jl)^depth_weight``, ``w = tau^alpha eta^beta`` (times any
    transition factors), the max over legal moves from j to unvisited cells other than i:
    one step of look-ahead. With ``depth_weight = 0`` it is the AS rule except that moves
    into cells with no way on weigh 0 (the kernel then chooses uniformly if all do)."""

    name = "look-ahead"
    problems = frozenset({"grid"})
    steps = LOOK_AHEAD
    summary = (
        "AS rule times the best legal continuation from the move's target (one-step look-ahead)"
    )
    source = SOURCE

    depth_weight: float = attrs.field(default=1.0, validator=non_negative)

    def walk_params(self, colony):
        return {**super().walk_params(colony), "depth_weight": self.depth_weight}


@njit(inline="always")
def _draw_exponents(ctx, P, A, k):
    A[k].alpha = P.alpha_low + (P.alpha_high - P.alpha_low) * draw(ctx.rng)
    A[k].beta = P.beta_low + (P.beta_high - P.beta_low) * draw(ctx.rng)


@njit(inline="always")
def _own_weight(ctx, P, A, k, node, prev, s):
    """``tau^alpha_k * eta^beta_k * edge * turn`` with ant k's own exponents, on legal
    moves to unvisited cells only (0 elsewhere): the two powers are the expensive part."""
    t = ctx.neighbors[node, s]
    if t < 0 or ctx.visited[k, t + ctx.pad]:
        return 0.0
    # the ant's own eta^beta where eta_beta stands; eta_beta is the edge factors alone here
    # (beta = 0), multiplied into the turn factor first, as this rule always has
    return transition(
        ctx.tau[node, s] ** A[k].alpha, ctx.eta[node, s] ** A[k].beta,
        ctx.eta_beta[node, s] * ctx.turn[prev, s],
    )  # fmt: skip


HETEROGENEOUS = acokit.Steps(
    begin=_draw_exponents,
    weight=_own_weight,
    choose=acokit.construction.roulette_choice,
    dead_end=acokit.construction.dead_end_policy,
    ant_fields=("alpha", "beta"),
)


@attrs.define(kw_only=True)
class Heterogeneous(acokit.Rule):
    """A heterogeneous colony: at the start of its walk each ant draws its own
    ``alpha ~ U[alpha_low, alpha_high]`` and ``beta ~ U[beta_low, beta_high]`` (from the
    run's generator) and samples every move with ``tau^alpha eta^beta`` (the AS rule).
    Each ant's exponents are in ``walks.ant_state["heterogeneous"]``. The shared ``alpha``
    and ``beta`` fields are unused (the heuristic's exponent is the ant's own)."""

    name = "heterogeneous"
    steps = HETEROGENEOUS
    summary = "each ant draws its own alpha and beta at the start of its walk (AS rule)"
    source = SOURCE

    alpha_low: float = attrs.field(default=0.5, validator=non_negative)
    alpha_high: float = attrs.field(default=1.5, validator=non_negative)
    beta_low: float = attrs.field(default=2.0, validator=non_negative)
    beta_high: float = attrs.field(default=4.0, validator=non_negative)

    def __attrs_post_init__(self):
        for low, high in (("alpha_low", "alpha_high"), ("beta_low", "beta_high")):
            if getattr(self, low) > getattr(self, high):
                raise acokit.ConfigError(
                    f"'{low}' of plugin '{self.name}' must be <= '{high}': "
                    f"{getattr(self, low)!r} > {getattr(self, high)!r}"
                )

    def walk_params(self, colony):
        bounds = ("alpha_low", "alpha_high", "beta_low", "beta_high")
        return {**super().walk_params(colony), **{b: getattr(self, b) for b in bounds}}

    @acokit.hookimpl
    def acokit_construction(self, colony):
        part = super().acokit_construction(colony)
        return attrs.evolve(part, beta=0.0)  # eta_beta = the edge factors alone


PLUGINS = [LookAhead, Heterogeneous]
