"""Rank-based Ant System's deposit selection (Bullnheimer, Hartl, Strauss 1999)."""

from __future__ import annotations

import attrs
import numpy as np

import acokit
from acokit.ranges import Int
from acokit.validators import positive_int


@attrs.define(kw_only=True)
class RankBased(acokit.Plugin):
    """The iteration's best ``w - 1`` walks deposit with weights ``w - r`` (rank r = 1 ..
    w - 1) and the best-so-far solution with weight ``w``.

    With at least ``w - 1`` successful walks the weights sum to ``w (w + 1) / 2``
    (21 for the default w = 6). Ties in rank: shorter first, then fewer turns.
    """

    name = "rank-based"
    claims = frozenset({"deposit_selection"})
    summary = "ASrank: best w-1 ants deposit with weight w-r, best-so-far with weight w"
    source = "Bullnheimer, Hartl & Strauss 1999, CEJOR 7(1); ACOTSP ras_update"

    w: int = attrs.field(default=6, validator=positive_int, metadata={"range": Int(2, 20)})

    @acokit.hookimpl
    def acokit_deposit_selection(self, colony, walks):
        ranked = walks.ranked()[: self.w - 1]
        kept = [(colony.best, float(self.w))] if colony.best is not None else []
        return acokit.Selection(ranked, self.w - np.arange(1.0, ranked.size + 1), kept)


PLUGINS = [RankBased]
