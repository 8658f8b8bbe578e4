"""Elitist Ant System's deposit selection: every ant, plus e copies of the best so far."""

from __future__ import annotations

import attrs
import numpy as np

import acokit
from acokit.validators import non_negative, optional


@attrs.define(kw_only=True)
class Elitist(acokit.Plugin):
    """Each successful walk deposits with weight 1 and the best-so-far solution with weight
    ``e`` (``e`` "elitist ants" retracing it), so the weights sum to ``successes + e``.

    ``e`` unset = the number of ants M: ACOTSP's default is e = n (cities), which has no
    grid meaning; M is our grid adaptation (a guess, see ACO_VARIANTS.md 2.2).
    """

    name = "elitist"
    claims = frozenset({"deposit_selection"})
    summary = "EAS: every ant deposits, plus e x the best-so-far (e = M by default)"
    source = "Dorigo et al. 1996; ACOTSP eas_update"

    e: float | None = attrs.field(default=None, validator=optional(non_negative))

    def weight(self, colony) -> float:
        return float(colony.n_ants if self.e is None else self.e)

    @acokit.hookimpl
    def acokit_deposit_selection(self, colony, walks):
        best = colony.best is not None and self.weight(colony) > 0
        kept = [(colony.best, self.weight(colony))] if best else []
        return acokit.Selection(np.flatnonzero(walks.success), solutions=kept)


PLUGINS = [Elitist]
