"""The grid's kernels: the walk construction (the hot loop) and route measures.

One implementation of each kernel. Randomness comes only from the run's
``np.random.Generator``, passed in, so the same seed gives the same walks bit for bit. The
walk is written over the step points of
[`acokit.construction.points`][acokit.construction.points] and compiled per composition of
plugins by `acokit.construction.compose`.
"""

from __future__ import annotations

import sys
from typing import Annotated, NamedTuple

import numpy as np
from numba import njit

from acokit.construction.context import Array, Scalar, WalkContext
from acokit.construction.points import (  # the kernel's step points
    DROPPED,
    KILL,
    U,
    begin_,
    borrowed,
    choose_,
    dead_end_,
    end_,
    moved_,
    prepare_,
    weight_,
)
from acokit.sampling import uniform

#: Compile-time option of a composition: ants walk one after another (see walk).
SEQUENTIAL = False

DIRS = np.array([(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1)])
"""Slot ``k`` moves a cell ``(x, y)`` by ``DIRS[k] = (dx, dy)``, an ``(8, 2)`` int array:
east first, each next slot 45 degrees on towards south; odd slots are diagonal. y grows
downwards (rows)."""
SQRT2 = np.sqrt(2.0)
SLOT_COSTS = np.where(np.abs(DIRS).sum(axis=1) == 2, SQRT2, 1.0)
#: ``SLOT_OF[dy + 1, dx + 1]`` is the slot of a unit move, -1 for (0, 0).
SLOT_OF = np.full((3, 3), -1, dtype=np.int64)
for _k, (_dx, _dy) in enumerate(DIRS):
    SLOT_OF[_dy + 1, _dx + 1] = _k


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


class GridWalk(NamedTuple):
    """The state of one call of the grid's walk kernel, as step functions see it (``ctx``).

    Each field's annotation declares its type (`acokit.construction.context`; shapes in N
    cells, S = 8 slots, M ants and L, the route capacity: the map's free cells). ``CONTEXT``
    declares it to the engine, which refuses a step function that reads another field.

    Attributes:
        tau: pheromone (the ACS local update edits it during the walk).
        eta: heuristic.
        eta_beta: ``eta**beta`` times the edge factors.
        turn: factor per (slot of the previous move, next slot); row 8: none.
        table: scratch a rule may fill in ``prepare`` (e.g. tau^alpha eta^beta).
        mirror: slot of the reverse move whose pheromone mirrors a move's (-1 everywhere on
            the grid: pheromone is directed).
        moves: legal-move bits (bit s: slot s is legal).
        neighbors: target of each slot, -1 where illegal.
        offsets: node-id change of each slot.
        width: the grid's width.
        start: the start node.
        goal: the goal node.
        visited: tabu of node v of ant k at ``visited[k, v + pad]``: 0 free, 1 visited,
            DROPPED (a step took it off the route; see points.DROPPED).
        pad: the offset of node 0 in each row of ``visited``.
        routes: each ant's route so far, ``sizes[k]`` nodes.
        slots: the slot of the move into each route node (8 at start).
        sizes: the number of nodes of each ant's route so far.
        node_of: each ant's cell.
        last_slot: the slot of each ant's last move (8: none).
        success: the ant reached the goal.
        rng: the generator's pointers, for [`acokit.sampling.draw`][acokit.sampling.draw].
    """

    tau: Annotated[np.ndarray, Array("float64", ("N", "S"))]
    eta: Annotated[np.ndarray, Array("float64", ("N", "S"))]
    eta_beta: Annotated[np.ndarray, Array("float64", ("N", "S"))]
    turn: Annotated[np.ndarray, Array("float64", ("S + 1", "S"))]
    table: Annotated[np.ndarray, Array("float64", ("N", "S"))]
    mirror: Annotated[np.ndarray, Array("int32", ("N", "S"))]
    moves: Annotated[np.ndarray, Array("uint8", ("N",))]
    neighbors: Annotated[np.ndarray, Array("int32", ("N", "S"))]
    offsets: Annotated[np.ndarray, Array("int64", ("S",))]
    width: Annotated[int, Scalar("int64")]
    start: Annotated[int, Scalar("int64")]
    goal: Annotated[int, Scalar("int64")]
    visited: Annotated[np.ndarray, Array("uint8", ("M", "N + 2 * pad"))]
    pad: Annotated[int, Scalar("int64")]
    routes: Annotated[np.ndarray, Array("int32", ("M", "L"))]
    slots: Annotated[np.ndarray, Array("int8", ("M", "L"))]
    sizes: Annotated[np.ndarray, Array("int32", ("M",))]
    node_of: Annotated[np.ndarray, Array("int64", ("M",))]
    last_slot: Annotated[np.ndarray, Array("int64", ("M",))]
    success: Annotated[np.ndarray, Array("bool", ("M",))]
    rng: Annotated[np.ndarray, Array("uintp", (2,))]


#: What the grid's walk offers its step functions (``GridProblem.walk_context``).
CONTEXT = WalkContext.declared("grid walk", GridWalk)


# The grid's walk kernel, as plain Python over the step points of acokit.construction.points.
# compose.py copies walk into one module per composition, binds the points, and compiles
# it (numba, cached per machine); the plain-Python path runs the same text. One function:
# numba inlines a helper by copying its code, and compiling the walk loop twice would
# lengthen every cold start.
# Speed without changing a bit of the result:
# * a move's target is node + offsets[slot], legality a per-node bit mask, and each ant's
#   tabu row is padded by width + 1 cells on both sides, so the 8 slots are read without
#   branches or a load of the move table;
# * tabu cells are read as visited[k, i], never through a row view (whose reference
#   counting costs more than the rest of a step);
# * loops have 8 literal iterations, weights are multiplied by the free mask (no branch),
#   and hot indices are unsigned (U: no wrap-around test);
# * routes are built in an uninitialised (n_ants, capacity) buffer, whose untouched pages
#   cost nothing, and only the longest route's width is returned;
# * lockstep rounds visit only the ants still walking (same order, so the same draws), and
#   every one of them uses one of its max_steps per round, so one counter serves all.


def walk(moves, neighbors, tau, eta, eta_beta, turn, mirror, start, goal, n_ants, max_steps,
         capacity, rng, stop, width, Ps, As):  # fmt: skip
    """Build ``n_ants`` walks from ``start``; see
    [`GridProblem.construct`][acokit.GridProblem.construct].

    ``stop`` is a (1,) uint8 flag read once per ant while the walks are laid out and once
    per round (a time limit's timer sets it from another thread: the kernel runs without
    the GIL); once set, the walk ends at once and returns no routes (0 rows), its other
    outputs to be thrown away.

    Args:
        moves: ``(N,)`` uint8 legal-move bits.
        neighbors: ``(N, 8)`` int32 target of each slot, -1 where illegal.
        tau: ``(N, 8)`` float64 pheromone.
        eta: ``(N, 8)`` float64 heuristic.
        eta_beta: ``(N, 8)`` float64 ``eta**beta`` times the edge factors.
        turn: ``(9, 8)`` float64 factor per (previous slot, next slot).
        mirror: ``(N, 8)`` int32 mirrored slot (-1: pheromone is directed).
        start: the start node.
        goal: the goal node.
        n_ants: the number of walks.
        max_steps: the most steps (moves and backtracks) of one walk.
        capacity: the most nodes of one route (the free cells).
        rng: the generator's pointers (`acokit.sampling.rng_pointers`).
        stop: ``(1,)`` uint8 stop flag.
        width: the grid's width.
        Ps: each part's parameters, bound by the composition.
        As: each part's per-ant state arrays, bound by the composition.

    Returns:
        routes ``(n_ants, longest route)`` int32 padded with -1, sizes ``(n_ants,)`` int32,
            success ``(n_ants,)`` bool, steps (total moves plus backtracks) int, and
            dead_ends ``(N * 8,)`` int32: per move (flat ``node * 8 + slot``), how many times
            an ant that had made it found no legal move after it (backtracked or killed).

    Raises:
        ValueError: a weight is negative or not finite, a chosen slot is not a legal unvisited
            move, or a move leaves the grid (``moves`` are not `move_bits` of this width).
    """
    n_nodes = moves.shape[0]
    pad = width + 1
    offsets = np.empty(8, dtype=np.int64)
    dxs = (1, 1, 0, -1, -1, -1, 0, 1)
    dys = (0, 1, 1, 1, 0, -1, -1, -1)
    for s in range(8):
        offsets[s] = dys[s] * width + dxs[s]
    # np.empty of few dtypes, filled here: numba compiles each signature of np.zeros, ones,
    # full and arange on its own, each lengthening the cold start.
    routes = np.empty((n_ants, capacity), dtype=np.int32)  # pages never written stay unmapped
    slots = np.empty((n_ants, capacity), dtype=np.int8)
    dead_ends = np.zeros(n_nodes * 8, dtype=np.int32)
    visited = np.zeros((n_ants, n_nodes + 2 * pad), dtype=np.uint8)
    table = np.empty((n_nodes, 8))
    sizes = np.empty(n_ants, dtype=np.int32)
    node_of = np.empty(n_ants, dtype=np.int64)
    last_slot = np.empty(n_ants, dtype=np.int64)
    success = np.empty(n_ants, dtype=np.bool_)
    for k in range(n_ants):  # touches every row's pages: for a huge colony, seconds
        if stop[0] != 0:
            break
        routes[k, 0] = start
        slots[k, 0] = 8
        visited[k, start + pad] = 1
        sizes[k] = 1
        node_of[k] = start
        last_slot[k] = 8
        success[k] = start == goal
    owned = (offsets, visited, routes, slots, table, sizes, node_of, last_slot, success)
    b = borrowed  # `owned` (used again below) and the arguments keep the memory alive
    ctx = GridWalk(
        b(tau), b(eta), b(eta_beta), b(turn), b(table), b(mirror), b(moves), b(neighbors),
        b(offsets), width, start, goal, b(visited), pad, b(routes), b(slots), b(sizes),
        b(node_of), b(last_slot), b(success), b(rng),
    )  # fmt: skip
    if start != goal:
        prepare_(ctx, Ps, As)
    # Every ant's walk. Ants walk in lockstep, one move each per round, or (SEQUENTIAL) one
    # after another: batches of all ants or of one.
    weights = np.empty(8)
    cum = np.empty(8)
    free = np.empty(8, dtype=np.uint8)  # written for every slot before it is read
    batch = 1 if SEQUENTIAL else n_ants
    order = np.empty(n_ants, dtype=np.int64)  # the ants of the batch still walking, in order
    steps = 0
    for first in range(0, 0 if start == goal else n_ants, batch):  # none at the goal already
        if stop[0] != 0:
            break
        for j in range(batch):
            order[j] = first + j
            begin_(ctx, Ps, As, first + j)
        live = batch
        rounds = 0
        while live > 0 and rounds < max_steps and stop[0] == 0:
            rounds += 1
            steps += live
            n = 0
            for j in range(live):  # each ant one move; keep the walking ones, in order
                k = order[j]
                top = U(sizes[k] - 1)
                node = node_of[k]
                prev = last_slot[k]
                un = U(node)
                bits = moves[un]
                base = U(node + pad)
                total = 0.0
                legal = 0
                sane = True
                for s in range(8):
                    f = ((bits >> s) & 1) & (visited[k, U(base + offsets[s])] == 0)
                    free[s] = f
                    legal += f
                    w = weight_(ctx, Ps, As, k, node, prev, s) * f  # every slot: no branch
                    sane &= w >= 0.0  # False for NaN (and for inf on a closed slot: inf * 0)
                    weights[s] = w
                    total += w
                    cum[s] = total
                if not (sane and total < np.inf):
                    raise ValueError("weight: a weight is negative or not finite")
                if legal == 0:  # a dead end
                    if top > 0:
                        dead_ends[routes[k, top - U(1)] * 8 + prev] += 1
                    if dead_end_(ctx, Ps, As, k) == KILL or top == 0:
                        end_(ctx, Ps, As, k)
                        continue
                    sizes[k] = top
                    back = routes[k, top - U(1)]
                    node_of[k] = back
                    last_slot[k] = slots[k, top - U(1)]
                    for s in range(8):  # cells dropped beside the dead cell or the cell
                        i = U(base + offsets[s])  # backed into are free again
                        if visited[k, i] == DROPPED:
                            visited[k, i] = 0
                        i = U(back + pad + offsets[s])
                        if visited[k, i] == DROPPED:
                            visited[k, i] = 0
                    order[n] = k
                    n += 1
                    continue
                if total > 0.0:
                    choice = choose_(ctx, Ps, As, k, weights, cum, total)
                    if choice < 0 or choice >= 8 or not free[choice]:
                        raise ValueError("choose: the chosen slot is not a legal unvisited move")
                else:  # legal moves that all weigh 0: choose uniformly among them
                    choice = uniform(free, legal, ctx.rng)
                t = node + offsets[U(choice)]
                if t < 0 or t >= n_nodes:  # only moves that are not this width's grid get here
                    raise ValueError(
                        "a move leaves the grid: moves are not move_bits of this width"
                    )
                routes[k, top + U(1)] = t
                slots[k, top + U(1)] = choice
                sizes[k] = top + U(2)
                node_of[k] = t
                last_slot[k] = choice
                visited[k, U(t + pad)] = 1
                moved_(ctx, Ps, As, k, node, choice, t)
                if t == goal:
                    ctx.success[k] = True
                    end_(ctx, Ps, As, k)
                    continue
                order[n] = k
                n += 1
            live = n
        if stop[0] != 0:  # abandoned: no ant ends
            break
        for j in range(live):  # out of steps
            end_(ctx, Ps, As, order[j])
    rows = 0 if stop[0] != 0 else n_ants  # an abandoned walk's routes are not copied
    longest = 0
    for k in range(rows):
        longest = max(longest, sizes[k])
    out = np.empty((rows, longest), dtype=np.int32)
    for k in range(rows):  # element by element: a slice copy compiles a shape check's
        for i in range(sizes[k]):  # error message, a second of a cold start
            out[k, i] = routes[k, i]
        for i in range(sizes[k], longest):
            out[k, i] = -1
    assert len(owned) == 9  # the last use of `owned`: its arrays live until here
    return out, sizes, success, steps, dead_ends


#: The kernel's source, in the order compose.py writes it (the last is the entry point).
KERNEL = (walk,)


def walk_colony(
    moves, tau, eta_beta, turn, alpha, q0, xi, tau0, start, goal, n_ants, max_steps,
    dead_end, capacity, rng, width,
):  # fmt: skip
    """The standard rule's walks
    ([`acokit.construction.standard_steps`][acokit.construction.standard_steps]) on raw arrays.

    Args:
        moves: (N,) uint8 legal-move bits per node, from `move_bits`.
        tau: (N, 8) float64 pheromone; updated in place when ``xi > 0`` (ACS local update).
        eta_beta: (N, 8) float64 ``eta**beta`` times the edge factors.
        turn: (9, 8) float64 factor per (slot of the previous move, next slot); row 8 = none.
        alpha: the pheromone exponent.
        q0: the exploitation probability (ACS; 0: always the proportional rule).
        xi: the local-update rate (0: none).
        tau0: the local update's target.
        start: the start node.
        goal: the goal node.
        n_ants: the number of ants.
        max_steps: moves plus backtracks allowed per ant.
        dead_end: BACKTRACK or KILL.
        capacity: the longest route possible (free cells).
        rng: the run's numpy Generator.
        width: the grid's width.

    Returns:
        what `walk` returns.
    """
    # here, not at the top: among this template module's globals they made the composed
    # kernel's cache key differ from one process to the next (no disk-cache hit)
    from acokit.construction import compose
    from acokit.construction.parts import WalkPart
    from acokit.construction.steps import standard_steps
    from acokit.sampling import rng_pointers

    n = moves.shape[0]
    if moves.dtype != np.uint8 or moves.ndim != 1 or width < 1 or n % width:
        raise ValueError(f"moves must be the (N,) uint8 bits of move_bits(neighbors, {width})")
    for name, array, shape in (("tau", tau, (n, 8)), ("eta_beta", eta_beta, (n, 8)),
                               ("turn", turn, (9, 8))):  # fmt: skip
        if array.shape != shape:
            raise ValueError(f"{name} must have shape {shape}: {array.shape}")
    params = {
        "alpha": alpha,
        "q0": q0,
        "xi": xi,
        "tau0_local": tau0,
        "kill": float(dead_end == KILL),
    }
    part = WalkPart("walk_colony", standard_steps(q0, xi, alpha), params)
    node = np.arange(n)[:, None]
    targets = node + DIRS[:, 1] * width + DIRS[:, 0]
    neighbors = np.where((moves[:, None] >> np.arange(8)) & 1, targets, -1).astype(np.int32)
    out, _ = compose.walk(
        sys.modules[__name__], [part], n_ants, moves, neighbors, tau, eta_beta, eta_beta, turn,
        np.full((n, 8), -1, dtype=np.int32), int(start), int(goal), int(n_ants),
        int(max_steps), int(capacity), rng_pointers(rng), np.zeros(1, np.uint8), int(width),
    )  # fmt: skip
    return out


@njit(cache=True, nogil=True)
def first_illegal_step(routes, sizes, success, moves, width, start, goal):
    """``(k, i)``: successful walk k's node i is not reached from node i - 1 by a legal
    move (i = 0: it does not begin at start; i = size: it does not end at goal), or
    ``(-1, -1)`` when every successful walk (all that deposit) is a legal route.
    ``moves``: the legal-move bits of move_bits.

    A step is legal when a slot whose node-id change it is has its bit set (legal moves
    never wrap a row), so no step costs a division.
    """
    offsets = np.empty(8, dtype=np.int64)
    for s in range(8):
        offsets[s] = DIRS[s, 1] * width + DIRS[s, 0]
    for k in range(routes.shape[0]):
        n = sizes[k]
        if not success[k]:
            continue
        if n < 1 or routes[k, 0] != start:
            return k, 0
        for i in range(1, n):
            a, b = np.int64(routes[k, i - 1]), np.int64(routes[k, i])
            bits = moves[a]
            legal = False
            for s in range(8):
                legal |= (offsets[s] == b - a) & ((bits >> s) & 1 == 1)
            if not legal:
                return k, i
        if routes[k, n - 1] != goal:
            return k, n
    return -1, -1


@njit(cache=True, nogil=True)
def measure_routes(routes, sizes, success, width, slot_of, slot_costs):
    """Length and turn count of every route; failed routes get length inf.

    Turns = number of changes of move direction along the route (any angle counts 1).
    Routes must be chains of unit moves (as every walk is).
    """
    # slot of a move from the change of node id (no division per move; width >= 3); arrays
    # from np.empty, as in walk (np.full and np.zeros would compile signatures of their own)
    step_slot = np.empty(2 * width + 3, dtype=np.int64)
    for d in range(step_slot.size):
        step_slot[d] = -1
    for dy in range(-1, 2):
        for dx in range(-1, 2):
            step_slot[dy * width + dx + width + 1] = slot_of[dy + 1, dx + 1]
    n = routes.shape[0]
    lengths = np.empty(n)
    turns = np.empty(n, dtype=np.int64)
    for k in range(n):
        if not success[k]:
            lengths[k] = np.inf
            turns[k] = 0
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
def route_edges(nodes, starts, ends, width, steps, dx_of_slot, n_slots):
    """Edge ids (``node * n_slots + slot``) of routes held in ``nodes``.

    Route r is ``nodes[starts[r]:ends[r]]`` (laid end to end, or rows of a walks' routes
    array, flattened); its ``size - 1`` edges are written in order. ``steps = step_table(width)``; ``dx_of_slot = DIRS[:, 0]``. Raises ValueError on a
    step that is not one of the 8 unit moves (including one that wraps around a row end).
    """
    n_routes = starts.size
    total = 0
    for r in range(n_routes):
        total += max(ends[r] - starts[r] - 1, 0)
    edges = np.empty(total, dtype=np.int64)
    counts = np.empty(n_routes, dtype=np.int64)  # np.empty, as in walk
    out = 0
    span = steps.size
    for r in range(n_routes):
        counts[r] = 0
        if ends[r] - starts[r] < 2:
            continue
        a = np.int64(nodes[starts[r]])
        x = a % width
        for i in range(starts[r] + 1, ends[r]):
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
        counts[r] = ends[r] - starts[r] - 1
    return edges, counts
