"""Heuristics: the desirability eta of each move."""

import attrs
import numpy as np

import acokit
from acokit.validators import positive


@attrs.define(kw_only=True)
class EdgeHeuristic(acokit.Plugin):
    """``eta_ij = 1 / d_ij``, the move's own cost (the PFACO paper's eq. 4; TSP's classic)."""

    name = "edge-heuristic"
    claims = frozenset({"heuristic"})
    summary = "eta = 1/d_ij, the inverse cost of the move"
    source = "Dorigo et al. 1996; PFACO paper eq. (4)"

    @acokit.hookimpl
    def acokit_heuristic(self, colony):
        with np.errstate(divide="ignore"):
            eta = 1.0 / colony.problem.costs
        return np.where(np.isfinite(eta), eta, 0.0)


@attrs.define(kw_only=True)
class GoalHeuristic(acokit.Plugin):
    """``eta_ij = 1 / Euc(j, T)``, the goal-distance heuristic of grid ACO codes.

    The move into the goal itself gets ``at_goal`` (100, as in the classic MATLAB grid ACO).
    """

    name = "goal-heuristic"
    claims = frozenset({"heuristic"})
    problems = frozenset({"grid"})
    summary = "eta = 1/Euclid(j, goal), goal-directed"
    source = "classic grid ACO codes (see reference/ACO_VARIANTS.md 1.4)"

    at_goal: float = attrs.field(default=100.0, validator=positive)

    @acokit.hookimpl
    def acokit_heuristic(self, colony):
        p = colony.problem
        to_goal = p.euclid_to(p.goal_xy)
        target = np.where(p.neighbors >= 0, p.neighbors, 0)
        with np.errstate(divide="ignore"):
            eta = np.where(target == p.goal, self.at_goal, 1.0 / to_goal[target])
        return np.where(p.neighbors >= 0, eta, 0.0)


PLUGINS = [EdgeHeuristic, GoalHeuristic]
