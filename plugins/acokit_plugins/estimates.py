"""Cheap solution-length estimates (the L_nn of ACOTSP) and the initial pheromone built on them.

Classic ACO initialisations scale tau0 by the length of a quick heuristic solution: ACOTSP uses
the nearest-neighbour tour ``L_nn``. These helpers use no shortest-path search:

* a problem that offers ``length_estimate() -> (length, moves)`` is asked for it;
* on a grid the estimate is the octile distance from start to goal (the length of the
  shortest path on the empty map) and its number of moves, ``max(|dx|, |dy|)``;
* any other problem gets a greedy nearest-neighbour walk over its candidate moves
  (``neighbors``/``costs``), ACOTSP's ``nn_tour`` on a TSP.
"""

from __future__ import annotations

from typing import Any

import attrs
import numpy as np

import acokit
from acokit.grid import octile
from acokit.validators import one_of
from acokit_plugins import parameters


def length_estimate(problem: Any) -> tuple[float, int]:
    """``(L_hat, n_moves)``: a positive estimate of a solution's length and move count."""
    own = getattr(problem, "length_estimate", None)
    if callable(own):
        length, moves = own()
    elif problem.kind == "grid":
        dx = problem.goal_xy[0] - problem.start_xy[0]
        dy = problem.goal_xy[1] - problem.start_xy[1]
        length, moves = octile(dx, dy), max(abs(dx), abs(dy))
    else:
        length, moves = greedy_walk_length(problem.neighbors, problem.costs)
    positive = problem.costs[np.isfinite(problem.costs) & (problem.costs > 0)]
    floor = float(np.min(positive, initial=1.0))  # > 0 even when cities coincide
    return max(float(length), floor), max(int(moves), 1)


def greedy_walk_length(neighbors: np.ndarray, costs: np.ndarray) -> tuple[float, int]:
    """Length and node count of a nearest-neighbour walk from node 0 visiting each node once.

    When the candidate moves run out before every node is visited, the length is scaled up
    by ``n_nodes / visited`` (a rough completion). Args: ``(N, S)`` neighbors and costs.
    """
    n = neighbors.shape[0]
    visited = np.zeros(n, dtype=bool)
    node, total, count = 0, 0.0, 1
    visited[0] = True
    while count < n:
        open_moves = (neighbors[node] >= 0) & ~visited[np.maximum(neighbors[node], 0)]
        if not open_moves.any():
            break
        s = int(np.argmin(np.where(open_moves, costs[node], np.inf)))
        total += float(costs[node, s])
        node = int(neighbors[node, s])
        visited[node] = True
        count += 1
    return total * n / count, n


@attrs.define(kw_only=True)
class LengthEstimateInit(acokit.Plugin):
    """Constant ``tau0`` scaled by a length estimate ``L_hat`` (see the module docstring).

    ``form = "rho"``: ``tau0 = Q / (rho * L_hat)``, Ant System's and MMAS's rule in ACOTSP
    (for MMAS it is the first estimate of ``tau_max``). ``form = "n"``:
    ``tau0 = Q / (n * L_hat)``, ACS's and BWAS's rule, with ``n`` the number of moves of the
    estimated solution (cities on a TSP; on a grid ``max(|dx|, |dy|)``, a grid adaptation).
    ACOTSP has ``Q = 1``; ``Q`` is kept so the ratio of tau0 to the deposits ``Q / L`` stays
    the published one when Q changes.
    """

    name = "length-estimate-init"
    claims = frozenset({"initial_pheromone"})
    summary = "tau0 = Q/(rho L_hat) (AS, MMAS) or Q/(n L_hat) (ACS, BWAS); L_hat geometric"
    source = "ACOTSP init_try (Stuetzle); Dorigo & Stuetzle 2004, ch. 3"

    Q: float = parameters.deposit_q()
    rho: float = parameters.rho()
    form: str = attrs.field(default="rho", validator=one_of("rho", "n"))

    @acokit.hookimpl
    def acokit_initial_pheromone(self, colony):
        p = colony.problem
        return np.full((p.n_nodes, p.n_slots), self.value(p))

    def value(self, problem: Any) -> float:
        """The constant tau0 for ``problem``."""
        length, moves = length_estimate(problem)
        return self.Q / ((self.rho if self.form == "rho" else moves) * length)


PLUGINS = [LengthEstimateInit]
