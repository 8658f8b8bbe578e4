"""The TSP's compiled kernels: tour construction (the hot loop), tour lengths, tour edges.

One implementation of each kernel. Randomness comes only from the run's
``np.random.Generator``, passed in, so the same seed gives the same tours bit for bit.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from acokit.kernels import next_double, rng_pointers


def candidate_lists(dist: np.ndarray, k: int) -> np.ndarray:
    """``(n, k)`` int32: each city's ``k`` nearest other cities, nearest first (ties by id)."""
    n = dist.shape[0]
    masked = dist + np.diag(np.full(n, np.inf))
    order = np.argsort(masked, axis=1, kind="stable")[:, :k]
    return np.ascontiguousarray(order, dtype=np.int32)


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


def build_tours(neighbors, reverse, dist, tau, eta_beta, alpha, q0, xi, tau0, n_ants, rng):
    """Build ``n_ants`` tours in lockstep, each ant one city per step, from random cities.

    An ant chooses among its current city's unvisited candidates with weight
    ``tau^alpha * eta_beta`` (pseudo-random rule with probability ``q0``); when every
    candidate is visited it moves to the nearest unvisited city (as ACOTSP does).

    Args:
        neighbors: (n, k) int32 candidate cities; reverse: (n, k) int32 reverse slots.
        dist: (n, n) float64 distances; tau: (n, k) float64 pheromone, updated in place on
            both directions of each candidate edge taken when ``xi > 0`` (ACS local update).
        eta_beta: (n, k) float64 ``eta**beta`` times the edge factors.
        alpha, q0, xi, tau0: exponent, exploitation probability, local-update rate, target.
        n_ants: number of tours; rng: the run's numpy Generator (the kernel draws exactly
            what ``rng.random()`` would, through its C routine).

    Returns:
        routes (n_ants, n) int32, each row a permutation of ``0..n-1``.
    """
    return _build_tours(
        neighbors, reverse, dist, tau, eta_beta, alpha, q0, xi, tau0, n_ants, rng_pointers(rng)
    )


@njit(cache=True, nogil=True)
def _build_tours(neighbors, reverse, dist, tau, eta_beta, alpha, q0, xi, tau0, n_ants, rng):
    n, k = neighbors.shape
    routes = np.empty((n_ants, n), dtype=np.int32)
    visited = np.zeros((n_ants, n), dtype=np.bool_)
    weights = np.empty(k)
    for a in range(n_ants):
        first = min(int(next_double(rng) * n), n - 1)
        routes[a, 0] = first
        visited[a, first] = True
    for step in range(1, n):
        for a in range(n_ants):
            city = routes[a, step - 1]
            total = 0.0
            for s in range(k):
                t = neighbors[city, s]
                w = 0.0
                if not visited[a, t]:
                    p = tau[city, s] if alpha == 1.0 else tau[city, s] ** alpha
                    w = p * eta_beta[city, s]
                    if not w > 0.0:
                        w = 1e-300  # an unvisited candidate stays choosable
                weights[s] = w
                total += w
            if total > 0.0:
                s = _choose(weights, total, q0, rng)
                nxt = neighbors[city, s]
                if xi > 0.0:
                    _local_update(tau, reverse, city, s, nxt, xi, tau0)
            else:
                nxt = _nearest_unvisited(dist[city], visited[a])
            routes[a, step] = nxt
            visited[a, nxt] = True
    return routes


@njit(cache=True, nogil=True)
def _choose(weights, total, q0, rng):
    """Slot by the pseudo-random proportional rule over positive ``weights``."""
    if q0 > 0.0 and next_double(rng) < q0:
        best, choice = -1.0, -1
        for s in range(weights.size):
            if weights[s] > best:
                best, choice = weights[s], s
        return choice
    r = next_double(rng) * total
    acc = 0.0
    choice = -1
    for s in range(weights.size):
        if weights[s] > 0.0:
            choice = s
            acc += weights[s]
            if r < acc:
                break
    return choice


@njit(cache=True, nogil=True)
def _local_update(tau, reverse, city, s, nxt, xi, tau0):
    tau[city, s] = (1.0 - xi) * tau[city, s] + xi * tau0
    back = reverse[city, s]
    if back >= 0:
        tau[nxt, back] = (1.0 - xi) * tau[nxt, back] + xi * tau0


@njit(cache=True, nogil=True)
def _nearest_unvisited(row, visited):
    best, choice = np.inf, -1
    for j in range(row.size):
        if not visited[j] and row[j] < best:
            best, choice = row[j], j
    return choice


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
