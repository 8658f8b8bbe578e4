"""The TSP's kernels: tour construction (the hot loop), tour lengths, tour edges.

One implementation of each kernel. Randomness comes only from the run's
``np.random.Generator``, passed in, so the same seed gives the same tours bit for bit.
"""

from __future__ import annotations

from typing import Annotated, NamedTuple

import numpy as np
from numba import njit

from acokit.construction.context import Array, Scalar, WalkContext
from acokit.construction.points import (  # the kernel's step points
    begin_,
    borrowed,
    choose_,
    end_,
    moved_,
    prepare_,
    weight_,
)
from acokit.sampling import draw, uniform

#: Compile-time option of a composition: ants build their tours one after another.
SEQUENTIAL = False


def candidate_lists(dist: np.ndarray, k: int) -> np.ndarray:
    """``(n, k)`` int32: each city's ``k`` nearest other cities, nearest first (ties by id)."""
    n = dist.shape[0]
    masked = dist + np.diag(np.full(n, np.inf))
    if k < n - 1 and _whole(dist) and dist.max() * n + n < _EXACT:
        # distance x n + id orders cities as (distance, id) with no two keys equal, so the
        # k smallest keys are the k first of a stable sort: found in linear time, then sorted
        keys = masked * n + np.arange(n)
        near = np.argpartition(keys, k - 1, axis=1)[:, :k]
        order = np.take_along_axis(near, np.argsort(np.take_along_axis(keys, near, 1), 1), 1)
    else:
        order = np.argsort(masked, axis=1, kind="stable")[:, :k]
    return np.ascontiguousarray(order, dtype=np.int32)


_EXACT = 2.0**53  # float64 holds every whole number below this exactly


def _whole(a: np.ndarray) -> bool:
    """True when every entry is a finite whole number >= 0 (TSPLIB's distances are)."""
    return bool(np.isfinite(a).all() and (a >= 0).all() and (a == np.floor(a)).all())


def reverse_slots(neighbors: np.ndarray) -> np.ndarray:
    """``(n, k)`` int32: slot of city ``i`` in the list of ``neighbors[i, s]``, -1 if absent."""
    n, k = neighbors.shape
    out = np.full((n, k), -1, dtype=np.int32)
    rows = np.repeat(np.arange(n), k)
    targets = neighbors.reshape(-1)
    hit = neighbors[targets] == rows[:, None]  # (n*k, k): does target's list hold i?
    found = hit.any(axis=1)
    out.reshape(-1)[found] = hit[found].argmax(axis=1)
    return out


class TourWalk(NamedTuple):
    """The state of one call of the TSP's tour kernel, as step functions see it (``ctx``).

    Each field's annotation declares its type (`acokit.construction.context`; shapes in N
    cities, S candidate slots per city, M ants; L = N). ``CONTEXT`` declares it to the
    engine, which refuses a step function that reads another field.

    Attributes:
        tau: pheromone over each city's candidate slots.
        eta: heuristic.
        eta_beta: ``eta**beta`` times the edge factors.
        turn: ones (tours have no heading).
        table: scratch a rule may fill in ``prepare``.
        mirror: slot of city i in the list of ``neighbors[i, s]`` (-1 if absent):
            pheromone is symmetric, so updates apply to both directions.
        neighbors: candidate cities.
        dist: distances.
        visited: tabu.
        pad: 0 (city v of ant k is ``visited[k, v + pad]``).
        routes: tours so far, ``sizes[k]`` cities.
        sizes: the number of cities of each tour so far.
        node_of: each ant's city.
        last_slot: S (no heading).
        success: True once the tour is complete.
        rng: the generator's pointers, for [`acokit.sampling.draw`][acokit.sampling.draw].
    """

    tau: Annotated[np.ndarray, Array("float64", ("N", "S"))]
    eta: Annotated[np.ndarray, Array("float64", ("N", "S"))]
    eta_beta: Annotated[np.ndarray, Array("float64", ("N", "S"))]
    turn: Annotated[np.ndarray, Array("float64", ("S + 1", "S"))]
    table: Annotated[np.ndarray, Array("float64", ("N", "S"))]
    mirror: Annotated[np.ndarray, Array("int32", ("N", "S"))]
    neighbors: Annotated[np.ndarray, Array("int32", ("N", "S"))]
    dist: Annotated[np.ndarray, Array("float64", ("N", "N"))]
    visited: Annotated[np.ndarray, Array("bool", ("M", "N + 2 * pad"))]
    pad: Annotated[int, Scalar("int64")]
    routes: Annotated[np.ndarray, Array("int32", ("M", "L"))]
    sizes: Annotated[np.ndarray, Array("int32", ("M",))]
    node_of: Annotated[np.ndarray, Array("int64", ("M",))]
    last_slot: Annotated[np.ndarray, Array("int64", ("M",))]
    success: Annotated[np.ndarray, Array("bool", ("M",))]
    rng: Annotated[np.ndarray, Array("uintp", (2,))]


#: What the tour kernel offers its step functions (``TSPProblem.walk_context``).
CONTEXT = WalkContext.declared("tsp walk", TourWalk)


# The TSP's tour kernel, as plain Python over the step points of acokit.construction.points
# (composed and compiled per composition by compose.py, like the grid's walk).


def _tour_step(ctx, Ps, As, a, weights, cum, free):
    """Ant a's next city: the rule among its unvisited candidates, else (every candidate
    visited) the nearest unvisited city, as ACOTSP does."""
    city = np.uint32(ctx.node_of[a])  # unsigned: indexing without negative-index checks
    k = weights.shape[0]
    total = 0.0
    legal = 0
    sane = True
    for s in range(k):
        f = 1 - ctx.visited[a, np.uint32(ctx.neighbors[city, s])]
        legal += f
        w = weight_(ctx, Ps, As, a, city, k, s) * f  # every slot, as on the grid
        sane &= w >= 0.0  # False for NaN (and for inf on a closed slot: inf * 0)
        weights[s] = w
        total += w
        cum[s] = total
    if not (sane and total < np.inf):
        raise ValueError("weight: a weight is negative or not finite")
    slot = -1
    if legal == 0:
        nxt = _nearest_unvisited(ctx.dist[city], ctx.visited[a])
    else:
        if total > 0.0:
            slot = choose_(ctx, Ps, As, a, weights, cum, total)
            if slot < 0 or slot >= k or ctx.visited[a, ctx.neighbors[city, slot]]:
                raise ValueError("choose: the chosen slot is not an unvisited candidate")
        else:  # unvisited candidates that all weigh 0: choose uniformly among them
            for s in range(k):  # (the free slots, only here: a store per slot costs)
                free[s] = 1 - ctx.visited[a, ctx.neighbors[city, s]]
            slot = uniform(free, legal, ctx.rng)
        nxt = ctx.neighbors[city, slot]
    ctx.routes[a, ctx.sizes[a]] = nxt
    ctx.sizes[a] += 1
    ctx.visited[a, nxt] = True
    ctx.node_of[a] = nxt
    moved_(ctx, Ps, As, a, city, slot, nxt)


def tours(neighbors, mirror, dist, tau, eta, eta_beta, turn, n_ants, rng, stop, Ps, As):
    """Build ``n_ants`` tours from random cities, each ant one city per step (all ants in
    lockstep, or one after another when SEQUENTIAL); see `TSPProblem.construct`. ``stop``
    is read as in the grid's walk, once per ant laid out and once per step of all ants:
    once set, the tours are abandoned unfinished (rows of garbage, to be thrown away).

    Args:
        neighbors: ``(N, S)`` int32 candidate cities.
        mirror: ``(N, S)`` int32 slot of each city in its candidates' lists (-1 if absent).
        dist: ``(N, N)`` float64 distances.
        tau: ``(N, S)`` float64 pheromone.
        eta: ``(N, S)`` float64 heuristic.
        eta_beta: ``(N, S)`` float64 ``eta**beta`` times the edge factors.
        turn: ``(S + 1, S)`` float64 ones.
        n_ants: the number of tours.
        rng: the generator's pointers (`acokit.sampling.rng_pointers`).
        stop: ``(1,)`` uint8 stop flag.
        Ps: each part's parameters, bound by the composition.
        As: each part's per-ant state arrays, bound by the composition.

    Returns:
        routes ``(n_ants, n)`` int32, each row a permutation of ``0..n-1``.
    """
    n, k = neighbors.shape
    routes = np.empty((n_ants, n), dtype=np.int32)
    visited = np.zeros((n_ants, n), dtype=np.bool_)
    node_of = np.empty(n_ants, dtype=np.int64)
    for a in range(n_ants):
        if stop[0] != 0:
            break
        first = min(int(draw(rng) * n), n - 1)
        routes[a, 0] = first
        visited[a, first] = True
        node_of[a] = first
    table = np.empty((n, k))
    sizes = np.ones(n_ants, dtype=np.int32)
    last_slot = np.full(n_ants, k, dtype=np.int64)
    success = np.zeros(n_ants, dtype=np.bool_)
    owned = (visited, routes, node_of, table, sizes, last_slot, success)
    b = borrowed  # `owned` (used again below) and the arguments keep the memory alive
    ctx = TourWalk(
        b(tau), b(eta), b(eta_beta), b(turn), b(table), b(mirror), b(neighbors), b(dist),
        b(visited), 0, b(routes), b(sizes), b(node_of), b(last_slot), b(success), b(rng),
    )  # fmt: skip
    weights = np.empty(k)
    cum = np.empty(k)
    free = np.zeros(k, dtype=np.uint8)
    prepare_(ctx, Ps, As)
    batch = 1 if SEQUENTIAL else n_ants  # lockstep: one batch of all ants
    for first in range(0, n_ants, batch):
        if stop[0] != 0:
            break
        for a in range(first, first + batch):
            begin_(ctx, Ps, As, a)
        for _ in range(1, n):
            if stop[0] != 0:
                break
            for a in range(first, first + batch):
                _tour_step(ctx, Ps, As, a, weights, cum, free)
        if stop[0] != 0:  # abandoned: no ant ends
            break
        for a in range(first, first + batch):
            success[a] = True
            end_(ctx, Ps, As, a)
    assert len(owned) == 7  # the last use of `owned`: its arrays live until here
    return routes


#: The kernel's source, in the order compose.py writes it (the last is the entry point).
KERNEL = (_tour_step, tours)


@njit(cache=True, nogil=True)
def _nearest_unvisited(row, visited):
    best, choice = np.inf, -1
    for j in range(row.size):
        if not visited[j] and row[j] < best:
            best, choice = row[j], j
    return choice


@njit(cache=True, nogil=True)
def first_non_tour(routes, sizes):
    """``(k, city)``: row k repeats a city or holds one out of range (city: that entry; -1:
    the row is not n cities long), or ``(-1, -1)`` when every row is a permutation."""
    m, n = routes.shape
    seen = np.zeros(n, dtype=np.int64)
    for k in range(m):
        if sizes[k] != n:
            return k, -1
        for i in range(n):
            c = routes[k, i]
            if c < 0 or c >= n or seen[c] == k + 1:
                return k, c
            seen[c] = k + 1
    return -1, -1


@njit(cache=True, nogil=True)
def tour_lengths(routes, dist):
    """(M,) float64 closed-tour length of every row of ``routes`` (M, n)."""
    m, n = routes.shape
    out = np.zeros(m)
    for a in range(m):
        total = 0.0
        for i in range(n):
            total += dist[routes[a, i], routes[a, (i + 1) % n]]
        out[a] = total
    return out


@njit(cache=True, nogil=True)
def tour_edges(routes, neighbors):
    """Flat ``(n * k)`` indices of both directions of each tour's candidate edges.

    Edges outside the candidate lists have no pheromone entry and are left out.

    Args:
        routes: (M, n) int32 tours; neighbors: (n, k) int32 candidate lists.

    Returns:
        edges (total,) int64, tour after tour; counts (M,) int64 entries of each tour.
    """
    m, n = routes.shape
    k = neighbors.shape[1]
    out = np.empty(2 * n * m, dtype=np.int64)
    counts = np.zeros(m, dtype=np.int64)
    size = 0
    for r in range(m):
        start = size
        for i in range(n):
            a = routes[r, i]
            b = routes[r, (i + 1) % n]
            for s in range(k):
                if neighbors[a, s] == b:
                    out[size] = a * k + s
                    size += 1
                    break
            for s in range(k):
                if neighbors[b, s] == a:
                    out[size] = b * k + s
                    size += 1
                    break
        counts[r] = size - start
    return out[:size], counts


@njit(cache=True, nogil=True)
def nearest_neighbour_tour(dist, start):
    """(n,) int32 greedy tour from ``start``: always to the nearest unvisited city."""
    n = dist.shape[0]
    tour = np.empty(n, dtype=np.int32)
    visited = np.zeros(n, dtype=np.bool_)
    tour[0] = start
    visited[start] = True
    for i in range(1, n):
        nxt = _nearest_unvisited(dist[tour[i - 1]], visited)
        tour[i] = nxt
        visited[nxt] = True
    return tour


def build_tours(neighbors, reverse, dist, tau, eta_beta, alpha, q0, xi, tau0, n_ants, rng):
    """The standard rule's tours
    ([`acokit.construction.standard_steps`][acokit.construction.standard_steps]) on raw arrays:
    candidate lists ``neighbors`` (n, k) with their ``reverse`` slots, distances, pheromone
    (updated in place on both directions when ``xi > 0``), ``eta**beta`` per candidate, alpha,
    q0, the local update's xi and target, the number of ants and the Generator.

    Returns:
        routes (n_ants, n) int32, each row a permutation of ``0..n-1``.
    """
    import sys

    # here, not at the top: this module is a walk template, and imported names among its
    # globals would make the composed kernel's cache key differ between processes (as in
    # acokit.grid.walk)
    from acokit.construction import compose
    from acokit.construction.parts import WalkPart
    from acokit.construction.steps import standard_steps
    from acokit.sampling import rng_pointers

    params = {"alpha": alpha, "kill": 0.0, "q0": q0, "xi": xi, "tau0_local": tau0}
    part = WalkPart("build_tours", standard_steps(q0, xi, alpha), params)
    turn = np.ones((neighbors.shape[1] + 1, neighbors.shape[1]))
    routes, _ = compose.walk(
        sys.modules[__name__], [part], n_ants, neighbors, reverse, dist, tau, eta_beta,
        eta_beta, turn, n_ants, rng_pointers(rng), np.zeros(1, np.uint8),
    )  # fmt: skip
    return routes
