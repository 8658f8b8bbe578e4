"""2-opt local search on every tour of the iteration (TSP), as a post-walk plugin.

First-improvement 2-opt with neighbour lists, fixed-radius search and don't-look bits, as in
ACOTSP's ``two_opt_first``: for a city ``c1`` and each tour neighbour ``x`` of it (successor
and predecessor), only cities ``c2`` nearer to ``c1`` than ``x`` are tried, nearest first;
a city whose search found nothing is skipped until one of its tour edges changes, and a
final sweep with all bits cleared confirms that no move is left. A segment reversal flips
the shorter side of the tour. Only strictly improving moves are applied, so a tour never
gets longer and stays a permutation.
"""

import attrs
import numpy as np
from numba import njit

import acokit
from acokit.plugin import one_of, positive_int
from acokit.tsp.kernels import candidate_lists, tour_lengths

_GAIN_EPS = 1e-9


@njit(cache=True, nogil=True)
def _reverse(tour, pos, i, j):
    """Reverse tour positions i..j (cyclic, inclusive), or the complement if shorter."""
    n = tour.size
    length = (j - i) % n + 1
    if 2 * length > n:
        i, j = (j + 1) % n, (i - 1) % n
        length = n - length
    for t in range(length // 2):
        a = (i + t) % n
        b = (j - t) % n
        ca, cb = tour[a], tour[b]
        tour[a], tour[b] = cb, ca
        pos[cb], pos[ca] = a, b


@njit(cache=True, nogil=True)
def _improve_city(tour, pos, dist, nn, c1, dlb):
    """Apply the first improving 2-opt move around ``c1``; True if one was found."""
    n = tour.size
    for direction in (1, -1):
        x = tour[(pos[c1] + direction) % n]  # successor, then predecessor of c1
        radius = dist[c1, x]
        for h in range(nn.shape[1]):
            c2 = nn[c1, h]
            d12 = dist[c1, c2]
            if d12 >= radius:
                break
            y = tour[(pos[c2] + direction) % n]
            if c2 == x or y == c1:
                continue
            gain = radius + dist[c2, y] - d12 - dist[x, y]
            if gain > _GAIN_EPS:
                if direction == 1:  # c1 x ... c2 y  ->  c1 c2 ... x y
                    _reverse(tour, pos, pos[x], pos[c2])
                else:  # y c2 ... x c1  ->  y x ... c2 c1
                    _reverse(tour, pos, pos[c2], pos[x])
                dlb[c1] = dlb[c2] = dlb[x] = dlb[y] = False
                return True
    return False


@njit(cache=True, nogil=True)
def two_opt(tour, dist, nn):
    """Improve one closed tour in place until no 2-opt move over ``nn`` gains.

    Don't-look bits alone can miss a move whose cities kept their own tour edges, so sweeps
    repeat, each with cleared bits, until one finds nothing: the result is 2-opt optimal
    with respect to the neighbour lists (plainly 2-opt optimal when they hold all cities).

    Args:
        tour: (n,) int32 permutation of the cities, changed in place.
        dist: (n, n) float64 symmetric distances; nn: (n, k) int32 neighbour lists,
            nearest first.

    Returns:
        the number of moves applied.
    """
    n = tour.size
    pos = np.empty(n, dtype=np.int64)
    for i in range(n):
        pos[tour[i]] = i
    dlb = np.zeros(n, dtype=np.bool_)
    moves = 0
    while True:
        dlb[:] = False
        found = _sweep(tour, pos, dist, nn, dlb)
        moves += found
        if found == 0:
            return moves


@njit(cache=True, nogil=True)
def _sweep(tour, pos, dist, nn, dlb):
    """Visit cities in tour order until every don't-look bit is set; moves applied."""
    order = tour.copy()
    moves = 0
    improved = True
    while improved:
        improved = False
        for c1 in order:
            if dlb[c1]:
                continue
            if _improve_city(tour, pos, dist, nn, c1, dlb):
                moves += 1
                improved = True
            else:
                dlb[c1] = True
    return moves


@njit(cache=True, nogil=True)
def two_opt_all(routes, which, dist, nn):
    """2-opt every row ``which`` of ``routes`` (M, n) in place; total moves applied."""
    moves = 0
    for a in which:
        moves += two_opt(routes[a], dist, nn)
    return moves


@attrs.define(kw_only=True)
class TwoOpt(acokit.Plugin):
    """2-opt local search with neighbour lists and don't-look bits on this iteration's tours.

    ``neighbours``: length of each city's search list (its nearest cities; ACOTSP uses 20).
    ``apply_to``: ``"all"`` tours (ACOTSP's practice) or only the iteration's ``"best"``.
    """

    name = "two-opt"
    problems = frozenset({"tsp"})
    summary = "2-opt local search (neighbour lists, don't-look bits) on the tours"
    source = "Croes 1958; Bentley 1992 (neighbour lists, don't-look bits); ACOTSP two_opt_first"

    neighbours: int = attrs.field(default=20, validator=positive_int)
    apply_to: str = attrs.field(default="all", validator=one_of("all", "best"))
    moves: int = attrs.field(default=0, init=False)
    _nn: np.ndarray = attrs.field(factory=lambda: np.empty((0, 0), dtype=np.int32), init=False)

    @acokit.hookimpl
    def acokit_initialize(self, colony):
        dist = colony.problem.dist
        self._nn = candidate_lists(dist, min(self.neighbours, dist.shape[0] - 1))

    @acokit.hookimpl
    def acokit_post_walk(self, colony, walks):
        which = np.flatnonzero(walks.success)
        if self.apply_to == "best" and which.size:
            best = np.argmin(tour_lengths(walks.routes[which], colony.problem.dist))
            which = which[best : best + 1]
        self.moves += two_opt_all(walks.routes, which, colony.problem.dist, self._nn)


PLUGINS = [TwoOpt]

_TSP_SOURCE = "Stuetzle & Hoos 2000; Dorigo & Gambardella 1997; ACOTSP (with local search)"
#: ACOTSP's settings with local search where they differ from the grid defaults (beta = 2;
#: MMAS: rho = 0.2, u_gb schedule 25-5-3-2-1; ACS: q0 = 0.98, rho = 0.1), every parameter
#: that must agree between plugins (Q, rho) spelt out.
_Q = 2.0
VARIANTS = [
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
