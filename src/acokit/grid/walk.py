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


def move_bits(neighbors: np.ndarray, width: int) -> np.ndarray:
    """The walk kernel's map input: bit k of ``bits[node]`` is set when slot k is legal there.

    Args:
        neighbors: (N, 8) target node per slot, -1 where illegal (``GridProblem.neighbors``).
        width: the grid's width (node = y * width + x).

    Raises:
        ValueError: ``neighbors`` is not the move table of an 8-connected grid of that width
            (a move that is not node + ``DIRS[k]``, or one that leaves the grid).
    """
    n_nodes = neighbors.shape[0]
    if neighbors.ndim != 2 or neighbors.shape[1] != 8 or width < 1 or n_nodes % width:
        raise ValueError(f"neighbors of shape {neighbors.shape} is not an (N, 8) move table "
                         f"of a grid {width} wide")  # fmt: skip
    node = np.arange(n_nodes)
    x, y = node % width, node // width
    for slot, (dx, dy) in enumerate(DIRS):
        legal = neighbors[:, slot] >= 0
        inside = (0 <= x + dx) & (x + dx < width) & (0 <= y + dy) & (y + dy < n_nodes // width)
        expected = node + dy * width + dx
        if np.any(legal & ~(inside & (neighbors[:, slot] == expected))):
            raise ValueError(f"neighbors is not the move table of a grid {width} wide: "
                             f"slot {slot} does not move by {(int(dx), int(dy))}")  # fmt: skip
    return legal_bits(neighbors)


def legal_bits(neighbors: np.ndarray) -> np.ndarray:
    """(N,) uint8: bit k set where ``neighbors[:, k] >= 0``, unchecked (see move_bits)."""
    return np.packbits(neighbors >= 0, axis=1, bitorder="little").reshape(-1)


def walk_colony(
    moves, tau, eta_beta, turn, alpha, q0, xi, tau0, start, goal, n_ants, max_steps,
    dead_end, capacity, rng, width,
):  # fmt: skip
    """Build ``n_ants`` walks from ``start`` in lockstep, each ant one move per step.

    Args:
        moves: (N,) uint8 legal-move bits per node, from :func:`move_bits` (slot k moves
            by ``DIRS[k]`` on a grid of ``width`` columns, node = y * width + x).
        tau: (N, 8) float64 pheromone; updated in place when ``xi > 0`` (ACS local update).
        eta_beta: (N, 8) float64 ``eta**beta`` times the edge factors.
        turn: (9, 8) float64 factor per (slot of the previous move, next slot); row 8 = none.
        alpha, q0, xi, tau0: exponent, exploitation probability, local-update rate and target.
        start, goal: node ids; n_ants; max_steps: moves plus backtracks allowed per ant.
        dead_end: BACKTRACK (pop the dead cell, it stays tabu) or KILL (the walk fails).
        capacity: longest route possible (free cells).
        rng: the run's numpy Generator; the kernel draws from it exactly as ``rng.random()``.
        width: the grid's width.

    Returns:
        routes (n_ants, longest route) int32 padded with -1, sizes (n_ants,) int32,
        success (n_ants,) bool, steps (total moves plus backtracks) int, and
        dead_ends (N * 8,) int32: per move (flat ``node * 8 + slot``), how many times an ant
        that had made it found no legal move after it (backtracked or killed).
    """
    n = moves.shape[0]
    if moves.dtype != np.uint8 or moves.ndim != 1 or width < 1 or n % width:
        raise ValueError(f"moves must be the (N,) uint8 bits of move_bits(neighbors, {width})")
    for name, array, shape in (("tau", tau, (n, 8)), ("eta_beta", eta_beta, (n, 8)),
                               ("turn", turn, (9, 8))):  # fmt: skip
        if array.shape != shape:
            raise ValueError(f"{name} must have shape {shape}: {array.shape}")
    return _walk_colony(
        moves, tau, eta_beta, turn, float(alpha), float(q0), float(xi), float(tau0),
        int(start), int(goal), int(n_ants), int(max_steps), int(dead_end), int(capacity),
        rng_pointers(rng), int(width),
    )  # fmt: skip


@njit(cache=True, nogil=True)
def _walk_colony(
    moves, tau, eta_beta, turn, alpha, q0, xi, tau0, start, goal, n_ants, max_steps,
    dead_end, capacity, rng, width,
):  # fmt: skip
    # The one walk kernel (see walk_colony). Per ant-step: the weight of each slot is
    # tau**alpha * eta_beta * turn[prev] on moves into unvisited cells, else 0; the move is
    # the first slot whose running sum of weights exceeds u * total (u uniform in [0, 1)).
    # Speed without changing a bit of the result:
    # * tau**alpha * eta_beta is tabulated once per call (unless the ACS local update
    #   changes tau during the walk); a turn factor of 1 multiplies exactly;
    # * a move's target is node + offset[slot], legality a per-node bit mask (built once
    #   per map), and each ant's tabu row is padded by width + 1 cells on both sides, so
    #   that the 8 slots are read without branches or a load of the move table;
    # * tabu cells are read as visited[k, i], never through a row view (whose reference
    #   counting costs more than the rest of a step);
    # * the sampling counts running sums <= r instead of branching;
    # * loops have 8 literal iterations and hot indices are unsigned (no wrap-around test);
    # * routes are built in an uninitialised (n_ants, capacity) buffer, whose untouched
    #   pages cost nothing, and only the longest route's width is returned;
    # * each round visits only the ants still walking (same order, so the same draws), and
    #   every one of them uses one of its max_steps per round, so one counter serves all.
    n_nodes = moves.shape[0]
    pad = width + 1
    off = np.empty(8, dtype=np.int64)
    dxs = (1, 1, 0, -1, -1, -1, 0, 1)
    dys = (0, 1, 1, 1, 0, -1, -1, -1)
    for s in range(8):
        off[s] = dys[s] * width + dxs[s]
    routes = np.empty((n_ants, capacity), dtype=np.int32)  # pages never written stay unmapped
    dead_ends = np.zeros(n_nodes * 8, dtype=np.int32)
    slots = np.empty((n_ants, capacity), dtype=np.int8)
    sizes = np.ones(n_ants, dtype=np.int32)
    success = np.zeros(n_ants, dtype=np.bool_)
    active = np.ones(n_ants, dtype=np.bool_)
    visited = np.zeros((n_ants, n_nodes + 2 * pad), dtype=np.bool_)
    node_of = np.full(n_ants, start, dtype=np.int64)  # each ant's cell and its last slot
    last_slot = np.full(n_ants, 8, dtype=np.int64)
    weights = np.empty(8)
    cum = np.empty(8)
    local = xi > 0.0
    table = np.empty((n_nodes, 8))
    if not local and alpha == 1.0:
        for i in range(n_nodes):
            for s in range(8):
                table[i, s] = tau[i, s] * eta_beta[i, s] if (moves[i] >> s) & 1 else 0.0
    elif not local:
        for i in range(n_nodes):
            for s in range(8):
                table[i, s] = tau[i, s] ** alpha * eta_beta[i, s] if (moves[i] >> s) & 1 else 0.0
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
    rounds = 0
    while live > 0 and rounds < max_steps:
        rounds += 1
        steps += live
        for j in range(live):
            k = order[j]
            top = np.uintp(sizes[k] - 1)
            node = node_of[k]
            prev = last_slot[k]
            un = np.uintp(node)
            bits = moves[un]
            base = np.uintp(node + pad)
            total = 0.0
            legal = 0
            if local:
                for s in range(8):
                    free = ((bits >> s) & 1) & (1 - visited[k, np.uintp(base + off[s])])
                    legal += free
                    w = 0.0
                    if free:
                        p = tau[un, s] if alpha == 1.0 else tau[un, s] ** alpha
                        w = p * eta_beta[un, s]
                    w = w * turn[prev, s]
                    weights[s] = w
                    total += w
                    cum[s] = total
            else:
                for s in range(8):
                    free = ((bits >> s) & 1) & (1 - visited[k, np.uintp(base + off[s])])
                    legal += free
                    w = table[un, s] * free * turn[prev, s]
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
                    node_of[k] = routes[k, top - np.uintp(1)]
                    last_slot[k] = slots[k, top - np.uintp(1)]
                continue
            if not total > 0.0:  # legal moves that all weigh 0: choose uniformly among them
                total = 0.0
                for s in range(8):
                    w = 1.0 if ((bits >> s) & 1) and not visited[k, np.uintp(base + off[s])] else 0.0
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
            if t < 0 or t >= n_nodes:  # only moves that are not this width's grid get here
                raise ValueError("a move leaves the grid: moves are not move_bits of this width")
            routes[k, top + np.uintp(1)] = t
            slots[k, top + np.uintp(1)] = choice
            sizes[k] = top + np.uintp(2)
            node_of[k] = t
            last_slot[k] = choice
            visited[k, np.uintp(t + pad)] = True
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
    longest = 0
    for k in range(n_ants):
        longest = max(longest, sizes[k])
    out = np.full((n_ants, longest), -1, dtype=np.int32)
    for k in range(n_ants):
        out[k, : sizes[k]] = routes[k, : sizes[k]]
    return out, sizes, success, steps, dead_ends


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
