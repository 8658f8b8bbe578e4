"""ADPI: PFACO's Adaptive Distance Pheromone Initialization (paper section III-A, eq. 5-6)."""

import attrs
import numpy as np

import acokit
from acokit.ranges import Float
from acokit.validators import positive
from acokit_plugins.init_strategies import move_targets, start_goal_ratio


@attrs.define(kw_only=True)
class ADPI(acokit.Plugin):
    """``tau0_ij = a * Euc(S, T) / (Euc(S, j) + Euc(j, T))`` on every legal move i -> j.

    ``a = gain`` (2) when the move approaches the goal (``Euc(i, T) > Euc(j, T)``), else
    ``base`` (1); 0 on moves into blocked cells (those moves do not exist).

    Choices where the paper is silent: distances are between cell centres, values are not
    normalised (the largest is ``gain``, on the straight segment S-T), and ``S == T`` gives 0
    everywhere, so the kernel then chooses uniformly.
    """

    name = "adpi"
    claims = frozenset({"initial_pheromone"})
    problems = frozenset({"grid"})
    summary = "PFACO's adaptive distance pheromone initialization"
    source = "Liu et al., PFACO, section III-A, eq. (5)-(6)"

    gain: float = attrs.field(
        default=2.0, validator=positive, metadata={"range": Float(0.5, 8.0, log=True)}
    )
    base: float = attrs.field(
        default=1.0, validator=positive, metadata={"range": Float(0.1, 10.0, log=True)}
    )

    @acokit.hookimpl
    def acokit_initial_pheromone(self, colony):
        p = colony.problem
        to_goal, target = p.euclid_to(p.goal_xy), move_targets(p)
        a = np.where(to_goal[:, None] > to_goal[target], self.gain, self.base)
        return np.where(p.neighbors >= 0, a * start_goal_ratio(p)[target], 0.0)


PLUGINS = [ADPI]
