"""The points of a walk at which a plugin's compiled step functions run: their contracts.

A walk kernel (one per problem: the grid's in `acokit.grid.walk`, the TSP's in
`acokit.tsp.kernels`) is written against the names below. For each composition of
plugins, `acokit.construction.compose` binds them to functions that call every
contributing plugin's step function in variant order, and compiles the kernel once per
machine. The stubs here only document each point and keep the kernel sources readable.

Every step function receives ``(ctx, P, A, k, ...)``:

* ``ctx``: the walk's state, a named tuple of arrays shared by all ants (see
  `acokit.grid.walk.GridWalk` and `acokit.tsp.kernels.TourWalk`);
* ``P``: the plugin's parameters for this iteration, a record with one float64 field per
  key of its [`WalkPart`][acokit.construction.WalkPart] ``params`` (``P.alpha``);
* ``A``: the plugin's per-ant state, a record array of ``n_ants`` rows with the fields it
  declares in ``Steps.ant_fields`` (``A[k].alpha``), zeroed at the start of every call;
* ``k``: the ant.

Which plugin supplies which point: the construction rule supplies ``weight``, ``choose``
and ``dead_end``; any plugin (the rule included) may supply ``prepare``, ``begin``,
``moved`` and ``end``, which then run for each contributor in variant order.

Attributes:
    BACKTRACK (int): what ``dead_end`` returns to step back to the previous cell (the dead
        cell stays tabu).
    KILL (int): what ``dead_end`` returns to end the walk unsuccessfully.
    DROPPED (int): the grid's ``ctx.visited`` value of a cell that a step took off the
        route (LTOS's re-parenting): tabu like a visited cell, until the ant backs into
        one of its neighbours (a dead end), which frees it again, so that no way on is
        lost to a shortcut.
"""

from __future__ import annotations

#: What ``dead_end`` returns: step back to the previous cell (the dead cell stays tabu),
#: or end the walk unsuccessfully.
BACKTRACK, KILL = 0, 1

#: The grid's ``ctx.visited`` value of a cell that a step took off the route (LTOS's
#: re-parenting): tabu like a visited cell, until the ant backs into one of its neighbours
#: (a dead end), which frees it again, so that no way on is lost to a shortcut.
DROPPED = 2


def borrowed(array):
    """An array as the walk's ``ctx`` holds it: itself on the plain-Python path; compiled,
    a view numba does not reference-count (`acokit.construction.arrays`).

    Args:
        array: a numpy array the caller keeps alive.

    Returns:
        ``array`` (plain Python) or a borrowed view of it (compiled).
    """
    return array


#: Index type of the kernels' hot loops: ``np.uintp`` when compiled (no wrap-around test on
#: negative indices), ``int`` on the plain-Python path.
U = int


def _unbound(point: str):
    def stub(*args):
        raise RuntimeError(f"walk point '{point}' is bound per composition (acokit.construction)")

    stub.__name__ = f"{point}_"
    return stub


prepare_ = _unbound("prepare")
"""``prepare(ctx, P, A)``: once per kernel call, before any ant moves (fill ``ctx.table``)."""

begin_ = _unbound("begin")
"""``begin(ctx, P, A, k)``: ant k starts its walk (draw its own parameters into ``A[k]``)."""

weight_ = _unbound("weight")
"""``weight(ctx, P, A, k, node, prev, s) -> float``: the weight of slot ``s`` from ``node``
after a move in slot ``prev`` (``n_slots`` for none). Evaluated once per step for every
slot of the node, in slot order (0 first), so that the kernel's loop has no branch (and a
step function may draw at slot 0 for the whole step, as ``epsilon-greedy`` does), and
multiplied by 0 where the move is illegal or its target visited; it must be finite and ``>= 0`` on every slot. A weight that looks
beyond the move checks that the slot is legal first (``ctx.neighbors[node, s] >= 0``)
and returns 0 where it is not."""

choose_ = _unbound("choose")
"""``choose(ctx, P, A, k, weights, cum, total) -> slot``: the move among the candidates;
``weights[s]`` is 0 for illegal or visited slots, ``cum`` their running sums, ``total > 0``
(the kernel itself chooses uniformly when every weight is 0)."""

moved_ = _unbound("moved")
"""``moved(ctx, P, A, k, node, slot, target)``: ant k moved from ``node`` through ``slot``
to ``target`` (``slot`` is -1 for a move that is none of the node's slots, as the TSP's
nearest-unvisited fallback). The move is already on the route; a plugin may rewrite the
route (``ctx.routes[k]``, ``ctx.sizes[k]``, and on the grid ``ctx.slots``/``ctx.last_slot``)
as long as it stays a chain of legal moves."""

dead_end_ = _unbound("dead_end")
"""``dead_end(ctx, P, A, k) -> BACKTRACK or KILL``: ant k has no legal unvisited move (grid)."""

end_ = _unbound("end")
"""``end(ctx, P, A, k)``: ant k's walk ended (``ctx.success[k]`` says whether it arrived)."""
