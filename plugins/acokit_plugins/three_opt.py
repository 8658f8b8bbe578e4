"""3-opt local search on every tour of the iteration (TSP), as a post-walk plugin.

Sequential 3-opt with neighbour lists, the gain criterion and don't-look bits, searched the
Lin-Kernighan way (ACOTSP's ``three_opt_first`` makes the same kinds of moves, reached from
other list entries, from each city's successor only): from a city
``t1`` and a tour neighbour ``t2`` of it, the search removes edge ``t1 t2``, adds
``t2 t3`` for ``t3`` in the list of ``t2``, removes ``t3 t4`` (``t4`` a tour neighbour of
``t3``), and either closes the tour with ``t4 t1`` (a 2-opt move) or adds ``t4 t5`` for
``t5`` in the list of ``t4``, removes ``t5 t6`` and closes with ``t6 t1``. Every partial
gain must stay positive (so each list is read nearest first only while it can); with lists
holding every city this loses no improving move, since every improving 2- or 3-opt move has
a rotation whose partial gains are all positive and every city is tried as ``t1`` in both
directions. Segment insertions (Or-opt) are among these moves.

A city whose search found nothing is skipped until one of its tour edges changes. With
``confirm`` (the default), sweeps with every bit cleared follow until one finds nothing, so
the result is 3-opt optimal with respect to the neighbour lists (plainly 3-opt optimal when
they hold every city); without, the search ends when every bit is set, as ACOTSP's does.
Moves are made of 2-opt exchanges, each reversing the shorter side of the tour. Only
strictly improving moves are applied, so a tour never gets longer and stays a permutation;
the search ends because each move shortens the tour by a whole number (TSPLIB distances).
"""

import attrs
import numpy as np
from numba import njit

import acokit
from acokit.ranges import Choice
from acokit.validators import flag
from acokit_plugins.two_opt import VARIANTS as TWO_OPT_VARIANTS
from acokit_plugins.two_opt import LocalSearch, _exchange

_GAIN_EPS = 1e-9


@njit(cache=True, nogil=True)
def _reconnect(tour, pos, ends, partner):
    """Apply the 3-opt move whose segments A B C (tour order) have end cities ``ends`` =
    (a0, a1, b0, b1, c0, c1) and whose new edges join end slots ``partner`` (slot s to
    ``partner[s]``); True if they make one tour, else nothing changes."""
    s, count = 0, 0
    while True:  # walk the segments along the new edges, from A's start
        s = partner[s ^ 1]
        count += 1
        if s == 0 or count > 3:
            break
    if count != 3 or (partner[1] == 2 and partner[3] == 4):  # not one tour, or unchanged
        return False
    a0, a1, b0, b1, c0, c1 = ends
    second, third = partner[1], partner[partner[1] ^ 1]
    if second == 2:  # A B C'
        _exchange(tour, pos, b1, c0, c1, a0)
    elif second == 3:  # A B' C, A B' C'
        _exchange(tour, pos, a1, b0, b1, c0)
        if third == 5:
            _exchange(tour, pos, b0, c0, c1, a0)
    else:  # A C' B' first, then A C B, A C' B or A C B' from it
        _exchange(tour, pos, a1, b0, c1, a0)
        if second == 4:
            _exchange(tour, pos, a1, c1, c0, b1)
            if third == 2:
                _exchange(tour, pos, c1, b1, b0, a0)
        elif third == 2:
            _exchange(tour, pos, c0, b1, b0, a0)
    return True


@njit(cache=True, nogil=True)
def _try_three(tour, pos, t, direction, scratch):
    """Apply the 3-opt move removing t1 t2, t3 t4, t5 t6 and adding t2 t3, t4 t5, t6 t1
    (``t`` = t1..t6, t2 after t1 in ``direction``) if it makes one tour; True if applied.
    ``scratch``: (3, 6) int64 work space."""
    n = tour.size
    base = pos[t[1]]
    off, slot, ends = scratch[0], scratch[1], scratch[2]
    for q in range(6):  # places in the direction's order, t2 at 0, t1 at n-1
        off[q] = ((pos[t[q]] - base) * direction) % n
    # distinct: t5 t6 is never the edge t3 t4 (t5 == t3 is skipped, t5 == t4 cannot be)
    lo1, lo2 = min(off[2], off[3]), min(off[4], off[5])
    i, j = min(lo1, lo2), max(lo1, lo2)
    # end slots: 0 A's start (t2) .. 5 C's end (t1); the removed edge at i joins slots 1, 2
    slot[0], slot[1] = 5, 0
    for q in range(2, 6):
        lo = lo1 if q < 4 else lo2
        slot[q] = (1 if lo == i else 3) + (off[q] != lo)
    partner = off  # off is no longer needed
    for q in (1, 3, 5):  # new edges t2 t3, t4 t5, t6 t1
        a, b = slot[q], slot[(q + 1) % 6]
        partner[a], partner[b] = b, a
    ends[0], ends[5] = t[1], t[0]
    ends[1], ends[2] = tour[(base + direction * i) % n], tour[(base + direction * (i + 1)) % n]
    ends[3], ends[4] = tour[(base + direction * j) % n], tour[(base + direction * (j + 1)) % n]
    return _reconnect(tour, pos, ends, partner)


@njit(cache=True, nogil=True)
def _neighbour(tour, pos, c, step):
    """The city ``step`` (+1 or -1) places from ``c`` along the tour array."""
    i = pos[c] + step
    if i == tour.size:
        i = 0
    elif i < 0:
        i = tour.size - 1
    return tour[i]


@njit(cache=True, nogil=True)
def _offset(pos, c, origin, direction, n):
    """Places from ``origin`` to ``c`` in ``direction`` (0 .. n-1), without a division."""
    d = (pos[c] - pos[origin]) * direction
    return d + n if d < 0 else d


@njit(cache=True, nogil=True)
def _improve_city(tour, pos, dist, nn, nd, t1, dlb, t, scratch):
    """Apply the first improving 2- or 3-opt move found from ``t1``; True if one was.
    ``t``: (6,) int64 and ``scratch``: (3, 6) int64 work space."""
    n = tour.size
    k = nn.shape[1]
    t[0] = t1
    for direction in (1, -1):
        t2 = _neighbour(tour, pos, t1, direction)
        t[1] = t2
        d12 = dist[t1, t2]
        for h in range(k):
            t3 = nn[t2, h]
            g1 = d12 - nd[t2, h]
            if g1 <= _GAIN_EPS:  # also ends the list at t3 == t1, whose g1 is 0
                break
            t[2] = t3
            for side in (-1, 1):  # t4 before t3 (closes as 2-opt), then after it
                t4 = _neighbour(tour, pos, t3, side * direction)
                if t4 == t2:
                    continue
                t[3] = t4
                g1b = g1 + dist[t3, t4]
                if side == -1 and g1b - dist[t4, t1] > _GAIN_EPS:  # t1 t2 .. t4 t3
                    _exchange(tour, pos, t1, t2, t4, t3)
                    dlb[t1] = dlb[t2] = dlb[t3] = dlb[t4] = False
                    return True
                # Which t6 make one tour: with t4 before t3, t6 follows t5 if t5 lies in
                # t2 .. t4 (the part the 2-opt move reverses), else t6 precedes t5; with t4
                # after t3, t5 must lie in t2 .. t3 and either neighbour will do.
                last = _offset(pos, t4 if side == -1 else t3, t2, direction, n)
                for g in range(k):
                    t5 = nn[t4, g]
                    g2 = g1b - nd[t4, g]
                    if g2 <= _GAIN_EPS:
                        break
                    if t5 == t3:
                        continue
                    inside = _offset(pos, t5, t2, direction, n) <= last
                    if side == 1 and not inside:
                        continue
                    t[4] = t5
                    for step in (1, -1):  # in the direction's order
                        if side == -1 and (step == 1) != inside:
                            continue
                        t6 = _neighbour(tour, pos, t5, step * direction)
                        if t6 == t4 or t6 == t1 or g2 + dist[t5, t6] - dist[t6, t1] <= _GAIN_EPS:
                            continue
                        t[5] = t6
                        if _try_three(tour, pos, t, direction, scratch):
                            for q in range(6):
                                dlb[t[q]] = False
                            return True
    return False


@njit(cache=True, nogil=True)
def three_opt(tour, dist, nn, confirm=True):
    """Improve one closed tour in place until no 2- or 3-opt move over ``nn`` gains.

    Args:
        tour: (n,) int32 permutation of the cities, changed in place.
        dist: (n, n) float64 symmetric distances; nn: (n, k) int32 neighbour lists,
            nearest first.
        confirm: repeat sweeps with every don't-look bit cleared until one finds nothing,
            so that the result is 3-opt optimal over ``nn``; without it the search stops
            once every bit is set (as ACOTSP's does), which can leave a move unfound.

    Returns:
        the number of moves applied.
    """
    row, no_stop = np.zeros(1, dtype=np.int64), np.zeros(1, dtype=np.uint8)
    return three_opt_all(tour.reshape(1, -1), row, dist, nn, confirm, no_stop)


@njit(cache=True, nogil=True)
def three_opt_all(routes, which, dist, nn, confirm, stop):
    """`three_opt` on every row ``which`` of ``routes`` (M, n); moves applied. Stops before
    the next tour once ``stop[0]`` is set (`acokit.Colony.stop`: the time limit)."""
    n, k = nn.shape
    if n < 4:  # three cities or fewer have a single tour
        return 0
    nd = np.empty((n, k))  # each list's distances, read in order (dist's rows are not)
    for c in range(n):
        for h in range(k):
            nd[c, h] = dist[c, nn[c, h]]
    pos = np.empty(n, dtype=np.int64)
    dlb = np.zeros(n, dtype=np.bool_)
    t = np.empty(6, dtype=np.int64)
    scratch = np.empty((3, 6), dtype=np.int64)
    moves = 0
    for a in which:
        if stop[0] != 0:
            break
        tour = routes[a]
        for i in range(n):
            pos[tour[i]] = i
        while True:
            dlb[:] = False
            found = _sweep(tour, pos, dist, nn, nd, dlb, t, scratch)
            moves += found
            if found == 0 or not confirm:
                break
    return moves


@njit(cache=True, nogil=True)
def _sweep(tour, pos, dist, nn, nd, dlb, t, scratch):
    """Visit cities in tour order until every don't-look bit is set; moves applied."""
    order = tour.copy()
    moves = 0
    improved = True
    while improved:
        improved = False
        for c1 in order:
            if dlb[c1]:
                continue
            if _improve_city(tour, pos, dist, nn, nd, c1, dlb, t, scratch):
                moves += 1
                improved = True
            else:
                dlb[c1] = True
    return moves


@attrs.define(kw_only=True)
class ThreeOpt(LocalSearch):
    """3-opt local search (2-opt, Or-opt and pure 3-opt moves) with neighbour lists and
    don't-look bits on this iteration's tours.

    ``neighbours``: length of each city's search list (its nearest cities; ACOTSP uses 20).
    ``apply_to``: ``"all"`` tours (ACOTSP's practice) or only the iteration's ``"best"``.
    ``confirm``: end each search with sweeps over every city until one finds nothing, so
    that each tour is 3-opt optimal over the lists (see `three_opt`); off, the search stops
    when every don't-look bit is set, as ACOTSP's does.
    """

    name = "three-opt"
    summary = "3-opt local search (2-opt, Or-opt, pure 3-opt) with neighbour lists, don't-look bits"
    source = "Lin 1965; Lin & Kernighan 1973 (gain criterion); Bentley 1992; ACOTSP three_opt_first"

    confirm: bool = attrs.field(
        default=True, validator=flag, metadata={"range": Choice((False, True))}
    )

    @acokit.hookimpl
    def acokit_post_walk(self, colony, walks):
        self.moves += three_opt_all(
            walks.routes, self.searched(colony, walks), colony.problem.dist, self._nn,
            self.confirm, colony.stop,
        )  # fmt: skip


PLUGINS = [ThreeOpt]


def _mmas_3opt() -> dict:
    """``mmas-2opt`` (ACOTSP's MMAS settings with local search) with this search instead,
    ending, like ACOTSP's, when every don't-look bit is set: at equal time that leaves
    about twice the iterations of confirmed local optima (benchmarks/tsp_equal_time.py)."""
    mmas_2opt = next(v for v in TWO_OPT_VARIANTS if v["name"] == "mmas-2opt")
    named = ((p if isinstance(p, str) else p[0], p) for p in mmas_2opt["plugins"])
    plugins = [p for name, p in named if name != "two-opt"]
    return {
        "name": "mmas-3opt",
        "plugins": [*plugins, ("three-opt", {"confirm": False})],
        "description": "TSP: MAX-MIN Ant System with 3-opt on every tour (ACOTSP-style)",
        "source": mmas_2opt["source"],
    }


VARIANTS = [_mmas_3opt()]
