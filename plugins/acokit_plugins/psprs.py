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

    elite_fraction: float = attrs.field(default=0.1, validator=in_range(0, 1, high_open=False),
        metadata={"range": Float(0.02, 0.5)})
    top_fraction: float = attrs.field(default=0.5, validator=in_range(0, 1, high_open=False),
        metadata={"range": Float(0.1, 1.0)})
    copies: int = attrs.field(default=5, validator=positive_int, metadata={"range": Int(1, 10)})
    elites: list = attrs.field(init=False, factory=list)

    @acokit.hookimpl
    def acokit_initialize(self, colony):
        self.elites = []

    @acokit.hookimpl
    def acokit_deposit_selection(self, colony, walks):
        top = walks.ranked()[: math.ceil(self.top_fraction * colony.n_ants)]
        size = max(1, math.floor(self.elite_fraction * colony.n_ants + 0.5))
        self._update_elites(walks, top, size)
        return acokit.Selection(top, solutions=[(e, float(self.copies)) for e in self.elites])

    def _update_elites(self, walks, top, size):
        """The best ``size`` distinct routes of the elites and the walks ``top`` (ranked), the
        elites first among equals; a Solution is made only of a walk that becomes an elite."""
        columns = (walks.lengths[top].tolist(), walks.turns[top].tolist(), top.tolist())
        pool = [(_quality(e.length, e.turns), e) for e in self.elites]
        pool += [(_quality(length, turns), k) for length, turns, k in zip(*columns, strict=True)]
        kept: dict[bytes, object] = {}
        for _, item in sorted(pool, key=lambda entry: entry[0]):  # stable: elites first
            walk = isinstance(item, int)
            route = (walks.routes[item, : walks.sizes[item]] if walk else item.route).tobytes()
            if route not in kept:
                kept[route] = walks.solution(item) if walk else item
                if len(kept) == size:
                    break
        self.elites[:] = kept.values()


def _quality(length, turns) -> tuple[float, int]:
    return round(length, 9), turns


PLUGINS = [PSPRS]
