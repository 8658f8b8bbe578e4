"""LTOS: PFACO's Lookahead Turning Optimization Strategy (paper section III-C, eq. 7)."""

import attrs
import numpy as np
from numba import njit

import acokit
from acokit.plugin import flag, positive, positive_int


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
class LTOS(acokit.Plugin):
    """Walk re-parenting with short-term memory plus the deposit ``Q / (L_k + Turn_k)``.

    (a) Re-parenting: when an ant reaches node v, it looks back ``depth`` (the paper's T,
    2 or 1) nodes beyond v's parent; the earliest of them that reaches v in one legal move
    becomes v's parent and the nodes in between leave the route. The paper does this during
    the walk; here it runs on the finished walks of the iteration. That gives the same
    routes when the ant never backtracked (dropped nodes stay tabu, and PFACO's transition
    rule does not depend on the heading); after a backtrack the walk itself may differ
    from an in-walk re-parenting, since the ant steps back to the node it came from.
    Set ``reparent = false`` to keep only (b).

    (b) Deposit amount ``Q / (L_k + turn_weight * Turn_k)`` (paper eq. 7 has weight 1).
    """

    name = "ltos"
    claims = frozenset({"deposit_amount"})
    problems = frozenset({"grid"})
    summary = "PFACO's look-back re-parenting and Q/(L+Turn) deposit"
    source = "Liu et al., PFACO, section III-C, eq. (7)"

    Q: float = attrs.field(default=2.0, validator=positive)
    depth: int = attrs.field(default=2, validator=positive_int)
    turn_weight: float = attrs.field(default=1.0, validator=positive)
    reparent: bool = attrs.field(default=True, validator=flag)

    @acokit.hookimpl
    def acokit_post_walk(self, colony, walks):
        if self.reparent:
            reparent_routes(
                walks.routes, walks.sizes, walks.success, colony.problem.neighbors, self.depth
            )

    @acokit.hookimpl
    def acokit_deposit_amount(self, colony, lengths, turns):
        return self.Q / np.maximum(lengths + self.turn_weight * turns, 1e-12)


PLUGINS = [LTOS]
