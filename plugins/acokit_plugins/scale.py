"""Strategies for large grids: acokit's own extensions, not part of the PFACO paper.

On maps much larger than the paper's 20 x 20, the paper's PFACO (``eta = 1/d_ij``) ends
about twice the optimum: an unguided ant wanders, and LTOS only straightens two-move
kinks. These plugins keep to local and geometric information (distances between cells,
whether the cells along a straight line are free): none computes a shortest path over the
map.

* ``shortcut`` (post-walk): string pulling. Each walk is replaced, greedily from its start,
  by straight octile segments between its own cells wherever the cells along the segment
  are free and every move is legal, then any loop the segments create is cut out.
  Lengths never grow.
* ``progress-heuristic`` (heuristic): ``eta_ij = exp(kappa * (Euc(i, T) - Euc(j, T))) / d_ij``,
  the paper's ``1/d_ij`` times a factor for the progress the move makes towards the goal.
* variant ``pfaco-large``: PFACO with both (ADPI, PSPRS, LTOS, evaporation as in the paper).
"""

import attrs
import numpy as np
from numba import njit

import acokit
from acokit.grid.walk import SLOT_OF
from acokit.ranges import Float, Int
from acokit.validators import non_negative, positive_int

SOURCE = "acokit extension (not in the PFACO paper)"


@njit(inline="always")
def _carry(r, twice_d, two_n):
    """One cell along a line: the remainder of 2 t d + n modulo 2n moves by 2d and the
    floor of (2 t d + n) / 2n by -1, 0 or +1 (|d| <= n: at most one wrap)."""
    r += twice_d
    if r >= two_n:
        return r - two_n, 1
    if r < 0:
        return r + two_n, -1
    return r, 0


@njit(cache=True, nogil=True)
def _line_is_clear(a, b, width, moves, slot_of):
    """True when the octile line of cells from a to b is a chain of legal moves (``moves``:
    the per-node bits of ``acokit.grid.walk.move_bits``).

    Cell t of the line (t = 0..n, n = max(|dx|, |dy|)) is
    ``(x0 + floor((2 t dx + n) / 2n), y0 + floor((2 t dy + n) / 2n))``; the floors are
    carried from one cell to the next (`_carry`), so no cell costs a division.
    """
    x0, y0 = a % width, a // width
    dx, dy = b % width - x0, b // width - y0
    n = max(abs(dx), abs(dy))
    two_n = 2 * n
    rx = ry = n  # remainders of 2 t dx + n and 2 t dy + n modulo 2n, at t = 0
    cur = a
    for _ in range(n):
        rx, sx = _carry(rx, 2 * dx, two_n)
        ry, sy = _carry(ry, 2 * dy, two_n)
        if not (moves[cur] >> slot_of[sy + 1, sx + 1]) & 1:
            return False
        cur += sy * width + sx
    return True


@njit(cache=True, nogil=True)
def shortcut_routes(routes, sizes, success, moves, width, window, patience, slot_of, passes=1):
    """String-pull every successful route in place, then cut the loops it made.

    From cell i of a route, the farthest later cell j (at most ``window`` cells ahead,
    giving up after ``patience`` blocked candidates in a row) whose octile line from i is
    clear replaces the cells between them by the line; repeated cells then close a loop
    that is removed. A segment of j - i moves becomes one of max(|dx|, |dy|) <= j - i moves
    of octile length, so routes never grow, in cells or length.

    A pass over a route that got shorter can pull it tighter still (its window now spans
    more ground), so up to ``passes`` passes run per route, stopping when one changes nothing.

    Args:
        routes: (M, L) int32 padded with -1.
        sizes: (M,) int32 the number of nodes of each route.
        success: (M,) bool, the walk reached the goal.
        moves: (N,) uint8 legal-move bits (``GridProblem.moves``).
        width: the grid's width.
        window: as above.
        patience: as above.
        passes: most passes per route (>= 1).
    """
    n_nodes = moves.shape[0]
    where = np.full(n_nodes, -1, dtype=np.int64)  # index of a cell in the output route
    src = np.empty(routes.shape[1], dtype=np.int64)
    for k in range(routes.shape[0]):
        if not success[k]:
            continue
        for _ in range(passes):
            n = sizes[k]
            if n < 3 or not _pull(routes, sizes, k, src, where, moves, width, window,
                                  patience, slot_of):  # fmt: skip
                break


@njit(cache=True, nogil=True)
def _pull(routes, sizes, k, src, where, moves, width, window, patience, slot_of):
    """One string-pulling pass over route k; True when it got shorter (in cells)."""
    n = sizes[k]
    for i in range(n):
        src[i] = routes[k, i]
    out = 1
    where[src[0]] = 0
    i = 0
    while i < n - 1:
        best = i + 1
        misses = 0
        for j in range(i + 2, min(n - 1, i + window) + 1):
            if _line_is_clear(src[i], src[j], width, moves, slot_of):
                best = j
                misses = 0
            else:
                misses += 1
                if misses >= patience:
                    break
        a, b = src[i], src[best]
        x0, y0 = a % width, a // width
        dx, dy = b % width - x0, b // width - y0
        m = max(abs(dx), abs(dy))
        for t in range(1, m + 1):
            v = (y0 + (2 * t * dy + m) // (2 * m)) * width + x0 + (2 * t * dx + m) // (2 * m)
            p = where[v]
            if 0 <= p < out and routes[k, p] == v:
                out = p + 1  # v is already on the route: drop the loop back to it
            else:
                routes[k, out] = v
                where[v] = out
                out += 1
        i = best
    for i in range(out, n):
        routes[k, i] = -1
    sizes[k] = out
    return out < n


@attrs.define(kw_only=True)
class Shortcut(acokit.Plugin):
    """Post-walk string pulling with octile lines of sight, then loop removal.

    acokit's own extension for large maps (not in the PFACO paper). Uses only whether the
    cells on a straight line between two cells of the walk are free (and the problem's
    corner rule); it never searches the map. See `shortcut_routes`.
    """

    name = "shortcut"
    problems = frozenset({"grid"})
    summary = "post-walk line-of-sight shortcuts + loop removal (acokit extension)"
    source = SOURCE

    window: int = attrs.field(default=64, validator=positive_int,
                              metadata={"range": Int(8, 128, log=True)})  # fmt: skip
    patience: int = attrs.field(default=16, validator=positive_int)
    passes: int = attrs.field(default=3, validator=positive_int, metadata={"range": Int(1, 5)})

    @acokit.hookimpl
    def acokit_post_walk(self, colony, walks):
        p = colony.problem
        shortcut_routes(
            walks.routes, walks.sizes, walks.success, p.moves, p.width,
            self.window, self.patience, SLOT_OF, self.passes,
        )  # fmt: skip


@attrs.define(kw_only=True)
class ProgressHeuristic(acokit.Plugin):
    """``eta_ij = exp(kappa * (Euc(i, T) - Euc(j, T))) / d_ij`` on every legal move.

    acokit's own extension (not in the PFACO paper): the paper's ``1/d_ij`` times a factor
    for the progress of the move towards the goal T (Euclidean distance between cell
    centres, no knowledge of obstacles). ``kappa = 0`` is the paper's heuristic.
    """

    name = "progress-heuristic"
    claims = frozenset({"heuristic"})
    problems = frozenset({"grid"})
    summary = "eta = exp(kappa * progress to goal) / d_ij (acokit extension)"
    source = SOURCE

    kappa: float = attrs.field(
        default=1.0, validator=non_negative, metadata={"range": Float(0.0, 5.0)}
    )

    @acokit.hookimpl
    def acokit_heuristic(self, colony):
        p = colony.problem
        to_goal = p.euclid_to(p.goal_xy)
        legal = p.neighbors >= 0
        target = np.where(legal, p.neighbors, 0)
        progress = to_goal[:, None] - to_goal[target]
        with np.errstate(divide="ignore"):
            eta = np.exp(self.kappa * progress) / p.costs
        return np.where(legal, eta, 0.0)


PLUGINS = [Shortcut, ProgressHeuristic]

VARIANTS = [
    dict(
        name="pfaco-large",
        plugins=[
            "adpi",
            "progress-heuristic",
            "random-proportional",
            "ltos",
            "shortcut",
            "psprs",
            "evaporation",
        ],
        description="acokit extension for large maps: PFACO + goal-progress heuristic "
        "+ line-of-sight shortcuts (not the paper's algorithm)",
        source=SOURCE,
    ),
]
