"""How every walk kernel draws: one implementation of each sampling rule, for every problem.

All draws come from the run's ``np.random.Generator`` through [`draw`][acokit.sampling.draw],
which calls the generator's own C routine, so a kernel's draws are bit for bit those of
``rng.random()``. The functions are compiled (numba) and inlined into the kernels that call
them; called from plain Python (the prototyping path of `acokit.construction`) they run compiled
on their own, with the same results.

The conventions, stated once:

* roulette: with ``cum[s]`` the running sum of ``weights[:s + 1]`` and ``r = u * total``
  (u uniform in [0, 1)), the choice is the first slot whose running sum exceeds ``r``; if
  rounding lifts ``r`` to the total, the last slot of positive weight;
* greedy: a slot of largest weight, ties broken uniformly at random among the equal maxima
  (one extra draw, only when there is a tie);
* all-zero weights: the kernel chooses uniformly among the legal candidates
  ([`uniform`][acokit.sampling.uniform]);
  rules are only asked to choose when the total weight is positive;
* the ACS local update ``tau <- (1 - xi) tau + xi tau0``
  ([`local_update`][acokit.sampling.local_update]).
"""

from __future__ import annotations

import ctypes

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic


@intrinsic
def _call_next_double(typingctx, fnptr, state):
    """Call a numpy BitGenerator's C ``next_double(state)`` through its address."""
    sig = types.float64(types.uintp, types.uintp)

    def codegen(context, builder, signature, args):
        fn_addr, state_addr = args
        fnty = ir.FunctionType(ir.DoubleType(), (context.get_value_type(types.uintp),))
        fn = builder.inttoptr(fn_addr, fnty.as_pointer())
        return builder.call(fn, (state_addr,))

    return sig, codegen


@njit(inline="always")
def draw(rng):
    """One uniform draw in [0, 1) from ``rng = rng_pointers(generator)``.

    The very C routine and state that ``generator.random()`` uses (numba's own ``Generator``
    support calls it the same way), so draws are bit for bit those of ``generator.random()``.

    Args:
        rng: the generator's pointers, ``rng_pointers(generator)`` (``ctx.rng`` in a step).

    Returns:
        The draw, float.
    """
    return _call_next_double(rng[0], rng[1])


def rng_pointers(rng: np.random.Generator) -> np.ndarray:
    """``(2,)`` uintp array: address of ``rng``'s ``next_double`` and of its state.

    Passing a ``Generator`` object into a numba kernel costs its unboxing on every call;
    these two addresses cost nothing, and [`draw`][acokit.sampling.draw] draws
    exactly what ``rng.random()`` would. The caller keeps ``rng`` alive while a kernel runs.

    Args:
        rng: the numpy generator.

    Returns:
        ``(2,)`` uintp: the two addresses.
    """
    global _LAST_POINTERS
    last = _LAST_POINTERS  # a run asks again every iteration; the cache holds rng alive
    if last is not None and last[0] is rng:
        return last[1]
    ct = rng.bit_generator.ctypes
    fn = ctypes.cast(ct.next_double, ctypes.c_void_p).value
    pointers = np.array([fn, ct.state_address], dtype=np.uintp)
    _LAST_POINTERS = (rng, pointers)
    return pointers


_LAST_POINTERS: tuple | None = None


@njit(inline="always")
def roulette(weights, cum, total, rng):
    """Slot drawn in proportion to ``weights`` (``cum``: their running sums, ``total > 0``).

    Args:
        weights: ``(S,)`` float64 weights, ``>= 0``.
        cum: ``(S,)`` float64 running sums of ``weights``.
        total: their sum, > 0.
        rng: the generator's pointers, ``rng_pointers(generator)`` (``ctx.rng`` in a step).

    Returns:
        The slot, int.
    """
    n = weights.shape[0]
    r = draw(rng) * total
    choice = 0
    for s in range(n):  # counting sums <= r instead of branching: the first sum > r
        choice += cum[s] <= r
    if choice >= n:  # r rounded up to the total: the last weighted slot
        for s in range(n):
            if weights[s] > 0.0:
                choice = s
    return choice


@njit(inline="always")
def greedy(weights, rng):
    """A slot of largest weight; ties broken uniformly at random (a draw only on a tie).

    Args:
        weights: ``(S,)`` float64 weights.
        rng: the generator's pointers, ``rng_pointers(generator)`` (``ctx.rng`` in a step).

    Returns:
        The slot, int.
    """
    n = weights.shape[0]
    best = weights[0]
    for s in range(1, n):  # branch-free passes: the walk inlines this into its hot loop
        best = max(best, weights[s])
    ties = 0
    choice = 0
    for s in range(n - 1, -1, -1):
        hit = weights[s] == best
        ties += hit
        choice = s if hit else choice
    if ties > 1:  # the pick-th maximum
        pick = min(int(draw(rng) * ties), ties - 1)
        seen = -1
        for s in range(n):
            hit = weights[s] == best
            seen += hit
            choice = s if hit and seen == pick else choice
    return choice


@njit(inline="always")
def uniform(free, n_free, rng):
    """One of the ``n_free`` slots where ``free`` is set, uniformly (``n_free >= 1``).

    Args:
        free: ``(S,)`` uint8, nonzero where a slot may be taken.
        n_free: how many are set, ``>= 1``.
        rng: the generator's pointers, ``rng_pointers(generator)`` (``ctx.rng`` in a step).

    Returns:
        The slot, int.
    """
    pick = min(int(draw(rng) * n_free), n_free - 1)
    seen = -1
    choice = -1
    for s in range(free.shape[0]):
        hit = free[s] != 0
        seen += hit
        if hit and seen == pick:
            choice = s
    return choice


@njit(inline="always")
def pseudo_random(weights, cum, total, q0, rng):
    """ACS's rule: with probability ``q0`` the greedy slot, else the roulette.

    Args:
        weights: ``(S,)`` float64 weights, ``>= 0``.
        cum: ``(S,)`` float64 running sums of ``weights``.
        total: their sum, > 0.
        q0: the probability of the greedy slot.
        rng: the generator's pointers, ``rng_pointers(generator)`` (``ctx.rng`` in a step).

    Returns:
        The slot, int.
    """
    if q0 > 0.0 and draw(rng) < q0:
        choice = greedy(weights, rng)
    else:
        choice = roulette(weights, cum, total, rng)
    return choice


@njit(inline="always")
def local_update(tau, node, slot, xi, tau0):
    """ACS's local update on one move: ``tau <- (1 - xi) tau + xi tau0``.

    Args:
        tau: ``(N, S)`` float64 pheromone, updated in place.
        node: the move's node.
        slot: the move's slot.
        xi: the local evaporation, in [0, 1].
        tau0: the value pheromone decays towards.
    """
    tau[node, slot] = (1.0 - xi) * tau[node, slot] + xi * tau0
