"""The symmetric travelling salesman problem on the generic colony engine.

Nodes are cities (0-based; TSPLIB city ``i + 1`` is node ``i``). Slot ``s`` of city ``i`` is
its ``s``-th nearest other city (a candidate list of ``k`` cities, 20 by default), so
pheromone, heuristic and every per-edge array of a plugin have shape ``(n, k)`` and
construction costs ``O(k)`` per step, not ``O(n)``.

Edges outside the candidate lists carry no pheromone: an ant whose candidates are all
visited moves to the nearest unvisited city (ACOTSP's fallback, which here ignores
pheromone), and a deposit on such an edge is dropped. A route is a permutation of the
``n`` cities; the closing edge back to the first city is implied.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from acokit.construction import compose
from acokit.errors import ConfigError
from acokit.sampling import rng_pointers
from acokit.tsp import kernels
from acokit.tsp.kernels import (
    candidate_lists,
    first_non_tour,
    nearest_neighbour_tour,
    reverse_slots,
    tour_edges,
    tour_lengths,
)
from acokit.tsp.tsplib import EDGE_WEIGHT_TYPES, Instance, read_tsp, tour_length
from acokit.walks import Walks

if TYPE_CHECKING:
    from acokit.construction import WalkPart
    from acokit.problem import ColonyView

DEFAULT_CANDIDATES = 20


class TSPProblem:
    """Visit every city once and return to the first, at least total distance.

    Args:
        instance: a TSPLIB instance, or the path of a ``.tsp`` file to read.
        candidates: the length of each city's candidate list (nearest cities first); at
            most ``n - 1`` are kept.

    Attributes:
        instance (Instance): the TSPLIB instance.
        name (str): the instance's name.
        n_nodes (int): ``n``, the number of cities.
        n_slots (int): ``k``, the candidate slots per city.
        dist (numpy.ndarray): ``(n, n)`` float64 distances.
        neighbors (numpy.ndarray): ``(n, k)`` int32 candidate cities, nearest first.
        costs (numpy.ndarray): ``(n, k)`` float64 distances to the candidates.
        reverse (numpy.ndarray): ``(n, k)`` int32 slot of ``i`` in the list of
            ``neighbors[i, s]`` (-1 if absent), for symmetric pheromone updates.

    Raises:
        ConfigError: ``candidates`` is not a whole number >= 1.
        MapError: the file cannot be read as a symmetric TSPLIB instance.
    """

    kind = "tsp"
    #: The ``ctx`` its tour kernel offers step functions (`acokit.tsp.kernels.TourWalk`).
    walk_context = kernels.CONTEXT

    def __init__(self, instance: Instance | str | Path, candidates: int = DEFAULT_CANDIDATES):
        if isinstance(instance, str | Path):
            instance = read_tsp(instance)
        if isinstance(candidates, bool) or not isinstance(candidates, int) or candidates < 1:
            raise ConfigError(f"'candidates' must be a whole number >= 1: {candidates!r}")
        self.instance = instance
        self.name = instance.name
        self.n_nodes = instance.n
        self.n_slots = min(candidates, self.n_nodes - 1)
        self.dist = np.ascontiguousarray(instance.distances())
        self.neighbors = candidate_lists(self.dist, self.n_slots)
        self.costs = np.take_along_axis(self.dist, self.neighbors.astype(np.int64), axis=1)
        self.reverse = reverse_slots(self.neighbors)
        self._turn = np.ones((self.n_slots + 1, self.n_slots))

    @classmethod
    def from_coords(
        cls, coords: np.ndarray, edge_weight_type: str = "EUC_2D", **kwargs
    ) -> TSPProblem:
        """A problem from ``(n, 2)`` coordinates under a TSPLIB distance rule.

        Args:
            coords: ``(n, 2)`` finite coordinates, ``n >= 3``.
            edge_weight_type: the TSPLIB distance rule (one of `EDGE_WEIGHT_TYPES`).
            **kwargs: passed on to the constructor (``candidates``).

        Returns:
            The problem, named ``"coords"``.

        Raises:
            ConfigError: ``coords`` is not ``(n, 2)`` finite numbers with ``n >= 3``, or the rule
                is unknown.
        """
        coords = np.asarray(coords, dtype=np.float64)
        if coords.ndim != 2 or coords.shape[1] != 2 or coords.shape[0] < 3:
            raise ConfigError(f"coords must have shape (n, 2) with n >= 3: {coords.shape}")
        if not np.isfinite(coords).all():
            raise ConfigError("coords must be finite numbers")
        if edge_weight_type not in EDGE_WEIGHT_TYPES:
            raise ConfigError(
                f"edge_weight_type must be one of {', '.join(EDGE_WEIGHT_TYPES)}: "
                f"{edge_weight_type!r}"
            )
        return cls(Instance("coords", edge_weight_type, coords), **kwargs)

    def construct(
        self, colony: ColonyView, parts: list[WalkPart], edge: np.ndarray | None, turn: np.ndarray
    ) -> Walks:
        """All ``colony.n_ants`` tours of one iteration: the tour kernel composed with the
        step functions of ``parts``; ``turn`` factors do not apply (tours have no heading).

        Args:
            colony: the colony (pheromone, heuristic, generator and stop flag).
            parts: the construction rule first, then any walk extensions.
            edge: ``(n, k)`` float64 factors on the heuristic, or None.
            turn: ignored.

        Returns:
            The iteration's tours, not yet measured.
        """
        beta = parts[0].beta
        eta_beta = colony.eta if beta == 1 else colony.eta**beta
        if edge is not None:
            eta_beta = eta_beta * edge
        m = colony.n_ants
        routes, state = compose.walk(
            kernels, parts, m, self.neighbors, self.reverse, self.dist, colony.tau, colony.eta,
            np.ascontiguousarray(eta_beta), self._turn, m, rng_pointers(colony.rng), colony.stop,
        )  # fmt: skip
        sizes = np.full(m, self.n_nodes, dtype=np.int32)
        return Walks(routes, sizes, np.ones(m, dtype=bool), steps=m * (self.n_nodes - 1),
                     ant_state=state)  # fmt: skip

    def illegal_route(self, walks: Walks) -> tuple[int, str] | None:
        """The first route that is not a tour of every city once, and why; or None.

        Args:
            walks: the iteration's walks.

        Returns:
            ``(ant, reason)`` of the first bad route, or None when every route is a tour.
        """
        k, city = first_non_tour(walks.routes, walks.sizes)
        if k < 0:
            return None
        if city == -1:
            return k, f"it has {walks.sizes[k]} cities, not {self.n_nodes}"
        return k, f"it visits node {city} twice or it is not a city"

    def measure(self, walks: Walks) -> None:
        """Closed-tour lengths; a tour has no turns (0).

        Args:
            walks: the walks to measure; their ``lengths`` and ``turns`` are set in place.
        """
        walks.lengths = tour_lengths(walks.routes, self.dist)
        walks.turns = np.zeros(walks.routes.shape[0], dtype=np.int64)

    def edges_of(self, route: np.ndarray) -> np.ndarray:
        """Flat indices of both directions of each tour edge that is a candidate edge.

        Args:
            route: a tour, 0-based city ids.

        Returns:
            Indices into the flat ``(n, k)`` pheromone.
        """
        return self.edges_of_routes([route])[0]

    def edges_of_routes(self, routes: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """[`edges_of`][acokit.tsp.problem.TSPProblem.edges_of] of several tours in one call.

        Args:
            routes: tours of ``n`` cities each.

        Returns:
            All indices, tour after tour, and the count of each tour's.
        """
        stacked = np.ascontiguousarray(np.stack(routes), dtype=np.int32)
        return tour_edges(stacked, self.neighbors)

    def describe(self, route: np.ndarray) -> list[int]:
        """The tour as TSPLIB city ids (1-based), rotated to start at city 1.

        Args:
            route: a tour, 0-based city ids.

        Returns:
            City ids from city 1 (empty for an empty route).
        """
        route = np.asarray(route, dtype=np.int64)
        if route.size == 0:
            return []
        first = int(np.flatnonzero(route == 0)[0]) if (route == 0).any() else 0
        return (np.roll(route, -first) + 1).tolist()

    def is_legal(self, route: np.ndarray) -> bool:
        """True when the route visits every city exactly once.

        Args:
            route: 0-based city ids.

        Returns:
            Whether it is a permutation of every city.
        """
        route = np.asarray(route)
        return route.size == self.n_nodes and np.array_equal(
            np.sort(route), np.arange(self.n_nodes)
        )

    def route_length(self, route: np.ndarray) -> float:
        """Closed-tour length of a route (0-based city ids).

        Args:
            route: 0-based city ids.

        Returns:
            The length, including the edge back to the first city.
        """
        return tour_length(route, self.dist)

    def nearest_neighbour_length(self, start: int = 0) -> float:
        """Length of the greedy nearest-neighbour tour from ``start`` (ACO's ``L_nn``).

        Args:
            start: the first city, 0-based.

        Returns:
            The closed tour's length.
        """
        return self.route_length(nearest_neighbour_tour(self.dist, start))

    def length_estimate(self) -> tuple[float, int]:
        """``(L_nn, n)``: the nearest-neighbour tour from city 1 and its number of moves,
        what ACOTSP scales tau0 and MMAS's first tau_max by.

        Returns:
            The tour's length and ``n``.
        """
        return self.nearest_neighbour_length(0), self.n_nodes
