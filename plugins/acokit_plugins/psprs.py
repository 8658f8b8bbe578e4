"""PSPRS: PFACO's Promising Solutions Pheromone Reinforcement Strategy (paper section III-B)."""

import math

import attrs

import acokit
from acokit.ranges import Float, Int
from acokit.validators import in_range, positive_int


@attrs.define(kw_only=True)
class PSPRS(acokit.Plugin):
    """Deposit set = the iteration's best half plus every global elite copied ``copies`` times.

    The global elite list keeps the best ``round(elite_fraction * M)`` (at least 1) distinct
    solutions found so far, updated with this iteration's walks before the deposit
    (Algorithm 1, lines 20-23). "Best" = shorter, ties broken by fewer turns; the top
    quality set is the best ``ceil(top_fraction * M)`` successful walks of the iteration.
    Algorithm 1 deposits only "if all ants reach the termination"; with backtracking every
    ant does, and otherwise (kill, step limit) the successful walks still deposit here.
    """

    name = "psprs"
    claims = frozenset({"deposit_selection"})
    summary = "PFACO's elite reinforcement: top half + 5 x global elites deposit"
    source = "Liu et al., PFACO, section III-B and Algorithm 1"

    elite_fraction: float = attrs.field(
        default=0.1, validator=in_range(0, 1, high_open=False), metadata={"range": Float(0.02, 0.5)}
    )
    top_fraction: float = attrs.field(
        default=0.5, validator=in_range(0, 1, high_open=False), metadata={"range": Float(0.1, 1.0)}
    )
    copies: int = attrs.field(default=5, validator=positive_int, metadata={"range": Int(1, 10)})
    elites: list = attrs.field(init=False, factory=list)
    _ranks: list = attrs.field(init=False, factory=list, repr=False)  # per elite: (key, route)

    @acokit.hookimpl
    def acokit_initialize(self, colony):
        self.elites, self._ranks = [], []

    @acokit.hookimpl
    def acokit_deposit_selection(self, colony, walks):
        ranked = walks.ranked()
        top = ranked[: math.ceil(self.top_fraction * colony.n_ants)]
        size = max(1, math.floor(self.elite_fraction * colony.n_ants + 0.5))
        self._update_elites(walks, ranked, size)
        return acokit.Selection(top, 1.0, [(e, float(self.copies)) for e in self.elites])

    def _update_elites(self, walks, top, size):
        """Merge the elites with the walks ``top`` (all of the iteration's successful walks:
        when its best half repeats one route, a distinct one ranked below it may still get
        in), both sorted by (length to 1e-9, turns) as ``walks.ranked()`` sorts, keeping the
        best ``size`` distinct routes (an elite before a walk of equal rank). A walk becomes a
        Solution only when it gets in."""
        lengths, turns = walks.lengths[top].round(9).tolist(), walks.turns[top].tolist()
        full = len(self.elites) == size
        if full and (not lengths or (lengths[0], turns[0]) >= self._ranks[-1][0]):
            return  # no walk ranks before the last elite (the usual case once converged)
        keys, ants = list(zip(lengths, turns, strict=True)), top.tolist()
        elites, ranks = self.elites, self._ranks
        kept, kept_ranks, seen = [], [], set()
        i = j = 0
        while len(kept) < size and (i < len(elites) or j < len(ants)):
            if j == len(ants) or (i < len(elites) and ranks[i][0] <= keys[j]):
                solution, (key, route) = elites[i], ranks[i]
                i += 1
            else:
                k, key = ants[j], keys[j]
                route = walks.routes[k, : walks.sizes[k]].tobytes()
                solution = None if route in seen else walks.solution(k)
                j += 1
            if route not in seen:
                seen.add(route)
                kept.append(solution)
                kept_ranks.append((key, route))
        self.elites, self._ranks = kept, kept_ranks


PLUGINS = [PSPRS]
