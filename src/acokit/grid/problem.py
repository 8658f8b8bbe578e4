"""Grid path planning on an 8-connected map: the problem the ants of PFACO solve."""

from __future__ import annotations

import threading
from collections import OrderedDict
from itertools import accumulate
from typing import TYPE_CHECKING, Any

import numpy as np

from acokit.construction import compose
from acokit.construction.parts import WalkPart
from acokit.errors import ConfigError
from acokit.grid import walk as grid_walk
from acokit.grid.maps import Grid
from acokit.grid.walk import (
    DIRS,
    SLOT_COSTS,
    SLOT_OF,
    first_illegal_step,
    legal_bits,
    measure_routes,
    route_edges,
    step_table,
)
from acokit.kernels import deposit
from acokit.sampling import rng_pointers
from acokit.walks import Walks

if TYPE_CHECKING:
    from acokit.problem import ColonyView

#: Diagonal rules: "strict" needs both orthogonal side cells free (Moving AI), "one-side"
#: at least one, "any" none.
CORNER_POLICIES = ("strict", "one-side", "any")
_DX = np.ascontiguousarray(DIRS[:, 0], dtype=np.int64)


class GridProblem:
    """Move from ``start`` to ``goal`` on ``grid`` with 8 moves (cost 1 or sqrt(2)).

    Nodes are cells, numbered ``y * width + x`` (blocked cells included, never entered);
    slot k is the move ``DIRS[k]``.

    Args:
        grid: the map.
        start: the start cell ``(x, y)``, free.
        goal: the goal cell ``(x, y)``, free.
        corner: the diagonal rule (`CORNER_POLICIES`): ``"strict"`` needs both side cells
            free (Moving AI), ``"one-side"`` one, ``"any"`` none.

    Attributes:
        start_xy (tuple[int, int]): the start cell ``(x, y)``.
        goal_xy (tuple[int, int]): the goal cell ``(x, y)`` (heuristics aim at it).
        start (int): the start node.
        goal (int): the goal node.
        width (int): the grid's width.
        height (int): the grid's height.
        n_nodes (int): ``N = width * height``.
        n_free (int): the number of free cells.
        neighbors (numpy.ndarray): ``(N, 8)`` int32 target node of each slot, -1 where the
            move is illegal.
        moves (numpy.ndarray): ``(N,)`` uint8, the same as bits (bit k set where slot k is
            legal).
        costs (numpy.ndarray): ``(N, 8)`` float64 move lengths (1 or sqrt 2), inf where
            illegal.

    The three tables are read-only: they are derived once per map (problems of the same
    map and corner rule share them) and the walk kernel's ``moves`` must match ``neighbors``.

    Raises:
        ConfigError: an unknown ``corner``, or a point that is not two whole numbers.
        MapError: ``start`` or ``goal`` is off the map or blocked.
    """

    kind = "grid"
    n_slots = 8
    #: The ``ctx`` its walk kernel offers step functions (`acokit.grid.walk.GridWalk`).
    walk_context = grid_walk.CONTEXT

    def __init__(
        self,
        grid: Grid,
        start: tuple[int, int],
        goal: tuple[int, int],
        corner: str = "strict",
    ) -> None:
        if corner not in CORNER_POLICIES:
            raise ConfigError(f"'corner' must be one of {', '.join(CORNER_POLICIES)}: {corner!r}")
        start, goal = _point("start", start), _point("goal", goal)
        grid.check_point("start", start)
        grid.check_point("goal", goal)
        self.grid, self.corner = grid, corner
        self.start_xy, self.goal_xy = start, goal
        self.width, self.height = grid.width, grid.height
        self.n_nodes = grid.width * grid.height
        self.start = self.node(start)
        self.goal = self.node(goal)
        self._neighbors, self._moves, self.costs, self._steps, self.n_free = _tables(
            grid.free, corner
        )
        self._eta_cache: tuple | None = None
        self._mirror = np.full((self.n_nodes, 8), -1, dtype=np.int32)  # directed pheromone

    @property
    def neighbors(self) -> np.ndarray:
        return self._neighbors

    @property
    def moves(self) -> np.ndarray:
        return self._moves

    def node(self, point: tuple[int, int]) -> int:
        """The node id of a cell.

        Args:
            point: ``(x, y)``.

        Returns:
            ``y * width + x``.
        """
        return point[1] * self.width + point[0]

    def xy(self, nodes: np.ndarray) -> np.ndarray:
        """``(x, y)`` of node ids.

        Args:
            nodes: node ids, any shape.

        Returns:
            int, the shape of ``nodes`` plus an axis of 2: ``(n, 2)`` for ``(n,)``.
        """
        nodes = np.asarray(nodes)
        return np.stack([nodes % self.width, nodes // self.width], axis=-1)

    _warm = False

    def warm_up(self) -> None:
        """Load the grid's compiled kernels that every variant runs (measure, edges, deposit)
        once per process; the engine calls this before a run's clock starts, whether or not an
        ant of its throwaway warm-up iteration reaches the goal. The walk kernel is the
        variant's own, which that iteration compiles (compiling the standard walk here as
        well would lengthen the cold start of every variant that does not run it)."""
        if GridProblem._warm:
            return
        tau = np.ones((self.n_nodes, self.n_slots))
        routes = np.full((1, 1), self.start, dtype=np.int32)  # the walk kernel's output types
        sizes = np.ones(1, dtype=np.int32)
        success = np.zeros(1, dtype=np.bool_)
        measure_routes(routes, sizes, success, self.width, SLOT_OF, SLOT_COSTS)
        edges, _ = self.edges_of_routes([routes[0, : sizes[0]]])
        deposit(tau, edges, np.ones(edges.size))
        GridProblem._warm = True

    def construct(
        self, colony: ColonyView, parts: list[WalkPart], edge: np.ndarray | None, turn: np.ndarray
    ) -> Walks:
        """All ``colony.n_ants`` walks of one iteration: the grid's walk kernel composed
        with the step functions of ``parts`` (the construction rule's first).

        Args:
            colony: the colony (pheromone, heuristic, generator and stop flag).
            parts: the construction rule first, then any walk extensions.
            edge: ``(N, 8)`` float64 factors on the heuristic, or None.
            turn: ``(9, 8)`` float64 factor per (previous slot, next slot); row 8: no previous
                move.

        Returns:
            The iteration's walks, not yet measured.
        """
        eta_beta = self._eta_beta(colony.eta, parts[0].beta)
        if edge is not None:
            eta_beta = eta_beta * edge
        (routes, sizes, success, steps, dead_ends), state = self.walk(
            parts, colony.tau, colony.eta, eta_beta, turn, colony.n_ants, colony.rng, colony.stop
        )
        return Walks(routes, sizes, success, steps=int(steps), dead_ends=dead_ends, ant_state=state)

    def walk(self, parts, tau, eta, eta_beta, turn, n_ants, rng, stop=None):
        """One call of the composed walk kernel (`acokit.grid.walk.walk`); the kernel's
        outputs and the per-ant state. ``stop``: the kernel's (1,) uint8 flag that abandons
        the walk once set (`Colony.stop`).

        Args:
            parts: the construction rule first, then any walk extensions.
            tau: ``(N, 8)`` float64 pheromone.
            eta: ``(N, 8)`` float64 heuristic.
            eta_beta: ``(N, 8)`` float64 ``eta**beta`` times the edge factors.
            turn: ``(9, 8)`` float64 turn factors, or None for none.
            n_ants: the number of walks.
            rng: the numpy generator the walks draw from.
            stop: the stop flag, or None for one never set.

        Returns:
            The kernel's ``(routes, sizes, success, steps, dead_ends)`` and the per-ant state of
                the parts.

        Raises:
            ValueError: ``tau``, ``eta_beta`` or ``turn`` has another shape.
        """
        turn = np.ones((9, 8)) if turn is None else turn
        for name, array, shape in (("tau", tau, (self.n_nodes, 8)), ("eta_beta", eta_beta,
                                   (self.n_nodes, 8)), ("turn", turn, (9, 8))):  # fmt: skip
            if array.shape != shape:
                raise ValueError(f"{name} must have shape {shape}: {array.shape}")
        max_steps = parts[0].max_steps or 2 * self.n_free + 2
        return compose.walk(
            grid_walk, parts, n_ants, self.moves, self.neighbors, tau, eta,
            np.ascontiguousarray(eta_beta, dtype=np.float64), np.ascontiguousarray(turn),
            self._mirror, self.start, self.goal, n_ants, max_steps, self.n_free,
            rng_pointers(rng), np.zeros(1, np.uint8) if stop is None else stop, self.width,
        )  # fmt: skip

    def _eta_beta(self, eta: np.ndarray, beta: float) -> np.ndarray:
        """``eta**beta``, computed once per run and reused while ``eta`` and beta stay the same.

        The cache keeps a copy of ``eta`` and compares it each iteration, so a plugin that
        edits ``colony.eta`` in place (or replaces it) is still seen at once.
        """
        if beta == 1:
            return eta
        cached = self._eta_cache
        if (
            cached is not None
            and cached[0] is eta
            and cached[1] == beta
            and np.array_equal(cached[2], eta)
        ):
            return cached[3]
        powered = eta**beta
        self._eta_cache = (eta, beta, eta.copy(), powered)
        return powered

    def measure(self, walks: Walks) -> None:
        """Set ``walks.lengths`` (inf for failed walks) and ``walks.turns`` from the routes.

        Args:
            walks: the walks to measure, in place.
        """
        walks.lengths, walks.turns = measure_routes(
            walks.routes, walks.sizes, walks.success, self.width, SLOT_OF, SLOT_COSTS
        )

    def slots_of(self, route: np.ndarray) -> np.ndarray:
        """Slot of each move of a route (size - 1 entries).

        Args:
            route: node ids, start first.

        Returns:
            ``(size - 1,)`` slots.
        """
        xy = self.xy(route)
        d = np.diff(xy, axis=0)
        return SLOT_OF[d[:, 1] + 1, d[:, 0] + 1]

    def edges_of(self, route: np.ndarray) -> np.ndarray:
        """Flat indices into ``tau`` (``node * 8 + slot``) of the route's moves, in order.

        Args:
            route: node ids, start first.

        Returns:
            ``(size - 1,)`` flat indices.
        """
        return self.edges_of_routes([route])[0]

    def edges_of_routes(self, routes: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """The edges of many routes at once: ``(edges, counts)``.

        ``edges`` holds every route's [`edges_of`][acokit.grid.problem.GridProblem.edges_of] one
        after the other and ``counts`` how many belong to each route; one compiled call instead
        of one per route (the engine's deposit uses it when a problem offers it).

        Args:
            routes: node ids of each route.

        Returns:
            ``edges`` and ``counts``.
        """
        bounds = np.array([0, *accumulate([len(r) for r in routes])], dtype=np.int64)
        nodes = np.concatenate(routes) if routes else np.empty(0, dtype=np.int32)
        return self.edges_of_nodes(nodes, bounds[:-1], bounds[1:])

    def edges_of_nodes(
        self, nodes: np.ndarray, starts: np.ndarray, ends: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """[`edges_of_routes`][acokit.grid.problem.GridProblem.edges_of_routes] of routes held in
        one array: route ``i`` is ``nodes[starts[i] : ends[i]]``.

        Args:
            nodes: every route's nodes, one after the other.
            starts: where each route begins in ``nodes``.
            ends: where each route ends in ``nodes`` (exclusive).

        Returns:
            ``edges`` and ``counts``, as ``edges_of_routes``.
        """
        if nodes.dtype != np.int32 and nodes.dtype != np.int64:
            nodes = nodes.astype(np.int64)
        starts, ends = (np.ascontiguousarray(b, dtype=np.int64) for b in (starts, ends))
        return route_edges(nodes, starts, ends, self.width, self._steps, _DX, self.n_slots)

    def illegal_route(self, walks: Walks) -> tuple[int, str] | None:
        """The first successful walk (those deposit) that is not a chain of legal moves from
        start to goal, with why; None when every one is legal.

        Args:
            walks: the iteration's walks.

        Returns:
            ``(ant, reason)`` of the first illegal walk, or None.
        """
        k, i = first_illegal_step(walks.routes, walks.sizes, walks.success, self.moves,
                                  self.width, self.start, self.goal)  # fmt: skip
        if k < 0:
            return None
        route = walks.routes[k]
        if i == 0:
            return k, f"it starts at node {int(route[0])}, not at the start {self.start}"
        if i >= walks.sizes[k]:
            return k, f"it is marked successful but ends at node {int(route[walks.sizes[k] - 1])}"
        a, b = (tuple(int(v) for v in self.xy(n)) for n in route[i - 1 : i + 1])
        return k, f"step {i} from {a} to {b} is not a legal move"

    def describe(self, route: np.ndarray) -> list[list[int]]:
        """A route as ``[x, y]`` points (what ``Result.path`` shows).

        Args:
            route: node ids.

        Returns:
            One ``[x, y]`` per node.
        """
        return self.xy(route).tolist()

    def is_legal(self, route: np.ndarray) -> bool:
        """True when the route starts at start, ends at goal and every move is legal.

        Args:
            route: node ids.

        Returns:
            Whether the route is a chain of legal moves from start to goal.
        """
        route = np.asarray(route)
        if route.size == 0 or route[0] != self.start or route[-1] != self.goal:
            return False
        for a, b in zip(route[:-1], route[1:], strict=True):
            if b not in self.neighbors[a]:
                return False
        return True

    def route_length(self, route: np.ndarray) -> float:
        """Length of a route, summed move by move in order (as the engine measures walks,
        so that it equals ``Result.length`` bit for bit).

        Args:
            route: node ids, start first.

        Returns:
            The sum of its move lengths.
        """
        if len(route) < 2:
            return 0.0
        return float(np.cumsum(SLOT_COSTS[self.edges_of(route) % self.n_slots])[-1])

    def route_turns(self, route: np.ndarray) -> int:
        """The number of heading changes along a route (a diagonal after a straight move counts).

        Args:
            route: node ids, start first.

        Returns:
            The turns.
        """
        s = self.slots_of(route)
        return int((s[1:] != s[:-1]).sum())

    def euclid_to(self, point: tuple[int, int]) -> np.ndarray:
        """(N,) Euclidean distance of every cell centre to ``point``.

        Args:
            point: a cell ``(x, y)``.

        Returns:
            ``(N,)`` float64 distances, in cells.
        """
        xy = self.xy(np.arange(self.n_nodes))
        return np.hypot(xy[:, 0] - point[0], xy[:, 1] - point[1])


def _point(what: str, value: Any) -> tuple[int, int]:
    try:
        x, y = value
        if int(x) != x or int(y) != y:
            raise ValueError
        return int(x), int(y)
    except (TypeError, ValueError):
        raise ConfigError(f"{what} must be two whole numbers (x, y): {value!r}") from None


#: Move tables of recent maps by content (map, corner rule), least recently used dropped
#: first, up to _TABLE_CELLS cells in all (about 100 bytes of tables each). An experiment
#: builds a problem per run, and building a map's table is a sizeable part of a short run.
_TABLES: OrderedDict[tuple, tuple] = OrderedDict()
_TABLE_CELLS = 1 << 19
_TABLES_LOCK = threading.Lock()  # problems may be built in threads (a Dask worker's)
_table_cells = 0


def _tables(free: np.ndarray, corner: str) -> tuple:
    """``(neighbors, moves, costs, steps, n_free)`` of a map, read-only but ``steps``
    (the edge kernel's private table)."""
    global _table_cells
    key = (free.shape, corner, free.tobytes())
    with _TABLES_LOCK:
        found = _TABLES.get(key)
        if found is not None:
            _TABLES.move_to_end(key)
            return found
    neighbors = _neighbors(free, corner)
    moves = legal_bits(neighbors)  # a grid's own table: nothing to check
    costs = np.where(neighbors >= 0, SLOT_COSTS[None, :], np.inf)
    for table in (neighbors, moves, costs):
        table.flags.writeable = False
    found = (neighbors, moves, costs, step_table(free.shape[1]), int(free.sum()))
    with _TABLES_LOCK:
        if free.size <= _TABLE_CELLS and key not in _TABLES:
            _TABLES[key] = found
            _table_cells += free.size
            while _table_cells > _TABLE_CELLS:
                (shape, *_), _ = _TABLES.popitem(last=False)
                _table_cells -= shape[0] * shape[1]
    return found


def _neighbors(free: np.ndarray, corner: str) -> np.ndarray:
    """(H*W, 8) int32 target node of each legal move, -1 where the move is illegal."""
    h, w = free.shape
    padded = np.zeros((h + 2, w + 2), dtype=bool)
    padded[1:-1, 1:-1] = free
    ys, xs = np.mgrid[0:h, 0:w]
    out = np.full((h, w, 8), -1, dtype=np.int32)
    for k, (dx, dy) in enumerate(DIRS):
        ok = free & padded[1 + dy : h + 1 + dy, 1 + dx : w + 1 + dx]
        if dx and dy:
            side_x = padded[1 : h + 1, 1 + dx : w + 1 + dx]
            side_y = padded[1 + dy : h + 1 + dy, 1 : w + 1]
            if corner == "strict":
                ok &= side_x & side_y
            elif corner == "one-side":
                ok &= side_x | side_y
        out[..., k] = np.where(ok, (ys + dy) * w + (xs + dx), -1)
    return out.reshape(h * w, 8)
