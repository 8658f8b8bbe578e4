"""What one iteration's construction produces: the walks, and the solutions taken from them."""

from __future__ import annotations

from collections.abc import Sequence

import attrs
import numpy as np


@attrs.frozen(eq=False)
class Solution:
    """A finished, successful walk: its node sequence, length and number of turns.

    What the colony keeps as [`Colony.best`][acokit.Colony] and ``iteration_best``, what
    a deposit selection keeps (``(solution, weight)`` pairs) and what elite lists hold.
    Frozen: a kept solution is never changed; ``route`` is a copy (or a view of a block
    copied from the iteration's routes), not the walk kernel's own array.

    Attributes:
        route: int32 node ids in walking order: on a grid the cells (``y * width + x``)
            from the start to the goal; on a TSP every city once, the return to the first
            implied.
        length: the route's length, as the problem measures it (octile moves on a grid,
            TSPLIB distances on a TSP).
        turns: the number of changes of direction along the route (0 on a TSP).
    """

    route: np.ndarray
    length: float
    turns: int

    def better_than(self, other: Solution | None) -> bool:
        """Shorter wins; equal length (to 1e-9) is broken by fewer turns.

        Args:
            other: the solution to beat, or None (always beaten).

        Returns:
            Whether this one is better.
        """
        if other is None:
            return True
        if abs(self.length - other.length) > 1e-9:
            return self.length < other.length
        return self.turns < other.turns


@attrs.frozen(eq=False)
class Selection:
    """What deposits in one iteration: walks of this iteration by index, each with a weight,
    then kept solutions (the best so far, elites), each with a weight.

    What the hook ``acokit_deposit_selection`` returns when it chooses among the iteration's
    walks: a walk that only deposits needs no [`Solution`][acokit.Solution] (making one per
    selected ant would be most of the cost of an all-ants deposit). The engine
    deposits the walks first, in the order given, then the solutions; ``Selection(ants, w)``
    deposits exactly what the list ``[(walks.solution(k), w_k) for k in ants]`` does.

    Attributes:
        ants: ``(n,)`` indices of successful walks of this iteration.
        weights: ``(n,)`` weight of each, or one number for all.
        solutions: ``(solution, weight)`` pairs deposited after the walks.
    """

    ants: np.ndarray
    weights: np.ndarray | float = 1.0
    solutions: Sequence[tuple[Solution, float]] = ()

    def ant_weights(self) -> np.ndarray:
        """``(n,)`` float64: the weight of each of ``ants``.

        Returns:
            The weights, one per walk of ``ants``.
        """
        ants = np.asarray(self.ants)
        if isinstance(
            self.weights, float | int
        ):  # one for all: np.full is cheaper than broadcast_to
            return np.full(ants.shape, float(self.weights))
        return np.broadcast_to(np.asarray(self.weights, dtype=np.float64), ants.shape)

    def pairs(self, walks: Walks) -> list[tuple[Solution, float]]:
        """The same selection as ``(solution, weight)`` pairs, in deposit order (to look at).

        Args:
            walks: the iteration's walks, which ``ants`` index.

        Returns:
            This iteration's walks first, then the kept ``solutions``.
        """
        return [*zip(walks.solutions(self.ants), self.ant_weights().tolist(), strict=True),
                *self.solutions]  # fmt: skip


@attrs.define(eq=False)
class Walks:
    """All walks of one iteration.

    Attributes:
        routes: ``(M, L)`` int32 node ids; row k holds ``sizes[k]`` nodes, the rest is -1.
            L is at least the longest route (the grid's walks have exactly that width); a
            post-walk plugin that lengthens a route assigns a wider array.
        sizes: ``(M,)`` int32 number of nodes of each route.
        success: ``(M,)`` bool, the walk reached its goal.
        lengths: ``(M,)`` float64 route length (inf for failed walks), set by ``measure``.
        turns: ``(M,)`` int64 turns of each route, set by ``measure``.
        steps: total ant-steps the kernel made (moves plus backtracks), for throughput.
        dead_ends: ``(n_nodes * n_slots,)`` int32, per move (flat edge index) the number of
            times an ant found no legal move right after it; None if the kernel does not
            report dead ends.
        ant_state: per plugin that keeps per-ant state during the walk (``Steps.ant_fields``),
            its ``(M,)`` record array as the walk left it (``walks.ant_state["x"].alpha``).
    """

    routes: np.ndarray
    sizes: np.ndarray
    success: np.ndarray
    lengths: np.ndarray = attrs.field(factory=lambda: np.empty(0))
    turns: np.ndarray = attrs.field(factory=lambda: np.empty(0, dtype=np.int64))
    steps: int = 0
    dead_ends: np.ndarray | None = None
    ant_state: dict[str, np.ndarray] = attrs.field(factory=dict)
    _ranked: np.ndarray | None = attrs.field(default=None, init=False, repr=False)

    def solution(self, k: int) -> Solution:
        """Walk ``k`` as a [`Solution`][acokit.Solution] (its route copied).

        Args:
            k: the ant.

        Returns:
            Its route, length and turns.
        """
        return Solution(
            self.routes[k, : self.sizes[k]].copy(), float(self.lengths[k]), int(self.turns[k])
        )

    def solutions(self, ks: Sequence[int] | np.ndarray) -> list[Solution]:
        """``[solution(k) for k in ks]`` in one go: the routes are copied in one block, and
        each solution's route is a view of its row (a kept solution keeps that block alive).

        Args:
            ks: the ants.

        Returns:
            One solution per ant of ``ks``, in that order.
        """
        ks = np.asarray(ks, dtype=np.intp)
        block = self.routes[ks]  # fancy indexing: a copy
        columns = (a[ks].tolist() for a in (self.sizes, self.lengths, self.turns))
        rows = zip(block, *columns, strict=True)
        return [Solution(row[:size], length, turns) for row, size, length, turns in rows]

    def ranked(self) -> np.ndarray:
        """Indices of successful walks, best first (length, then turns).

        Computed once: the engine calls it after the walks are measured, and nothing
        changes them afterwards.

        Returns:
            ``(n_success,)`` indices into the walks.
        """
        if self._ranked is None:
            ok = np.asarray(self.success).nonzero()[0]  # methods over np.* functions: faster
            lengths = np.asarray(self.lengths)[ok].round(9)
            self._ranked = ok.take(np.lexsort((np.asarray(self.turns)[ok], lengths)))
        return self._ranked
