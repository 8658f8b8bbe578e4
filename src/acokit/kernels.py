"""What the transition phase hands to a problem's walk kernel, and generic array kernels."""

from __future__ import annotations

import ctypes
import math

import attrs
import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

from acokit.errors import ConfigError

DEAD_END_POLICIES = ("backtrack", "kill")


def _check(name: str, ok: bool, rule: str, value: object) -> None:
    if not ok:
        raise ConfigError(f"transition rule '{name}' must be {rule}: {value!r}")


@attrs.frozen
class TransitionRule:
    """How the walk kernel samples every ant's next move during one iteration.

    Attributes:
        alpha, beta: exponents of pheromone and heuristic.
        q0: probability of taking the best move outright (ACS pseudo-random rule); 0 = AS.
        xi: ACS local update ``tau <- (1 - xi) * tau + xi * tau0_local`` on each move; 0 = off.
        tau0_local: target of the local update.
        dead_end: ``"backtrack"`` (pop the dead cell, keep it tabu, choose again) or
            ``"kill"`` (the walk ends unsuccessfully).
        max_steps: step limit per walk (moves plus backtracks); None = the problem's default.
    """

    alpha: float = 1.0
    beta: float = 3.0
    q0: float = 0.0
    xi: float = 0.0
    tau0_local: float = 0.0
    dead_end: str = "backtrack"
    max_steps: int | None = None

    def __attrs_post_init__(self) -> None:
        for name in ("alpha", "beta", "q0", "xi", "tau0_local"):
            v = getattr(self, name)
            _check(name, isinstance(v, int | float) and math.isfinite(v), "finite", v)
        _check("q0", 0 <= self.q0 <= 1, "in [0, 1]", self.q0)
        _check("xi", 0 <= self.xi < 1, "in [0, 1)", self.xi)
        _check("dead_end", self.dead_end in DEAD_END_POLICIES, "backtrack or kill", self.dead_end)
        _check("max_steps", self.max_steps is None or self.max_steps >= 1, ">= 1", self.max_steps)


@attrs.frozen
class TransitionFactors:
    """Multiplicative transition factors from one plugin (see ``acokit_transition_factors``).

    Attributes:
        edge: ``(n_nodes, n_slots)`` factor per move, or None.
        turn: ``(n_slots + 1, n_slots)`` factor per (previous slot, next slot), row
            ``n_slots`` used for the first move; or None. Only problems with headings use it.
    """

    edge: np.ndarray | None = None
    turn: np.ndarray | None = None


def combine_factors(
    factors: list[TransitionFactors], n_nodes: int, n_slots: int
) -> tuple[np.ndarray | None, np.ndarray]:
    """Product of all edge factors (None when there are none) and of all turn factors."""
    edge = None
    turn = np.ones((n_slots + 1, n_slots))
    for f in factors:
        if f.edge is not None:
            edge = f.edge.astype(np.float64) if edge is None else edge * f.edge
        if f.turn is not None:
            turn = turn * f.turn
    if edge is not None and edge.shape != (n_nodes, n_slots):
        raise ConfigError(f"edge factor must have shape {(n_nodes, n_slots)}: {edge.shape}")
    return edge, turn


def deposit(tau: np.ndarray, edges: np.ndarray, amounts: np.ndarray) -> None:
    """Add ``amounts[k]`` to ``tau.flat[edges[k]]`` for every k, repeated edges summed."""
    edges = np.ascontiguousarray(edges, dtype=np.int64)
    amounts = np.ascontiguousarray(amounts, dtype=np.float64)
    if edges.ndim != 1 or edges.shape != amounts.shape:
        raise ValueError(f"edges {edges.shape} and amounts {amounts.shape} must be 1-d, one length")
    if not (tau.flags.c_contiguous and tau.flags.writeable and tau.dtype == np.float64):
        if edges.size and (edges.min() < 0 or edges.max() >= tau.size):
            raise ValueError(f"edge index out of range [0, {tau.size})")
        tau += np.bincount(edges, weights=amounts, minlength=tau.size).reshape(tau.shape)
        return
    flat = tau.reshape(-1)
    # Same sums as ``flat += np.bincount(edges, amounts)`` (each edge's amounts added in order,
    # then once to tau), touching only the deposited edges instead of all n_nodes x n_slots.
    _deposit_sparse(flat, edges, amounts, np.zeros(flat.size))


# --- compiled helpers shared by the problems' kernels -------------------------------------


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
def next_double(rng_ptrs):
    """One uniform draw in [0, 1) from ``rng_ptrs = rng_pointers(rng)`` inside a kernel.

    The very C routine and state that ``rng.random()`` uses (numba's own ``Generator``
    support calls it the same way), so draws are bit for bit those of ``rng.random()``.
    """
    return _call_next_double(rng_ptrs[0], rng_ptrs[1])


def rng_pointers(rng: np.random.Generator) -> np.ndarray:
    """``(2,)`` uintp array: address of ``rng``'s ``next_double`` and of its state.

    Passing a ``Generator`` object into a numba kernel costs about 30 us per call (its
    unboxing); these two addresses cost nothing, and :func:`next_double` draws exactly what
    ``rng.random()`` would. The caller keeps ``rng`` alive while a kernel runs.
    """
    ct = rng.bit_generator.ctypes
    fn = ctypes.cast(ct.next_double, ctypes.c_void_p).value
    return np.array([fn, ct.state_address], dtype=np.uintp)


@njit(cache=True, nogil=True)
def _deposit_sparse(flat, edges, amounts, scratch):
    # per edge: sum its amounts in order of appearance (as np.bincount does), then add once
    for i in range(edges.size):
        if edges[i] < 0 or edges[i] >= flat.size:
            raise ValueError("edge index out of range")
    for i in range(edges.size):
        scratch[edges[i]] += amounts[i]
    for i in range(edges.size):
        e = edges[i]
        v = scratch[e]
        if v != 0.0:  # adding 0.0 changes nothing; a repeated edge was added already
            flat[e] += v
            scratch[e] = 0.0
