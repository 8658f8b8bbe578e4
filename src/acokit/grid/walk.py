"""The grid's compiled kernels: the walk construction (the hot loop) and route measures.

One implementation of each kernel. Randomness comes only from the run's
``np.random.Generator``, passed in, so the same seed gives the same walks bit for bit.
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: Slot k moves by ``DIRS[k] = (dx, dy)``; odd slots are diagonal. y grows downwards.
DIRS = np.array([(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1)])
SQRT2 = np.sqrt(2.0)
SLOT_COSTS = np.where(np.abs(DIRS).sum(axis=1) == 2, SQRT2, 1.0)
#: ``SLOT_OF[dy + 1, dx + 1]`` is the slot of a unit move, -1 for (0, 0).
SLOT_OF = np.full((3, 3), -1, dtype=np.int64)
for _k, (_dx, _dy) in enumerate(DIRS):
    SLOT_OF[_dy + 1, _dx + 1] = _k

BACKTRACK, KILL = 0, 1


@njit(cache=True, nogil=True)
def walk_colony(
    neighbors, tau, eta_beta, turn, alpha, q0, xi, tau0, start, goal, n_ants, max_steps,
    dead_end, capacity, rng,
):  # fmt: skip
    """Build ``n_ants`` walks from ``start`` in lockstep, each ant one move per step.

    Args:
        neighbors: (N, 8) int32 target node per slot, -1 where illegal.
        tau: (N, 8) float64 pheromone; updated in place when ``xi > 0`` (ACS local update).
        eta_beta: (N, 8) float64 ``eta**beta`` times the edge factors.
        turn: (9, 8) float64 factor per (slot of the previous move, next slot); row 8 = none.
        alpha, q0, xi, tau0: exponent, exploitation probability, local-update rate and target.
        start, goal: node ids; n_ants; max_steps: moves plus backtracks allowed per ant.
        dead_end: BACKTRACK (pop the dead cell, it stays tabu) or KILL (the walk fails).
        capacity: longest route possible (free cells), the routes' row length.
        rng: the run's numpy Generator.

    Returns:
        routes (n_ants, capacity) int32 padded with -1, sizes (n_ants,) int32,
        success (n_ants,) bool, steps (total moves plus backtracks) int.
    """
    n_nodes, n_slots = neighbors.shape
    routes = np.full((n_ants, capacity), -1, dtype=np.int32)
    slots = np.full((n_ants, capacity), n_slots, dtype=np.int8)
    sizes = np.ones(n_ants, dtype=np.int32)
    success = np.zeros(n_ants, dtype=np.bool_)
    active = np.ones(n_ants, dtype=np.bool_)
    visited = np.zeros((n_ants, n_nodes), dtype=np.bool_)
    used = np.zeros(n_ants, dtype=np.int64)
    weights = np.empty(n_slots)
    routes[:, 0] = start
    visited[:, start] = True
    live = n_ants
    if start == goal:
        success[:] = True
        live = 0
    steps = 0
    while live > 0:
        for k in range(n_ants):
            if not active[k]:
                continue
            if used[k] >= max_steps:
                active[k] = False
                live -= 1
                continue
            used[k] += 1
            steps += 1
            node = routes[k, sizes[k] - 1]
            prev = slots[k, sizes[k] - 1]
            total = 0.0
            legal = 0
            for s in range(n_slots):
                t = neighbors[node, s]
                w = 0.0
                if t >= 0 and not visited[k, t]:
                    legal += 1
                    p = tau[node, s] if alpha == 1.0 else tau[node, s] ** alpha
                    w = p * eta_beta[node, s] * turn[prev, s]
                weights[s] = w
                total += w
            if legal == 0:
                if dead_end == KILL or sizes[k] == 1:
                    active[k] = False
                    live -= 1
                else:
                    sizes[k] -= 1
                    routes[k, sizes[k]] = -1
                continue
            if not total > 0.0:  # legal moves that all weigh 0: choose uniformly among them
                for s in range(n_slots):
                    t = neighbors[node, s]
                    weights[s] = 1.0 if t >= 0 and not visited[k, t] else 0.0
                total = float(legal)
            choice = -1
            if q0 > 0.0 and rng.random() < q0:
                best = -1.0
                for s in range(n_slots):
                    if weights[s] > best:
                        best = weights[s]
                        choice = s
            else:
                r = rng.random() * total
                acc = 0.0
                for s in range(n_slots):
                    if weights[s] > 0.0:
                        choice = s
                        acc += weights[s]
                        if r < acc:
                            break
            t = neighbors[node, choice]
            routes[k, sizes[k]] = t
            slots[k, sizes[k]] = choice
            sizes[k] += 1
            visited[k, t] = True
            if xi > 0.0:
                tau[node, choice] = (1.0 - xi) * tau[node, choice] + xi * tau0
            if t == goal:
                success[k] = True
                active[k] = False
                live -= 1
    return routes, sizes, success, steps


@njit(cache=True, nogil=True)
def measure_routes(routes, sizes, success, width, slot_of, slot_costs):
    """Length and turn count of every route; failed routes get length inf.

    Turns = number of changes of move direction along the route (any angle counts 1).
    """
    n = routes.shape[0]
    lengths = np.full(n, np.inf)
    turns = np.zeros(n, dtype=np.int64)
    for k in range(n):
        if not success[k]:
            continue
        total = 0.0
        count = 0
        last = -1
        for i in range(1, sizes[k]):
            a = routes[k, i - 1]
            b = routes[k, i]
            s = slot_of[b // width - a // width + 1, b % width - a % width + 1]
            total += slot_costs[s]
            if last >= 0 and s != last:
                count += 1
            last = s
        lengths[k] = total
        turns[k] = count
    return lengths, turns
