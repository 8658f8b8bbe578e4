"""The engine's two contracts: what it needs from a problem (grid path planning, TSP, ...),
and what a problem and the plugins' hooks see of the running colony.

Both are protocols, so that the problems and the hook specifications name no engine class:
[`Colony`][acokit.Colony] is the one `ColonyView` the engine hands them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

if TYPE_CHECKING:
    from acokit.catalogue import Registry
    from acokit.construction import WalkPart
    from acokit.plugin import Plugin
    from acokit.variant import Variant
    from acokit.walks import Solution, Walks


class Problem(Protocol):
    """A problem on which ants walk over numbered candidate moves (slots).

    Attributes:
        kind: the problem's kind, ``"grid"`` ([`GridProblem`][acokit.GridProblem]) or
            ``"tsp"`` ([`TSPProblem`][acokit.tsp.TSPProblem]) for the built-in ones; a new
            problem class names its own. A plugin lists the kinds it works on in
            [`Plugin.problems`][acokit.Plugin].
        n_nodes: number of nodes (grid cells, cities): the first dimension of every per-edge
            array.
        n_slots: candidate moves per node (8 on a grid, the candidate-list size on a TSP):
            the second dimension.
        neighbors: ``(n_nodes, n_slots)`` int32 target node of each move, -1 where none.
        costs: ``(n_nodes, n_slots)`` float64 cost of each move (inf where none).
    """

    kind: str
    n_nodes: int
    n_slots: int
    costs: np.ndarray

    @property
    def neighbors(self) -> np.ndarray:
        """``(n_nodes, n_slots)`` int32 target node of each move, -1 where none; read-only
        (a problem may share its tables)."""
        ...

    def construct(
        self, colony: ColonyView, parts: list[WalkPart], edge: np.ndarray | None, turn: np.ndarray
    ) -> Walks:
        """Build all ``colony.n_ants`` walks of one iteration: the problem's walk kernel
        composed with the step functions of ``parts`` (the construction rule's first), with
        the product of the edge factors (None: none) and of the turn factors.

        Args:
            colony: the colony (pheromone, heuristic, generator and stop flag).
            parts: the construction rule first, then any walk extensions.
            edge: ``(N, S)`` float64 product of the edge factors, or None.
            turn: ``(S + 1, S)`` float64 product of the turn factors.

        Returns:
            The iteration's walks, not yet measured.
        """
        ...

    def illegal_route(self, walks: Walks) -> tuple[int, str] | None:
        """The first successful walk that is not a legal solution and why, or None.

        Args:
            walks: the iteration's walks.

        Returns:
            ``(ant, reason)`` of the first illegal walk, or None.
        """
        ...

    def measure(self, walks: Walks) -> None:
        """Set ``walks.lengths`` and ``walks.turns`` from the routes.

        Args:
            walks: the walks to measure, in place.
        """
        ...

    def edges_of(self, route: np.ndarray) -> np.ndarray:
        """Flat indices into ``tau`` of the edges a route deposits on.

        Args:
            route: node ids.

        Returns:
            Indices into the flat ``(N, S)`` pheromone.
        """
        ...

    def describe(self, route: np.ndarray) -> Any:
        """The route in the user's terms (list of ``[x, y]`` points, city tour, ...).

        Args:
            route: node ids.

        Returns:
            What ``Result.path`` shows.
        """
        ...


class ColonyView(Protocol):
    """The running colony as a problem and the hooks see it: the fields of
    [`Colony`][acokit.Colony], which documents each."""

    problem: Problem
    variant: Variant
    n_ants: int
    n_iterations: int
    rng: np.random.Generator
    plugins: dict[str, Plugin]
    hooks: Any
    tau: np.ndarray
    eta: np.ndarray
    iteration: int
    best: Solution | None
    iteration_best: Solution | None
    best_iteration: int
    steps: int
    registry: Registry | None
    stop: np.ndarray


# Optional, used when a problem has them:
#   edges_of_routes(routes: list[np.ndarray]) -> (edges, counts): the edges of many routes in
#       one call (flat indices, concatenated) and how many belong to each; faster deposits.
#   edges_of_nodes(nodes, starts, ends) -> (edges, counts): the same for routes held in one
#       array, route i = nodes[starts[i]:ends[i]]; deposits of a Selection's walks read the
#       rows of walks.routes through it without slicing them apart.
#   warm_up() -> None: load compiled kernels; called before a run's clock starts.
#   length_estimate() -> (length, moves): a quick estimate of a solution (e.g. a nearest-
#       neighbour tour) for length-based initial pheromone (MMAS, ACS).
