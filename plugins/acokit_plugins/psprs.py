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
        ranked = walks.ranked()
        top = walks.solutions(ranked[: math.ceil(self.top_fraction * colony.n_ants)])
        self._update_elites(top, max(1, math.floor(self.elite_fraction * colony.n_ants + 0.5)))
        return [(s, 1.0) for s in top] + [(e, float(self.copies)) for e in self.elites]

    def _update_elites(self, candidates, size):
        """Merge the sorted elites with the sorted candidates, keeping distinct routes."""
        kept: dict[bytes, object] = {}
        for s in sorted(self.elites + candidates, key=_quality):
            kept.setdefault(s.route.tobytes(), s)
            if len(kept) == size:
                break
        self.elites[:] = kept.values()


def _quality(s) -> tuple[float, int]:
    return round(s.length, 9), s.turns


PLUGINS = [PSPRS]
