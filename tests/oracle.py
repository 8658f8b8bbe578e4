"""An independent oracle for grid paths, written from the rules alone: it shares no code with
acokit (not its A*, its move table, ``is_legal`` or ``route_length``) and reads the maps itself.

Moves go to the 8 neighbouring cells, orthogonal ones cost 1 and diagonal ones sqrt(2). A
diagonal move must not cut a corner: ``strict`` needs both orthogonal side cells free (the Moving
AI rule), ``one-side`` at least one, ``any`` none. Points are (x, y) = (column, row).
"""

from __future__ import annotations

import heapq
import math
from pathlib import Path

SQRT2 = math.sqrt(2.0)
PASSABLE = ".GS"


def read_free(path: str | Path) -> list[list[bool]]:
    """``free[y][x]`` of a Moving AI map file (header of 4 lines) or plain rows of characters."""
    lines = Path(path).read_text(encoding="utf-8-sig").splitlines()
    if lines and lines[0].startswith("type"):
        height = int(lines[1].split()[1])
        lines = lines[4 : 4 + height]
    return [[c in PASSABLE for c in line.rstrip("\r")] for line in lines if line.strip()]


def _free(free, x: int, y: int) -> bool:
    return 0 <= y < len(free) and 0 <= x < len(free[0]) and free[y][x]


def step_cost(free, a, b, corner: str) -> float | None:
    """Cost of the move a -> b, or None when it is not a legal move."""
    (ax, ay), (bx, by) = a, b
    dx, dy = bx - ax, by - ay
    if (dx, dy) == (0, 0) or abs(dx) > 1 or abs(dy) > 1:
        return None
    if not (_free(free, ax, ay) and _free(free, bx, by)):
        return None
    if dx == 0 or dy == 0:
        return 1.0
    sides = (_free(free, ax + dx, ay), _free(free, ax, ay + dy))
    ok = {"strict": all(sides), "one-side": any(sides), "any": True}[corner]
    return SQRT2 if ok else None


def neighbours(free, a, corner: str):
    x, y = a
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            b = (x + dx, y + dy)
            cost = step_cost(free, a, b, corner)
            if cost is not None:
                yield b, cost


def graph(free, corner: str = "strict") -> dict:
    """Every free cell's legal moves: ``{(x, y): [((x2, y2), cost), ...]}``."""
    cells = [(x, y) for y, row in enumerate(free) for x, ok in enumerate(row) if ok]
    return {a: list(neighbours(free, a, corner)) for a in cells}


def dijkstra(free, start, goal, corner: str = "strict", moves: dict | None = None) -> float:
    """Length of a shortest path from start to goal (inf when none), by Dijkstra's algorithm;
    ``moves`` is :func:`graph` of the map, to reuse over many queries."""
    start, goal = tuple(start), tuple(goal)
    if not (_free(free, *start) and _free(free, *goal)):
        return math.inf
    moves = graph(free, corner) if moves is None else moves
    best = {start: 0.0}
    heap = [(0.0, start)]
    while heap:
        d, a = heapq.heappop(heap)
        if a == goal:
            return d
        if d > best[a]:
            continue
        for b, cost in moves[a]:
            nd = d + cost
            if nd < best.get(b, math.inf):
                best[b] = nd
                heapq.heappush(heap, (nd, b))
    return math.inf


def path_length(free, path, corner: str = "strict") -> float:
    """Length of a path of (x, y) points; raises AssertionError naming the first illegal move."""
    total = 0.0
    for a, b in zip(path[:-1], path[1:], strict=True):
        cost = step_cost(free, tuple(a), tuple(b), corner)
        assert cost is not None, f"illegal move {tuple(a)} -> {tuple(b)} ({corner})"
        total += cost
    return total


def turns(path) -> int:
    """Changes of direction along a path."""
    steps = [(b[0] - a[0], b[1] - a[1]) for a, b in zip(path[:-1], path[1:], strict=True)]
    return sum(s != t for s, t in zip(steps[:-1], steps[1:], strict=True))


def check_path(free, path, start, goal, corner: str, length: float, n_turns: int) -> float:
    """Assert that ``path`` is legal from start to goal, of the reported length and turns and
    no shorter than the optimum; returns the optimum."""
    assert [tuple(p) for p in path[:1]] == [tuple(start)], f"path starts at {path[:1]}"
    assert tuple(path[-1]) == tuple(goal), f"path ends at {path[-1]}, goal {goal}"
    own = path_length(free, path, corner)
    assert math.isclose(own, length, rel_tol=1e-12, abs_tol=1e-9), (own, length)
    assert turns(path) == n_turns
    optimum = dijkstra(free, start, goal, corner)
    assert length >= optimum - 1e-9, (length, optimum)
    return optimum
