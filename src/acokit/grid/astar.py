"""The exact reference planner: A* with the octile heuristic under the same move rules."""

from __future__ import annotations

import heapq
import math

import numpy as np

from acokit.grid.problem import GridProblem
from acokit.grid.walk import SLOT_COSTS

SQRT2_MINUS_1 = math.sqrt(2.0) - 1.0


def octile(dx: int, dy: int) -> float:
    """Length of the shortest 8-connected path on an empty grid (admissible, consistent)."""
    dx, dy = abs(dx), abs(dy)
    return max(dx, dy) + SQRT2_MINUS_1 * min(dx, dy)


def astar(problem: GridProblem) -> tuple[float, np.ndarray | None]:
    """Exact shortest path from ``problem.start`` to ``problem.goal``.

    Ties on f are broken towards larger g (deeper nodes first).

    Returns:
        ``(length, route)``; ``(inf, None)`` when the goal is unreachable.
    """
    width, goal = problem.width, problem.goal
    gx, gy = problem.goal_xy
    neighbors = problem.neighbors  # a row read per expanded node: the whole table as lists
    # of Python ints took 600 bytes a cell (10 GB on a 4096x4096 map)
    costs = SLOT_COSTS.tolist()
    g = {problem.start: 0.0}
    parent = {problem.start: -1}
    sx, sy = problem.start_xy
    heap = [(octile(sx - gx, sy - gy), 0.0, problem.start)]
    closed = set()
    while heap:
        _, neg_g, node = heapq.heappop(heap)
        if node in closed:
            continue
        if node == goal:
            return g[goal], _route(parent, goal)
        closed.add(node)
        base = -neg_g
        for slot, nxt in enumerate(neighbors[node].tolist()):
            if nxt < 0 or nxt in closed:
                continue
            cand = base + costs[slot]
            if cand < g.get(nxt, math.inf) - 1e-12:
                g[nxt] = cand
                parent[nxt] = node
                h = octile(nxt % width - gx, nxt // width - gy)
                heapq.heappush(heap, (cand + h, -cand, nxt))
    return math.inf, None


def _route(parent: dict[int, int], goal: int) -> np.ndarray:
    route = [goal]
    while parent[route[-1]] >= 0:
        route.append(parent[route[-1]])
    return np.array(route[::-1], dtype=np.int32)
