"""The grid's compiled kernels: the walk construction (the hot loop) and route measures.

One implementation of each kernel. Randomness comes only from the run's
``np.random.Generator``, passed in, so the same seed gives the same walks bit for bit.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from acokit.kernels import next_double, rng_pointers

#: Slot k moves by ``DIRS[k] = (dx, dy)``; odd slots are diagonal. y grows downwards.
DIRS = np.array([(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1)])
SQRT2 = np.sqrt(2.0)
SLOT_COSTS = np.where(np.abs(DIRS).sum(axis=1) == 2, SQRT2, 1.0)
#: ``SLOT_OF[dy + 1, dx + 1]`` is the slot of a unit move, -1 for (0, 0).
SLOT_OF = np.full((3, 3), -1, dtype=np.int64)
for _k, (_dx, _dy) in enumerate(DIRS):
    SLOT_OF[_dy + 1, _dx + 1] = _k

BACKTRACK, KILL = 0, 1


def walk_colony(
    neighbors, tau, eta_beta, turn, alpha, q0, xi, tau0, start, goal, n_ants, max_steps,
    dead_end, capacity, rng, width=None,
):  # fmt: skip
    """Build ``n_ants`` walks from ``start`` in lockstep, each ant one move per step.

    Args:
        neighbors: (N, 8) int32 target node per slot, -1 where illegal; slot k moves by
            ``DIRS[k]`` on a grid of ``width`` columns (node = y * width + x).
        tau: (N, 8) float64 pheromone; updated in place when ``xi > 0`` (ACS local update).
        eta_beta: (N, 8) float64 ``eta**beta`` times the edge factors.
        turn: (9, 8) float64 factor per (slot of the previous move, next slot); row 8 = none.
        alpha, q0, xi, tau0: exponent, exploitation probability, local-update rate and target.
        start, goal: node ids; n_ants; max_steps: moves plus backtracks allowed per ant.
        dead_end: BACKTRACK (pop the dead cell, it stays tabu) or KILL (the walk fails).
        capacity: longest route possible (free cells), the routes' row length.
        rng: the run's numpy Generator; the kernel draws from it exactly as ``rng.random()``.
        width: the grid's width; inferred from ``neighbors`` when None.

    Returns:
        routes (n_ants, capacity) int32 padded with -1, sizes (n_ants,) int32,
        success (n_ants,) bool, steps (total moves plus backtracks) int, and
        dead_ends (N * 8,) int32: per move (flat ``node * 8 + slot``), how many times an ant
        that had made it found no legal move after it (backtracked or killed).

    Raises:
        ValueError: ``neighbors`` is not an 8-connected grid's move table of that width.
    """
    if width is None:
        width = _infer_width(neighbors)
    return _walk_colony(
        neighbors, tau, eta_beta, turn, float(alpha), float(q0), float(xi), float(tau0),
        int(start), int(goal), int(n_ants), int(max_steps), int(dead_end), int(capacity),
        rng_pointers(rng), int(width),
    )  # fmt: skip


def _infer_width(neighbors: np.ndarray) -> int:
    """Grid width from a move table: the id step of any vertical or diagonal move."""
    for slot, (dx, dy) in enumerate(DIRS):
        if dy:
            rows = np.flatnonzero(neighbors[:, slot] >= 0)
            if rows.size:
                return int((neighbors[rows[0], slot] - rows[0] - dx) // dy)
    return int(neighbors.shape[0])  # one row: no vertical moves, any width >= 1 works


@njit(cache=True, nogil=True)
def _walk_colony(
    neighbors, tau, eta_beta, turn, alpha, q0, xi, tau0, start, goal, n_ants, max_steps,
    dead_end, capacity, rng, width,
):  # fmt: skip
    # The one walk kernel (see walk_colony). Per ant-step: the weight of each slot is
    # tau**alpha * eta_beta * turn[prev] on moves into unvisited cells, else 0; the move is
    # the first slot whose running sum of weights exceeds u * total (u uniform in [0, 1)).
    # Speed without changing a bit of the result:
    # * tau**alpha * eta_beta is tabulated once per call (unless the ACS local update
    #   changes tau during the walk); turn factors are skipped when all are 1;
    # * a move's target is node + offset[slot], legality a per-node bit mask, and each
    #   ant's tabu row is padded by width + 1 cells on both sides, so that the 8 slots are
    #   read without branches or a load of the move table;
    # * the sampling counts running sums <= r instead of branching;
    # * loops have 8 literal iterations and hot indices are unsigned (no wrap-around test);
    # * each round visits only the ants still walking (same order, so the same draws).
    n_nodes, n_slots = neighbors.shape
    if n_slots != 8:
        raise ValueError("the grid walk kernel needs 8 move slots")
    pad = width + 1
    off = np.empty(8, dtype=np.int64)
    dxs = (1, 1, 0, -1, -1, -1, 0, 1)
    dys = (0, 1, 1, 1, 0, -1, -1, -1)
    for s in range(8):
        off[s] = dys[s] * width + dxs[s]
    mask = np.zeros(n_nodes, dtype=np.int64)
    for i in range(n_nodes):
        m = 0
        for s in range(8):
            t = neighbors[i, s]
            if t >= 0:
                if t != i + off[s]:
                    raise ValueError("neighbors is not the move table of a grid of this width")
                m |= 1 << s
        mask[i] = m
    routes = np.full((n_ants, capacity), -1, dtype=np.int32)
    dead_ends = np.zeros(n_nodes * 8, dtype=np.int32)
    slots = np.empty((n_ants, capacity), dtype=np.int8)
    sizes = np.ones(n_ants, dtype=np.int32)
    success = np.zeros(n_ants, dtype=np.bool_)
    active = np.ones(n_ants, dtype=np.bool_)
    visited = np.zeros((n_ants, n_nodes + 2 * pad), dtype=np.bool_)
    used = np.zeros(n_ants, dtype=np.int64)
    weights = np.empty(8)
    cum = np.empty(8)
    local = xi > 0.0
    table = np.zeros((n_nodes, 8))
    if not local:
        for i in range(n_nodes):
            for s in range(8):
                if neighbors[i, s] >= 0:
                    p = tau[i, s] if alpha == 1.0 else tau[i, s] ** alpha
                    table[i, s] = p * eta_beta[i, s]
    plain_turn = True
    for a in range(turn.shape[0]):
        for s in range(8):
            if turn[a, s] != 1.0:
                plain_turn = False
    for k in range(n_ants):
        routes[k, 0] = start
        slots[k, 0] = 8
        visited[k, start + pad] = True
    live = n_ants
    if start == goal:
        success[:] = True
        live = 0
    order = np.arange(n_ants)  # the ants still walking, in ant order
    steps = 0
    while live > 0:
        for j in range(live):
            k = order[j]
            if used[k] >= max_steps:
                active[k] = False
                continue
            used[k] += 1
            steps += 1
            top = np.uintp(sizes[k] - 1)
            node = routes[k, top]
            prev = slots[k, top]
            seen = visited[k]
            un = np.uintp(node)
            bits = mask[un]
            base = np.uintp(node + pad)
            total = 0.0
            legal = 0
            for s in range(8):
                free = ((bits >> s) & 1) & (1 - seen[np.uintp(base + off[s])])
                legal += free
                if local:
                    w = 0.0
                    if free:
                        p = tau[un, s] if alpha == 1.0 else tau[un, s] ** alpha
                        w = p * eta_beta[un, s]
                else:
                    w = table[un, s] * free
                if not plain_turn:
                    w = w * turn[prev, s]
                weights[s] = w
                total += w
                cum[s] = total
            if legal == 0:
                if top > 0:
                    dead_ends[routes[k, top - np.uintp(1)] * 8 + prev] += 1
                if dead_end == KILL or top == 0:
                    active[k] = False
                else:
                    sizes[k] = top
                    routes[k, top] = -1
                continue
            if not total > 0.0:  # legal moves that all weigh 0: choose uniformly among them
                total = 0.0
                for s in range(8):
                    w = 1.0 if ((bits >> s) & 1) and not seen[np.uintp(base + off[s])] else 0.0
                    weights[s] = w
                    total += w
                    cum[s] = total
            choice = 0
            if q0 > 0.0 and next_double(rng) < q0:
                best = -1.0
                for s in range(8):
                    if weights[s] > best:
                        best = weights[s]
                        choice = s
            else:
                r = next_double(rng) * total
                for s in range(8):
                    choice += cum[s] <= r
                if choice >= 8:  # r rounded up to the total: the last weighted move
                    for s in range(8):
                        if weights[s] > 0.0:
                            choice = s
            t = node + off[np.uintp(choice)]
            routes[k, top + np.uintp(1)] = t
            slots[k, top + np.uintp(1)] = choice
            sizes[k] = top + np.uintp(2)
            seen[np.uintp(t + pad)] = True
            if local:
                tau[un, choice] = (1.0 - xi) * tau[un, choice] + xi * tau0
            if t == goal:
                success[k] = True
                active[k] = False
        n = 0  # drop the ants that stopped this round, keeping the order
        for j in range(live):
            if active[order[j]]:
                order[n] = order[j]
                n += 1
        live = n
    return routes, sizes, success, steps, dead_ends


@njit(cache=True, nogil=True)
def measure_routes(routes, sizes, success, width, slot_of, slot_costs):
    """Length and turn count of every route; failed routes get length inf.

    Turns = number of changes of move direction along the route (any angle counts 1).
    Routes must be chains of unit moves (as every walk is).
    """
    # slot of a move from the change of node id (no division per move; width >= 3)
    step_slot = np.full(2 * width + 3, -1, dtype=np.int64)
    for dy in range(-1, 2):
        for dx in range(-1, 2):
            step_slot[dy * width + dx + width + 1] = slot_of[dy + 1, dx + 1]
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
            a, b = np.int64(routes[k, i - 1]), np.int64(routes[k, i])
            if width >= 3:
                d = b - a + width + 1
                if d < 0 or d >= step_slot.size or step_slot[d] < 0:
                    raise ValueError("a route step is not one of the 8 unit moves")
                s = step_slot[d]
            else:  # ids of different moves can coincide on maps under 3 cells wide
                dy, dx = b // width - a // width, b % width - a % width
                if dy < -1 or dy > 1 or slot_of[dy + 1, dx + 1] < 0:
                    raise ValueError("a route step is not one of the 8 unit moves")
                s = slot_of[dy + 1, dx + 1]
            total += slot_costs[s]
            if last >= 0 and s != last:
                count += 1
            last = s
        lengths[k] = total
        turns[k] = count
    return lengths, turns


def step_table(width: int) -> np.ndarray:
    """``table[d + width + 1]`` = slot of the unit move that changes a node id by ``d``
    (-1 for any other ``d``), for ``route_edges``."""
    table = np.full(2 * width + 3, -1, dtype=np.int64)
    for k, (dx, dy) in enumerate(DIRS):
        table[dy * width + dx + width + 1] = k
    return table


@njit(cache=True, nogil=True)
def route_edges(nodes, starts, width, steps, dx_of_slot, n_slots):
    """Edge ids (``node * n_slots + slot``) of routes laid end to end in ``nodes``.

    Route r is ``nodes[starts[r]:starts[r + 1]]``; its ``size - 1`` edges are written in
    order. ``steps = step_table(width)``; ``dx_of_slot = DIRS[:, 0]``. Raises ValueError on a
    step that is not one of the 8 unit moves (including one that wraps around a row end).
    """
    n_routes = starts.size - 1
    total = 0
    for r in range(n_routes):
        total += max(starts[r + 1] - starts[r] - 1, 0)
    edges = np.empty(total, dtype=np.int64)
    counts = np.zeros(n_routes, dtype=np.int64)
    out = 0
    span = steps.size
    for r in range(n_routes):
        if starts[r + 1] - starts[r] < 2:
            continue
        a = np.int64(nodes[starts[r]])
        x = a % width
        for i in range(starts[r] + 1, starts[r + 1]):
            b = np.int64(nodes[i])
            if width >= 3:
                d = b - a + width + 1
                s = steps[d] if 0 <= d < span else -1
                if s >= 0:
                    x += dx_of_slot[s]
            else:  # ids of different moves can coincide on maps under 3 cells wide
                dx, rest = b % width - x, b - a - (b % width - x)
                dy = 1 if rest == width else (-1 if rest == -width else (0 if rest == 0 else 9))
                s = -1
                if -1 <= dx <= 1 and dy != 9 and (dx != 0 or dy != 0):
                    s = SLOT_OF[dy + 1, dx + 1]
                    x += dx
            if s < 0 or x < 0 or x >= width:
                raise ValueError("a route step is not one of the 8 unit moves")
            edges[out] = a * n_slots + s
            out += 1
            a = b
        counts[r] = starts[r + 1] - starts[r] - 1
    return edges, counts
