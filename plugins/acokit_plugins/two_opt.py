"""2-opt (and optionally Or-opt) local search on every tour of the iteration (TSP), as a
post-walk plugin.

First-improvement 2-opt with neighbour lists, fixed-radius search and don't-look bits, as in
ACOTSP's ``two_opt_first``: for a city ``c1`` and each tour neighbour ``x`` of it (successor
and predecessor), only cities ``c2`` nearer to ``c1`` than ``x`` are tried, nearest first;
a city whose search found nothing is skipped until one of its tour edges changes; passes
over the cities (in the order of the tour it started from) repeat until one finds nothing.
ACOTSP stops there; sweeps with every bit cleared may follow until one finds nothing, since bits alone can
miss a move whose cities kept their own tour edges (the plugin's ``confirm``: on the
iteration's best tour by default, on every tour, or on none as in ACOTSP). A segment
reversal flips the shorter side of the tour. Only strictly improving moves are
applied, so a tour never gets longer and stays a permutation. The search ends because
every applied move shortens the tour by a whole number (TSPLIB distances are whole numbers
small enough that sums of them are exact, see `acokit.tsp.tsplib`); distances that are not
finite are refused.
"""

from typing import Any

import attrs
import numpy as np
from numba import njit

import acokit
from acokit.ranges import Choice, Int
from acokit.tsp.kernels import candidate_lists, tour_lengths
from acokit.tsp.tsplib import EXACT_LIMIT
from acokit.validators import flag, one_of, positive_int

_GAIN_EPS = 1e-9


@njit(cache=True, nogil=True, inline="always")
def _city(c):
    """A city id as an unsigned number: numba then indexes with it without the check for
    negative indices (a third of the 2-opt kernel's time)."""
    return np.uint32(c)


@njit(cache=True, nogil=True, inline="always")
def _step(i, direction, n):
    """Tour position ``i + direction`` (direction 1 or -1), wrapped into ``0..n-1``."""
    i += direction
    return 0 if i == n else (n - 1 if i < 0 else i)


@njit(cache=True, nogil=True)
def _reverse(tour, pos, i, j):
    """Reverse tour positions i..j (cyclic, inclusive), or the complement if shorter."""
    n = tour.size
    length = (j - i) % n + 1
    if 2 * length > n:
        i, j = (j + 1) % n, (i - 1) % n
        length = n - length
    for _ in range(length // 2):
        ca, cb = _city(tour[i]), _city(tour[j])
        tour[i], tour[j] = cb, ca
        pos[cb], pos[ca] = i, j
        i = i + 1 if i + 1 < n else 0
        j = j - 1 if j > 0 else n - 1


@njit(cache=True, nogil=True)
def _two_opt_sweep(tour, pos, dist, nn, dlb):
    """Passes over the cities in tour order, each city's first improving 2-opt move applied,
    until every don't-look bit is set; moves applied.

    One loop, not a function per city as in Or-opt and 3-opt: this is the search that runs
    most, and numba compiles the loop with the move inlined into faster code.
    """
    n, k = tour.size, nn.shape[1]
    order = tour.copy()
    moves = 0
    improved = True
    while improved:
        improved = False
        for c in order:
            c1 = _city(c)
            if dlb[c1]:
                continue
            found = False
            for direction in (1, -1):  # successor, then predecessor of c1
                x = _city(tour[_step(pos[c1], direction, n)])
                radius = dist[c1, x]
                for h in range(k):
                    c2 = _city(nn[c1, h])
                    d12 = dist[c1, c2]
                    if d12 >= radius:
                        break
                    y = _city(tour[_step(pos[c2], direction, n)])
                    if c2 == x or y == c1:
                        continue
                    if radius + dist[c2, y] - d12 - dist[x, y] > _GAIN_EPS:
                        if direction == 1:  # c1 x ... c2 y  ->  c1 c2 ... x y
                            _reverse(tour, pos, pos[x], pos[c2])
                        else:  # y c2 ... x c1  ->  y x ... c2 c1
                            _reverse(tour, pos, pos[c2], pos[x])
                        dlb[c1] = dlb[c2] = dlb[x] = dlb[y] = False
                        found = True
                        break
                if found:
                    break
            if found:
                moves += 1
                improved = True
            else:
                dlb[c1] = True
    return moves


TWO_OPT, OR_OPT = 0, 1


@njit(cache=True, nogil=True)
def two_opt(tour, dist, nn, confirm=True):
    """Improve one closed tour in place until no 2-opt move over ``nn`` gains.

    Don't-look bits alone can miss a move whose cities kept their own tour edges, so sweeps
    repeat, each with cleared bits, until one finds nothing: the result is 2-opt optimal
    with respect to the neighbour lists (plainly 2-opt optimal when they hold all cities).
    Without ``confirm`` the search stops, as ACOTSP's does, after the first sweep: when a
    pass finds no move from any city whose bit is clear (about 0.7 times the time).

    Args:
        tour: (n,) int32 permutation of the cities, changed in place.
        dist: (n, n) float64 symmetric distances; nn: (n, k) int32 neighbour lists,
            nearest first.
        confirm: repeat with cleared bits until a sweep finds nothing (the default).

    Returns:
        the number of moves applied.
    """
    return _local_search(tour, dist, nn, TWO_OPT, confirm)


@njit(cache=True, nogil=True)
def or_opt(tour, dist, nn):
    """Improve one closed tour in place by Or-opt moves until none over ``nn`` gains.

    A move takes a segment of 1 to 3 consecutive cities out and puts it back, in either
    orientation, between two neighbouring cities elsewhere, one of which is in the list
    ``nn`` of a segment end that the segment then touches. Only cities nearer to that end
    than the removal gain are tried (the gain criterion), nearest first. Sweeps repeat with
    cleared don't-look bits until one finds nothing, so no such move is left. Arguments and
    return as `two_opt`.
    """
    return _local_search(tour, dist, nn, OR_OPT, True)


@njit(cache=True, nogil=True)
def _local_search(tour, dist, nn, kind, confirm):
    n = tour.size
    pos = np.empty(n, dtype=np.int64)
    for i in range(n):
        pos[tour[i]] = i
    dlb = np.zeros(n, dtype=np.bool_)
    moves = 0
    while True:
        if kind == TWO_OPT:
            found = _two_opt_sweep(tour, pos, dist, nn, dlb)
        else:
            found = _or_opt_sweep(tour, pos, dist, nn, dlb)
        moves += found
        if found == 0 or not confirm:
            return moves
        dlb[:] = False


@njit(cache=True, nogil=True)
def _or_opt_sweep(tour, pos, dist, nn, dlb):
    """Visit cities in tour order until every don't-look bit is set; Or-opt moves applied.

    three_opt's `_sweep` is this loop with another move. They are not one function taking
    the move as an argument because numba never caches such a function (it compiles again
    in every process: a cold start for every solve)."""
    order = tour.copy()
    moves = 0
    improved = True
    while improved:
        improved = False
        for c1 in order:
            if dlb[c1]:
                continue
            if _or_move_city(tour, pos, dist, nn, c1, dlb):
                moves += 1
                improved = True
            else:
                dlb[c1] = True
    return moves


@njit(cache=True, nogil=True)
def _exchange(tour, pos, a, b, c, d):
    """2-opt move on tour edges {a, b}, {c, d} met as a -> b ... c -> d in one direction of
    the tour: they become {a, c}, {b, d}."""
    if tour[(pos[a] + 1) % tour.size] == b:
        _reverse(tour, pos, pos[b], pos[c])
    else:  # the array runs the other way: d -> c ... b -> a
        _reverse(tour, pos, pos[c], pos[b])


@njit(cache=True, nogil=True)
def move_segment(tour, pos, first, last, c, d, reverse):
    """Move the segment ``first .. last`` (tour order) between tour neighbours ``c -> d``.

    Three 2-opt exchanges: p S nx .. c d  ->  p c .. nx S' d  ->  p nx .. c S' d, then
    S' -> S unless ``reverse`` (S' = the segment reversed, ``c`` next to ``last``).
    ``c`` and ``d`` must lie outside the segment, with ``d`` after ``c`` in tour order.
    """
    n = tour.size
    p = tour[(pos[first] - 1) % n]
    nx = tour[(pos[last] + 1) % n]
    _exchange(tour, pos, p, first, c, d)
    _exchange(tour, pos, p, c, nx, last)
    if not reverse:
        _exchange(tour, pos, c, last, first, d)


@njit(cache=True, nogil=True)
def _or_move_city(tour, pos, dist, nn, c1, dlb):
    """Apply the first improving Or-opt move of a segment starting at ``c1``."""
    n = tour.size
    for length in range(1, min(3, n - 3) + 1):
        first, last = c1, tour[(pos[c1] + length - 1) % n]
        p, nx = tour[(pos[first] - 1) % n], tour[(pos[last] + 1) % n]
        removal = dist[p, first] + dist[last, nx] - dist[p, nx]
        if removal <= _GAIN_EPS:
            continue
        for end in range(2):
            x = first if end == 0 else last  # the segment end that touches the candidate
            for h in range(nn.shape[1]):
                c2 = nn[x, h]
                if dist[x, c2] >= removal:
                    break
                if (pos[c2] - pos[first]) % n < length:
                    continue  # inside the segment
                for side in range(2):  # c2 before the segment end x, or after it
                    c = c2 if side == 0 else tour[(pos[c2] - 1) % n]
                    d = tour[(pos[c] + 1) % n]
                    if c == p or c == last or d == first:
                        continue
                    a, b = (first, last) if (end == 0) == (side == 0) else (last, first)
                    add = dist[c, a] + dist[b, d] - dist[c, d]  # c - a .. b - d
                    if removal - add > _GAIN_EPS:
                        move_segment(tour, pos, first, last, c, d, a == last)
                        dlb[p] = dlb[nx] = dlb[first] = dlb[last] = dlb[c] = dlb[d] = False
                        return True
    return False


@njit(cache=True, nogil=True)
def local_search(tour, dist, nn, with_or_opt, confirm=True):
    """2-opt, then (``with_or_opt``) Or-opt and 2-opt again until Or-opt finds nothing;
    ``confirm`` as in `two_opt`."""
    moves = two_opt(tour, dist, nn, confirm)
    while with_or_opt:
        found = or_opt(tour, dist, nn)
        if found == 0:
            break
        moves += found + two_opt(tour, dist, nn, confirm)
    return moves


@njit(cache=True, nogil=True)
def local_search_all(routes, which, dist, nn, with_or_opt, confirm, stop):
    """`local_search` on every row ``which`` of ``routes`` (M, n); moves applied. Stops
    before the next tour once ``stop[0]`` is set (`acokit.Colony.stop`: the time limit)."""
    moves = 0
    for a in which:
        if stop[0] != 0:
            break
        moves += local_search(routes[a], dist, nn, with_or_opt, confirm)
    return moves


@attrs.define(kw_only=True)
class LocalSearch(acokit.Plugin):
    """What the TSP's local search plugins share (not registered): the neighbour lists and
    which of the iteration's tours are searched.

    ``neighbours``: length of each city's search list (its nearest cities; ACOTSP uses 20).
    ``apply_to``: ``"all"`` tours (ACOTSP's practice) or only the iteration's ``"best"``.
    """

    problems = frozenset({"tsp"})

    neighbours: int = attrs.field(
        default=20, validator=positive_int, metadata={"range": Int(5, 40)}
    )
    apply_to: str = attrs.field(default="all", validator=one_of("all", "best"))
    moves: int = attrs.field(default=0, init=False)
    _nn: np.ndarray = attrs.field(factory=lambda: np.empty((0, 0), dtype=np.int32), init=False)

    @acokit.hookimpl
    def acokit_initialize(self, colony):
        dist = colony.problem.dist
        if not (np.isfinite(dist).all() and dist.max() * dist.shape[0] < EXACT_LIMIT):
            raise acokit.ConfigError(  # rounded gains could undo each other and never stop
                f"{self.name} needs finite distances with n x max below 2^53: max {dist.max():g}"
            )
        k = min(self.neighbours, dist.shape[0] - 1)
        held = colony.problem.neighbors  # the same lists when as long: reuse, don't sort again
        enough = held.shape[1] >= k and held.dtype == np.int32
        self._nn = np.ascontiguousarray(held[:, :k]) if enough else candidate_lists(dist, k)

    def searched(self, colony, walks) -> np.ndarray:
        """The tours to search: every complete one, or the shortest (``apply_to``)."""
        which = np.flatnonzero(walks.success)
        if self.apply_to == "best" and which.size:
            best = np.argmin(tour_lengths(walks.routes[which], colony.problem.dist))
            which = which[best : best + 1]
        return which


@attrs.define(kw_only=True)
class TwoOpt(LocalSearch):
    """2-opt local search with neighbour lists and don't-look bits on this iteration's tours.

    ``neighbours``: length of each city's search list (its nearest cities; ACOTSP uses 20).
    ``apply_to``: ``"all"`` tours (ACOTSP's practice) or only the iteration's ``"best"``.
    ``or_opt``: also move segments of 1-3 cities (Or-opt), alternating with 2-opt.
    ``confirm``: which tours' searches end with sweeps of cleared don't-look bits until one
    finds nothing (2-opt optimal over the lists): the iteration's ``"best"`` (after every
    tour's search; the tour MMAS deposits with, so MMAS keeps the quality of "all" for a
    thirtieth of the cost), ``"all"`` (an MMAS solve 8-19 % longer than with "none") or
    ``"none"`` (ACOTSP's rule).
    """

    name = "two-opt"
    summary = "2-opt (+ optional Or-opt) local search with neighbour lists, don't-look bits"
    source = (
        "Croes 1958; Or 1976; Bentley 1992 (neighbour lists, don't-look bits); ACOTSP two_opt_first"
    )

    or_opt: bool = attrs.field(
        default=False, validator=flag, metadata={"range": Choice((False, True))}
    )
    confirm: str = attrs.field(default="best", validator=one_of("best", "all", "none"))

    @acokit.hookimpl
    def acokit_post_walk(self, colony, walks):
        which = self.searched(colony, walks)
        dist = colony.problem.dist
        every = self.confirm == "all"
        self.moves += local_search_all(walks.routes, which, dist, self._nn, self.or_opt, every,
                                      colony.stop)  # fmt: skip
        if self.confirm == "best" and which.size:
            best = which[np.argmin(tour_lengths(walks.routes[which], dist))]
            self.moves += local_search(walks.routes[best], dist, self._nn, self.or_opt, True)


PLUGINS = [TwoOpt]

_TSP_SOURCE = "Stuetzle & Hoos 2000; Dorigo & Gambardella 1997; ACOTSP (with local search)"
#: ACOTSP's settings with local search where they differ from the grid defaults (beta = 2;
#: MMAS: rho = 0.2, u_gb schedule 25-5-3-2-1; ACS: q0 = 0.98, rho = 0.1), every parameter
#: that must agree between plugins (Q, rho) spelt out.
_Q = 2.0
VARIANTS: list[dict[str, Any]] = [
    {
        "name": "mmas-2opt",
        "plugins": [
            ("length-estimate-init", {"Q": _Q, "rho": 0.2, "form": "rho"}),
            "edge-heuristic",
            ("random-proportional", {"beta": 2.0}),
            ("evaporation", {"rho": 0.2}),
            ("mmas-deposit", {"schedule": "ls"}),
            ("inverse-length", {"Q": _Q}),
            ("mmas-bounds", {"Q": _Q, "rho": 0.2}),
            "two-opt",
        ],
        "description": "TSP: MAX-MIN Ant System with 2-opt on every tour (ACOTSP-style)",
        "source": _TSP_SOURCE,
    },
    {
        "name": "acs-2opt",
        "plugins": [
            ("length-estimate-init", {"Q": _Q, "form": "n"}),
            "edge-heuristic",
            ("pseudo-random-proportional", {"q0": 0.98, "xi": 0.1, "beta": 2.0}),
            ("acs-global-update", {"rho": 0.1}),
            ("inverse-length", {"Q": _Q}),
            "two-opt",
        ],
        "description": "TSP: Ant Colony System with 2-opt on every tour (ACOTSP-style)",
        "source": _TSP_SOURCE,
    },
    {
        "name": "as-2opt",
        "plugins": [
            ("length-estimate-init", {"Q": _Q, "rho": 0.5, "form": "rho"}),
            "edge-heuristic",
            ("random-proportional", {"beta": 2.0}),
            ("evaporation", {"rho": 0.5}),
            "all-ants",
            ("inverse-length", {"Q": _Q}),
            "two-opt",
        ],
        "description": "TSP: Ant System (tau0 = Q/(rho L_nn), rho = 0.5) with 2-opt on every tour",
        "source": _TSP_SOURCE,
    },
]
