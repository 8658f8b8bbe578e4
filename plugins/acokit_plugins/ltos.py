"""LTOS: PFACO's Lookahead Turning Optimization Strategy (paper section III-C, eq. 7).

What the paper specifies: the deposit ``Q / (L_k + Turn_k)`` (eq. 7), and in words only "a
forward-looking node reconfiguration mechanism" that "dynamically adjusts parent nodes in the
local search space during the search process, reducing redundant turns", with ants "endowed
with short-term memory" (section II), applied as "Updating the route of ant m by LTOS" after
each move (Algorithm 1). It states no rule for choosing the new parent and no depth.

What acokit chose (its reading, not the paper's text): when an ant reaches a node, the
earliest of the ``depth`` route nodes before the node's parent that reaches it in one legal
move becomes its parent, and the nodes in between leave the route (a look-back over the ant's
short-term memory of ``depth`` nodes, default 2). A one-move look-ahead reading (before
moving to j from i, check whether j is reachable from i's parent) makes the same route as this
look-back at depth 1, so it is ``ltos`` with ``depth = 1``, not a plugin of its own.

Measured (``benchmarks/results/ltos.md``): added to Ant System alone, this re-parenting and
deposit take AS's mean gap on the reconstructed 20x20 dataset from 18.3% to 0.67%, about 96%
of PFACO's whole advantage over AS; ADPI alone reaches 12.3% and PSPRS alone 8.7%.
"""

import attrs
import numpy as np
from numba import njit

import acokit
from acokit.construction import DROPPED
from acokit.ranges import Float, Int
from acokit.validators import flag, positive, positive_int
from acokit_plugins import parameters


@njit(inline="always")
def _slot_between(ctx, u, v):
    """Slot of the legal move from node u to node v, or -1 when there is none (a legal
    slot whose node-id change is v - u reaches v: legal moves never wrap a row)."""
    bits = ctx.moves[u]
    for s in range(8):
        if ctx.offsets[s] == v - u and (bits >> s) & 1:
            return s
    return -1


@njit(inline="always")
def reparent_step(ctx, P, A, k, node, slot, target):
    """LTOS in the walk: ant k has just reached ``target``; the earliest of the ``depth``
    route nodes before its parent that reaches it in one legal move becomes its parent,
    and the nodes in between leave the route. They stay tabu (so that, until an ant
    backtracks, its walk is the one post-walk re-parenting would have shortened), and are
    freed when the ant backs into a cell beside them (so that no way on is lost). Later
    moves, turns and backtracks see the re-parented route."""
    size = ctx.sizes[k]
    for back in range(min(int(P.depth), size - 2), 0, -1):
        s = _slot_between(ctx, ctx.routes[k, size - 2 - back], target)
        if s >= 0:
            for i in range(size - 1 - back, size - 1):  # tabu until the ant backs in beside it
                ctx.visited[k, ctx.routes[k, i] + ctx.pad] = DROPPED
            size -= back
            ctx.routes[k, size - 1] = target
            ctx.slots[k, size - 1] = s
            ctx.sizes[k] = size
            ctx.last_slot[k] = s
            return


#: LTOS's walk step: re-parenting after every move.
LTOS_STEPS = acokit.Steps(moved=reparent_step)


@njit(cache=True, nogil=True)
def reparent_routes(routes, sizes, success, neighbors, depth):
    """Re-parent each node of each successful route to the earliest of its ``depth`` earlier
    ancestors (beyond its parent) that reaches it in one legal move, dropping the nodes in
    between. Routes are edited in place; each shortcut replaces two or more moves by one,
    so length never grows.

    Args:
        routes: (M, L) int32 routes padded with -1; sizes: (M,) int32; success: (M,) bool.
        neighbors: (N, S) int32 legal move targets; depth: look-back T >= 1.
    """
    n_slots = neighbors.shape[1]
    for k in range(routes.shape[0]):
        if not success[k]:
            continue
        out = 1
        for i in range(1, sizes[k]):
            v = routes[k, i]
            routes[k, out] = v
            out += 1
            for back in range(min(depth, out - 2), 0, -1):
                u = routes[k, out - 2 - back]
                linked = False
                for s in range(n_slots):
                    if neighbors[u, s] == v:
                        linked = True
                        break
                if linked:
                    out -= back
                    routes[k, out - 1] = v
                    break
        routes[k, out : sizes[k]] = -1
        sizes[k] = out


@attrs.define(kw_only=True)
class _Ltos(acokit.Plugin):
    """What both LTOS plugins share: look-back depth and the deposit (not registered)."""

    claims = frozenset({"deposit_amount"})
    problems = frozenset({"grid"})

    Q: float = parameters.deposit_q()
    depth: int = attrs.field(default=2, validator=positive_int, metadata={"range": Int(1, 4)})
    turn_weight: float = attrs.field(
        default=1.0, validator=positive, metadata={"range": Float(0.1, 5.0, log=True)}
    )

    @acokit.hookimpl
    def acokit_deposit_amount(self, colony, lengths, turns):
        return self.Q / np.maximum(lengths + self.turn_weight * turns, 1e-12)


@attrs.define(kw_only=True)
class LTOS(_Ltos):
    """Walk re-parenting with short-term memory plus the deposit ``Q / (L_k + Turn_k)``.

    (a) Re-parenting, during the walk as the paper's Algorithm 1 places it (the rule itself is
    acokit's reading; see the module's text): each time an ant reaches a node v, it looks back
    ``depth`` nodes (acokit's parameter, default 2; the paper names no depth) beyond v's
    parent; the earliest of them that reaches v in one legal move becomes v's parent, and the
    nodes in between leave the route. They stay tabu until the ant backtracks into a cell beside
    them (a dead end), which frees them again, so that no way on is lost to a shortcut
    (kept tabu for good, an ant in a maze can lose the only way to the goal). The ant walks
    on from the re-parented route: its next turn factor sees the new last move, and a
    backtrack from v returns to the new parent. Until an ant backtracks, its walk is exactly
    the one that ``ltos-post-walk`` shortens after the walk. ``reparent = false`` keeps
    only (b).

    (b) Deposit amount ``Q / (L_k + turn_weight * Turn_k)`` (paper eq. 7 has weight 1).
    """

    name = "ltos"
    summary = "PFACO's Q/(L+Turn) deposit with acokit's look-back re-parenting during the walk"
    source = "Liu et al., PFACO, section III-C, eq. (7); the re-parenting rule is acokit's reading"

    reparent: bool = attrs.field(default=True, validator=flag)
    _part: acokit.WalkPart | None = attrs.field(default=None, init=False, repr=False, eq=False)

    @acokit.hookimpl
    def acokit_walk_steps(self, colony):
        if not self.reparent:
            return None
        if self._part is None or self._part.params["depth"] != self.depth:  # made once
            self._part = acokit.WalkPart(self.name, LTOS_STEPS, {"depth": self.depth})
        return self._part


@attrs.define(kw_only=True)
class LTOSPostWalk(_Ltos):
    """LTOS with re-parenting after the walk: the finished walks of each iteration are
    re-parented node by node with the same rule (`reparent_routes`), and the deposit
    ``Q / (L_k + turn_weight * Turn_k)``.

    That gives the same routes as ``ltos`` when no ant backtracks (dropped nodes stay tabu
    in both, and a turn-free rule does not depend on the heading); after a backtrack the
    walks differ, since here the ant steps back to the node it came from. acokit's LTOS
    before it re-parented in the walk (kept for comparison; not the paper's order).
    """

    name = "ltos-post-walk"
    summary = "LTOS re-parenting of the finished walks (post-walk) and Q/(L+Turn) deposit"
    source = (
        "Liu et al., PFACO, section III-C, eq. (7); acokit's re-parenting rule, "
        "moved after the walk"
    )

    @acokit.hookimpl
    def acokit_post_walk(self, colony, walks):
        reparent_routes(
            walks.routes, walks.sizes, walks.success, colony.problem.neighbors, self.depth
        )


PLUGINS = [LTOS, LTOSPostWalk]
