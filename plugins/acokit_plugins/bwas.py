"""Best-Worst Ant System (Cordon, Fernandez de Viana & Herrera 2000/2002), as in ACOTSP.

Not the homonymous "BEST-WORST Ant System" of Zhang et al. (2011).
"""

from __future__ import annotations

import attrs
import numpy as np

import acokit
from acokit.ranges import Float
from acokit.validators import flag, in_range, non_negative
from acokit_plugins import parameters

#: Floor of mutated pheromone (ACOTSP sets non-positive trails to a tiny epsilon).
EPSILON = 1e-12


def worst_edges_off_best(problem, worst_route, best_route) -> np.ndarray:
    """Flat edge indices of ``worst_route`` that are not edges of ``best_route``, sorted and
    distinct (``np.setdiff1d``'s result; Python sets are faster on routes this short)."""
    worst, best = problem.edges_of(worst_route).tolist(), problem.edges_of(best_route).tolist()
    return np.array(sorted(set(worst).difference(best)), dtype=np.int64)


@attrs.define(kw_only=True)
class BestWorst(acokit.Plugin):
    """BWAS's three components, on top of the variant's evaporation:

    1. best-worst update: the best-so-far solution deposits (weight 1, amount from the
       ``deposit_amount`` plugin); the iteration-worst walk's edges that are not on the
       best-so-far path evaporate once more, ``tau <- (1 - rho) tau``;
    2. restart: when fewer than ``restart_distance`` (5 %) of the worst walk's edges are off
       the best path (relative to the best path's edge count, a grid adaptation of ACOTSP's
       5 % of n), every move returns to its initial pheromone; 0 disables it;
    3. mutation (when no restart): ``round(mutation_rate * n_nodes / 2)`` random existing
       moves get ``+-strength`` with equal probability, ``strength = 4 * mean(tau on the
       best path) * (t - t_restart) / (K - t_restart)``; as in ACOTSP none happens before
       the first restart unless ``mutate_before_restart``; 0 disables it.

    Generic: uses only ``problem.neighbors`` and ``problem.edges_of``.
    """

    name = "best-worst"
    claims = frozenset({"deposit_selection"})
    summary = "BWAS: best-so-far deposits, worst ant's edges evaporate, mutation, restart"
    source = "Cordon, Fernandez de Viana & Herrera 2002; ACOTSP bwas_update"

    rho: float = parameters.rho()
    restart_distance: float = attrs.field(
        default=0.05, validator=in_range(0, 1, low_open=False, high_open=False)
    )
    mutation_rate: float = attrs.field(
        default=0.3, validator=non_negative, metadata={"range": Float(0.0, 1.0)}
    )
    mutate_before_restart: bool = attrs.field(default=False, validator=flag)
    restarts: list = attrs.field(init=False, factory=list)
    _initial: np.ndarray = attrs.field(init=False, factory=lambda: np.empty((0, 0)))

    @acokit.hookimpl
    def acokit_initialize(self, colony):
        self._initial = colony.tau.copy()

    @acokit.hookimpl
    def acokit_deposit_selection(self, colony, walks):
        return [] if colony.best is None else [(colony.best, 1.0)]

    @acokit.hookimpl
    def acokit_after_deposit(self, colony, walks):
        ranked = walks.ranked()
        if colony.best is None or ranked.size == 0:
            return
        worst = walks.solution(ranked[-1]).route
        off_best = worst_edges_off_best(colony.problem, worst, colony.best.route)
        colony.tau.reshape(-1)[off_best] *= 1.0 - self.rho
        best_edges = max(colony.best.route.size - 1, 1)
        if off_best.size < self.restart_distance * best_edges:
            colony.tau[...] = self._initial
            self.restarts.append(colony.iteration)
        else:
            self._mutate(colony)

    def _mutate(self, colony) -> None:
        if colony.best.route.size < 2 or not (self.restarts or self.mutate_before_restart):
            return
        p = colony.problem
        existing = np.flatnonzero((p.neighbors >= 0).reshape(-1))
        count = round(self.mutation_rate * p.n_nodes / 2)
        if count == 0 or existing.size == 0:
            return
        since = self.restarts[-1] if self.restarts else 0
        elapsed = (colony.iteration - since) / max(colony.n_iterations - since, 1)
        flat = colony.tau.reshape(-1)
        strength = 4.0 * flat[p.edges_of(colony.best.route)].mean() * elapsed
        chosen = colony.rng.choice(existing, size=count)
        signs = np.where(colony.rng.random(count) < 0.5, 1.0, -1.0)
        np.add.at(flat, chosen, signs * strength)
        flat[chosen] = np.maximum(flat[chosen], EPSILON)


PLUGINS = [BestWorst]
