"""A new post-walk strategy: line-of-sight shortcuts on every successful walk.

Walking along a route, from each kept node the farthest later node (at most ``max_span`` moves
ahead) that a straight grid line reaches more cheaply than the route does replaces the stretch
in between. The straight line is Bresenham's 8-connected line, whose length is the octile
distance, so a shortcut is the shortest path between its ends in open space. A shortcut is
taken only when every one of its moves is legal (``problem.neighbors``, so the map's corner
rule holds), it visits no cell the route keeps elsewhere, and it is strictly shorter. Hence
a refined route is legal, loop-free, keeps its start and goal, never gets longer and never
has more nodes (the route arrays need no resizing).
"""

import attrs
import numpy as np
from numba import njit

import acokit
from acokit.validators import positive_int

SQRT2 = np.sqrt(2.0)


@njit(cache=True, nogil=True)
def _line(a, b, width, neighbors, used, pos, seen, stamp, last, buf):
    """Bresenham cells from node a (excluded) to node b (included) into ``buf``.

    Returns (number of cells, cost), or (-1, 0.0) when a move is illegal or an inner cell is
    kept elsewhere (``used``) or lies beyond ``last`` on the original route.
    """
    x, y = a % width, a // width
    x1, y1 = b % width, b // width
    dx, dy = abs(x1 - x), -abs(y1 - y)
    sx = 1 if x < x1 else -1
    sy = 1 if y < y1 else -1
    err = dx + dy
    n, cost, cur = 0, 0.0, a
    while x != x1 or y != y1:
        e2 = 2 * err
        mx = my = 0
        if e2 >= dy:
            err += dy
            x += sx
            mx = 1
        if e2 <= dx:
            err += dx
            y += sy
            my = 1
        t = y * width + x
        legal = False
        for s in range(neighbors.shape[1]):
            if neighbors[cur, s] == t:
                legal = True
                break
        if not legal:
            return -1, 0.0
        if t != b and (used[t] == stamp or (seen[t] == stamp and pos[t] > last)):
            return -1, 0.0
        cost += SQRT2 if mx and my else 1.0
        buf[n] = t
        n += 1
        cur = t
    return n, cost


@njit(cache=True, nogil=True)
def shortcut_routes(routes, sizes, success, neighbors, width, max_span):
    """Apply line-of-sight shortcuts to every successful route, in place.

    Args:
        routes: (M, L) int32 node ids padded with -1; sizes: (M,) int32; success: (M,) bool.
        neighbors: (N, S) int32 legal move targets (-1 none); width: grid width.
        max_span: how many moves ahead a shortcut may reach.

    Returns:
        the number of shortcuts taken.
    """
    n_nodes = neighbors.shape[0]
    used = np.zeros(n_nodes, np.int64)
    seen = np.zeros(n_nodes, np.int64)
    pos = np.zeros(n_nodes, np.int64)
    buf = np.empty(routes.shape[1], np.int32)
    out = np.empty(routes.shape[1], np.int32)
    taken = 0
    for k in range(routes.shape[0]):
        n = sizes[k]
        if not success[k] or n < 3:
            continue
        stamp = k + 1
        r = routes[k, :n].copy()
        cum = np.zeros(n)
        for t in range(n):
            pos[r[t]] = t
            seen[r[t]] = stamp
            if t:
                diag = r[t] % width != r[t - 1] % width and r[t] // width != r[t - 1] // width
                cum[t] = cum[t - 1] + (SQRT2 if diag else 1.0)
        out[0] = r[0]
        used[r[0]] = stamp
        m, i = 1, 0
        while i < n - 1:
            nxt = i + 1
            for j in range(min(n - 1, i + max_span), i + 1, -1):
                cells, cost = _line(r[i], r[j], width, neighbors, used, pos, seen, stamp, j, buf)
                if cells > 0 and cost < cum[j] - cum[i] - 1e-9:
                    for c in range(cells - 1):
                        out[m] = buf[c]
                        used[buf[c]] = stamp
                        m += 1
                    nxt = j
                    taken += 1
                    break
            out[m] = r[nxt]
            used[r[nxt]] = stamp
            m += 1
            i = nxt
        routes[k, :m] = out[:m]
        routes[k, m:n] = -1
        sizes[k] = m
    return taken


@attrs.define(kw_only=True)
class LineOfSight(acokit.Plugin):
    """Post-walk refinement: replace stretches of each successful walk by straight,
    strictly shorter, legal grid lines reaching at most ``max_span`` moves ahead.

    Runs after any plugin listed before it in the variant (e.g. after LTOS re-parenting).
    Claims no role, so it can be added to any grid variant: ``as + line-of-sight``.
    """

    name = "line-of-sight"
    problems = frozenset({"grid"})
    summary = "post-walk line-of-sight shortcuts: straight, legal, shorter (example package)"
    source = "acokit-example-plugin (any-angle smoothing idea, 8-connected Bresenham lines)"

    max_span: int = attrs.field(default=12, validator=positive_int)
    shortcuts: int = attrs.field(default=0, init=False)

    @acokit.hookimpl
    def acokit_post_walk(self, colony, walks):
        p = colony.problem
        self.shortcuts += shortcut_routes(walks.routes, walks.sizes, walks.success, p.neighbors,
                                          p.width, self.max_span)  # fmt: skip
