"""Dead-end policy ``penalise``: lower the pheromone on moves that led ants into dead ends.

The other two policies, ``backtrack`` and ``kill``, are the ``dead_end`` option of every
transition rule (the walk kernel applies them).
"""

from __future__ import annotations

import attrs
import numpy as np

import acokit
from acokit.ranges import Float
from acokit.validators import in_range


def dead_end_moves(problem, walks) -> np.ndarray:
    """Flat edge indices of the last move of each walk that ended in a dead end.

    A walk ended in a dead end when it failed and its last node has no move to a node off
    its route. With ``dead_end = "kill"`` that is exactly the walks the kernel killed; with
    ``"backtrack"`` the kernel pops dead cells and does not report them, so only walks that
    backed out all the way (or hit the step limit at a dead end) are seen.
    """
    failed = np.flatnonzero(~walks.success & (walks.sizes >= 2))
    if failed.size == 0:
        return np.empty(0, dtype=np.int64)
    n_nodes, n_slots = problem.neighbors.shape
    rows = np.arange(failed.size)
    routes = walks.routes[failed]
    on_route = np.zeros((failed.size, n_nodes + 1), dtype=bool)  # column n_nodes: "no node"
    on_route[rows[:, None], np.where(routes >= 0, routes, n_nodes)] = True
    on_route[:, n_nodes] = True  # a missing move is as closed as a visited cell
    sizes = walks.sizes[failed]
    last, prev = routes[rows, sizes - 1], routes[rows, sizes - 2]
    targets = problem.neighbors[last]
    closed = on_route[rows[:, None], np.where(targets >= 0, targets, n_nodes)]
    dead = closed.all(axis=1)
    slots = np.argmax(problem.neighbors[prev[dead]] == last[dead][:, None], axis=1)
    return prev[dead].astype(np.int64) * n_slots + slots


@attrs.define(kw_only=True)
class DeadEndPenalty(acokit.Plugin):
    """After the deposit, ``tau <- (1 - penalty) tau`` on a move each time an ant of this
    iteration found a dead end right after it (so a trap that catches many ants fades
    faster). Works with either dead-end rule: the grid kernel reports every dead end it
    backs out of or kills at (``walks.dead_ends``); for a kernel that does not, the last
    moves of failed walks that end in a dead end are used (`dead_end_moves`).
    The policy is attributed to NCAACO's "dynamic punishment" [RECOLL]; its form here is
    ours. Generic: uses ``problem.neighbors`` and ``problem.edges_of``.
    """

    name = "dead-end-penalty"
    summary = "penalise: multiply tau by (1 - penalty) on moves into dead ends"
    source = "dead-end punishment attributed to NCAACO (Luo et al. 2020) [recollection]; form ours"

    penalty: float = attrs.field(
        default=0.5, validator=in_range(0, 1, high_open=False), metadata={"range": Float(0.05, 1.0)}
    )

    @acokit.hookimpl
    def acokit_after_deposit(self, colony, walks):
        counts = walks.dead_ends
        if counts is None:
            counts = np.bincount(dead_end_moves(colony.problem, walks), minlength=colony.tau.size)
        hit = np.flatnonzero(counts)
        if hit.size:
            colony.tau.reshape(-1)[hit] *= (1.0 - self.penalty) ** counts[hit]


PLUGINS = [DeadEndPenalty]
